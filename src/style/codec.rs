//! The one place that turns [`StyleFeatures`] into bytes and back.
//!
//! Layout: the magic `SFEAT`, one format-version byte, then the features in bincode 2.0.1
//! (serde, standard configuration); from version 2 on, the SHA-256 of everything before it
//! closes the file; from version 3 on, the features carry their posture statistics; from
//! version 4 on, postures have 45 numbers, the elbows after the paper's 39 (older files read
//! with no change of the elbows); from version 5 on, they carry the rest layout of the
//! reference's rig (older files read without one); from version 6 on, postures have 48
//! numbers, the head's place last (older files read with a head the style does not move,
//! and without their rest layout, so that the head's missing statistics anchor nothing);
//! from version 7 on, they carry the descriptors of their base's motion (older files read
//! without them, and `apply` applies them the paper's way); from version 8 on, postures have
//! 54 numbers, the shoulders' places over the clavicles last (older files read with
//! shoulders the style does not move); from version 9 on, they carry how far the base's
//! and the reference's wrists bend at most (older files read without, and their wrists
//! apply unbounded).
//! bincode is pinned and unmaintained, so it stays behind this module: a
//! later format can change the encoding behind a new version byte while old files still
//! decode.
//!
//! The checksum is there because bincode alone notices almost no damage: most flipped bits
//! inside a payload still decode, to different numbers. Version 1 files (no checksum) are
//! still read.

use std::io::Read;
use std::path::Path;

use sha2::{Digest, Sha256};

use crate::body::posture::{
    PAPER_POSTURE_LEN, POSTURE_LEN, POSTURE_LEN_WITHOUT_HEAD, POSTURE_LEN_WITHOUT_SHOULDERS,
};
use crate::style::features::StyleFeatures;
use crate::style::statistics::Statistics;

/// The first bytes of every encoded feature set.
pub const MAGIC: &[u8; 5] = b"SFEAT";

/// The format this build writes: version 9, bincode then a SHA-256 checksum; the features
/// carry their posture statistics, the reference's rest layout, the base's descriptors and
/// how far the wrists bend, and postures their elbows, the head's place and the shoulders'
/// places.
pub const FORMAT_VERSION: u8 = 9;

/// The format with postures of 54 numbers but without the wrists' bends: still read.
pub const FORMAT_VERSION_WITHOUT_WRISTS: u8 = 8;

/// The format with the base's descriptors but postures of 48 numbers (no shoulder places):
/// still read.
pub const FORMAT_VERSION_WITHOUT_SHOULDERS: u8 = 7;

/// The format with postures of 48 numbers but without the base's descriptors: still read.
pub const FORMAT_VERSION_WITHOUT_DESCRIPTORS: u8 = 6;

/// The format with the rest layout but postures of 45 numbers (no head place): still read.
pub const FORMAT_VERSION_WITHOUT_HEAD: u8 = 5;

/// The format with statistics and elbows but without the rest layout: still read.
pub const FORMAT_VERSION_WITHOUT_REST: u8 = 4;

/// The format with statistics but postures of the paper's 39 numbers: still read.
pub const FORMAT_VERSION_WITHOUT_ELBOWS: u8 = 3;

/// The format with a checksum but without posture statistics: still read.
pub const FORMAT_VERSION_WITHOUT_STATISTICS: u8 = 2;

/// The first format, without a checksum: still read.
pub const FORMAT_VERSION_UNCHECKED: u8 = 1;

/// Bytes of the checksum that closes a version 2 feature set.
pub const CHECKSUM_LEN: usize = 32;

/// Decoding refuses payloads that would need more than this much memory.
const LIMIT: usize = 64 << 20;

/// The largest feature file [`read_file`] reads (and blob the library takes): a real feature
/// set is tens of kilobytes, so anything near this is not one.
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// The largest magnitude a delta may have. Postures are normalised by limb lengths, so real
/// deltas are of order 1; values near `f64::MAX` come from broken input (a BVH value of
/// 1e308) and would overflow when applied.
pub const MAX_MAGNITUDE: f64 = 1e6;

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
    #[error("the feature data is corrupt: unknown format version {found}")]
    UnknownVersion { found: u8 },
    #[error(
        "the feature data is corrupt: its checksum does not match (the bytes changed after they were written)"
    )]
    Checksum,
    #[error("the feature data is corrupt: {0}")]
    Corrupt(String),
    /// Features that decode but cannot be applied (a number overflowed when they were
    /// extracted, from a broken input motion): refused before they are written.
    #[error("the features are not usable (is a value in an input file absurdly large?): {0}")]
    Unusable(String),
    #[error("{path}: {cause}")]
    Io { path: String, cause: std::io::Error },
    #[error("{path}: not a regular file")]
    NotAFile { path: String },
    #[error("{path}: larger than {MAX_FILE_BYTES} bytes, the most a feature file may have")]
    TooLarge { path: String },
}

/// The features as formats 1 and 2 laid them out: everything but the statistics.
#[derive(serde::Serialize, serde::Deserialize)]
struct FeaturesWithoutStatistics {
    resolution: usize,
    key_deltas: Vec<Vec<f64>>,
    time_warps: Vec<Vec<f64>>,
    duration_ratios: Vec<f64>,
    trajectory_deltas: Vec<ndarray::Array2<f64>>,
    base: crate::style::features::MotionInfo,
    reference: crate::style::features::MotionInfo,
}

/// The features as formats 7 and 8 laid them out: everything but the wrists' bends.
#[derive(serde::Serialize, serde::Deserialize)]
struct FeaturesWithoutWrists {
    resolution: usize,
    key_deltas: Vec<Vec<f64>>,
    time_warps: Vec<Vec<f64>>,
    duration_ratios: Vec<f64>,
    trajectory_deltas: Vec<ndarray::Array2<f64>>,
    base: crate::style::features::MotionInfo,
    reference: crate::style::features::MotionInfo,
    statistics: Option<(Statistics, Statistics)>,
    rest: Option<crate::body::rest::RestLayout>,
    base_descriptors: Option<crate::body::descriptors::Descriptors>,
}

impl From<FeaturesWithoutWrists> for StyleFeatures {
    fn from(f: FeaturesWithoutWrists) -> StyleFeatures {
        StyleFeatures {
            resolution: f.resolution,
            key_deltas: f.key_deltas,
            time_warps: f.time_warps,
            duration_ratios: f.duration_ratios,
            trajectory_deltas: f.trajectory_deltas,
            base: f.base,
            reference: f.reference,
            statistics: f.statistics,
            rest: f.rest,
            base_descriptors: f.base_descriptors,
            wrists: None,
        }
    }
}

impl From<&StyleFeatures> for FeaturesWithoutWrists {
    fn from(f: &StyleFeatures) -> FeaturesWithoutWrists {
        FeaturesWithoutWrists {
            resolution: f.resolution,
            key_deltas: f.key_deltas.clone(),
            time_warps: f.time_warps.clone(),
            duration_ratios: f.duration_ratios.clone(),
            trajectory_deltas: f.trajectory_deltas.clone(),
            base: f.base.clone(),
            reference: f.reference.clone(),
            statistics: f.statistics.clone(),
            rest: f.rest,
            base_descriptors: f.base_descriptors.clone(),
        }
    }
}

/// The features as formats 5 and 6 laid them out: everything but the base's descriptors.
#[derive(serde::Serialize, serde::Deserialize)]
struct FeaturesWithoutDescriptors {
    resolution: usize,
    key_deltas: Vec<Vec<f64>>,
    time_warps: Vec<Vec<f64>>,
    duration_ratios: Vec<f64>,
    trajectory_deltas: Vec<ndarray::Array2<f64>>,
    base: crate::style::features::MotionInfo,
    reference: crate::style::features::MotionInfo,
    statistics: Option<(Statistics, Statistics)>,
    rest: Option<crate::body::rest::RestLayout>,
}

impl From<FeaturesWithoutDescriptors> for FeaturesWithoutWrists {
    fn from(f: FeaturesWithoutDescriptors) -> FeaturesWithoutWrists {
        FeaturesWithoutWrists {
            resolution: f.resolution,
            key_deltas: f.key_deltas,
            time_warps: f.time_warps,
            duration_ratios: f.duration_ratios,
            trajectory_deltas: f.trajectory_deltas,
            base: f.base,
            reference: f.reference,
            statistics: f.statistics,
            rest: f.rest,
            base_descriptors: None,
        }
    }
}

impl From<FeaturesWithoutWrists> for FeaturesWithoutDescriptors {
    fn from(f: FeaturesWithoutWrists) -> FeaturesWithoutDescriptors {
        FeaturesWithoutDescriptors {
            resolution: f.resolution,
            key_deltas: f.key_deltas,
            time_warps: f.time_warps,
            duration_ratios: f.duration_ratios,
            trajectory_deltas: f.trajectory_deltas,
            base: f.base,
            reference: f.reference,
            statistics: f.statistics,
            rest: f.rest,
        }
    }
}

/// The features as formats 3 and 4 laid them out: everything but the rest layout.
#[derive(serde::Serialize, serde::Deserialize)]
struct FeaturesWithoutRest {
    resolution: usize,
    key_deltas: Vec<Vec<f64>>,
    time_warps: Vec<Vec<f64>>,
    duration_ratios: Vec<f64>,
    trajectory_deltas: Vec<ndarray::Array2<f64>>,
    base: crate::style::features::MotionInfo,
    reference: crate::style::features::MotionInfo,
    statistics: Option<(Statistics, Statistics)>,
}

impl From<FeaturesWithoutRest> for StyleFeatures {
    fn from(f: FeaturesWithoutRest) -> StyleFeatures {
        StyleFeatures {
            resolution: f.resolution,
            key_deltas: f.key_deltas,
            time_warps: f.time_warps,
            duration_ratios: f.duration_ratios,
            trajectory_deltas: f.trajectory_deltas,
            base: f.base,
            reference: f.reference,
            statistics: f.statistics,
            rest: None,
            base_descriptors: None,
            wrists: None,
        }
    }
}

impl From<&StyleFeatures> for FeaturesWithoutRest {
    fn from(f: &StyleFeatures) -> FeaturesWithoutRest {
        FeaturesWithoutRest {
            resolution: f.resolution,
            key_deltas: f.key_deltas.clone(),
            time_warps: f.time_warps.clone(),
            duration_ratios: f.duration_ratios.clone(),
            trajectory_deltas: f.trajectory_deltas.clone(),
            base: f.base.clone(),
            reference: f.reference.clone(),
            statistics: f.statistics.clone(),
        }
    }
}

impl From<FeaturesWithoutStatistics> for FeaturesWithoutRest {
    fn from(f: FeaturesWithoutStatistics) -> FeaturesWithoutRest {
        FeaturesWithoutRest {
            resolution: f.resolution,
            key_deltas: f.key_deltas,
            time_warps: f.time_warps,
            duration_ratios: f.duration_ratios,
            trajectory_deltas: f.trajectory_deltas,
            base: f.base,
            reference: f.reference,
            statistics: None,
        }
    }
}

impl From<FeaturesWithoutRest> for FeaturesWithoutStatistics {
    fn from(f: FeaturesWithoutRest) -> FeaturesWithoutStatistics {
        FeaturesWithoutStatistics {
            resolution: f.resolution,
            key_deltas: f.key_deltas,
            time_warps: f.time_warps,
            duration_ratios: f.duration_ratios,
            trajectory_deltas: f.trajectory_deltas,
            base: f.base,
            reference: f.reference,
        }
    }
}

/// The bytes of `features`. It encodes whatever it is given; [`write_file`] and the library
/// call [`validate`] first, so that no file or row is written that every reader would refuse.
pub fn encode(features: &StyleFeatures) -> Vec<u8> {
    encode_as(features, FORMAT_VERSION).expect("the current format is known")
}

/// The bytes of `features` in an older `version` (8, without the wrists' bends; 7, also
/// postures without the shoulders' places; 6, also without the base's descriptors; 5,
/// also postures without the head's place; 4, also without the rest layout; 3, also
/// postures without the elbows; 1 or 2, which also have no statistics: for a reader that
/// predates them) or the current one; `None` for a version this build does not write.
pub fn encode_as(features: &StyleFeatures, version: u8) -> Option<Vec<u8>> {
    let mut out = MAGIC.to_vec();
    out.push(version);
    let config = bincode::config::standard();
    let narrow;
    let features = match version {
        FORMAT_VERSION | FORMAT_VERSION_WITHOUT_WRISTS => features,
        FORMAT_VERSION_WITHOUT_SHOULDERS | FORMAT_VERSION_WITHOUT_DESCRIPTORS => {
            narrow = narrowed(features, POSTURE_LEN_WITHOUT_SHOULDERS);
            &narrow
        }
        FORMAT_VERSION_WITHOUT_HEAD | FORMAT_VERSION_WITHOUT_REST => {
            narrow = narrowed(features, POSTURE_LEN_WITHOUT_HEAD);
            &narrow
        }
        _ => {
            narrow = narrowed(features, PAPER_POSTURE_LEN);
            &narrow
        }
    };
    match version {
        FORMAT_VERSION => bincode::serde::encode_into_std_write(features, &mut out, config),
        FORMAT_VERSION_WITHOUT_WRISTS | FORMAT_VERSION_WITHOUT_SHOULDERS => {
            bincode::serde::encode_into_std_write(
                FeaturesWithoutWrists::from(features),
                &mut out,
                config,
            )
        }
        FORMAT_VERSION_WITHOUT_DESCRIPTORS | FORMAT_VERSION_WITHOUT_HEAD => {
            bincode::serde::encode_into_std_write(
                FeaturesWithoutDescriptors::from(FeaturesWithoutWrists::from(features)),
                &mut out,
                config,
            )
        }
        FORMAT_VERSION_WITHOUT_REST | FORMAT_VERSION_WITHOUT_ELBOWS => {
            bincode::serde::encode_into_std_write(
                FeaturesWithoutRest::from(features),
                &mut out,
                config,
            )
        }
        FORMAT_VERSION_WITHOUT_STATISTICS | FORMAT_VERSION_UNCHECKED => {
            bincode::serde::encode_into_std_write(
                FeaturesWithoutStatistics::from(FeaturesWithoutRest::from(features)),
                &mut out,
                config,
            )
        }
        _ => return None,
    }
    .expect("style features always encode into memory");
    if version != FORMAT_VERSION_UNCHECKED {
        let digest = Sha256::digest(&out);
        out.extend_from_slice(&digest);
    }
    Some(out)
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
    let payload = match version {
        FORMAT_VERSION
        | FORMAT_VERSION_WITHOUT_WRISTS
        | FORMAT_VERSION_WITHOUT_SHOULDERS
        | FORMAT_VERSION_WITHOUT_DESCRIPTORS
        | FORMAT_VERSION_WITHOUT_HEAD
        | FORMAT_VERSION_WITHOUT_REST
        | FORMAT_VERSION_WITHOUT_ELBOWS
        | FORMAT_VERSION_WITHOUT_STATISTICS => {
            let body_len = bytes
                .len()
                .checked_sub(CHECKSUM_LEN)
                .filter(|&n| n > MAGIC.len())
                .ok_or_else(|| CodecError::Corrupt("too short for its checksum".into()))?;
            let (body, checksum) = bytes.split_at(body_len);
            if Sha256::digest(body).as_slice() != checksum {
                return Err(CodecError::Checksum);
            }
            &payload[..payload.len() - CHECKSUM_LEN]
        }
        FORMAT_VERSION_UNCHECKED => payload,
        found if found > FORMAT_VERSION => return Err(CodecError::Version { found }),
        found => return Err(CodecError::UnknownVersion { found }),
    };
    let config = bincode::config::standard().with_limit::<LIMIT>();
    let corrupt = |e: bincode::error::DecodeError| CodecError::Corrupt(e.to_string());
    let (features, used): (StyleFeatures, usize) = if version >= FORMAT_VERSION {
        bincode::serde::decode_from_slice(payload, config).map_err(corrupt)?
    } else if version >= FORMAT_VERSION_WITHOUT_SHOULDERS {
        let (older, used): (FeaturesWithoutWrists, usize) =
            bincode::serde::decode_from_slice(payload, config).map_err(corrupt)?;
        (older.into(), used)
    } else if version >= FORMAT_VERSION_WITHOUT_HEAD {
        let (older, used): (FeaturesWithoutDescriptors, usize) =
            bincode::serde::decode_from_slice(payload, config).map_err(corrupt)?;
        (FeaturesWithoutWrists::from(older).into(), used)
    } else if version >= FORMAT_VERSION_WITHOUT_ELBOWS {
        let (older, used): (FeaturesWithoutRest, usize) =
            bincode::serde::decode_from_slice(payload, config).map_err(corrupt)?;
        (older.into(), used)
    } else {
        let (older, used): (FeaturesWithoutStatistics, usize) =
            bincode::serde::decode_from_slice(payload, config).map_err(corrupt)?;
        (FeaturesWithoutRest::from(older).into(), used)
    };
    if used != payload.len() {
        return Err(CodecError::Corrupt(format!(
            "{} bytes after the features",
            payload.len() - used
        )));
    }
    let features = match version {
        FORMAT_VERSION | FORMAT_VERSION_WITHOUT_WRISTS => features,
        FORMAT_VERSION_WITHOUT_SHOULDERS | FORMAT_VERSION_WITHOUT_DESCRIPTORS => {
            widened(features, POSTURE_LEN_WITHOUT_SHOULDERS).map_err(CodecError::Corrupt)?
        }
        FORMAT_VERSION_WITHOUT_HEAD | FORMAT_VERSION_WITHOUT_REST => StyleFeatures {
            rest: None,
            ..widened(features, POSTURE_LEN_WITHOUT_HEAD).map_err(CodecError::Corrupt)?
        },
        _ => widened(features, PAPER_POSTURE_LEN).map_err(CodecError::Corrupt)?,
    };
    validate(&features).map_err(CodecError::Corrupt)?;
    Ok(features)
}

/// `features` with every posture cut to its first `len` numbers, as older formats hold them
/// (39, the paper's, in formats 3 and older; 45, without the head, in formats 4 and 5; 48,
/// without the shoulders, in formats 6 and 7).
fn narrowed(features: &StyleFeatures, len: usize) -> StyleFeatures {
    let cut = |v: &Vec<f64>| v[..v.len().min(len)].to_vec();
    let mut f = features.clone();
    f.key_deltas = f.key_deltas.iter().map(cut).collect();
    f.trajectory_deltas = f
        .trajectory_deltas
        .iter()
        .map(|q| {
            let columns = q.ncols().min(len);
            q.slice(ndarray::s![.., ..columns]).to_owned()
        })
        .collect();
    if let Some((base, reference)) = &mut f.statistics {
        for st in [base, reference] {
            st.mean = cut(&st.mean);
            st.spread = cut(&st.spread);
        }
    }
    f
}

/// `features` of an older format, postures of `len` numbers extended by the fields it did
/// not have, which the style then does not change: zero deltas, and statistics alike in
/// base and reference.
///
/// # Errors
/// A message naming the first posture row of another length than its format's: a row
/// already as long as today's would otherwise pass [`validate`] unwidened.
fn widened(mut f: StyleFeatures, len: usize) -> Result<StyleFeatures, String> {
    let rows = f
        .key_deltas
        .iter()
        .map(|d| ("a key delta", d.len()))
        .chain(
            f.trajectory_deltas
                .iter()
                .map(|q| ("a trajectory delta", q.ncols())),
        )
        .chain(f.statistics.iter().flat_map(|(b, r)| {
            [b, r].into_iter().flat_map(|st| {
                [
                    ("statistics", st.mean.len()),
                    ("statistics", st.spread.len()),
                ]
            })
        }));
    for (what, n) in rows {
        if n != len {
            return Err(format!(
                "{what} with {n} numbers in a format whose postures have {len}"
            ));
        }
    }
    let extend = |v: &mut Vec<f64>| {
        if v.len() == len {
            v.resize(POSTURE_LEN, 0.0);
        }
    };
    f.key_deltas.iter_mut().for_each(extend);
    for q in &mut f.trajectory_deltas {
        if q.ncols() == len {
            let mut wide = ndarray::Array2::zeros((q.nrows(), POSTURE_LEN));
            wide.slice_mut(ndarray::s![.., ..len]).assign(q);
            *q = wide;
        }
    }
    if let Some((base, reference)) = &mut f.statistics {
        for st in [base, reference] {
            extend(&mut st.mean);
            extend(&mut st.spread);
        }
    }
    Ok(f)
}

/// Checks that the parts of a feature set fit together and that every number is usable.
///
/// # Errors
/// A message saying what does not fit, or which number is wrong and where.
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
        return Err(format!("a key delta without {POSTURE_LEN} numbers"));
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
    let bad = |v: f64| !v.is_finite() || v.abs() > MAX_MAGNITUDE;
    for (k, d) in f.key_deltas.iter().enumerate() {
        if let Some((i, v)) = d.iter().enumerate().find(|(_, v)| bad(**v)) {
            return Err(format!("key delta {k}, posture value {i} is {v:e}"));
        }
    }
    for (s, w) in f.time_warps.iter().enumerate() {
        if let Some((i, v)) = w.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(format!("time warp of segment {s}, sample {i} is {v:e}"));
        }
    }
    for (s, v) in f.duration_ratios.iter().enumerate() {
        if !(v.is_finite() && *v > 0.0 && *v <= MAX_MAGNITUDE) {
            return Err(format!("duration ratio of segment {s} is {v:e}"));
        }
    }
    for (s, q) in f.trajectory_deltas.iter().enumerate() {
        if let Some(((t, i), v)) = q.indexed_iter().find(|(_, v)| bad(**v)) {
            return Err(format!(
                "trajectory delta of segment {s}, sample {t}, posture value {i} is {v:e}"
            ));
        }
    }
    if let Some((base, reference)) = &f.statistics {
        for (which, st) in [("base", base), ("reference", reference)] {
            if st.mean.len() != POSTURE_LEN || st.spread.len() != POSTURE_LEN {
                return Err(format!("{which} statistics without {POSTURE_LEN} numbers"));
            }
            let numbers = st.mean.iter().chain(&st.spread).enumerate();
            if let Some((i, v)) = numbers.clone().find(|(_, v)| bad(**v)) {
                return Err(format!("{which} statistics, value {i} is {v:e}"));
            }
            if let Some((i, v)) = st.spread.iter().enumerate().find(|(_, v)| **v < 0.0) {
                return Err(format!("{which} statistics, spread {i} is {v:e}"));
            }
        }
    }
    if f.rest.is_some_and(|r| !r.is_valid()) {
        return Err("a rest layout direction that is not a unit vector".into());
    }
    if let Some(w) = &f.wrists
        && let Some(v) = w
            .base
            .iter()
            .chain(&w.reference)
            .find(|v| !(v.is_finite() && (0.0..=std::f64::consts::PI).contains(*v)))
    {
        return Err(format!(
            "a wrist bend of {v:e}, not an angle within half a turn"
        ));
    }
    if let Some(d) = &f.base_descriptors {
        d.check_numbers()
            .map_err(|e| format!("base motion's descriptors: {e}"))?;
        // Extraction describes the base without a label (labels are the library's, kept
        // with its rows), so a label here is not one this format writes.
        if d.action.is_some() {
            return Err(
                "base motion's descriptors carry an action label, which feature \
                        files do not"
                    .into(),
            );
        }
    }
    for (which, m) in [("base", &f.base), ("reference", &f.reference)] {
        let numbers = [
            ("frame time", m.frame_time),
            ("leg length", m.leg_length),
            ("arm length", m.arm_length),
        ];
        for (what, v) in numbers {
            if !v.is_finite() {
                return Err(format!("{which} motion: {what} is {v:e}"));
            }
        }
        if m.frame_time <= 0.0 {
            return Err(format!("{which} motion: frame time is {:e}", m.frame_time));
        }
        if let Some((s, v)) = m
            .segment_seconds
            .iter()
            .enumerate()
            .find(|(_, v)| !v.is_finite())
        {
            return Err(format!("{which} motion: segment {s} lasts {v:e} s"));
        }
    }
    Ok(())
}

/// Writes `features` to `path`.
///
/// # Errors
/// [`CodecError::Unusable`] for features that [`validate`] refuses (nothing is written then),
/// or [`CodecError::Io`] naming the path.
pub fn write_file(features: &StyleFeatures, path: impl AsRef<Path>) -> Result<(), CodecError> {
    let path = path.as_ref();
    validate(features).map_err(CodecError::Unusable)?;
    let bytes = encode(features);
    std::fs::write(path, bytes).map_err(|source| CodecError::Io {
        path: path.display().to_string(),
        cause: source,
    })
}

/// Reads features from `path`.
///
/// # Errors
/// [`CodecError::Io`] naming the path, [`CodecError::NotAFile`] for a device, pipe or folder,
/// [`CodecError::TooLarge`] beyond [`MAX_FILE_BYTES`], or as [`decode`].
pub fn read_file(path: impl AsRef<Path>) -> Result<StyleFeatures, CodecError> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let io = |source| CodecError::Io {
        path: name.clone(),
        cause: source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    if !file.metadata().map_err(io)?.is_file() {
        return Err(CodecError::NotAFile { path: name });
    }
    // `take` as well as the size check: a file may grow while it is read.
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(CodecError::TooLarge { path: name });
    }
    decode(&bytes)
}
