//! Argument handling shared by several subcommands.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use styledb::kinematics::forward_clip;
use styledb::roles::{RigFile, Roles};

/// The joint roles of `motion`, with `rig`'s overrides.
pub fn find_roles(motion: &styledb::Motion, rig: Option<&PathBuf>) -> Result<Roles> {
    let rig = match rig {
        Some(p) => RigFile::read(p)?,
        None => RigFile::default(),
    };
    let poses = forward_clip(&motion.skeleton, &motion.clip);
    Ok(Roles::find_with(&motion.skeleton, Some(&poses), &rig)?)
}

/// Reads a motion and its roles, naming the file in any error.
pub fn load(path: &Path, rig: Option<&PathBuf>) -> Result<(styledb::Motion, Roles)> {
    let motion = styledb::read_motion(path)?;
    let roles =
        find_roles(&motion, rig).with_context(|| format!("{}: joint roles", path.display()))?;
    Ok((motion, roles))
}

/// A `--keys 0,14,29` list (commas or spaces).
#[derive(Clone, Debug)]
pub struct KeyList(pub Vec<usize>);

impl std::str::FromStr for KeyList {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        styledb::keytimes::parse_list(text).map(KeyList)
    }
}

/// A motion read, mapped and analysed with its keytimes (flag, else sidecar, else
/// automatic), reporting on stderr which keytimes it used.
pub struct Prepared {
    pub motion: styledb::Motion,
    pub roles: Roles,
    pub analysis: styledb::features::Analysis,
    pub period: Option<usize>,
}

pub fn prepare(path: &Path, keys: Option<&KeyList>, rig: Option<&PathBuf>) -> Result<Prepared> {
    let (motion, roles) = load(path, rig)?;
    let (keys, source, period) = styledb::keytimes::resolve(
        path,
        keys.map(|k| k.0.as_slice()),
        &motion.skeleton,
        &roles,
        &motion.clip,
    )
    .with_context(|| format!("{}: keytimes", path.display()))?;
    let cyclic = styledb::keytimes::detect(&motion.skeleton, &roles, &motion.clip).cyclic;
    eprintln!("{}: keytimes {keys:?} ({source})", path.display());
    let analysis = styledb::features::analyse(
        &motion.skeleton,
        &roles,
        &motion.clip,
        &keys,
        period,
        cyclic,
    );
    Ok(Prepared {
        motion,
        roles,
        analysis,
        period,
    })
}
