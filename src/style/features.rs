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

use crate::body::descriptors::{Descriptors, describe};
use crate::body::posture::{
    self, Effector, Field, POSTURE_LEN, Posture, PostureTrack, motion_frame,
};
use crate::body::rest::RestLayout;
use crate::body::roles::{LEFT, RIGHT};
use crate::style::statistics::Statistics;

/// Samples per segment of the time warps and trajectory deltas.
pub const RESOLUTION: usize = 32;

/// The number of end effectors ([`Effector::ALL`]).
pub const EFFECTORS: usize = Effector::ALL.len();

/// Why features could not be extracted.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FeatureError {
    #[error(
        "the base motion has {base} keytimes and the reference {reference}: both need the same \
         segments"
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
    /// ΔP_j per keytime (54 numbers each), hand and foot fields in motion-direction frames.
    pub key_deltas: Vec<Vec<f64>>,
    /// Per segment: the reference's normalised time at `resolution` evenly spaced normalised
    /// base times (monotone, from 0 to 1).
    pub time_warps: Vec<Vec<f64>>,
    /// Per segment: reference duration / base duration.
    pub duration_ratios: Vec<f64>,
    /// ΔQ_i(t) per segment: `resolution × 54`.
    pub trajectory_deltas: Vec<Array2<f64>>,
    pub base: MotionInfo,
    pub reference: MotionInfo,
    /// The posture statistics of the base's and the reference's keyed ranges (none in
    /// feature files of format 1 and 2, which came before them).
    pub statistics: Option<(Statistics, Statistics)>,
    /// The rest layout of the reference's rig, which its statistics' joint rotations are
    /// measured from (the mirror image's for a mirrored set). Without one (feature files
    /// before format 5, which apply as they did; sets whose arms and legs were exchanged,
    /// whose means belong to other limbs; blends of rigs laid out differently) the output's
    /// mean posture is not anchored ([`crate::style::statistics::anchor_correction`]).
    pub rest: Option<RestLayout>,
    /// What kind of motion the base is ([`crate::body::descriptors`], without an action
    /// label): how near an input is to the motion the features were taken from, which says
    /// how they carry over to it ([`crate::library::choice::plan_for`]). None in feature
    /// files before format 7, which `apply` applies the paper's way.
    pub base_descriptors: Option<Descriptors>,
    /// How far the base's and the reference's wrists bend at most, which bounds how far the
    /// styled wrist may ([`crate::style::apply::wrist_limits`]). None in feature files
    /// before format 9, whose wrists apply unbounded, as they did.
    pub wrists: Option<WristBends>,
}

/// The most each wrist bends over the keyed ranges of an example's base and reference
/// ([`crate::body::posture::most_wrist_bends`]): radians, `[left, right]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WristBends {
    pub base: [f64; 2],
    pub reference: [f64; 2],
}

/// The most each wrist bends over the keyed range of `a`.
pub fn most_wrist_bends(a: &Analysis) -> [f64; 2] {
    crate::body::posture::most_wrist_bends(keyed_postures(a), &a.track.body)
}

impl StyleFeatures {
    pub fn segment_count(&self) -> usize {
        self.time_warps.len()
    }

    pub fn keytime_count(&self) -> usize {
        self.key_deltas.len()
    }

    /// The same set with its statistics' change of spread taken out: the reference's
    /// spreads are the base's, so that its statistics change only the mean (what a
    /// [`crate::style::apply::Transfer::Shift`] reads of them). A set without statistics
    /// is returned as it is.
    pub fn without_spread_change(&self) -> StyleFeatures {
        let mut out = self.clone();
        if let Some((base, reference)) = out.statistics.as_mut() {
            reference.spread.clone_from(&base.spread);
        }
        out
    }

    /// For a gait, the reference's stride over the base's: how much further its body
    /// travels in one cycle. The mean travel speeds (over every steady cycle, from the
    /// statistics) times the cycles' durations (the base's segments, stretched by the
    /// duration ratios). `None` for a non-cyclic action, for features without statistics,
    /// and where the base hardly travels (below [`MIN_STRIDE_SPEED`]), where a ratio would
    /// be noise; otherwise within [`MAX_STRIDE_RATIO`] either way.
    pub fn stride_ratio(&self) -> Option<f64> {
        if !(self.base.cyclic && self.reference.cyclic) {
            return None;
        }
        let (base, reference) = self.statistics.as_ref()?;
        let speed = |s: &Statistics| {
            let v = s.mean().get(Field::PelvisAbsoluteVelocity);
            DVec3::new(v.x, 0.0, v.z).length()
        };
        let (from, to) = (speed(base), speed(reference));
        let base_seconds: f64 = self.base.segment_seconds.iter().sum();
        let reference_seconds: f64 = self
            .base
            .segment_seconds
            .iter()
            .zip(&self.duration_ratios)
            .map(|(s, r)| s * r)
            .sum();
        if !(from >= MIN_STRIDE_SPEED && to.is_finite() && base_seconds > 0.0) {
            return None;
        }
        let ratio = (to * reference_seconds) / (from * base_seconds);
        ratio
            .is_finite()
            .then(|| ratio.clamp(1.0 / MAX_STRIDE_RATIO, MAX_STRIDE_RATIO))
    }
}

/// Leg lengths per second below which a gait's base counts as not travelling (a walk in
/// place, a treadmill take): about a tenth of a slow walk.
pub const MIN_STRIDE_SPEED: f64 = 0.1;

/// The largest change of stride [`StyleFeatures::stride_ratio`] gives, either way: the
/// bound a segment's duration ratio has ([`crate::style::apply::MAX_DURATION_RATIO`]), as a
/// stride is a cycle's duration times its speed. The Bandai styles of walk, run, backward
/// walk and dash range over 0.49–1.33.
pub const MAX_STRIDE_RATIO: f64 = 2.0;

pub use crate::body::analysis::{Analysis, analyse};

/// The posture at a fractional frame, interpolated between frames ([`Posture::interpolate`]).
pub fn posture_at(track: &PostureTrack, frame: f64) -> Posture {
    let n = track.postures.len();
    let f = frame.clamp(0.0, (n - 1) as f64);
    let i = (f.floor() as usize).min(n - 1);
    let j = (i + 1).min(n - 1);
    track.postures[i].interpolate(&track.postures[j], f - i as f64)
}

/// Indices of the posture's position fields that measure postural progress: hands, feet and
/// the relative pelvis.
const PROGRESS_FIELDS: [Field; 5] = [
    Field::LeftHandPosition,
    Field::RightHandPosition,
    Field::LeftFootPosition,
    Field::RightFootPosition,
    Field::PelvisRelativePosition,
];

/// Postural progress S (eq. 3) at every frame of `start..=end`: 0 at `start`, 1 at `end`.
/// A segment without movement progresses evenly.
pub fn progress(track: &PostureTrack, start: usize, end: usize) -> Vec<f64> {
    let mut s = vec![0.0; end - start + 1];
    for f in start + 1..=end {
        let (now, before) = (&track.postures[f], &track.postures[f - 1]);
        let step: f64 = PROGRESS_FIELDS
            .iter()
            .map(|&field| (now.get(field) - before.get(field)).length())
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

/// Deviation (a Gaussian's, in normalised segment time) over which a time warp's departure
/// from the identity is smoothed. A warp compares two postural progress rates, each a sum
/// of per-frame step lengths, and their ratio carries the frame-to-frame noise of both as a
/// jitter of pace that every joint of the output feels; a tenth of a segment (a step is two
/// segments) keeps how the style paces a step and drops that noise. The trajectory deltas
/// are extracted through the same warp, so the reference's postures are still reproduced
/// where the features are applied to their own base.
pub const WARP_SMOOTHING: f64 = 0.1;

/// `warp` (samples evenly spaced over [0, 1]) with its departure from the identity smoothed
/// by a Gaussian of `sigma` samples, reflected oddly at both ends so that the ends keep no
/// departure: a warp that starts at 0 and ends at 1 still does.
fn smoothed_warp(warp: &[f64], sigma: f64) -> Vec<f64> {
    let n = warp.len();
    if n < 3 {
        return warp.to_vec();
    }
    let identity = |k: usize| k as f64 / (n - 1) as f64;
    let departure: Vec<f64> = warp
        .iter()
        .enumerate()
        .map(|(k, w)| w - identity(k))
        .collect();
    let smoothed = crate::motion::signal::gaussian(&departure, sigma, None);
    smoothed
        .iter()
        .enumerate()
        .map(|(k, d)| (identity(k) + d).clamp(0.0, 1.0))
        .collect()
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
    let raw: Vec<f64> = sb.iter().map(|&s| invert_curve(&sr, s)).collect();
    let mut warp = smoothed_warp(&raw, WARP_SMOOTHING * (RESOLUTION - 1) as f64);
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
            Effector::ALL.map(|e| {
                let at = |f: usize| track.postures[f].get(e.position());
                motion_frame(at(w[1]) - at(w[0]))
            })
        })
        .collect()
}

/// The frames hand and foot deltas are expressed in, per segment between `keys`: the
/// motion-direction frames (eq. 9) for an action, the body frames themselves (identity) for
/// cyclic locomotion. In a gait every effector swings forth in one step and back in the
/// next, so its motion-direction frame turns half round at every keytime and a delta read
/// in it would mean "forward" in one step and "backward" in the next; the body frames are
/// what a walk's and a run's swings share. A key's deltas use the frame of the segment the
/// key starts (the last key, the segment it ends), at extraction and application alike.
pub fn effector_frames(
    track: &PostureTrack,
    keys: &[usize],
    cyclic: bool,
) -> Vec<[DMat3; EFFECTORS]> {
    if cyclic {
        vec![[DMat3::IDENTITY; EFFECTORS]; keys.len().saturating_sub(1)]
    } else {
        motion_frames(track, keys)
    }
}

/// Re-expresses the hand and foot fields of `delta` from world-of-the-body-frame coordinates
/// into the motion frames `frames` (`into = true`, eq. 11) or back out of them (eq. 12).
pub fn convert_effectors(delta: &mut Posture, frames: &[DMat3; EFFECTORS], into: bool) {
    for (e, m) in Effector::ALL.iter().zip(frames) {
        let m = if into { m.transpose() } else { *m };
        for field in [e.position(), e.orientation()] {
            delta.set(field, m * delta.get(field));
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

/// The posture statistics of the keyed range of `a` (first keytime to last, the last
/// excluded: for a cycle it is the next cycle's first).
pub fn keyed_statistics(a: &Analysis) -> Statistics {
    Statistics::of(keyed_postures(a))
}

/// The mean posture of [`keyed_statistics`] alone.
pub fn keyed_mean(a: &Analysis) -> Posture {
    Statistics::mean_of(keyed_postures(a))
}

/// The postures of the keyed range of `a`.
fn keyed_postures(a: &Analysis) -> &[Posture] {
    let (first, last) = (a.keys[0], *a.keys.last().expect("keys"));
    &a.track.postures[first..last.max(first + 1)]
}

/// The posture statistics of an example: for a gait, over every steady cycle of the take
/// ([`crate::body::keytimes::steady_cycles`]: one cycle is one sample of how the actor
/// walks, several are a better one); otherwise over the keyed range.
pub fn example_statistics(a: &Analysis) -> Statistics {
    let cycles = if a.cyclic {
        crate::body::keytimes::steady_cycles(a)
    } else {
        Vec::new()
    };
    if cycles.len() < 2 {
        return keyed_statistics(a);
    }
    let postures: Vec<Posture> = cycles
        .iter()
        .flat_map(|c| a.track.postures[c[0]..c[2]].iter().copied())
        .collect();
    Statistics::of(&postures)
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
    let frames = effector_frames(&base.track, &base.keys, base.cyclic);
    let segments = base.keys.len() - 1;
    // Key differences (eq. 7) in the body frames.
    let mut key_differences: Vec<Posture> = (0..base.keys.len())
        .map(|j| {
            posture::difference(
                &reference.track.postures[reference.keys[j]],
                &base.track.postures[base.keys[j]],
            )
        })
        .collect();
    // A gait cycle's first and last keys are the same moment of the cycle: one difference
    // for both, so that cycles tiled one after another meet without a jump.
    let closes_cycle = base.cyclic && reference.cyclic && segments >= 2;
    if closes_cycle {
        let mean = key_differences[0].lerp(&key_differences[segments], 0.5);
        key_differences[0] = mean;
        key_differences[segments] = mean;
    }
    // Each key delta in its key's effector frame.
    let key_deltas: Vec<Posture> = key_differences
        .iter()
        .enumerate()
        .map(|(j, d)| {
            let mut d = *d;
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
        // Trajectory deltas (eq. 8): what is left after interpolating the key differences,
        // less what a shared cycle-closing difference leaves at the segment's ends, so that
        // they vanish at both keytimes; then in the segment's effector frame.
        let sample = |t: f64, warped: f64| {
            let pb = posture_at(&base.track, b0 as f64 + t * (b1 - b0) as f64);
            let pr = posture_at(&reference.track, r0 as f64 + warped * (r1 - r0) as f64);
            posture::difference(&pr, &pb)
        };
        let residual = |t: f64, warped: f64, key: &Posture| {
            let d = sample(t, warped);
            Posture::from_array(std::array::from_fn(|c| d[c] - key[c]))
        };
        let (start, end) = (
            residual(0.0, 0.0, &key_differences[i]),
            residual(1.0, 1.0, &key_differences[i + 1]),
        );
        let mut q = Array2::<f64>::zeros((RESOLUTION, POSTURE_LEN));
        for k in 0..RESOLUTION {
            let t = k as f64 / (RESOLUTION - 1) as f64;
            let d = sample(t, warp[k]);
            let keyed = key_differences[i].lerp(&key_differences[i + 1], t);
            let ends = start.lerp(&end, t);
            let mut rest = Posture::from_array(std::array::from_fn(|c| d[c] - keyed[c] - ends[c]));
            convert_effectors(&mut rest, &frames[i], true);
            for c in 0..POSTURE_LEN {
                q[[k, c]] = rest[c];
            }
        }
        time_warps.push(warp);
        trajectory_deltas.push(q);
    }
    let mut features = StyleFeatures {
        resolution: RESOLUTION,
        key_deltas: key_deltas.iter().map(|d| d.to_vec()).collect(),
        time_warps,
        duration_ratios,
        trajectory_deltas,
        base: motion_info(base_name, base),
        reference: motion_info(reference_name, reference),
        statistics: Some((example_statistics(base), example_statistics(reference))),
        rest: Some(reference.track.body.rest),
        base_descriptors: Some(describe(base, None)),
        wrists: Some(WristBends {
            base: most_wrist_bends(base),
            reference: most_wrist_bends(reference),
        }),
    };
    for side in [LEFT, RIGHT] {
        if has_shoulder(&base.track, side) != has_shoulder(&reference.track, side) {
            leave_shoulder(&mut features, side);
        }
    }
    Ok(features)
}

/// Whether the rig of `track` moves the shoulder of `side` on a clavicle: the posture has no
/// shoulder place where it has no clavicle (the field stays zero).
fn has_shoulder(track: &PostureTrack, side: usize) -> bool {
    track
        .postures
        .first()
        .is_some_and(|p| p.get(Field::shoulder(side)) != DVec3::ZERO)
}

/// `features` with the shoulder of `side` left as the input has it: for a pair of which only
/// one rig has that clavicle, whose difference would be the clavicle itself, not a style.
fn leave_shoulder(features: &mut StyleFeatures, side: usize) {
    let range = Field::shoulder(side).range();
    for d in &mut features.key_deltas {
        d[range.clone()].fill(0.0);
    }
    for q in &mut features.trajectory_deltas {
        q.slice_mut(ndarray::s![.., range.clone()]).fill(0.0);
    }
    if let Some((base, reference)) = &mut features.statistics {
        reference.mean[range.clone()].copy_from_slice(&base.mean[range.clone()]);
        reference.spread[range.clone()].copy_from_slice(&base.spread[range.clone()]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::posture::Body;

    /// A track whose left hand moves along X by `steps[f]` each frame; the other fields rest.
    fn track_of(steps: &[f64]) -> PostureTrack {
        let mut x = 0.0;
        let mut postures = vec![Posture::ZERO];
        for s in steps {
            x += s;
            let mut p = Posture::ZERO;
            p.set(Field::LeftHandPosition, glam::DVec3::new(x, 0.0, 0.0));
            postures.push(p);
        }
        PostureTrack {
            postures,
            frames: Vec::new(),
            pelvis_absolute: Vec::new(),
            headings: Vec::new(),
            body: Body {
                leg_length: 1.0,
                arm_length: 1.0,
                ankle_floor: 0.0,
                rest: crate::body::rest::RestLayout::default(),
                hand_lines: [None; 2],
            },
        }
    }

    #[test]
    fn postural_progress_runs_from_0_to_1_and_never_decreases() {
        let track = track_of(&[0.0, 0.3, 0.0, 1.2, -0.5, 0.1, 0.0, 0.7]);
        let s = progress(&track, 1, 8);
        assert_eq!(s.len(), 8);
        assert_eq!(s[0], 0.0);
        assert!((s[7] - 1.0).abs() < 1e-12, "{s:?}");
        assert!(s.windows(2).all(|w| w[1] >= w[0]), "{s:?}");
        // Backwards movement is progress too: progress measures how far, not where.
        assert!(s[4] > s[3], "{s:?}");
    }

    #[test]
    fn progress_of_a_still_segment_is_even() {
        let track = track_of(&[0.0; 4]);
        let s = progress(&track, 0, 4);
        assert_eq!(s, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    }

    #[test]
    fn a_warp_keeps_its_ends_and_its_pace_and_loses_its_frame_noise() {
        let n = RESOLUTION;
        let t = |k: usize| k as f64 / (n - 1) as f64;
        // The identity stays the identity.
        let identity: Vec<f64> = (0..n).map(t).collect();
        let same = smoothed_warp(&identity, 3.0);
        assert!(
            same.iter()
                .zip(&identity)
                .all(|(a, b)| (a - b).abs() < 1e-12)
        );
        // A slow first half and a fast second (the style's pace) with a zigzag of ±0.01 on
        // top (the frames' noise): the ends stay, the pace stays, the zigzag goes.
        let paced = |u: f64| {
            if u < 0.5 {
                0.6 * u
            } else {
                0.3 + 1.4 * (u - 0.5)
            }
        };
        let noisy: Vec<f64> = (0..n)
            .map(|k| {
                let zig = if k == 0 || k == n - 1 {
                    0.0
                } else {
                    0.01 * (-1f64).powi(k as i32)
                };
                paced(t(k)) + zig
            })
            .collect();
        let smooth = smoothed_warp(&noisy, WARP_SMOOTHING * (n - 1) as f64);
        assert!(smooth[0].abs() < 1e-12 && (smooth[n - 1] - 1.0).abs() < 1e-12);
        let zigzag = |w: &[f64]| {
            w.windows(3)
                .map(|p| (p[0] - 2.0 * p[1] + p[2]).abs())
                .fold(0.0, f64::max)
        };
        assert!(zigzag(&smooth) < 0.2 * zigzag(&noisy), "{smooth:?}");
        // Away from the change of pace (whose corner is rounded) the pace is kept.
        for u in [0.25, 0.75] {
            let (got, wanted) = (sample_curve(&smooth, u), paced(u));
            assert!((got - wanted).abs() < 0.01, "{u}: {got} vs {wanted}");
        }
    }

    #[test]
    fn time_warps_start_at_0_end_at_1_and_never_decrease() {
        let base = progress(&track_of(&[1.0; 10]), 0, 10);
        let reference = progress(&track_of(&[0.1, 0.1, 0.1, 2.0, 2.0, 2.0, 0.1, 0.1]), 0, 8);
        let w = time_warp(&base, &reference);
        assert_eq!(w.len(), RESOLUTION);
        assert_eq!((w[0], w[RESOLUTION - 1]), (0.0, 1.0));
        assert!(w.windows(2).all(|p| p[1] >= p[0]), "{w:?}");
        // The reference covers most of its movement in its middle: at base half-way (half the
        // movement done) the reference is in its middle third.
        let mid = sample_curve(&w, 0.5);
        assert!((0.375..0.75).contains(&mid), "{mid}");
        // Equal progress gives the identity warp.
        let same = time_warp(&base, &base);
        for (k, v) in same.iter().enumerate() {
            let t = k as f64 / (RESOLUTION - 1) as f64;
            assert!((v - t).abs() < 1e-9, "{k}: {v} vs {t}");
        }
    }

    #[test]
    fn inverting_a_warp_undoes_it() {
        let base = progress(&track_of(&[1.0; 12]), 0, 12);
        let reference = progress(
            &track_of(&[0.2, 0.5, 1.0, 3.0, 1.0, 0.5, 0.2, 0.1, 0.1]),
            0,
            9,
        );
        let w = time_warp(&base, &reference);
        let mut worst: f64 = 0.0;
        for k in 0..=100 {
            let t = k as f64 / 100.0;
            worst = worst.max((invert_curve(&w, sample_curve(&w, t)) - t).abs());
        }
        println!("warp⁻¹ ∘ warp: worst error {worst:.2e}");
        assert!(worst < 1e-9, "{worst}");
    }

    #[test]
    fn effector_deltas_survive_a_round_trip_through_motion_frames() {
        let frames = [
            motion_frame(glam::DVec3::new(0.0, 0.0, 1.0)),
            motion_frame(glam::DVec3::new(1.0, 0.5, 0.0)),
            motion_frame(glam::DVec3::new(0.0, 1.0, 0.0)),
            motion_frame(glam::DVec3::new(-0.3, -0.2, 0.8)),
        ];
        let mut d = Posture::ZERO;
        for k in 0..POSTURE_LEN {
            d[k] = (k as f64 * 0.7).sin();
        }
        let before = d;
        convert_effectors(&mut d, &frames, true);
        assert_ne!(d, before);
        // The pelvis and trunk fields are not effector fields: untouched.
        assert_eq!(d.get(Field::BackRotation), before.get(Field::BackRotation));
        convert_effectors(&mut d, &frames, false);
        for k in 0..POSTURE_LEN {
            assert!((d[k] - before[k]).abs() < 1e-12, "{k}");
        }
    }
}
