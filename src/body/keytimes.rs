//! Keytimes: the frames that divide a motion into the segments the method compares.
//!
//! Keytimes come from the command line, else from a sidecar file beside the motion
//! ([`crate::body::sidecar`]), else from [`detect`]; [`resolve`] applies that order and
//! [`validate`] checks the result against the clip, which may loop ([`crate::body::loops`]).
//!
//! # Automatic keytimes
//!
//! - **Cyclic locomotion**: one gait cycle, left heel strike → right heel strike → next left
//!   heel strike (three keytimes, two step segments). Every cycle is bounded by the same foot's
//!   contact with the other foot's contact between; starting with the left foot always makes
//!   the segments of two motions correspond. Of several cycles, the one nearest the middle of
//!   the clip is taken, away from a styled take's start and stop; only when the clip holds no
//!   whole left-first cycle does one start with the right foot (and says so). A candidate
//!   must look like gait: 0.35–2.5 s long, its two steps within a factor 1.8 of each other,
//!   carrying the pelvis at least 0.3 leg lengths. A clip that is itself one
//!   cycle (its last frame leads back into its first) is treated as repeating, so its cycle
//!   may end past its last frame.
//! - **Other actions**: rest → onset → peak → release → rest (five keytimes) of the primary
//!   effector, the hand, foot or trunk that moves furthest from where it starts (in its body
//!   frame, in limb lengths; the trunk by its rotation on the pelvis): the first frame; the
//!   onset, where the effector last rested before its approach to the peak (its speed under a
//!   fifth of the approach's top speed, so that a guard or wind-up counts as preparation); the
//!   peak, where it turns back (the slowest frame among those at least 80% as far from the
//!   start as it ever gets); the release, the last frame before it has left the peak by a
//!   tenth of its reach; and the rest after its retreat has slowed down the same way (or the
//!   last frame).

use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::Serialize;

use crate::body::contacts::{ContactParams, Contacts};
use crate::body::measure::mean_leg_length;
use crate::body::posture::{self, Mover};
use crate::body::roles::Roles;
use crate::motion::kinematics::{ClipPoses, forward_clip};
use crate::motion::skeleton::{Clip, Skeleton};

// Sidecar files and looping clips have their own modules; these keep their old paths
// (`keytimes::read_sidecar`, `keytimes::unroll`, …) working.
pub use crate::body::loops::{
    covering_clip, covering_clip_with_poses, foot_anchors, loop_period, unroll, unroll_with_poses,
};
pub use crate::body::sidecar::{parse_list, read_sidecar, sidecar_paths, write_sidecar};

/// Names of the effectors [`Detection::primary_effector`] may name.
pub const EFFECTOR_NAMES: [&str; 5] = [
    Mover::LeftHand.name(),
    Mover::RightHand.name(),
    Mover::LeftFoot.name(),
    Mover::RightFoot.name(),
    Mover::Trunk.name(),
];

/// A share of an approach's top speed below which the effector counts as resting.
const REST_SPEED: f64 = 0.2;

/// An approach or retreat counts once its speed reaches this share of the clip's top speed.
const SIGNIFICANT_SPEED: f64 = 0.25;

/// Frames at least this share of the furthest distance from the start may be the peak.
const PEAK_SHARE: f64 = 0.8;

/// Bounds on a gait cycle: its duration, how unequal its two steps may be, and how far (in
/// leg lengths) it must carry the pelvis.
const MIN_CYCLE_SECONDS: f64 = 0.35;
const MAX_CYCLE_SECONDS: f64 = 2.5;
const MAX_STEP_RATIO: f64 = 1.8;
const MIN_CYCLE_TRAVEL: f64 = 0.3;

/// Why keytimes could not be read, written or used.
#[derive(Debug, thiserror::Error)]
pub enum KeyError {
    #[error("{path}: {cause}")]
    Io { path: String, cause: std::io::Error },
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    #[error("keytimes {keys:?} do not fit a clip of {frames} frames: {reason}")]
    Invalid {
        keys: Vec<usize>,
        frames: usize,
        reason: String,
    },
}

/// Checks that keytimes ascend strictly and lie within `frames` (or, for a looping clip,
/// within two repetitions of it).
///
/// # Errors
/// [`KeyError::Invalid`] saying what is wrong.
pub fn validate(keys: &[usize], frames: usize, period: Option<usize>) -> Result<(), KeyError> {
    let invalid = |reason: &str| KeyError::Invalid {
        keys: keys.to_vec(),
        frames,
        reason: reason.into(),
    };
    if keys.len() < 2 {
        return Err(invalid("at least two keytimes are needed"));
    }
    if keys.windows(2).any(|w| w[0] >= w[1]) {
        return Err(invalid("keytimes must increase"));
    }
    let limit = period.map_or(frames, |p| 2 * p);
    if keys.last().is_some_and(|&k| k >= limit) {
        return Err(invalid(if period.is_some() {
            "a looping clip's keytimes must lie within two repetitions"
        } else {
            "a keytime is past the last frame"
        }));
    }
    Ok(())
}

/// What [`detect`] found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Detection {
    pub keys: Vec<usize>,
    /// Cyclic locomotion (alternating foot strikes) or not.
    pub cyclic: bool,
    /// The loop period when the clip is one repetition of a loop: keytimes may then run past
    /// its end (see [`loop_period`]).
    pub loop_period: Option<usize>,
    /// For non-cyclic actions: the primary effector (0 left hand, 1 right hand, 2 left foot,
    /// 3 right foot, 4 the trunk), as in [`EFFECTOR_NAMES`].
    pub primary_effector: Option<usize>,
    /// How the keytimes were placed, for a person.
    pub method: String,
}

/// Whether a candidate cycle is gait-like: a plausible duration, two steps of similar length,
/// and the pelvis carried forward by them (a kick or a slash that re-plants the feet is not).
fn is_gait_cycle(cycle: &[usize; 3], gait: &GaitCheck) -> bool {
    let seconds = (cycle[2] - cycle[0]) as f64 * gait.frame_time;
    let (a, b) = ((cycle[1] - cycle[0]) as f64, (cycle[2] - cycle[1]) as f64);
    let travel = gait.pelvis[cycle[2]] - gait.pelvis[cycle[0]];
    let travel = DVec3::new(travel.x, 0.0, travel.z).length();
    (MIN_CYCLE_SECONDS..=MAX_CYCLE_SECONDS).contains(&seconds)
        && a.max(b) <= MAX_STEP_RATIO * a.min(b)
        && travel >= MIN_CYCLE_TRAVEL * gait.leg_length
}

/// Every gait cycle (left strike, right strike, left strike) of an analysed take that passes
/// the same checks as the automatic keytimes' cycle: the steady part of a take, without its
/// start and stop.
pub fn steady_cycles(a: &crate::body::analysis::Analysis) -> Vec<[usize; 3]> {
    let gait = GaitCheck {
        frame_time: a.clip.frame_time(),
        leg_length: a.track.body.leg_length,
        pelvis: a.track.frames.iter().map(|f| f.pelvis_centre).collect(),
    };
    let left = a.contacts.strikes(0);
    let right = a.contacts.strikes(1);
    left.windows(2)
        .filter_map(|w| {
            right
                .iter()
                .find(|&&r| r > w[0] && r < w[1])
                .map(|&r| [w[0], r, w[1]])
        })
        .filter(|c| is_gait_cycle(c, &gait))
        .collect()
}

/// What [`is_gait_cycle`] needs to know about a clip.
struct GaitCheck {
    frame_time: f64,
    leg_length: f64,
    /// Pelvis position per frame.
    pelvis: Vec<DVec3>,
}

impl GaitCheck {
    fn new(skeleton: &Skeleton, roles: &Roles, poses: &ClipPoses, frame_time: f64) -> GaitCheck {
        GaitCheck {
            frame_time,
            leg_length: mean_leg_length(skeleton, roles),
            pelvis: (0..poses.frame_count())
                .map(|f| poses.global_positions(f)[roles.pelvis])
                .collect(),
        }
    }
}

/// One gait cycle nearest the middle of `range`, from strikes within it: `lead` foot, the
/// other foot, `lead` foot again.
fn middle_cycle(
    contacts: &Contacts,
    range: std::ops::Range<usize>,
    gait: &GaitCheck,
    lead: usize,
) -> Option<[usize; 3]> {
    let left: Vec<usize> = contacts
        .strikes(lead)
        .into_iter()
        .filter(|f| range.contains(f))
        .collect();
    let right: Vec<usize> = contacts
        .strikes(1 - lead)
        .into_iter()
        .filter(|f| range.contains(f))
        .collect();
    let middle = (range.start + range.end) as f64 / 2.0;
    left.windows(2)
        .filter_map(|w| {
            right
                .iter()
                .find(|&&r| r > w[0] && r < w[1])
                .map(|&r| [w[0], r, w[1]])
        })
        .filter(|c| is_gait_cycle(c, gait))
        .min_by(|a, b| {
            let da = ((a[0] + a[2]) as f64 / 2.0 - middle).abs();
            let db = ((b[0] + b[2]) as f64 / 2.0 - middle).abs();
            da.total_cmp(&db)
        })
}

/// Places keytimes automatically (see the module documentation).
pub fn detect(skeleton: &Skeleton, roles: &Roles, clip: &Clip) -> Detection {
    detect_with_poses(skeleton, roles, clip, &forward_clip(skeleton, clip))
}

/// As [`detect`], given the clip's poses.
pub fn detect_with_poses(
    skeleton: &Skeleton,
    roles: &Roles,
    clip: &Clip,
    poses: &ClipPoses,
) -> Detection {
    let n = poses.frame_count();
    let params = ContactParams::default();
    let looping = loop_period(roles, poses);
    let cyclic = |cycle: [usize; 3], method: &str| Detection {
        keys: cycle.to_vec(),
        cyclic: true,
        loop_period: looping,
        primary_effector: None,
        method: method.into(),
    };
    if let Some(period) = looping
        && let Some(cycle) = loop_cycle(skeleton, roles, clip, poses, period, &params)
    {
        return cyclic(
            cycle,
            "one gait cycle of a looping clip: left strike, right strike, left strike",
        );
    }
    let contacts =
        crate::body::contacts::detect(skeleton, roles, poses, clip.frame_time(), &params);
    let gait = GaitCheck::new(skeleton, roles, poses, clip.frame_time());
    if let Some(cycle) = middle_cycle(&contacts, 0..n, &gait, 0) {
        return cyclic(
            cycle,
            "the gait cycle nearest the middle: left strike, right strike, left strike",
        );
    }
    if let Some(cycle) = middle_cycle(&contacts, 0..n, &gait, 1) {
        return cyclic(
            cycle,
            "the gait cycle nearest the middle, starting with the right foot (the clip has no \
             whole left-first cycle): right strike, left strike, right strike",
        );
    }
    action_keys(skeleton, roles, poses, &contacts, clip.frame_time())
}

/// The gait cycle of a clip that is one repetition of a loop of `period` frames: the left
/// and right landings of its middle repetition, once repeated three times, if they make a
/// gait cycle.
fn loop_cycle(
    skeleton: &Skeleton,
    roles: &Roles,
    clip: &Clip,
    poses: &ClipPoses,
    period: usize,
    params: &ContactParams,
) -> Option<[usize; 3]> {
    let n = period;
    let (_, up) = unroll_with_poses(skeleton, clip, poses, period, 3, &foot_anchors(roles));
    let mut contacts =
        crate::body::contacts::detect(skeleton, roles, &up, clip.frame_time(), params);
    // A loop whose root travel does not quite match its footprints makes the planted foot
    // jump at the seam; a break in contact across a seam shorter than any swing (a foot is
    // in the air for well over a third of a cycle) is that, not a step.
    let bridge = (3 * n / 10).max(2);
    for flags in &mut contacts.feet {
        for gap in crate::body::contacts::runs_of(flags, false) {
            let crosses = (1..3).any(|k| gap.start <= k * n && k * n <= gap.end);
            if crosses && gap.len() <= bridge && gap.start > 0 && gap.end < flags.len() {
                flags[gap].fill(true);
            }
        }
    }
    let gait = GaitCheck::new(skeleton, roles, &up, clip.frame_time());
    // In the middle repetition each foot lands once; where a badly closed loop breaks a
    // contact at the seam, the landing is the strike that starts the longest contact.
    let landing = |side: usize| {
        let runs = contacts.runs(side);
        runs.iter()
            .filter(|r| r.start >= n && r.start < 2 * n && r.start > 0)
            .filter(|r| r.start == 0 || !contacts.feet[side][r.start - 1])
            .max_by_key(|r| r.len())
            .map(|r| r.start - n)
    };
    let (l, r) = (landing(0)?, landing(1)?);
    let r = if r < l { r + n } else { r };
    let cycle = [l, r, l + n];
    is_gait_cycle(&cycle, &gait).then_some(cycle)
}

/// Keytimes of a motion that is not locomotion: rest, onset, peak, release and rest of the
/// effector that moves most (see the module documentation).
fn action_keys(
    skeleton: &Skeleton,
    roles: &Roles,
    poses: &ClipPoses,
    contacts: &Contacts,
    frame_time: f64,
) -> Detection {
    let n = poses.frame_count();
    let track = posture::track(skeleton, roles, poses, contacts, &[], frame_time, false);
    // Hands and feet by position; the trunk by its rotation on the pelvis (see
    // [`Mover::field`]).
    let effector_positions = |e: usize| -> Vec<DVec3> {
        let field = Mover::ALL[e].field();
        track.postures.iter().map(|p| p.get(field)).collect()
    };
    let (effector, d, _) = match primary_effector(&effector_positions) {
        Some(b) if n >= 5 && b.2 > 1e-6 => b,
        _ => {
            let keys = if n >= 2 { vec![0, n - 1] } else { vec![0] };
            return Detection {
                keys,
                cyclic: false,
                loop_period: None,
                primary_effector: None,
                method: "no movement to follow: first and last frames".into(),
            };
        }
    };
    let pos = effector_positions(effector);
    let gap = (MIN_SEGMENT_SECONDS / frame_time).ceil() as usize;
    let keys = distinct_keys(action_phases(&pos, &d, frame_time), n - 1, gap);
    Detection {
        keys,
        cyclic: false,
        loop_period: None,
        primary_effector: Some(effector),
        method: format!(
            "rest, onset, peak, release, rest of the {}",
            EFFECTOR_NAMES[effector]
        ),
    }
}

/// The effector (an index into [`Mover::ALL`]) that gets furthest from where it starts, with
/// its distance from the start per frame and the furthest distance; `None` for a clip
/// without frames.
fn primary_effector(
    effector_positions: &dyn Fn(usize) -> Vec<DVec3>,
) -> Option<(usize, Vec<f64>, f64)> {
    let mut best: Option<(usize, Vec<f64>, f64)> = None;
    for e in 0..Mover::ALL.len() {
        let pos = effector_positions(e);
        let Some(&start) = pos.first() else { continue };
        let d: Vec<f64> = pos.iter().map(|p| (*p - start).length()).collect();
        let max = d.iter().copied().fold(0.0, f64::max);
        if best.as_ref().is_none_or(|b| max > b.2) {
            best = Some((e, d, max));
        }
    }
    best
}

/// The first frame, onset, peak, release and final rest of an effector at `pos` per frame,
/// `d` from where it starts; they may coincide (see [`distinct_keys`]).
fn action_phases(pos: &[DVec3], d: &[f64], frame_time: f64) -> Vec<usize> {
    let n = pos.len();
    // The approach to the peak starts where the effector last rested before it (walking back
    // from the peak until the speed drops to a fifth of the approach's top speed), so that a
    // guard or wind-up before a strike counts as preparation. The release is where it leaves
    // the peak, and the final rest where its retreat has slowed down the same way.
    let speed: Vec<f64> = (0..n)
        .map(|f| {
            let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
            (pos[b] - pos[a]).length() / ((b - a).max(1) as f64 * frame_time)
        })
        .collect();
    // The peak is where the effector turns back: the slowest frame among those far from the
    // start (a retreat that swings even further out passes by quickly).
    let max = d.iter().copied().fold(0.0, f64::max);
    let peak = (0..n)
        .filter(|&f| d[f] >= PEAK_SHARE * max)
        .min_by(|&a, &b| speed[a].total_cmp(&speed[b]))
        .expect("the furthest frame qualifies");
    let top = speed.iter().copied().fold(0.0, f64::max);
    let settle = |frames: &mut dyn Iterator<Item = usize>| {
        let mut fastest = 0.0_f64;
        for f in frames {
            fastest = fastest.max(speed[f]);
            if fastest >= SIGNIFICANT_SPEED * top && speed[f] <= REST_SPEED * fastest {
                return Some(f);
            }
        }
        None
    };
    let onset = settle(&mut (0..peak).rev()).unwrap_or(0);
    let reach = (pos[peak] - pos[onset]).length();
    let release = (peak + 1..n)
        .find(|&f| (pos[f] - pos[peak]).length() > 0.1 * reach)
        .map_or(n - 1, |f| f - 1)
        .max(peak + 1)
        .min(n - 1);
    let rest = settle(&mut (release + 1..n)).unwrap_or(n - 1);
    vec![0, onset, peak, release, rest]
}

/// The shortest a segment between automatic action keytimes may be, seconds. An onset found
/// a frame after the start (a wind-up that begins at once) would make a one-frame segment
/// whose duration ratio against another take's is meaningless (42 for a guide gesture).
pub const MIN_SEGMENT_SECONDS: f64 = 0.1;

/// `keys` pulled apart so that they ascend by at least `gap` frames (as far as the clip's
/// `last` frame allows; at least one frame) and end by `last`.
fn distinct_keys(mut keys: Vec<usize>, last: usize, gap: usize) -> Vec<usize> {
    // Five distinct keytimes whatever the movement, so that every action's segments line up
    // with another's: a coinciding pair is pulled apart.
    let count = keys.len();
    let gap = gap.min(last / count.saturating_sub(1).max(1)).max(1);
    for i in 1..count {
        keys[i] = keys[i].max(keys[i - 1] + gap);
    }
    for i in (0..count).rev() {
        let limit = if i + 1 < count {
            keys[i + 1].saturating_sub(gap)
        } else {
            last
        };
        keys[i] = keys[i].min(limit);
    }
    // A clip too short for the gap still gets ascending keys a frame apart.
    for i in 1..count {
        keys[i] = keys[i].max(keys[i - 1] + 1);
    }
    for i in (0..count).rev() {
        let limit = if i + 1 < count { keys[i + 1] - 1 } else { last };
        keys[i] = keys[i].min(limit);
    }
    keys
}

/// Where keytimes came from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum KeySource {
    /// Given on the command line.
    Flag,
    /// Read from a sidecar file.
    Sidecar(PathBuf),
    /// Placed by [`detect`].
    Automatic(String),
}

impl std::fmt::Display for KeySource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            KeySource::Flag => write!(f, "given"),
            KeySource::Sidecar(p) => write!(f, "from {}", p.display()),
            KeySource::Automatic(how) => write!(f, "automatic ({how})"),
        }
    }
}

/// Keytimes for the motion in `path`: `flag` when given, else its sidecar, else automatic;
/// with where they came from and the clip's loop period (see [`loop_period`]).
///
/// # Errors
/// [`KeyError`] if a sidecar cannot be read, or the keytimes do not fit the clip.
pub fn resolve(
    path: &Path,
    flag: Option<&[usize]>,
    skeleton: &Skeleton,
    roles: &Roles,
    clip: &Clip,
) -> Result<(Vec<usize>, KeySource, Option<usize>), KeyError> {
    let poses = forward_clip(skeleton, clip);
    let looping = loop_period(roles, &poses);
    let (keys, source) = if let Some(keys) = flag {
        (keys.to_vec(), KeySource::Flag)
    } else if let Some((keys, file)) = read_sidecar(path)? {
        (keys, KeySource::Sidecar(file))
    } else {
        let d = detect(skeleton, roles, clip);
        (d.keys, KeySource::Automatic(d.method))
    };
    validate(&keys, clip.frame_count(), looping)?;
    Ok((keys, source, looping))
}
