//! The curator's everyday edits as pure functions: trim frames, resample to another frame
//! rate, re-express rotation channels in another order.

use std::fmt;
use std::str::FromStr;

use crate::bvh::{Bvh, Channel};
use crate::motion::euler::RotationOrder;
use crate::motion::skeleton::{Clip, Skeleton};

/// Why an edit could not be made.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum EditError {
    #[error("frame range {range} is outside the clip's frames 0..{frames}")]
    OutOfRange { range: FrameRange, frames: usize },
    #[error("frame range {0} selects no frames")]
    EmptyRange(FrameRange),
    #[error("frame rate {0} is not a positive number of frames per second")]
    FrameRate(f64),
    #[error("resampling to {fps} fps would make {frames} frames; refusing more than {max}")]
    TooManyFrames { fps: f64, frames: f64, max: usize },
    #[error("cannot resample a clip with no frames")]
    NoFrames,
}

/// Frames `start..end` (0-based, end exclusive); parsed from `A..B`, `A..=B`, `A..` or `..B`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRange {
    pub start: usize,
    /// Exclusive; `None` runs to the last frame.
    pub end: Option<usize>,
}

impl FrameRange {
    /// The concrete `start..end` within a clip of `frames` frames.
    ///
    /// # Errors
    /// [`EditError`] if the range is empty or reaches past the clip.
    pub fn resolve(self, frames: usize) -> Result<std::ops::Range<usize>, EditError> {
        let end = self.end.unwrap_or(frames);
        if end > frames || self.start > frames {
            return Err(EditError::OutOfRange {
                range: self,
                frames,
            });
        }
        if self.start >= end {
            return Err(EditError::EmptyRange(self));
        }
        Ok(self.start..end)
    }
}

impl fmt::Display for FrameRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.end {
            Some(end) => write!(f, "{}..{}", self.start, end),
            None => write!(f, "{}..", self.start),
        }
    }
}

impl FromStr for FrameRange {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || format!("'{s}': expected a frame range like 10..50, 10..=49, 10.. or ..50");
        let (a, b, inclusive) = if let Some((a, b)) = s.split_once("..=") {
            (a, b, true)
        } else if let Some((a, b)) = s.split_once("..") {
            (a, b, false)
        } else {
            return Err(bad());
        };
        let start = if a.trim().is_empty() {
            0
        } else {
            a.trim().parse().map_err(|_| bad())?
        };
        let end = if b.trim().is_empty() {
            if inclusive {
                return Err(bad());
            }
            None
        } else {
            let e: usize = b.trim().parse().map_err(|_| bad())?;
            Some(if inclusive { e + 1 } else { e })
        };
        Ok(FrameRange { start, end })
    }
}

/// Frames `range` of `clip`.
///
/// # Errors
/// [`EditError`] if the range is empty or outside the clip.
pub fn trim(clip: &Clip, range: FrameRange) -> Result<Clip, EditError> {
    let r = range.resolve(clip.frame_count())?;
    let n = clip.joint_count();
    let t = clip.all_local_translations()[r.start * n..r.end * n].to_vec();
    let q = clip.all_local_rotations()[r.start * n..r.end * n].to_vec();
    Ok(Clip::new(clip.frame_time(), n, t, q).expect("a slice of a valid clip is valid"))
}

/// Frames `range` of a BVH file's motion, values untouched.
///
/// # Errors
/// [`EditError`] if the range is empty or outside the motion.
pub fn trim_bvh(bvh: &Bvh, range: FrameRange) -> Result<Bvh, EditError> {
    let r = range.resolve(bvh.frame_count)?;
    let n = bvh.channel_count();
    Ok(Bvh {
        joints: bvh.joints.clone(),
        frame_time: bvh.frame_time,
        frame_count: r.len(),
        values: bvh.values[r.start * n..r.end * n].to_vec(),
    })
}

/// The frame time a file means: `0.0333333` is 1/30 s and `0.008333` is 1/120 s, written
/// with few digits. A frame time within 1e-4 (relative) of a whole number of frames per second
/// becomes exactly that; any other is kept.
pub fn nominal_frame_time(frame_time: f64) -> f64 {
    let fps = 1.0 / frame_time;
    let whole = fps.round();
    if whole >= 1.0 && (fps - whole).abs() <= 1e-4 * fps {
        1.0 / whole
    } else {
        frame_time
    }
}

/// Resampling never makes more frames than this: a typo like `--fps 30000` should fail fast.
pub const MAX_RESAMPLED_FRAMES: usize = 10_000_000;

/// `clip` resampled to `fps` frames per second over the same duration: translations
/// interpolated linearly, rotations by slerp along the shorter arc. The first frame is kept;
/// the last new frame is the last one that fits in the duration. The source's frame time is
/// read as its [`nominal_frame_time`], so 30 → 60 fps puts every other frame on an old one.
///
/// # Errors
/// [`EditError::FrameRate`] for a rate that is not positive and finite,
/// [`EditError::NoFrames`] for an empty clip, [`EditError::TooManyFrames`] past
/// [`MAX_RESAMPLED_FRAMES`].
pub fn resample(clip: &Clip, fps: f64) -> Result<Clip, EditError> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(EditError::FrameRate(fps));
    }
    let frames = clip.frame_count();
    if frames == 0 {
        return Err(EditError::NoFrames);
    }
    let dt = 1.0 / fps;
    let source_dt = nominal_frame_time(clip.frame_time());
    let duration = (frames - 1) as f64 * source_dt;
    // The tolerance keeps a frame that lands on the end up to rounding (30 → 60 fps).
    let count = (duration / dt + 1e-6).floor() + 1.0;
    if count > MAX_RESAMPLED_FRAMES as f64 {
        return Err(EditError::TooManyFrames {
            fps,
            frames: count,
            max: MAX_RESAMPLED_FRAMES,
        });
    }
    let count = count as usize;
    let n = clip.joint_count();
    let mut translations = Vec::with_capacity(count * n);
    let mut rotations = Vec::with_capacity(count * n);
    for k in 0..count {
        let src = (k as f64 * dt / source_dt).min((frames - 1) as f64);
        let i0 = (src.floor() as usize).min(frames - 1);
        let i1 = (i0 + 1).min(frames - 1);
        let a = src - i0 as f64;
        let (t0, t1) = (clip.local_translations(i0), clip.local_translations(i1));
        let (q0, q1) = (clip.local_rotations(i0), clip.local_rotations(i1));
        for j in 0..n {
            translations.push(t0[j].lerp(t1[j], a));
            rotations.push(q0[j].slerp(q1[j], a).normalize());
        }
    }
    Ok(Clip::new(dt, n, translations, rotations).expect("resampled arrays are whole frames"))
}

/// `skeleton` with every joint's rotation channels re-expressed in `order`, in place of the
/// old rotation channels (position channels stay where they were). A joint with one or two
/// rotation channels gets all three, so that any rotation stays expressible; a joint with none
/// keeps none. The clip does not change: its rotations are quaternions, and the writer
/// expresses them in whatever channels the skeleton has.
pub fn with_rotation_order(skeleton: &Skeleton, order: RotationOrder) -> Skeleton {
    let mut specs = skeleton.to_joint_specs();
    for spec in &mut specs {
        let Some(first) = spec.channels.iter().position(|c| c.is_rotation()) else {
            continue;
        };
        let positions_before: Vec<Channel> = spec.channels[..first]
            .iter()
            .copied()
            .filter(|c| !c.is_rotation())
            .collect();
        let positions_after: Vec<Channel> = spec.channels[first..]
            .iter()
            .copied()
            .filter(|c| !c.is_rotation())
            .collect();
        spec.channels = positions_before
            .into_iter()
            .chain(order.axes().map(Channel::rotation_about))
            .chain(positions_after)
            .collect();
    }
    Skeleton::new(specs).expect("changing channel order keeps a valid skeleton valid")
}
