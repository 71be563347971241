//! BVH text ↔ [`Bvh`], the file-format type.
//!
//! [`Bvh`] mirrors the file: joints in file (depth-first) order with their offsets, channel
//! lists and End Sites, and the motion as rows of channel values in degrees and file units.
//! It does no kinematics; [`crate::motion::skeleton`] turns it into the working types.
//!
//! I/O happens in few places: here ([`read_file`], [`BvhReader`] for streaming frame by frame,
//! [`write_file`] and [`write()`]), the keytime sidecar files ([`crate::body::sidecar`]), rig files
//! ([`crate::body::rig`]), the style library ([`crate::library::store`]) and the binary.

mod reader;
mod writer;

use std::fmt;

pub use reader::{
    BvhReader, MAX_FILE_BYTES, MAX_FRAMES, from_bytes, from_str, open_checked, read_file,
};
pub use writer::{format_number, to_string, write, write_file};

/// One channel of a BVH joint, named as in the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Channel {
    Xposition,
    Yposition,
    Zposition,
    Xrotation,
    Yrotation,
    Zrotation,
}

impl Channel {
    /// The channel's name as written in BVH files.
    pub fn as_str(self) -> &'static str {
        match self {
            Channel::Xposition => "Xposition",
            Channel::Yposition => "Yposition",
            Channel::Zposition => "Zposition",
            Channel::Xrotation => "Xrotation",
            Channel::Yrotation => "Yrotation",
            Channel::Zrotation => "Zrotation",
        }
    }

    /// Parses a channel name, ignoring ASCII case (`XPOSITION` and `xrotation` occur in the wild).
    pub fn from_name(name: &str) -> Option<Channel> {
        const ALL: [Channel; 6] = [
            Channel::Xposition,
            Channel::Yposition,
            Channel::Zposition,
            Channel::Xrotation,
            Channel::Yrotation,
            Channel::Zrotation,
        ];
        ALL.into_iter()
            .find(|c| c.as_str().eq_ignore_ascii_case(name))
    }

    /// The axis the channel acts along or about: 0 for X, 1 for Y, 2 for Z.
    pub fn axis(self) -> usize {
        match self {
            Channel::Xposition | Channel::Xrotation => 0,
            Channel::Yposition | Channel::Yrotation => 1,
            Channel::Zposition | Channel::Zrotation => 2,
        }
    }

    /// Whether this is one of the three rotation channels.
    pub fn is_rotation(self) -> bool {
        matches!(
            self,
            Channel::Xrotation | Channel::Yrotation | Channel::Zrotation
        )
    }

    /// The rotation channel about `axis` (0, 1, 2 for X, Y, Z).
    ///
    /// # Panics
    /// If `axis > 2`.
    pub fn rotation_about(axis: usize) -> Channel {
        [Channel::Xrotation, Channel::Yrotation, Channel::Zrotation][axis]
    }

    /// The position channel along `axis` (0, 1, 2 for X, Y, Z).
    ///
    /// # Panics
    /// If `axis > 2`.
    pub fn position_along(axis: usize) -> Channel {
        [Channel::Xposition, Channel::Yposition, Channel::Zposition][axis]
    }
}

impl fmt::Display for Channel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One `ROOT` or `JOINT` block of a BVH file.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhJoint {
    pub name: String,
    /// Index of the parent joint in [`Bvh::joints`]; `None` for a `ROOT`.
    pub parent: Option<usize>,
    pub offset: [f64; 3],
    /// Channels in file order.
    pub channels: Vec<Channel>,
    /// The `End Site` offset, when the block has one.
    pub end_site: Option<[f64; 3]>,
}

/// A whole BVH file: hierarchy and motion, values exactly as written (degrees, file units).
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    /// Joints in file order, which is depth-first: a parent always comes before its children.
    pub joints: Vec<BvhJoint>,
    /// Seconds per frame, as written after `Frame Time:`.
    pub frame_time: f64,
    pub frame_count: usize,
    /// `frame_count` rows of [`Bvh::channel_count`] values, row-major.
    pub values: Vec<f64>,
}

impl Bvh {
    /// Total number of channels over all joints: the number of values in one frame.
    pub fn channel_count(&self) -> usize {
        self.joints.iter().map(|j| j.channels.len()).sum()
    }

    /// The values of frame `index`.
    ///
    /// # Panics
    /// If `index >= frame_count` or `values` is shorter than the channel layout requires.
    pub fn frame(&self, index: usize) -> &[f64] {
        let n = self.channel_count();
        &self.values[index * n..(index + 1) * n]
    }
}

/// Why a BVH file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum BvhError {
    /// The file could not be opened, read or written.
    #[error("{path}: {cause}")]
    Io { path: String, cause: std::io::Error },
    /// The text is not valid BVH; `message` says what was expected and what was found.
    #[error("{file}:{line}:{col}: {message}")]
    Syntax {
        file: String,
        line: usize,
        col: usize,
        message: String,
    },
    /// Not a regular file (a folder, a device such as `/dev/zero`, a pipe).
    #[error("{path}: not a regular file")]
    NotAFile { path: String },
    /// Larger than [`MAX_FILE_BYTES`].
    #[error(
        "{path}: {bytes} bytes, more than the {MAX_FILE_BYTES} bytes (512 MiB) styledb reads from one motion or manifest file"
    )]
    TooLarge { path: String, bytes: u64 },
    /// A [`Bvh`] value that cannot be written (built by code, not read from a file).
    #[error("cannot write BVH: {0}")]
    Invalid(String),
}
