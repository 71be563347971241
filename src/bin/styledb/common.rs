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
