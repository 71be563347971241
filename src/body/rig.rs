//! Rig files: a person's joint-name → role mapping (TOML, or JSON), which overrides the roles
//! [`Roles::find_with`] would find, and the template `styledb rig` writes.

use serde::{Deserialize, Serialize};

use crate::body::roles::{LEFT, RIGHT, Roles};
use crate::motion::skeleton::Skeleton;

/// A joint-name → role mapping that overrides what is found; every field optional.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pelvis: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub back: Option<Vec<String>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub neck: Option<Vec<String>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub head: Option<String>,
    #[serde(default, skip_serializing_if = "SideFile::is_empty")]
    pub left: SideFile,
    #[serde(default, skip_serializing_if = "SideFile::is_empty")]
    pub right: SideFile,
}

/// One side's roles in a [`RigFile`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SideFile {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clavicle: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper_arm: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elbow: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hand: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thigh: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub knee: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub foot: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub toe: Option<String>,
}

impl SideFile {
    fn is_empty(&self) -> bool {
        self == &SideFile::default()
    }
}

/// Why a rig file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum RigFileError {
    #[error("{path}: {cause}")]
    Io { path: String, cause: std::io::Error },
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
}

impl RigFile {
    /// Parses a rig file: TOML, or JSON when `path` ends in `.json`.
    ///
    /// # Errors
    /// [`RigFileError::Parse`] naming the path and what is wrong (an unknown key included).
    pub fn from_text(text: &str, path: &str) -> Result<RigFile, RigFileError> {
        let parse = |message: String| RigFileError::Parse {
            path: path.to_string(),
            message,
        };
        if path.to_ascii_lowercase().ends_with(".json") {
            serde_json::from_str(text).map_err(|e| parse(e.to_string()))
        } else {
            toml::from_str(text).map_err(|e| parse(e.to_string()))
        }
    }

    /// Reads and parses a rig file.
    ///
    /// # Errors
    /// [`RigFileError::Io`] if it cannot be read, else as [`RigFile::from_text`].
    pub fn read(path: impl AsRef<std::path::Path>) -> Result<RigFile, RigFileError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text =
            crate::body::sidecar::read_small_text(path).map_err(|source| RigFileError::Io {
                path: name.clone(),
                cause: source,
            })?;
        RigFile::from_text(&text, &name)
    }

    /// The rig file that names exactly `roles` on `skeleton`: the template `styledb rig`
    /// writes.
    pub fn from_roles(roles: &Roles, skeleton: &Skeleton) -> RigFile {
        let name = |j: usize| skeleton.names()[j].clone();
        let side = |s: usize| SideFile {
            clavicle: roles.arms[s].clavicle.map(name),
            upper_arm: Some(name(roles.arms[s].upper_arm)),
            elbow: Some(name(roles.arms[s].elbow)),
            hand: Some(name(roles.arms[s].hand)),
            thigh: Some(name(roles.legs[s].thigh)),
            knee: Some(name(roles.legs[s].knee)),
            foot: Some(name(roles.legs[s].foot)),
            toe: roles.legs[s].toe.map(name),
        };
        RigFile {
            pelvis: Some(name(roles.pelvis)),
            back: Some(roles.back.iter().map(|&j| name(j)).collect()),
            neck: Some(roles.neck.iter().map(|&j| name(j)).collect()),
            head: Some(name(roles.head)),
            left: side(LEFT),
            right: side(RIGHT),
        }
    }

    /// This rig file as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a rig file serialises")
    }
}
