//! Foot contacts: when each foot is planted on the ground.
//!
//! A foot is tested at its ankle and, when the rig has one, its toe joint. Heights are measured
//! from each point's planted height (a low percentile over both feet, so a foot that never lands
//! still has a floor), speeds are horizontal and taken over a fixed time span (about 1/30 s) so
//! that 120 fps jitter does not read as motion. Both are relative to leg length, so the same
//! thresholds serve centimetres and CMU units. A hysteresis state machine per foot enters
//! contact below the `on` thresholds and leaves only above the `off` ones; then contacts and
//! gaps shorter than `min_seconds` are dropped.

use glam::DVec3;
use serde::Serialize;

use crate::body::roles::Roles;
use crate::motion::kinematics::ClipPoses;

// Body measurements have their own module; these keep their old paths
// (`contacts::mean_leg_length`, …) working.
pub(crate) use crate::body::measure::percentile;
pub use crate::body::measure::{arm_length, leg_length, mean_leg_length};
use crate::motion::skeleton::Skeleton;

/// Thresholds of [`detect`], relative to leg length (`L`) and in seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactParams {
    /// Enter contact below this height above the planted height (× L)…
    pub height_on: f64,
    /// …and leave above this one.
    pub height_off: f64,
    /// Enter contact below this horizontal speed (× L per second)…
    pub speed_on: f64,
    /// …and leave above this one.
    pub speed_off: f64,
    /// Contacts and gaps shorter than this are removed (seconds).
    pub min_seconds: f64,
    /// Speeds are measured over this span (seconds), centred on the frame.
    pub speed_span: f64,
    /// The percentile of a point's height taken as its planted height.
    pub floor_percentile: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            height_on: 0.06,
            height_off: 0.10,
            speed_on: 0.55,
            speed_off: 0.9,
            min_seconds: 0.05,
            speed_span: 1.0 / 15.0,
            floor_percentile: 0.05,
        }
    }
}

/// Contact flags per frame for both feet.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Contacts {
    /// `[left, right]`, one flag per frame.
    pub feet: [Vec<bool>; 2],
}

impl Contacts {
    pub fn frame_count(&self) -> usize {
        self.feet[0].len()
    }

    /// Whether both feet are down at `frame`.
    pub fn is_double_support(&self, frame: usize) -> bool {
        self.feet[0][frame] && self.feet[1][frame]
    }

    /// Frames where foot `side` lands (contact starts), not counting a contact already under
    /// way at the first frame.
    pub fn strikes(&self, side: usize) -> Vec<usize> {
        let f = &self.feet[side];
        (1..f.len()).filter(|&i| f[i] && !f[i - 1]).collect()
    }

    /// Frames where foot `side` lifts off (the first frame out of contact).
    pub fn lifts(&self, side: usize) -> Vec<usize> {
        let f = &self.feet[side];
        (1..f.len()).filter(|&i| !f[i] && f[i - 1]).collect()
    }

    /// Runs of contact of foot `side` as `start..end` frame ranges.
    pub fn runs(&self, side: usize) -> Vec<std::ops::Range<usize>> {
        runs_of(&self.feet[side], true)
    }
}

/// Runs of `value` in `flags` as frame ranges.
pub fn runs_of(flags: &[bool], value: bool) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, &f) in flags.iter().enumerate() {
        match (f == value, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push(s..i);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push(s..flags.len());
    }
    out
}

/// Removes runs of `value` shorter than `min` frames (flipping them). A contact touching an
/// end of the clip is kept however short, since the clip may have cut it; a short lift at an
/// end is not (no foot is in the air for a few milliseconds).
fn drop_short(flags: &mut [bool], value: bool, min: usize) {
    let n = flags.len();
    for run in runs_of(flags, value) {
        let inside = run.start > 0 && run.end < n;
        if run.len() < min && (inside || !value) && run.len() < n {
            for f in &mut flags[run] {
                *f = !value;
            }
        }
    }
}

/// Detects foot contacts over a whole clip.
pub fn detect(
    skeleton: &Skeleton,
    roles: &Roles,
    poses: &ClipPoses,
    frame_time: f64,
    params: &ContactParams,
) -> Contacts {
    let frames = poses.frame_count();
    let leg = mean_leg_length(skeleton, roles);
    let leg = if leg > 0.0 { leg } else { 1.0 };
    // Points per foot: the ankle, then the toe when there is one.
    let points = |side: usize| -> Vec<usize> {
        let l = &roles.legs[side];
        std::iter::once(l.foot).chain(l.toe).collect()
    };
    let point_sets = [points(0), points(1)];
    // Planted height of the ankle and of the toe, from both feet together.
    let floor = |k: usize| {
        let mut ys: Vec<f64> = (0..frames)
            .flat_map(|f| {
                point_sets
                    .iter()
                    .filter_map(move |ps| ps.get(k))
                    .map(move |&j| poses.global_positions(f)[j].y)
            })
            .collect();
        percentile(&mut ys, params.floor_percentile)
    };
    let floors = [floor(0), floor(1)];
    let span = ((0.5 * params.speed_span / frame_time).round() as usize).max(1);
    let horizontal = |v: DVec3| DVec3::new(v.x, 0.0, v.z).length();
    let min_frames = ((params.min_seconds / frame_time).ceil() as usize).max(1);
    let mut feet: [Vec<bool>; 2] = [vec![false; frames], vec![false; frames]];
    for (side, flags) in feet.iter_mut().enumerate() {
        let ps = &point_sets[side];
        let mut down = false;
        for (f, flag) in flags.iter_mut().enumerate() {
            let a = f.saturating_sub(span);
            let b = (f + span).min(frames.saturating_sub(1));
            let dt = (b - a).max(1) as f64 * frame_time;
            let mut enter = false;
            let mut stay = false;
            for (k, &j) in ps.iter().enumerate() {
                let h = (poses.global_positions(f)[j].y - floors[k]) / leg;
                let v = if b > a {
                    horizontal(poses.global_positions(b)[j] - poses.global_positions(a)[j])
                        / dt
                        / leg
                } else {
                    0.0
                };
                enter |= h < params.height_on && v < params.speed_on;
                stay |= h < params.height_off && v < params.speed_off;
            }
            down = if down { stay } else { enter };
            *flag = down;
        }
        drop_short(flags, false, min_frames);
        drop_short(flags, true, min_frames);
    }
    Contacts { feet }
}
