//! The one place that turns [`StyleFeatures`] into bytes and back.
//!
//! Layout: the magic `SFEAT`, one format-version byte, then the features in bincode 2.0.1
//! (serde, standard configuration). bincode is pinned and unmaintained, so it stays behind
//! this module: a later format can change the encoding behind a new version byte while old
//! files still decode.

use std::path::Path;

use crate::body::posture::POSTURE_LEN;
use crate::style::features::StyleFeatures;

/// The first bytes of every encoded feature set.
pub const MAGIC: &[u8; 5] = b"SFEAT";

/// The format this build writes (and the only one it reads so far).
pub const FORMAT_VERSION: u8 = 1;

/// Decoding refuses payloads that would need more than this much memory.
const LIMIT: usize = 64 << 20;

/// Why bytes are not a feature set this build can use.
#[derive(Debug, thiserror::Error)]
pub enum CodecError {
    #[error(
        "not a styledb feature file (it does not start with SFEAT): corrupt, or the wrong file"
    )]
    Magic,
    #[error(
        "feature format version {found} is newer than this styledb reads ({FORMAT_VERSION}); upgrade styledb"
    )]
    Version { found: u8 },
    #[error("the feature data is corrupt: {0}")]
    Corrupt(String),
    #[error("{path}: {cause}")]
    Io { path: String, cause: std::io::Error },
}

/// The bytes of `features`.
pub fn encode(features: &StyleFeatures) -> Vec<u8> {
    let mut out = MAGIC.to_vec();
    out.push(FORMAT_VERSION);
    let payload = bincode::serde::encode_to_vec(features, bincode::config::standard())
        .expect("style features always encode");
    out.extend(payload);
    out
}

/// Decodes and checks a feature set.
///
/// # Errors
/// [`CodecError::Magic`] for other data, [`CodecError::Version`] for a newer format,
/// [`CodecError::Corrupt`] for a payload that does not decode or whose parts do not fit
/// together (segment counts, sample counts, non-finite numbers).
pub fn decode(bytes: &[u8]) -> Result<StyleFeatures, CodecError> {
    let rest = bytes
        .strip_prefix(MAGIC.as_slice())
        .ok_or(CodecError::Magic)?;
    let (&version, payload) = rest
        .split_first()
        .ok_or_else(|| CodecError::Corrupt("no format version byte".into()))?;
    if version != FORMAT_VERSION {
        return Err(CodecError::Version { found: version });
    }
    let config = bincode::config::standard().with_limit::<LIMIT>();
    let (features, used): (StyleFeatures, usize) =
        bincode::serde::decode_from_slice(payload, config)
            .map_err(|e| CodecError::Corrupt(e.to_string()))?;
    if used != payload.len() {
        return Err(CodecError::Corrupt(format!(
            "{} bytes after the features",
            payload.len() - used
        )));
    }
    validate(&features).map_err(CodecError::Corrupt)?;
    Ok(features)
}

/// Checks that the parts of a feature set fit together.
///
/// # Errors
/// A message saying what does not fit.
pub fn validate(f: &StyleFeatures) -> Result<(), String> {
    let segments = f.time_warps.len();
    if segments == 0 {
        return Err("no segments".into());
    }
    if f.key_deltas.len() != segments + 1 {
        return Err(format!(
            "{} key deltas for {segments} segments",
            f.key_deltas.len()
        ));
    }
    if f.duration_ratios.len() != segments || f.trajectory_deltas.len() != segments {
        return Err("per-segment parts of different lengths".into());
    }
    if f.resolution < 2 {
        return Err(format!("resolution {}", f.resolution));
    }
    if f.key_deltas.iter().any(|d| d.len() != POSTURE_LEN) {
        return Err("a key delta without 39 numbers".into());
    }
    if f.time_warps.iter().any(|w| w.len() != f.resolution) {
        return Err("a time warp of the wrong length".into());
    }
    if f.trajectory_deltas
        .iter()
        .any(|q| q.shape() != [f.resolution, POSTURE_LEN])
    {
        return Err("a trajectory delta of the wrong shape".into());
    }
    let finite = f.key_deltas.iter().flatten().all(|v| v.is_finite())
        && f.time_warps.iter().flatten().all(|v| v.is_finite())
        && f.duration_ratios.iter().all(|v| v.is_finite() && *v > 0.0)
        && f.trajectory_deltas
            .iter()
            .all(|q| q.iter().all(|v| v.is_finite()));
    if !finite {
        return Err("non-finite numbers".into());
    }
    Ok(())
}

/// Writes `features` to `path`.
///
/// # Errors
/// [`CodecError::Io`] naming the path.
pub fn write_file(features: &StyleFeatures, path: impl AsRef<Path>) -> Result<(), CodecError> {
    let path = path.as_ref();
    std::fs::write(path, encode(features)).map_err(|source| CodecError::Io {
        path: path.display().to_string(),
        cause: source,
    })
}

/// Reads features from `path`.
///
/// # Errors
/// [`CodecError::Io`] naming the path, or as [`decode`].
pub fn read_file(path: impl AsRef<Path>) -> Result<StyleFeatures, CodecError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| CodecError::Io {
        path: path.display().to_string(),
        cause: source,
    })?;
    decode(&bytes)
}
