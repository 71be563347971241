//! Style features (§4, 5.2, 5.3 of the paper): what a reference motion does differently from
//! its base motion, in a form that applies to other motions and other bodies.
//!
//! - **Temporal** (§4): per segment, a monotone time warp from the base's normalised time to
//!   the reference's, built from *postural progress* S(t) (eq. 3: how far the accumulated
//!   movement of the hands, feet and pelvis has come), and the ratio of their durations.
//! - **Key poses** (eq. 7): ΔP_j, the posture difference at each keytime.
//! - **Trajectories** (eq. 8): ΔQ_i(t), what remains of the difference along each segment
//!   once the key deltas are interpolated out, sampled at [`RESOLUTION`] points of normalised
//!   base time (an `ndarray` per segment).
//!
//! Hand and foot deltas are expressed in each segment's *motion-direction frame* of the base
//! motion (eqs. 9–11): Z along the effector's displacement over the segment. Applying them in
//! the input's own motion-direction frames (eqs. 12–13) is what turns a forward punch style
//! into an upward one for an uppercut. Pelvis travel is split off (§5.4): its absolute
//! velocity difference is kept for description only and never applied as a pose change.
//!
//! A styled take usually walks several cycles: the features come from one cycle, the one its
//! keytimes pick (automatically, the steady cycle nearest the middle of the take), not an
//! average of cycles: averaging needs the cycles aligned to one another and blurs the very
//! timing a style is made of, while the middle cycle is already clear of the take's start and
//! stop.

use glam::{DMat3, DVec3};
use ndarray::Array2;
use serde::{Deserialize, Serialize};

use crate::body::contacts::{self, ContactParams, Contacts};
use crate::body::keytimes;
use crate::body::posture::{
    self, POSTURE_LEN, Posture, PostureTrack, effector_field, motion_frame,
};
use crate::body::roles::Roles;
use crate::motion::kinematics::{ClipPoses, forward_clip};
use crate::motion::skeleton::{Clip, Skeleton};

/// Samples per segment of the time warps and trajectory deltas.
pub const RESOLUTION: usize = 32;

/// The four end effectors, in [`effector_field`] order.
pub const EFFECTORS: usize = 4;

/// Why features could not be extracted.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FeatureError {
    #[error(
        "the base motion has {base} keytimes and the reference {reference}: both need the same \
         segments (give matching keytimes with --base-keys/--reference-keys)"
    )]
    KeyCount { base: usize, reference: usize },
    #[error("{which} motion: {reason}")]
    Keys { which: String, reason: String },
}

/// What the features remember of a motion they were extracted from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionInfo {
    pub name: String,
    pub keytimes: Vec<usize>,
    pub frame_time: f64,
    pub frames: usize,
    pub cyclic: bool,
    pub leg_length: f64,
    pub arm_length: f64,
    /// Seconds of each segment.
    pub segment_seconds: Vec<f64>,
}

/// The style features of one base/reference pair.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StyleFeatures {
    /// Samples per segment in `time_warps` and `trajectory_deltas`.
    pub resolution: usize,
    /// ΔP_j per keytime (39 numbers each), hand and foot fields in motion-direction frames.
    pub key_deltas: Vec<Vec<f64>>,
    /// Per segment: the reference's normalised time at `resolution` evenly spaced normalised
    /// base times (monotone, from 0 to 1).
    pub time_warps: Vec<Vec<f64>>,
    /// Per segment: reference duration / base duration.
    pub duration_ratios: Vec<f64>,
    /// ΔQ_i(t) per segment: `resolution × 39`.
    pub trajectory_deltas: Vec<Array2<f64>>,
    pub base: MotionInfo,
    pub reference: MotionInfo,
}

impl StyleFeatures {
    pub fn segment_count(&self) -> usize {
        self.time_warps.len()
    }

    pub fn keytime_count(&self) -> usize {
        self.key_deltas.len()
    }
}

/// A motion with everything the method computes from it: the clip covering its keytimes (a
/// loop repeated as needed), forward kinematics, contacts, postures.
#[derive(Clone, Debug)]
pub struct Analysis {
    pub clip: Clip,
    pub poses: ClipPoses,
    pub contacts: Contacts,
    pub track: PostureTrack,
    pub keys: Vec<usize>,
    pub cyclic: bool,
}

/// Analyses `clip` with `keys` (see [`keytimes`]); `period` is its loop period, if it loops.
pub fn analyse(
    skeleton: &Skeleton,
    roles: &Roles,
    clip: &Clip,
    keys: &[usize],
    period: Option<usize>,
    cyclic: bool,
) -> Analysis {
    let clip = keytimes::covering_clip(skeleton, roles, clip, keys, period);
    let poses = forward_clip(skeleton, &clip);
    let contacts = contacts::detect(
        skeleton,
        roles,
        &poses,
        clip.frame_time(),
        &ContactParams::default(),
    );
    let track = posture::track(skeleton, roles, &poses, &contacts, keys, clip.frame_time());
    Analysis {
        clip,
        poses,
        contacts,
        track,
        keys: keys.to_vec(),
        cyclic,
    }
}

/// The posture at a fractional frame, interpolated linearly between frames (rotation
/// vectors of neighbouring frames are close, so they interpolate like vectors).
pub fn posture_at(track: &PostureTrack, frame: f64) -> Posture {
    let n = track.postures.len();
    let f = frame.clamp(0.0, (n - 1) as f64);
    let i = (f.floor() as usize).min(n - 1);
    let j = (i + 1).min(n - 1);
    let a = f - i as f64;
    let mut p = [0.0; POSTURE_LEN];
    for (k, v) in p.iter_mut().enumerate() {
        *v = track.postures[i][k] * (1.0 - a) + track.postures[j][k] * a;
    }
    p
}

/// Indices of the posture's position fields that measure postural progress: hands, feet and
/// the relative pelvis.
const PROGRESS_FIELDS: [usize; 5] = [0, 6, 12, 18, 27];

/// Postural progress S (eq. 3) at every frame of `start..=end`: 0 at `start`, 1 at `end`.
/// A segment without movement progresses evenly.
pub fn progress(track: &PostureTrack, start: usize, end: usize) -> Vec<f64> {
    let point = |f: usize, k: usize| {
        let s = PROGRESS_FIELDS[k];
        let p = &track.postures[f];
        DVec3::new(p[s], p[s + 1], p[s + 2])
    };
    let mut s = vec![0.0; end - start + 1];
    for f in start + 1..=end {
        let step: f64 = (0..PROGRESS_FIELDS.len())
            .map(|k| (point(f, k) - point(f - 1, k)).length())
            .sum();
        s[f - start] = s[f - start - 1] + step;
    }
    let total = *s.last().expect("at least one frame");
    if total > 1e-12 {
        s.iter_mut().for_each(|v| *v /= total);
    } else {
        let len = (end - start).max(1) as f64;
        s.iter_mut()
            .enumerate()
            .for_each(|(i, v)| *v = i as f64 / len);
    }
    s
}

/// `curve` (values at evenly spaced normalised times, non-decreasing from 0 to 1) at `t`.
pub fn sample_curve(curve: &[f64], t: f64) -> f64 {
    let n = curve.len();
    if n == 1 {
        return curve[0];
    }
    let x = t.clamp(0.0, 1.0) * (n - 1) as f64;
    let i = (x.floor() as usize).min(n - 2);
    let a = x - i as f64;
    curve[i] * (1.0 - a) + curve[i + 1] * a
}

/// The normalised time at which a non-decreasing `curve` (sampled evenly over [0, 1]) first
/// reaches `value`.
pub fn invert_curve(curve: &[f64], value: f64) -> f64 {
    let n = curve.len();
    if n < 2 {
        return 0.0;
    }
    let v = value.clamp(curve[0], curve[n - 1]);
    let k = curve.partition_point(|&c| c < v);
    if k == 0 {
        return 0.0;
    }
    if k >= n {
        return 1.0;
    }
    let (a, b) = (curve[k - 1], curve[k]);
    let frac = if b > a { (v - a) / (b - a) } else { 0.0 };
    ((k - 1) as f64 + frac) / (n - 1) as f64
}

/// The time warp of one segment: reference normalised time at evenly spaced base times.
fn time_warp(base: &[f64], reference: &[f64]) -> Vec<f64> {
    let norm = |s: &[f64]| -> Vec<f64> {
        // Progress per frame, resampled to an even grid of normalised time.
        let n = s.len();
        (0..RESOLUTION)
            .map(|k| {
                let t = k as f64 / (RESOLUTION - 1) as f64;
                if n < 2 { t } else { sample_curve(s, t) }
            })
            .collect()
    };
    let sb = norm(base);
    let sr = norm(reference);
    let mut warp: Vec<f64> = sb.iter().map(|&s| invert_curve(&sr, s)).collect();
    warp[0] = 0.0;
    warp[RESOLUTION - 1] = 1.0;
    for k in 1..RESOLUTION {
        warp[k] = warp[k].max(warp[k - 1]);
    }
    warp
}

/// The motion-direction frames of one motion: per segment and effector.
pub fn motion_frames(track: &PostureTrack, keys: &[usize]) -> Vec<[DMat3; EFFECTORS]> {
    keys.windows(2)
        .map(|w| {
            std::array::from_fn(|e| {
                let s = effector_field(e);
                let at = |f: usize| {
                    let p = &track.postures[f];
                    DVec3::new(p[s], p[s + 1], p[s + 2])
                };
                motion_frame(at(w[1]) - at(w[0]))
            })
        })
        .collect()
}

/// Re-expresses the hand and foot fields of `delta` from world-of-the-body-frame coordinates
/// into the motion frames `frames` (`into = true`, eq. 11) or back out of them (eq. 12).
pub fn convert_effectors(delta: &mut [f64], frames: &[DMat3; EFFECTORS], into: bool) {
    for (e, m) in frames.iter().enumerate() {
        let m = if into { m.transpose() } else { *m };
        for start in [effector_field(e), effector_field(e) + 3] {
            let v = DVec3::new(delta[start], delta[start + 1], delta[start + 2]);
            let w = m * v;
            delta[start..start + 3].copy_from_slice(&w.to_array());
        }
    }
}

fn check_keys(which: &str, a: &Analysis) -> Result<(), FeatureError> {
    let n = a.track.postures.len();
    if a.keys.len() < 2 {
        return Err(FeatureError::Keys {
            which: which.into(),
            reason: "needs at least two keytimes".into(),
        });
    }
    if a.keys.windows(2).any(|w| w[0] >= w[1]) || a.keys.last().is_some_and(|&k| k >= n) {
        return Err(FeatureError::Keys {
            which: which.into(),
            reason: format!("keytimes {:?} do not fit its {n} frames", a.keys),
        });
    }
    Ok(())
}

/// Describes a motion for [`StyleFeatures`].
pub fn motion_info(name: &str, a: &Analysis) -> MotionInfo {
    MotionInfo {
        name: name.to_string(),
        keytimes: a.keys.clone(),
        frame_time: a.clip.frame_time(),
        frames: a.clip.frame_count(),
        cyclic: a.cyclic,
        leg_length: a.track.body.leg_length,
        arm_length: a.track.body.arm_length,
        segment_seconds: a
            .keys
            .windows(2)
            .map(|w| (w[1] - w[0]) as f64 * a.clip.frame_time())
            .collect(),
    }
}

/// Extracts the style features that turn `base` into `reference`.
///
/// # Errors
/// [`FeatureError`] if the two have different numbers of keytimes, or keytimes that do not
/// fit their clips.
pub fn extract(
    base: &Analysis,
    base_name: &str,
    reference: &Analysis,
    reference_name: &str,
) -> Result<StyleFeatures, FeatureError> {
    check_keys("base", base)?;
    check_keys("reference", reference)?;
    if base.keys.len() != reference.keys.len() {
        return Err(FeatureError::KeyCount {
            base: base.keys.len(),
            reference: reference.keys.len(),
        });
    }
    let frames = motion_frames(&base.track, &base.keys);
    let segments = base.keys.len() - 1;
    // Key deltas (eq. 7), effectors in the frame of the segment a key starts (the last key,
    // the segment it ends).
    let key_deltas: Vec<Posture> = (0..base.keys.len())
        .map(|j| {
            let mut d = posture::difference(
                &reference.track.postures[reference.keys[j]],
                &base.track.postures[base.keys[j]],
            );
            convert_effectors(&mut d, &frames[j.min(segments - 1)], true);
            d
        })
        .collect();
    let mut time_warps = Vec::with_capacity(segments);
    let mut duration_ratios = Vec::with_capacity(segments);
    let mut trajectory_deltas = Vec::with_capacity(segments);
    for i in 0..segments {
        let (b0, b1) = (base.keys[i], base.keys[i + 1]);
        let (r0, r1) = (reference.keys[i], reference.keys[i + 1]);
        let warp = time_warp(
            &progress(&base.track, b0, b1),
            &progress(&reference.track, r0, r1),
        );
        let base_seconds = (b1 - b0) as f64 * base.clip.frame_time();
        let reference_seconds = (r1 - r0) as f64 * reference.clip.frame_time();
        duration_ratios.push(reference_seconds / base_seconds);
        // Trajectory deltas (eq. 8): what is left after interpolating the key deltas.
        let mut q = Array2::<f64>::zeros((RESOLUTION, POSTURE_LEN));
        for k in 0..RESOLUTION {
            let t = k as f64 / (RESOLUTION - 1) as f64;
            let pb = posture_at(&base.track, b0 as f64 + t * (b1 - b0) as f64);
            let pr = posture_at(&reference.track, r0 as f64 + warp[k] * (r1 - r0) as f64);
            let mut d = posture::difference(&pr, &pb);
            convert_effectors(&mut d, &frames[i], true);
            for c in 0..POSTURE_LEN {
                q[[k, c]] = d[c] - (1.0 - t) * key_deltas[i][c] - t * key_deltas[i + 1][c];
            }
        }
        time_warps.push(warp);
        trajectory_deltas.push(q);
    }
    Ok(StyleFeatures {
        resolution: RESOLUTION,
        key_deltas: key_deltas.iter().map(|d| d.to_vec()).collect(),
        time_warps,
        duration_ratios,
        trajectory_deltas,
        base: motion_info(base_name, base),
        reference: motion_info(reference_name, reference),
    })
}
