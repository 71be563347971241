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
    prepare_quietly(path, keys, rig, false)
}

/// As [`prepare`]; `quiet` keeps the keytime report off stderr (for progress-bar work).
pub fn prepare_quietly(
    path: &Path,
    keys: Option<&KeyList>,
    rig: Option<&PathBuf>,
    quiet: bool,
) -> Result<Prepared> {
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
    if !quiet {
        eprintln!("{}: keytimes {keys:?} ({source})", path.display());
    }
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

/// A motion file prepared for the library: its record (hash, descriptors, …) and analysis.
pub struct Recorded {
    pub prepared: Prepared,
    pub record: styledb::store::MotionRecord,
}

/// Reads, analyses and describes a motion for the library.
pub fn record(
    path: &Path,
    keys: Option<&KeyList>,
    action: Option<&str>,
    rig: Option<&PathBuf>,
    quiet: bool,
) -> Result<Recorded> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let prepared = prepare_quietly(path, keys, rig, quiet)?;
    let descriptors = styledb::descriptors::describe(&prepared.analysis, action);
    let record = styledb::store::MotionRecord {
        content_hash: styledb::store::content_hash(&bytes),
        name: path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        ),
        source_path: Some(path.display().to_string()),
        skeleton_signature: styledb::store::skeleton_signature(&prepared.motion.skeleton),
        frames: prepared.motion.clip.frame_count(),
        frame_rate: 1.0 / prepared.motion.clip.frame_time(),
        keytimes: prepared.analysis.keys.clone(),
        descriptors,
    };
    Ok(Recorded { prepared, record })
}
