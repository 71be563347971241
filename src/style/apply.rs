//! Applying style features to an input motion (§5.2 eq. 6, §5.3 eqs. 12–13, §6).
//!
//! Every output frame is an input pose (at a time the temporal features choose) turned into
//! its abstract posture, offset by the scaled postural features, and turned back into joint
//! rotations: the pelvis is placed and turned, the back and neck rotations are spread over
//! their chains, and hands and feet are put in place by two-bone IK that keeps the input's
//! elbow and knee directions. Feet the input has planted stay where the input put them, moved
//! apart or together only by the style's change of step width, held through each contact so
//! that they do not slide ([`FrameApplier::target_and_footprint_shifts`]). A gait takes
//! the example's stride ([`StyleFeatures::stride_ratio`], with its timing or alone): the
//! body travels that much further or less far per cycle along the input's path, from the
//! input's start, each footprint moved on with it and each foot in the air making up the
//! difference between its footprints as it goes, at its own pace ([`InputFrame::swing_shift`]).
//! Where the style's foot is on its way while the input's still stands, or down while the
//! input's still swings, a gait's swing foot makes up the gap over the half swing after it
//! lifts and the half before it lands (`swing_gaps`), rather than in the moment it leaves
//! or meets its footprint.
//!
//! [`FrameApplier`] does one frame and is what an engine calls each tick; [`apply_clip`]
//! drives it over a whole clip, with the time warps.

use std::str::FromStr;

use rayon::prelude::*;

use glam::{DMat3, DQuat, DVec3};

use crate::body::contacts::ContactParams;
use crate::body::posture::{
    self, Body, Effector, Field, Posture, body_frames, from_rotation_vector, pelvis_centre,
    pelvis_frame, shoulder_frame,
};
use crate::body::roles::{LEFT, RIGHT, Roles};
use crate::motion::ik::{PoseEdit, canonical, rotation_arc, soft_reach, two_bone, two_bone_toward};
use crate::motion::signal::{Kernel, gaussian, smoothstep};
use crate::motion::skeleton::{Clip, Skeleton};
use crate::style::features::{
    Analysis, EFFECTORS, MAX_STRIDE_RATIO, StyleFeatures, convert_effectors, effector_frames,
    invert_curve, keyed_mean,
};
use crate::style::statistics::{
    ANCHOR_WEIGHT, AnchorScope, StatisticsChange, anchor_correction, transfer,
};

/// Which parts of the features to apply (`--only temporal,keyposes,trajectories,stride`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Parts {
    /// The time warps and duration ratios T_i.
    pub temporal: bool,
    /// The key-pose deltas ΔP_j.
    pub keyposes: bool,
    /// The trajectory deltas ΔQ_i(t).
    pub trajectories: bool,
    /// A gait's stride: how much further or less far the body travels per cycle
    /// ([`StyleFeatures::stride_ratio`]), for a gait input only. The word `temporal` of
    /// `--only` sets it too, as the example's timing comes with its stride; alone, the
    /// input keeps its own timing and covers the example's share of its ground per cycle.
    pub stride: bool,
}

impl Parts {
    pub const ALL: Parts = Parts {
        temporal: true,
        keyposes: true,
        trajectories: true,
        stride: true,
    };
}

impl Default for Parts {
    fn default() -> Self {
        Parts::ALL
    }
}

impl FromStr for Parts {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut parts = Parts {
            temporal: false,
            keyposes: false,
            trajectories: false,
            stride: false,
        };
        for word in s.split(',').map(str::trim).filter(|w| !w.is_empty()) {
            match word {
                "temporal" => {
                    parts.temporal = true;
                    parts.stride = true;
                }
                "keyposes" => parts.keyposes = true,
                "trajectories" => parts.trajectories = true,
                "stride" => parts.stride = true,
                other => {
                    return Err(format!(
                        "'{other}': the parts are temporal, keyposes, trajectories and stride"
                    ));
                }
            }
        }
        Ok(parts)
    }
}

/// How strongly and which parts to apply.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ApplyOptions {
    /// The paper's s: 0 leaves the input as it is, 1 applies the style as extracted.
    pub scale: f64,
    pub parts: Parts,
    /// How the postural change is carried over.
    pub transfer: Transfer,
    /// How far the output's mean posture goes from the input's plus the style's change
    /// towards the reference's own ([`crate::style::statistics::ANCHOR_WEIGHT`]): 0 the
    /// change alone, as the paper; 1 the reference's mean.
    pub anchor: f64,
}

/// How the postural part of a style is carried over to an input.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Transfer {
    /// The paper's: key-pose deltas at the keytimes and the example's trajectory deltas
    /// between them (each as `Parts` selects).
    #[default]
    Paper,
    /// The change of the posture statistics ([`crate::style::statistics`]): the input's
    /// own movement, its mean shifted and its spread scaled as the example's are. With the
    /// temporal part, each segment is stretched evenly by its duration ratio: the time
    /// warps' pacing inside a segment times the example's own events, which only the
    /// paper's trajectory deltas are aligned with. For an input near the example but not
    /// its own motion (see [`crate::library::choice`]).
    Statistics,
    /// The shift of the posture statistics' mean alone: the input's own movement about its
    /// mean, unscaled, moved as the example's mean moves. For another action than the
    /// example's (see [`crate::library::choice`]): a walk's change of swing says little
    /// about a run's, whose amplitudes its speed sets, and scaling them scales the run's
    /// own accelerations with them.
    Shift,
}

impl FromStr for Transfer {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "paper" => Ok(Transfer::Paper),
            "statistics" => Ok(Transfer::Statistics),
            "shift" => Ok(Transfer::Shift),
            other => Err(format!(
                "'{other}': the transfers are paper, statistics and shift"
            )),
        }
    }
}

impl Default for ApplyOptions {
    fn default() -> Self {
        ApplyOptions {
            scale: 1.0,
            parts: Parts::ALL,
            transfer: Transfer::Paper,
            anchor: ANCHOR_WEIGHT,
        }
    }
}

/// Why features could not be applied.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ApplyError {
    #[error(
        "the features have {features} keytimes and the input {input}: the input needs keytimes \
         that match, features of the same kind of action, or the shift transfer (which needs \
         features with posture statistics)"
    )]
    KeyCount { features: usize, input: usize },
    #[error("scale {0} is not a finite number")]
    Scale(f64),
}

/// Where a frame is in the segment structure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SegmentTime {
    /// Before the first keytime; the first input segment uses feature segment `feature`.
    Before { feature: usize },
    /// Inside input segment `input` (which uses feature segment `feature`) at normalised
    /// input time `t`.
    In {
        input: usize,
        feature: usize,
        t: f64,
    },
    /// After the last keytime; the last input segment, `input`, used feature segment
    /// `feature`.
    After { input: usize, feature: usize },
}

/// The input side of one frame for [`FrameApplier::apply`].
#[derive(Clone, Debug)]
pub struct InputFrame<'a> {
    pub local_translations: &'a [DVec3],
    pub local_rotations: &'a [DQuat],
    /// The input's heading (q_abs) and absolute pelvis position and velocity at this time.
    pub heading: DQuat,
    pub pelvis_absolute: DVec3,
    pub pelvis_absolute_velocity: DVec3,
    /// Per foot, how planted it is (0 free, 1 on its footprint).
    pub planted: [f64; 2],
    /// Per foot, the input's footprint: where the foot is (global position and rotation) at
    /// the input frame nearest this time. Interpolating a planted leg's joint angles would
    /// move the foot a little; the footprint does not.
    pub footprints: [(DVec3, DQuat); 2],
    /// Per foot, how far the style moves its footprint (world, horizontal): held through
    /// each of the input's contacts (see `held_footprint_shifts`), zero for none.
    pub footprint_shift: [DVec3; 2],
    /// Per foot, how far a changed stride moves it from where its hip carries it (world,
    /// horizontal): the body goes further (or less far) per cycle than the input's, but a
    /// planted foot stays put, so a foot in the air makes up the difference on its way to its
    /// next footprint, and lands on it. Zero at the stride of the input.
    pub swing_shift: [DVec3; 2],
    /// Per foot, how far it stands on its toe rather than its ankle (0 to 1): a planted foot
    /// the style turns turns about that point (see [`FrameApplier::toe_share`]).
    pub on_toe: [f64; 2],
    /// Per foot, how far on its way to its next footprint a foot in the air is (0 just
    /// lifted, 1 about to land; see `landing_shares`): how far its reach lowers the hips.
    /// 1 (all of it, as for a planted foot) where the frame is styled on its own.
    pub landing: [f64; 2],
}

/// Per foot, the global position and rotation its leg is solved to.
type FootTargets = [(DVec3, DQuat); 2];

/// The fewest frames one parallel task of [`apply_clip`] makes. A frame took about ten
/// microseconds when this was measured; on the 27-frame styled run of the criterion bench, two frames per task
/// gave 86–99 thousand frames a second against 72–92 thousand for four (two cores, noisy:
/// the second core joins a short pass late, and smaller tasks leave it more to take).
const FRAMES_PER_TASK: usize = 2;

/// The fewest output frames [`apply_clip`] shares among the cores. A shorter clip is styled
/// on the calling thread alone: its passes take about as long as waking another thread
/// does on a busy machine. The 27-frame styled run of the criterion bench took 224–231 µs
/// on the calling thread against 232–241 µs entering the pool (two cores, both busy), and
/// 225 against 230 µs on one core; the 218-frame walk gains a quarter from two cores.
const PARALLEL_FROM: usize = 32;

/// Half-width (one standard deviation) of the smoothing of the style's edit, seconds.
///
/// Each output frame is solved on its own, and the solve has corners: a foot's target starts
/// or stops being raised clear of the ground, a leg reaches its limit, a contact begins. A
/// corner is a jump in velocity, and a jump in velocity reads as an acceleration of the jump
/// over one frame time: four times larger at 120 frames per second than at 30, so a clip
/// that is clean at 30 jitters at 120. The edit (what the style changes, joint by joint) has
/// no business changing faster than a movement does; smoothed over 15 ms its corners become
/// bends of about that length at any frame rate, well below the tenth of a second that a
/// step's own events last. The planted feet are then put back on their footprints
/// (`Replanting::replant`). The p99 acceleration ratio went from 2.59 to 1.67 on the Xia identity
/// (120 fps), from 2.10 to 1.42 on the Bandai styles onto the Xia walk, and from 1.39 to
/// 1.34 on the Bandai identity (30 fps), with the signature, the body statistics and the
/// stance hover unchanged to the third decimal. 25 ms gave 1.29 on the Bandai identity but
/// lowered the dash's signature (0.832 → 0.825) and body statistics (0.715 → 0.699).
pub const EDIT_SMOOTHING: f64 = 0.015;

/// Half-width of the smoothing of the feet's targets before they are replanted, seconds.
/// Less than [`EDIT_SMOOTHING`]: a foot landing at speed `v` comes down onto the ground in a
/// corner, and smoothing it over σ holds the foot above the ground by about `0.4 v σ` at
/// the landing; at 8 ms a foot landing at 3 leg lengths a second (a dash) stays within 1 %
/// of a leg, half of [`crate::evaluate::clean::HOVER`]. At 30 frames per second this is
/// under a quarter of a frame, which smooths nothing.
pub const FOOT_SMOOTHING: f64 = 0.008;

/// A Gaussian of `seconds` over the `n` frames of a clip, or over the first `cycle` of them
/// going round for a loop (a later frame takes its place in the cycle); `None` where it
/// would smooth nothing.
fn frames_kernel(seconds: f64, frame_time: f64, n: usize, cycle: Option<usize>) -> Option<Kernel> {
    let cycle = cycle.filter(|&c| c >= 3 && c <= n);
    Kernel::new(seconds / frame_time, cycle.unwrap_or(n), cycle.is_some())
}

/// Smooths in time what the style changes: each output frame is its input pose with the
/// edit (per joint, the local rotation and translation that take the input's to the
/// output's) smoothed over [`EDIT_SMOOTHING`]. A loop's first `cycle` frames go round.
/// Made from the whole clip ([`EditSmoothing::new`]), applied frame by frame
/// ([`EditSmoothing::smooth`]).
struct EditSmoothing {
    kernel: Kernel,
    /// The joints whose translation, and those whose rotation, the style changes.
    moved: Vec<usize>,
    turned: Vec<usize>,
    /// Per such joint and frame, the edit: the translation's change, and the rotation's,
    /// kept in one hemisphere from frame to frame so that it averages.
    moves: Vec<Vec<[f64; 3]>>,
    turns: Vec<Vec<[f64; 4]>>,
}

impl EditSmoothing {
    /// `None` where there is nothing to smooth over (too few frames).
    fn new(
        frames: &[Pose],
        input_t: &[DVec3],
        input_r: &[DQuat],
        cycle: Option<usize>,
        frame_time: f64,
    ) -> Option<EditSmoothing> {
        let kernel = frames_kernel(EDIT_SMOOTHING, frame_time, frames.len(), cycle)?;
        let span = kernel.samples();
        let joints = frames[0].0.len();
        // A joint the style leaves alone (a finger, a toe; the translation of most joints)
        // keeps its input's transforms exactly, and smoothing would change nothing.
        let moved: Vec<usize> = (0..joints)
            .filter(|&j| (0..span).any(|f| frames[f].0[j] != input_t[f * joints + j]))
            .collect();
        let turned: Vec<usize> = (0..joints)
            .filter(|&j| (0..span).any(|f| frames[f].1[j] != input_r[f * joints + j]))
            .collect();
        let moves = moved
            .iter()
            .map(|&j| {
                (0..span)
                    .map(|f| (frames[f].0[j] - input_t[f * joints + j]).to_array())
                    .collect()
            })
            .collect();
        let turns = turned
            .iter()
            .map(|&j| {
                in_one_hemisphere(
                    (0..span).map(|f| input_r[f * joints + j].inverse() * frames[f].1[j]),
                )
            })
            .collect();
        Some(EditSmoothing {
            kernel,
            moved,
            turned,
            moves,
            turns,
        })
    }

    /// Output frame `f` (`frame`, whose input pose is frame `f` of `input_t` and `input_r`)
    /// with its edit smoothed. Frames past the kernel's (a loop's closing frame) are left
    /// as they are.
    fn smooth(&self, f: usize, frame: &mut Pose, input_t: &[DVec3], input_r: &[DQuat]) {
        if f >= self.kernel.samples() {
            return;
        }
        let joints = frame.0.len();
        let taps = self.kernel.taps(f);
        for (&j, values) in self.moved.iter().zip(&self.moves) {
            let d = self.kernel.apply(&taps, values, [0.0; 3]);
            frame.0[j] = input_t[f * joints + j] + DVec3::from_array(d);
        }
        for (&j, values) in self.turned.iter().zip(&self.turns) {
            let q = DQuat::from_array(self.kernel.apply(&taps, values, [0.0; 4]));
            // The input's rotation is a unit one: normalising the product normalises `q`.
            frame.1[j] = (input_r[f * joints + j] * q).normalize();
        }
    }
}

/// The feet's targets smoothed in time over [`FOOT_SMOOTHING`], as the edit is: a foot
/// held still stays still, and a corner in its path (where it starts to clear the ground it
/// would otherwise touch) is rounded. A loop's first `cycle` targets go round, moved on by
/// the foot's travel over the cycle.
fn smooth_feet(feet: &[FootTargets], cycle: Option<usize>, frame_time: f64) -> Vec<FootTargets> {
    let mut out = feet.to_vec();
    // A loop's travel is the foot's one cycle on, so that frame must be there.
    let cycle = cycle.filter(|&c| c < feet.len());
    let Some(kernel) = frames_kernel(FOOT_SMOOTHING, frame_time, feet.len(), cycle) else {
        return out;
    };
    let span = kernel.samples();
    let per_side = [LEFT, RIGHT].map(|side| {
        let travel = if kernel.is_periodic() {
            feet[span][side].0 - feet[0][side].0
        } else {
            DVec3::ZERO
        };
        let positions: Vec<[f64; 3]> = feet[..span].iter().map(|f| f[side].0.to_array()).collect();
        let rotations = in_one_hemisphere(feet[..span].iter().map(|f| f[side].1));
        (travel, positions, rotations)
    });
    for (f, pair) in out[..span].iter_mut().enumerate() {
        let taps = kernel.taps(f);
        for (side, (travel, positions, rotations)) in per_side.iter().enumerate() {
            pair[side] = (
                DVec3::from_array(kernel.apply(&taps, positions, travel.to_array())),
                DQuat::from_array(kernel.apply(&taps, rotations, [0.0; 4])).normalize(),
            );
        }
    }
    out
}

/// Per frame and foot, how far a foot that is not fully planted is moved, along the ground,
/// from where the style puts it: the horizontal gap between its footprint and its styled
/// place, made up over the half of the swing after it lifts and the half before it lands.
/// Each half is a cubic (Hermite) in time: from the gap and its rate as the foot lifts down
/// to nothing at mid-swing, and from nothing at mid-swing up to the gap and its rate as it
/// lands. The foot so leaves and meets its footprints at the pace the footprint and the
/// style move there, and passes mid-swing, where it is highest and fastest, on the style's
/// own path.
///
/// Where a style lifts or lands a foot at another moment of the step than the input (an old
/// walk's long double support, a strut's early lift), its styled foot is already on its way
/// while the input's still stands, or already down while the input's still swings. Eased
/// from the one to the other within [`PLANT_EASE`], the foot caught up in a tenth of a
/// second and the leg jolted: the old walk-back applied to its own base moved at 1.88 times
/// the input's p99 acceleration (the actor: 0.63; now 0.70), the Xia strut at 1.74 (now
/// 1.62). One cubic over the whole swing, from the lifting gap to the landing gap, jolted
/// as little but moved the whole swing off the style's path: the Bandai identity's
/// signature fell from +0.901 to +0.897 (the dash's from 0.832 to 0.817); through the
/// style's path at mid-swing it is +0.902. Heights are left to the ease and the ground
/// checks: carried too, the gap held the foot lower through its swing (its footprint is on
/// the ground where the styled foot is already up), and the identity's body statistics fell
/// from +0.741 to +0.712.
///
/// `gaps` are, per frame and foot, footprint less styled place; where a foot is fully
/// planted (`planted` 1) the result is zero, for the foot stands on its footprint. Before
/// the first plant and after the last the gap there holds; in a loop (`cycle`: its first
/// `cycle` frames going round, the rest repeating them) the swings go round the seam.
fn swing_gaps(gaps: &[[DVec3; 2]], planted: &[[f64; 2]], cycle: Option<usize>) -> Vec<[DVec3; 2]> {
    let n = gaps.len().min(planted.len());
    let mut out = vec![[DVec3::ZERO; 2]; n];
    for side in [LEFT, RIGHT] {
        let Some(swings) = Swings::of(&planted[..n], cycle, side) else {
            continue;
        };
        let gap = |f: usize| DVec3::new(gaps[f][side].x, 0.0, gaps[f][side].z);
        for &(from, to) in &swings.between {
            let frames = (to - from) as f64;
            let (g0, g1) = (gap(swings.frame(from)), gap(swings.frame(to)));
            // The gap's rate at either end, one frame into its own stance, per half swing.
            let before = match swings.cycle {
                Some(c) => (from + c - 1) % c,
                None => from.saturating_sub(1),
            };
            let m0 = (g0 - gap(before)) * (frames / 2.0);
            let m1 = (gap(swings.frame(to + 1)) - g1) * (frames / 2.0);
            for g in from + 1..to {
                let t = (g - from) as f64 / frames;
                out[swings.frame(g)][side] = if t < 0.5 {
                    hermite(2.0 * t, (g0, m0), (DVec3::ZERO, DVec3::ZERO))
                } else {
                    hermite(2.0 * t - 1.0, (DVec3::ZERO, DVec3::ZERO), (g1, m1))
                };
            }
        }
        if swings.cycle.is_none() {
            for f in (0..swings.first).chain(swings.last + 1..swings.span) {
                out[f][side] = gap(if f < swings.first {
                    swings.first
                } else {
                    swings.last
                });
            }
        }
    }
    repeat_cycle(&mut out, cycle);
    out
}

/// The swings of one foot between its plants (frames `planted` 1), as [`swing_gaps`] and
/// [`landing_shares`] go through them.
struct Swings {
    /// The frames the swings are over: a loop's cycle, or all.
    span: usize,
    /// The loop's cycle, if the frames are one.
    cycle: Option<usize>,
    /// The first and last plant frames within the span.
    first: usize,
    last: usize,
    /// Each swing as its last plant frame and its next, the next a cycle on for the swing
    /// that goes round a loop's seam (see [`Swings::frame`]).
    between: Vec<(usize, usize)>,
}

impl Swings {
    /// The swings of foot `side` (none for a foot never planted); `cycle` as [`swing_gaps`].
    fn of(planted: &[[f64; 2]], cycle: Option<usize>, side: usize) -> Option<Swings> {
        let n = planted.len();
        let cycle = cycle.filter(|&c| c >= 2 && c <= n);
        let span = cycle.unwrap_or(n);
        let plants: Vec<usize> = (0..span).filter(|&f| planted[f][side] >= 1.0).collect();
        let (&first, &last) = (plants.first()?, plants.last()?);
        let mut between: Vec<(usize, usize)> = plants
            .windows(2)
            .filter(|pair| pair[1] > pair[0] + 1)
            .map(|pair| (pair[0], pair[1]))
            .collect();
        if let Some(c) = cycle
            && first + c > last + 1
        {
            between.push((last, first + c));
        }
        Some(Swings {
            span,
            cycle,
            first,
            last,
            between,
        })
    }

    /// The frame `g` of a swing stands for: in a loop it may lie a cycle on.
    fn frame(&self, g: usize) -> usize {
        match self.cycle {
            Some(c) => g % c,
            None => g.min(self.span - 1),
        }
    }
}

/// A loop's frames past its `cycle` (as [`swing_gaps`]) made to repeat its first ones.
fn repeat_cycle<T: Copy>(out: &mut [T], cycle: Option<usize>) {
    let n = out.len();
    let span = cycle.filter(|&c| c >= 2 && c <= n).unwrap_or(n);
    for f in span..n {
        out[f] = out[f - span];
    }
}

/// Per frame and foot, how far a foot in the air is on its way from its last plant to its
/// next (`planted` 1 marks a plant): a smoothstep from 0 on the frame after the one to 1 on
/// the frame before the next, 1 on plants, before the first plant (on its way there) and
/// for a foot never planted, 0 after the last; in a loop (`cycle`, as [`swing_gaps`]) the
/// swings go round the seam.
fn landing_shares(planted: &[[f64; 2]], cycle: Option<usize>) -> Vec<[f64; 2]> {
    let mut out = vec![[1.0; 2]; planted.len()];
    for side in [LEFT, RIGHT] {
        let Some(swings) = Swings::of(planted, cycle, side) else {
            continue;
        };
        for &(from, to) in &swings.between {
            for g in from + 1..to {
                out[swings.frame(g)][side] = smoothstep((g - from) as f64 / (to - from) as f64);
            }
        }
        if swings.cycle.is_none() {
            for o in &mut out[swings.last + 1..swings.span] {
                o[side] = 0.0;
            }
        }
    }
    repeat_cycle(&mut out, cycle);
    out
}

/// Per foot, how far its need counts towards the hips' drop: as far as it is `planted` or
/// on its way to land (`landing`, see [`landing_shares`]).
fn drop_weights(planted: [f64; 2], landing: [f64; 2]) -> [f64; 2] {
    [LEFT, RIGHT].map(|s| drop_weight(planted[s], landing[s]))
}

/// [`drop_weights`] of one foot.
fn drop_weight(planted: f64, landing: f64) -> f64 {
    planted.max(landing).clamp(0.0, 1.0)
}

/// The cubic Hermite at `t` (0 to 1) from `start` to `end`, each a value and its rate (per
/// unit of `t`).
fn hermite(t: f64, start: (DVec3, DVec3), end: (DVec3, DVec3)) -> DVec3 {
    let (t2, t3) = (t * t, t * t * t);
    start.0 * (2.0 * t3 - 3.0 * t2 + 1.0)
        + start.1 * (t3 - 2.0 * t2 + t)
        + end.0 * (3.0 * t2 - 2.0 * t3)
        + end.1 * (t3 - t2)
}

/// Puts each planted foot of a smoothed frame back on its target, as far as it is planted:
/// the legs solved again from the smoothed hips. Smoothing the edit rounds a stance foot's
/// path too, most where the edit changes fastest (as a contact begins or the heel rises),
/// and a foot on the ground must stay on it.
struct Replanting<'a> {
    roles: &'a Roles,
    /// An edit of the first frame, which each worker copies once and reuses frame by frame.
    start: PoseEdit<'a>,
    /// The legs and what carries them: all that is read and moved.
    legs: Vec<usize>,
}

impl<'a> Replanting<'a> {
    fn new(skeleton: &'a Skeleton, roles: &'a Roles, first: &Pose) -> Replanting<'a> {
        let start = PoseEdit::new(skeleton, &first.0, &first.1);
        let legs = start.lineage(&[roles.legs[LEFT].thigh, roles.legs[RIGHT].thigh]);
        Replanting { roles, start, legs }
    }

    /// `frame`'s feet put on `targets` as far as `weights` plant them, solved in `edit` (a
    /// copy of `start`, whose transforms are replaced).
    fn replant(
        &self,
        edit: &mut PoseEdit<'a>,
        frame: &mut Pose,
        targets: &FootTargets,
        weights: &[f64; 2],
    ) {
        if weights.iter().all(|&w| w <= 0.0) {
            return;
        }
        edit.local_translations.copy_from_slice(&frame.0);
        edit.local_rotations.copy_from_slice(&frame.1);
        edit.refresh_joints(&self.legs);
        // The pelvis frame is made from the hips alone, which are up to date (the arms are
        // stale).
        let knee_axis = -pelvis_frame(self.roles, &edit.global_positions).x_axis;
        for (s, ((target, rotation), &w)) in targets.iter().zip(weights).enumerate() {
            let w = w.clamp(0.0, 1.0);
            if w <= 0.0 {
                continue;
            }
            let leg = &self.roles.legs[s];
            let at = edit.global_positions[leg.foot].lerp(*target, w);
            let turn = edit.global_rotations[leg.foot].slerp(*rotation, w);
            two_bone(edit, leg.thigh, leg.knee, leg.foot, at, knee_axis);
            edit.set_global_rotation(leg.foot, turn.normalize());
        }
        frame.0.copy_from_slice(&edit.local_translations);
        frame.1.copy_from_slice(&edit.local_rotations);
    }
}

/// Half-width of the smoothing in time of how far each foot stands on its toe, seconds.
/// A planted foot that rolls onto its toe comes down by as much as the style's turn lifts
/// the toe (see [`FrameApplier::toe_share`]), up to the turn times the foot's length. Made
/// as fast as the input's heel rises at toe-off (a few hundredths of a second in a run) it
/// jolted the leg; spread over a tenth of a second, about as long as a walk's roll onto the
/// toe, it does so less.
pub const PIVOT_SMOOTHING: f64 = 0.1;

/// Per output frame and foot, [`FrameApplier::toe_share`] of the input's foot there,
/// smoothed over [`PIVOT_SMOOTHING`] (a loop's first `cycle` frames going round).
fn toe_shares(
    applier: &FrameApplier,
    roles: &Roles,
    inputs: &[InputFrame],
    input_t: &[DVec3],
    joints: usize,
    cycle: Option<usize>,
    frame_time: f64,
) -> Vec<[f64; 2]> {
    let raw: Vec<[f64; 2]> = inputs
        .iter()
        .enumerate()
        .map(|(f, frame)| {
            [LEFT, RIGHT].map(|s| match roles.legs[s].toe {
                Some(toe) => applier.toe_share(s, frame.footprints[s].1, input_t[f * joints + toe]),
                None => 0.0,
            })
        })
        .collect();
    smooth_per_foot(raw, PIVOT_SMOOTHING, frame_time, cycle, (0.0, 1.0))
}

/// Per frame and foot values `raw` smoothed over `seconds` (a loop's first `cycle` frames
/// going round, later frames repeating them) and kept within `bounds`; `raw` itself where
/// there is too little to smooth over.
fn smooth_per_foot(
    raw: Vec<[f64; 2]>,
    seconds: f64,
    frame_time: f64,
    cycle: Option<usize>,
    bounds: (f64, f64),
) -> Vec<[f64; 2]> {
    let Some(kernel) = frames_kernel(seconds, frame_time, raw.len(), cycle) else {
        return raw;
    };
    let span = kernel.samples();
    (0..raw.len())
        .map(|f| {
            kernel
                .apply(&kernel.taps(f % span), &raw[..span], [0.0; 2])
                .map(|v| v.clamp(bounds.0, bounds.1))
        })
        .collect()
}

/// Rolls each planted foot that the style stands on its toe about that toe: while a foot is
/// fully planted, its footprint (the ankle) moves by as much as the style's turn moves the
/// toe relative to the ankle beyond the input's own turn, as far as the styled foot stands
/// on its toe ([`FrameApplier::toe_share`]), and keeps what it has moved until the
/// foot lifts. Turned about the ankle alone, a foot that the style rolls onto its toe
/// earlier or further than the input (a happy walk's bounce, a strut) dragged its toe back
/// along the ground by the foot's length times the turn: on the Xia walks the styled feet
/// slid in 24 % of the input's stance frames where the input's stood still (now 0.6 %),
/// with the Bandai styles on the CMU walk 11 % (now 5 %).
///
/// Only the difference from the input's own turn rolls the foot, so where the style turns
/// the foot as the input does, nothing moves (the input's own roll is already in its
/// footprints); a foot that the style keeps flat while the input rolls onto its toe stays
/// as [`FrameApplier::pivoted_footprint`] has it. What has rolled is kept, not taken back as
/// the foot comes down off its toe (a backward walk lands on its toes): taken back, the
/// ankle slid to the input's footprint and the walk-backs jolted at 1.5 times the input's
/// p99 acceleration. Easing in, a foot does not roll (the input's is still on its way
/// down); once fully planted it rolls until it lifts, easing off included (stopped there,
/// the ankle's pace broke as it eased off: the Bandai identity's p99 acceleration went
/// from 1.20 to 1.21 times the input's, against 1.20 rolling on). Horizontally only: heights
/// are the ground checks'. Frames are walked in order from one where the foot is in the air
/// (in a loop, `cycle`, round the seam; frames past the cycle repeat the first ones' shifts).
///
/// A foot that the style lifts early (a strut) now stands where the input's stands until
/// it lifts, and then catches up with the style's swing: the Xia walks' p99 acceleration
/// went from 1.28 to 1.38 times the input's (the strut from 1.62 to 1.76), the Bandai
/// styles on the CMU walk from 1.42 to 1.45.
fn stand_on_styled_toes(
    applier: &FrameApplier,
    frames: &[InputFrame],
    reaches: &mut [ReachPose],
    cycle: Option<usize>,
) {
    let n = reaches.len().min(frames.len());
    if n == 0 {
        return;
    }
    let span = cycle.filter(|&c| c >= 2 && c <= n).unwrap_or(n);
    for side in [LEFT, RIGHT] {
        let Some(toe) = applier.roles.legs[side].toe else {
            continue;
        };
        let start = if cycle.is_some() {
            (0..span)
                .find(|&f| frames[f].planted[side] <= 0.0)
                .unwrap_or(0)
        } else {
            0
        };
        let mut shifts = vec![DVec3::ZERO; span];
        // The shift so far, and the last frame's toe offsets, styled and input.
        let mut held: Option<(DVec3, DVec3, DVec3)> = None;
        let mut planted_yet = false;
        for k in 0..span {
            let f = (start + k) % span;
            let w = frames[f].planted[side];
            if w <= 0.0 {
                held = None;
                planted_yet = false;
                continue;
            }
            let reach = &reaches[f];
            let rotation = reach.foot_targets[side].1;
            let offset = reach.edit.local_translations[toe];
            let (styled_toe, input_toe) =
                (rotation * offset, frames[f].footprints[side].1 * offset);
            planted_yet |= w >= 1.0;
            let shift = match held {
                Some((shift, styled_was, input_was)) if planted_yet => {
                    let share = applier.toe_share(side, rotation, offset);
                    let roll = (styled_toe - styled_was) - (input_toe - input_was);
                    shift - DVec3::new(roll.x, 0.0, roll.z) * share
                }
                Some((shift, ..)) => shift,
                None => DVec3::ZERO,
            };
            held = Some((shift, styled_toe, input_toe));
            shifts[f] = shift;
        }
        for f in 0..n {
            applier.shift_footprint(&frames[f], &mut reaches[f], side, shifts[f % span]);
        }
    }
}

/// How much higher above its ankle a foot's toe (`toe_offset` from the ankle, in the foot's
/// frame) stands turned to `styled` than turned to `input`: what a foot on its toe must come
/// down by to stand on it still (see [`FrameApplier::toe_share`]).
fn toe_lift(input: DQuat, styled: DQuat, toe_offset: DVec3) -> f64 {
    (styled * toe_offset).y - (input * toe_offset).y
}

/// A run of rotations as quaternion components, each `q` or its negative (the same
/// rotation), whichever lies in the hemisphere of the one before: so kept from one to the
/// next, they average as the rotations do.
fn in_one_hemisphere(rotations: impl IntoIterator<Item = DQuat>) -> Vec<[f64; 4]> {
    let mut last = DQuat::IDENTITY;
    rotations
        .into_iter()
        .map(|q| {
            last = if q.dot(last) < 0.0 { -q } else { q };
            last.to_array()
        })
        .collect()
}

/// A pose half made by [`FrameApplier::reach_pose`]: what remains is the hips' drop and
/// the limbs.
#[derive(Clone, Debug)]
pub struct ReachPose<'a> {
    edit: PoseEdit<'a>,
    /// Per foot, the global position and rotation its leg is solved to.
    foot_targets: FootTargets,
    /// How far the hips come down for both feet to reach their targets, eased in before a
    /// leg reaches its limit (see [`DROP_SOFTNESS`]).
    drop: f64,
    /// Per foot, where the style puts the ankle (above the ground), and its footprint: the
    /// two that `foot_targets` blends as far as the foot is planted.
    styled_feet: [DVec3; 2],
    footprints: [DVec3; 2],
    /// What easing the drop in would take off the input's own pose (see [`DROP_SOFTNESS`]).
    input_ease: f64,
    /// Per leg, the share of its length it may reach ([`leg_reach`]).
    reach: [f64; 2],
    /// Per foot, how far its need counts towards the drop: as far as it is planted, or
    /// on its way to land ([`InputFrame::landing`]).
    drop_weights: [f64; 2],
    /// Per foot, [`InputFrame::landing`].
    landing: [f64; 2],
}

/// Applies features one frame at a time for one input motion.
#[derive(Clone, Debug)]
pub struct FrameApplier<'a> {
    features: &'a StyleFeatures,
    skeleton: &'a Skeleton,
    roles: &'a Roles,
    body: Body,
    /// The input's effector frames per input segment ([`effector_frames`]); a key uses the
    /// frame of the segment it starts, the last key that of the segment it ends.
    input_frames: Vec<[DMat3; EFFECTORS]>,
    options: ApplyOptions,
    /// The joint whose translation moves the pelvis.
    carrier: usize,
    /// Per hand, the most its wrist may bend ([`wrist_limits`]).
    wrist_limit: [f64; 2],
    /// Per foot, the lowest the input puts its ankle and its toe: the ground a styled foot
    /// may not go through.
    ground: [(f64, Option<f64>); 2],
    /// For [`Transfer::Statistics`] and [`Transfer::Shift`]: the input's mean posture and
    /// the example's change.
    statistics: Option<(Posture, StatisticsChange)>,
    /// [`anchor_correction`] at [`ApplyOptions::anchor`], added to every delta (zero for
    /// features without statistics or a rest layout, or with the key poses left out).
    anchor: Posture,
    /// Whether a gait is styled as a gait (cyclic features on a cyclic input): its legs
    /// straighten at the input's own moments (see [`LEG_REACH`]).
    gait: bool,
}

/// What the anchor may move when `features` are applied to the motion analysed in `input`
/// ([`AnchorScope`]): joint rotations where the reference's rig and the input's are laid out
/// alike at rest, the arms' places where the example and the input are all gaits. None for
/// features that know no rest layout, which are not anchored
/// ([`StyleFeatures::rest`](crate::style::features::StyleFeatures::rest)). A blend carries
/// the descriptors of its heaviest set ([`crate::style::blend`]), so that set says whether
/// the blend's example is a gait.
pub fn anchor_scope(
    features: &StyleFeatures,
    input: &Analysis,
    transfer: Transfer,
) -> Option<AnchorScope> {
    let rest = features.rest.as_ref()?;
    if is_other_kind(features, input) {
        return None;
    }
    Some(AnchorScope {
        same_rest_layout: rest.is_like(&input.track.body.rest),
        gaits: features.base.cyclic && features.reference.cyclic && input.cyclic,
        reach_kept: transfer == Transfer::Shift,
    })
}

/// Whether `features` come from another kind of action than the motion analysed in `input`,
/// as their keytimes say: another number of them (a gait's cycle of three strikes against
/// an action's rest, onset, peak, release and rest). Their keytimes then name different
/// events: only [`Transfer::Shift`], which
/// reads none of them, applies ([`apply_clip`]), over the input's own timing, and it shifts
/// only the trunk's and the head's carriage ([`Field::is_trunk_carriage`]); the anchor is
/// off ([`anchor_scope`]), since one kind of action's posture is no place for another's.
///
/// Measured on the 84 Bandai-Namco cases of the 14 styles' walk pairs onto the neutral bow
/// and guide, and their bow and guide pairs onto the neutral walk and run, against the
/// actor's styled takes (signature / body statistics; the input unchanged scores 0): the
/// whole shift −0.442 / −0.582 (a bow's change is mostly how deep it bows: a proud bow's
/// shallower one leaned a walk back, −2.5 on the signature; a walk's hands turned on a bow's
/// broke its wrists, 0.7 → 3.8 spreads from the actor's); without the hands' turn −0.058 /
/// −0.214; without any limb −0.013 / −0.009; the trunk and head alone −0.005 / +0.016, at
/// 1.00 times the input's p99 acceleration. Little carries from one kind of action to
/// another beyond the trunk's carriage, and that only for the styles that are a carriage:
/// the old style gains +0.15 to +0.35 on the body statistics in all six directions, the
/// tired one in three; most others move within ±0.05.
pub fn is_other_kind(features: &StyleFeatures, input: &Analysis) -> bool {
    features.keytime_count() != input.keys.len()
}

/// What [`is_other_kind`] means for the user, as a clause to follow the choice.
pub const OTHER_KIND_NOTE: &str = "another kind of action than the examples': only the \
     trunk's and head's carriage shifted, over the input's own timing";

/// `rotation` of a hand whose line is `along` (in its own frame), turned back towards the
/// unit `forearm` by as much as it points more than `limit` radians away from it: about the
/// axis square to both, so that its turn about its own line is kept.
fn bent_no_further(rotation: DQuat, along: DVec3, forearm: DVec3, limit: f64) -> DQuat {
    let pointing = rotation * along;
    let bend = posture::angle_between(forearm, pointing);
    if !(bend > limit && bend.is_finite()) {
        return rotation;
    }
    let unbend = rotation_arc(pointing, forearm);
    DQuat::IDENTITY.slerp(unbend, (bend - limit) / bend) * rotation
}

/// Per hand of the input, the most the styled wrist may bend (radians, the angle between
/// the forearm and the hand's line, [`crate::body::posture::wrist_bend`]) at `scale`: the
/// most the input's own wrist bends anywhere in its take, and more by as much as the
/// example's reference bends it at most (over its keyed range) beyond its base, taken as a
/// ratio or as a difference, whichever allows more (a wrist the input never bends may
/// still bend by what the style adds), each scaled as the style is. Where the input is the
/// base, the limit is at least the reference's own most, so the identity is not held back.
/// Unbounded for features that do not know their wrists (files before format 9).
///
/// Each part of the posture is moved by the style on its own: the hand's turn in the
/// shoulder frame, the hand's and the elbow's places. Where the example's action carries
/// its arms elsewhere than the input's (a guide points, a bow hangs its arms), the guide's
/// hand turn on the bow's forearm bent the wrist as neither take does: the 14 guide → bow
/// cases' wrists came out 0.72 → 2.13 spreads from the actor's, their body statistics at
/// −0.160 (the naive baseline +0.076). Held to this limit, guide → bow scores +0.022 on
/// the body statistics, still below the naive baseline, and +0.142 on the signature
/// (+0.150 before); dash → run +0.267 → +0.304 and +0.243 → +0.250; the 28 walk → run
/// and walk-back cases +0.150 → +0.156 and +0.201 → +0.202; the identity is unchanged
/// (+0.902), as the limit then allows the reference's own most. A limit read from the
/// posture statistics' mean (the example's mean bend, reference over base) cost the
/// identity 0.001; held to the input's own most alone, it fell to +0.884; held to the bend
/// the target posture itself asks for, guide → bow stayed at −0.149.
pub fn wrist_limits(
    features: &StyleFeatures,
    roles: &Roles,
    input: &Analysis,
    scale: f64,
) -> [f64; 2] {
    let Some(wrists) = features.wrists else {
        return [std::f64::consts::PI; 2];
    };
    // The whole take: a frame outside the keyed range that bends its wrist further is still
    // the input's own. Read from its world poses, the bend the posture's would give
    // ([`crate::body::posture::wrist_bend`]) without turning rotation vectors back into
    // rotations: a clip's styling reads every frame of its input here.
    let own: [f64; 2] = std::array::from_fn(|side| {
        let arm = &roles.arms[side];
        let Some(line) = input.track.body.hand_lines[side] else {
            return 0.0;
        };
        (0..input.poses.frame_count())
            .map(|f| {
                let (g, r) = (
                    input.poses.global_positions(f),
                    input.poses.global_rotations(f),
                );
                posture::angle_between(g[arm.hand] - g[arm.elbow], r[arm.hand] * line)
            })
            .filter(|a| a.is_finite())
            .fold(0.0, f64::max)
    });
    let scale = scale.max(0.0);
    std::array::from_fn(|side| {
        let (base, reference) = (wrists.base[side], wrists.reference[side]);
        let ratio = if base > 1e-9 { reference / base } else { 1.0 };
        let by_ratio = own[side] * ratio.max(1.0).powf(scale);
        let by_difference = own[side] + scale * (reference - base).max(0.0);
        by_ratio.max(by_difference).min(std::f64::consts::PI)
    })
}

/// The lowest height joint `j` reaches in `poses`.
fn lowest(poses: &crate::motion::kinematics::ClipPoses, j: usize) -> f64 {
    (0..poses.frame_count())
        .map(|f| poses.global_positions(f)[j].y)
        .fold(f64::INFINITY, f64::min)
}

/// The nearest joint at or above `joint` that has position channels (else the root).
fn translation_carrier(skeleton: &Skeleton, joint: usize) -> usize {
    let mut at = joint;
    loop {
        if skeleton.channels(at).iter().any(|c| !c.is_rotation()) {
            return at;
        }
        match skeleton.parents()[at] {
            Some(p) => at = p,
            None => return at,
        }
    }
}

impl<'a> FrameApplier<'a> {
    /// Prepares to apply `features` to the motion analysed in `input`, whose segments are
    /// those between `input_keys`.
    pub fn new(
        features: &'a StyleFeatures,
        skeleton: &'a Skeleton,
        roles: &'a Roles,
        input: &Analysis,
        input_keys: &[usize],
        options: ApplyOptions,
    ) -> FrameApplier<'a> {
        // The input's mean posture, where a transfer of statistics or the anchor reads it
        // (none for an input without keys or postures, which application refuses before it
        // gets here: nothing to anchor or shift). Neither reads the input's spread: the
        // example's change of spread scales the input's deviations as they come.
        let anchored = options.parts.keyposes && options.anchor != 0.0 && features.rest.is_some();
        let needed = anchored || matches!(options.transfer, Transfer::Statistics | Transfer::Shift);
        let input_mean = (needed
            && features.statistics.is_some()
            && input
                .keys
                .first()
                .is_some_and(|&k| k < input.track.postures.len()))
        .then(|| keyed_mean(input));
        FrameApplier {
            features,
            skeleton,
            roles,
            body: input.track.body.clone(),
            input_frames: effector_frames(&input.track, input_keys, features.base.cyclic),
            options,
            carrier: translation_carrier(skeleton, roles.pelvis),
            statistics: match (options.transfer, &features.statistics, &input_mean) {
                (Transfer::Statistics, Some((base, reference)), Some(own)) => {
                    Some((*own, StatisticsChange::between(base, reference)))
                }
                (Transfer::Shift, Some((base, reference)), Some(own)) => {
                    let change = StatisticsChange::between(base, reference).without_spread();
                    Some((
                        *own,
                        if is_other_kind(features, input) {
                            change.only(Field::is_trunk_carriage)
                        } else {
                            change
                        },
                    ))
                }
                _ => None,
            },
            anchor: match (
                &features.statistics,
                &input_mean,
                anchor_scope(features, input, options.transfer),
            ) {
                (Some((base, reference)), Some(own), Some(scope)) if anchored => {
                    anchor_correction(base, reference, own, options.anchor, scope)
                }
                _ => Posture::ZERO,
            },
            wrist_limit: wrist_limits(features, roles, input, options.scale),
            gait: features.base.cyclic && input.cyclic,
            ground: std::array::from_fn(|s| {
                let leg = &roles.legs[s];
                (
                    lowest(&input.poses, leg.foot),
                    leg.toe.map(|t| lowest(&input.poses, t)),
                )
            }),
        }
    }

    /// The most the wrist of `side` may bend, radians ([`wrist_limits`]).
    pub fn wrist_limit(&self, side: usize) -> f64 {
        self.wrist_limit[side.min(1)]
    }

    /// `rotation` for the hand of arm `side` (its forearm as placed in `edit`), turned back
    /// towards the forearm by as much as it bends the wrist past [`wrist_limits`]'s limit.
    fn within_wrist_limit(&self, side: usize, edit: &PoseEdit, rotation: DQuat) -> DQuat {
        let arm = &self.roles.arms[side];
        let g = &edit.global_positions;
        let (Some(forearm), Some(along)) = (
            (g[arm.hand] - g[arm.elbow]).try_normalize(),
            self.body.hand_lines[side],
        ) else {
            return rotation;
        };
        bent_no_further(rotation, along, forearm, self.wrist_limit[side])
    }

    /// `target` for the ankle of foot `side`, raised as far as needed for the ankle and the
    /// toe (with the foot turned to `rotation`) to stay above the input's ground by at least
    /// [`CLEARANCE_KEPT`] of the clearance the input's own foot (`input_foot`: position and
    /// rotation) has at this time: never through the floor, and a foot the input swings
    /// clear of the floor does not scuff along it.
    fn above_ground(
        &self,
        side: usize,
        target: DVec3,
        rotation: DQuat,
        input_foot: (DVec3, DQuat),
        edit: &PoseEdit,
    ) -> DVec3 {
        let (ankle_floor, toe_floor) = self.ground[side];
        let keep = |floor: f64, input_height: f64| {
            floor + CLEARANCE_KEPT * (input_height - floor).max(0.0)
        };
        let mut lift = (keep(ankle_floor, input_foot.0.y) - target.y).max(0.0);
        if let (Some(toe), Some(floor)) = (self.roles.legs[side].toe, toe_floor) {
            let offset = edit.local_translations[toe];
            let toe_y = target.y + (rotation * offset).y;
            let input_toe_y = input_foot.0.y + (input_foot.1 * offset).y;
            lift = lift.max(keep(floor, input_toe_y) - toe_y);
        }
        target + DVec3::new(0.0, lift, 0.0)
    }

    /// Where the ankle of planted foot `side` goes when the foot, at the input's footprint
    /// (`input_foot`: ankle position and rotation), is turned to `rotation`: the ankle stays
    /// for a foot flat or on its heel; for one rolled onto its toe late in a stance (`on_toe`
    /// of the way, see [`FrameApplier::toe_share`]) it comes down by as much as the turn
    /// lifts the toe above where the input's toe stands, so the foot stands on its toe
    /// still. Turned about the ankle alone, a foot on its toe lifted the toe off the ground
    /// when the style flattened it, and the whole foot hovered: in 9 % of the input's stance
    /// frames over the Bandai identity, 15 % of dash → run.
    ///
    /// In height only: turning about the toe in full also moves the ankle along the ground
    /// by the turn times the foot's length, which on another skeleton's feet (the Bandai
    /// styles onto the CMU walk) jolted the leg at toe-off, 1.42 → 1.75 times the input's
    /// p99 acceleration, against 1.59 for this.
    fn pivoted_footprint(
        &self,
        side: usize,
        input_foot: (DVec3, DQuat),
        on_toe: f64,
        rotation: DQuat,
        edit: &PoseEdit,
    ) -> DVec3 {
        let Some(toe) = self.roles.legs[side].toe else {
            return input_foot.0;
        };
        if on_toe <= 0.0 {
            return input_foot.0;
        }
        let lift = toe_lift(input_foot.1, rotation, edit.local_translations[toe]);
        input_foot.0 - DVec3::new(0.0, lift * on_toe.min(1.0), 0.0)
    }

    /// How far foot `side`, turned to `rotation` (its toe `toe_offset` from the ankle),
    /// stands on its toe by its turn alone: 0 while its toe hangs below its ankle no further
    /// than standing flat (ankle and toe each on its own ground: flat or on its heel), 1 once
    /// it hangs [`PIVOT_RISE`] leg lengths further (its ankle risen that much higher above
    /// its ground than the toe above the toe's), eased between. The same measure serves the
    /// input's foot and the styled one. 0 for a foot without a toe.
    pub fn toe_share(&self, side: usize, rotation: DQuat, toe_offset: DVec3) -> f64 {
        let (ankle_floor, Some(toe_floor)) = self.ground[side] else {
            return 0.0;
        };
        let rise = -(rotation * toe_offset).y - (ankle_floor - toe_floor);
        smoothstep(rise / (PIVOT_RISE * self.body.leg_length))
    }

    /// The scaled posture delta at `at`, in the input's body frames: each key delta turned
    /// out of its key's effector frame, the trajectory delta out of its segment's (see
    /// [`effector_frames`]), so that the delta is continuous across keytimes.
    pub fn delta(&self, at: SegmentTime) -> Posture {
        let f = self.features;
        let parts = self.options.parts;
        let last_input = self.input_frames.len().saturating_sub(1);
        let key_delta = |key: usize, input_key: usize| -> Posture {
            let mut d = Posture::from_slice(&f.key_deltas[key]).unwrap_or_default();
            if let Some(m) = self.input_frames.get(input_key.min(last_input)) {
                convert_effectors(&mut d, m, false);
            }
            d
        };
        let mut d = Posture::ZERO;
        match at {
            // Outside the keyed range the nearest key's delta holds: the key that starts the
            // first segment and the one that ends the last, whichever feature keys those
            // are (a long take's keys go round a cycle's several times, so its last segment
            // need not end on the features' last key: holding that one jumped).
            SegmentTime::Before { feature } if parts.keyposes => d = key_delta(feature, 0),
            SegmentTime::After { input, feature } if parts.keyposes => {
                d = key_delta(feature + 1, input + 1);
            }
            SegmentTime::In { input, feature, t } => {
                let t = t.clamp(0.0, 1.0);
                if parts.keyposes {
                    d = key_delta(feature, input).lerp(&key_delta(feature + 1, input + 1), t);
                }
                if parts.trajectories {
                    let q = &f.trajectory_deltas[feature];
                    let x = t * (f.resolution - 1) as f64;
                    let i = (x.floor() as usize).min(f.resolution - 2);
                    let a = x - i as f64;
                    let mut traj = Posture::ZERO;
                    for (k, v) in traj.iter_mut().enumerate() {
                        *v = q[[i, k]] * (1.0 - a) + q[[i + 1, k]] * a;
                    }
                    if let Some(m) = self.input_frames.get(input.min(last_input)) {
                        convert_effectors(&mut traj, m, false);
                    }
                    for (v, w) in d.iter_mut().zip(traj.iter()) {
                        *v += w;
                    }
                }
            }
            _ => {}
        }
        // Absolute travel belongs to the input's footprints, not to the style.
        d.set(Field::PelvisAbsoluteVelocity, DVec3::ZERO);
        let s = self.options.scale;
        d.iter_mut().for_each(|v| *v *= s);
        d
    }

    /// The posture of `input` (computed with its heading and absolute pelvis).
    pub fn input_posture(&self, input: &InputFrame) -> Posture {
        self.input_posture_and_pelvis(input).0
    }

    /// The input's posture and its pelvis frame, from one forward kinematics.
    fn input_posture_and_pelvis(&self, input: &InputFrame) -> (Posture, DMat3) {
        let n = self.skeleton.joint_count();
        let mut gp = vec![DVec3::ZERO; n];
        let mut gr = vec![DQuat::IDENTITY; n];
        crate::motion::kinematics::forward_frame(
            self.skeleton,
            input.local_translations,
            input.local_rotations,
            &mut gp,
            &mut gr,
        );
        let frames = body_frames(self.roles, &gp);
        let posture = posture::posture_of(
            self.roles,
            &gp,
            &gr,
            &frames,
            input.heading,
            input.pelvis_absolute,
            input.pelvis_absolute_velocity,
            &self.body,
        );
        (posture, frames.pelvis)
    }

    /// The posture the output should have at `at`: eq. 6 (or, for
    /// [`Transfer::Statistics`], the input's posture with the statistics' change).
    pub fn target_posture(&self, input: &InputFrame, at: SegmentTime) -> Posture {
        self.target_of(&self.input_posture(input), at)
    }

    fn target_of(&self, posture: &Posture, at: SegmentTime) -> Posture {
        let s = self.options.scale;
        let mut delta = match &self.statistics {
            Some((mean, change)) => {
                let mut d = transfer(posture, mean, change);
                d.iter_mut().for_each(|v| *v *= s);
                d
            }
            None => self.delta(at),
        };
        for (d, a) in delta.iter_mut().zip(self.anchor.iter()) {
            *d += a * s;
        }
        posture::add(posture, &delta)
    }

    /// The target posture at `at` (as [`FrameApplier::target_posture`]) and how far the
    /// style moves each footprint sideways (world, horizontal): half its change of the
    /// feet's lateral separation, outwards for a wider step and inwards for a narrower one.
    /// [`apply_clip`] holds the latter through each of the input's contacts and passes it on
    /// as [`InputFrame::footprint_shift`].
    ///
    /// Step width is the one part of where a foot lands that a style can change without
    /// changing where the body goes: the change of each foot's place from its hip (the
    /// target posture against the input's, turned into the world by the input's pelvis
    /// frame) is read along the heading's lateral axis, and only the difference between the
    /// feet is kept. What the feet share — both further left, or further ahead of the hips —
    /// is the hips' place relative to the feet, which the pelvis's relative position carries
    /// and the absolute pelvis (the middle of the footprints) is measured against; moving the
    /// footprints by it would cancel it. Strides stay the input's: they are its travel.
    pub fn target_and_footprint_shifts(
        &self,
        input: &InputFrame,
        at: SegmentTime,
    ) -> (Posture, [DVec3; 2]) {
        let (posture, pelvis) = self.input_posture_and_pelvis(input);
        let target = self.target_of(&posture, at);
        let lateral = input.heading * DVec3::X;
        let [left, right] = [LEFT, RIGHT].map(|side| {
            let field = Effector::foot(side).position();
            let change = target.get(field) - posture.get(field);
            (pelvis * change).dot(lateral) * self.body.leg_length
        });
        let half = (left - right) / 2.0;
        (target, [lateral * half, -lateral * half])
    }

    /// One output pose: the input frame offset by the features at `at`. Returns the local
    /// translations and rotations.
    pub fn apply(&self, input: &InputFrame, at: SegmentTime) -> (Vec<DVec3>, Vec<DQuat>) {
        self.apply_posture(input, &self.target_posture(input, at))
    }

    /// One output pose with the target posture `p` given (see [`FrameApplier::apply`]).
    pub fn apply_posture(&self, input: &InputFrame, p: &Posture) -> (Vec<DVec3>, Vec<DQuat>) {
        let reach = self.reach_pose(input, p);
        self.finish_pose(input, p, reach)
    }

    /// Shoulders: each upper-arm joint to its place over its clavicle's base, by turning the
    /// clavicle (a rig without clavicles has shoulders fixed to the chest, and nothing to
    /// turn). The place is given in the shoulder frame, which the upper-arm joints themselves
    /// make; the turn is made in the input's frame, before the back's turn, which then
    /// carries the clavicles with the chest and meets the back's rotation exactly. The
    /// shoulders end within a few thousandths of an arm of their places: the turn moves the
    /// frame by a fraction of itself, and the chest turns about its spine while the frame is
    /// measured from the hips. A second turn in the frame the first left changed no eval mean
    /// by more than 0.002; turned again after the back, the clavicles moved the frame the
    /// back had been solved for.
    fn place_shoulders(&self, edit: &mut PoseEdit<'_>, p: &Posture, hips_centre: DVec3) {
        let roles = self.roles;
        if roles.arms.iter().all(|a| a.clavicle.is_none()) {
            return;
        }
        let frame = shoulder_frame(roles, &edit.global_positions, hips_centre);
        for (side, arm) in roles.arms.iter().enumerate() {
            let Some(clavicle) = arm.clavicle else {
                continue;
            };
            let from = edit.global_positions[arm.upper_arm] - edit.global_positions[clavicle];
            let to = frame * p.get(Field::shoulder(side));
            if let (Some(from), Some(to)) = (from.try_normalize(), to.try_normalize()) {
                edit.rotate(clavicle, rotation_arc(from, to));
            }
        }
    }

    /// The first half of [`FrameApplier::apply_posture`]: the pelvis, back and neck posed,
    /// the feet's targets, and how far the hips must come down for the legs to reach them.
    pub fn reach_pose(&self, input: &InputFrame, p: &Posture) -> ReachPose<'a> {
        let roles = self.roles;
        let body = &self.body;
        let p = *p;
        let mut edit = PoseEdit::new(
            self.skeleton,
            input.local_translations,
            input.local_rotations,
        );
        let input_feet = input.footprints;
        // Each leg may reach as far as the input's own does at this moment (its joints are
        // still the input's here), outside a gait also as far as the style's own (the target
        // posture's foot off its hip), and never less than `LEG_REACH` (see [`leg_reach`]).
        let reach = [LEFT, RIGHT].map(|side| {
            let leg = &roles.legs[side];
            let g = &edit.global_positions;
            let length = limb_length(g, leg.thigh, leg.knee, leg.foot);
            let input_own = (g[leg.foot] - g[leg.thigh]).length() / length;
            let styled_own =
                p.get(Effector::foot(side).position()).length() * body.leg_length / length;
            let own = if styled_own.is_finite() && !self.gait {
                input_own.max(styled_own)
            } else {
                input_own
            };
            if own.is_finite() {
                own.clamp(LEG_REACH, LEG_REACH_MOST)
            } else {
                LEG_REACH
            }
        });
        // What easing the hips' drop in would take off the input's own pose: the drop eases
        // in by the excess over that, so the input itself (scale 0) is not lowered at all.
        let width = DROP_SOFTNESS * body.leg_length;
        let drop_weights = drop_weights(input.planted, input.landing);
        let input_ease = {
            let own = drop_needs(
                roles,
                &edit,
                roles.legs.each_ref().map(|l| edit.global_positions[l.foot]),
                reach,
                drop_weights,
            );
            smooth_max(&own, width) - smooth_max(&own, 0.0)
        };
        // Pelvis: orientation relative to the heading, then the hip centre's position.
        let pelvis_rotation =
            input.heading * from_rotation_vector(p.get(Field::PelvisRelativeOrientation));
        edit.set_global_rotation(roles.pelvis, pelvis_rotation.normalize());
        let centre_target = input.pelvis_absolute
            + input.heading * (p.get(Field::PelvisRelativePosition) * body.leg_length);
        let centre = pelvis_centre(roles, &edit.global_positions);
        edit.translate(self.carrier, centre_target - centre);
        // The shoulders first, as the style places them over the clavicles: the shoulder
        // frame the back is turned for is made of the upper-arm joints, which the clavicles
        // move. Placed after the back, a raised or drawn-back shoulder moved that frame off
        // the back's (the Xia strut leaned 3° more than the actor).
        let hips_centre = pelvis_centre(roles, &edit.global_positions);
        self.place_shoulders(&mut edit, &p, hips_centre);
        // Back: turn the chain until the shoulder frame sits on the pelvis frame as wanted.
        let back_target = from_rotation_vector(p.get(Field::BackRotation));
        // The chain turns about its own joints, not the hip centre the shoulder frame is
        // measured from: a secant solve ([`SecantSteps`]). The shoulder frame is all the
        // solve reads, so only the shoulders follow each step; the hips stay where they are.
        let mut secant = SecantSteps::default();
        let shoulders = roles.arms.each_ref().map(|a| a.upper_arm);
        let want = DQuat::from_mat3(&pelvis_frame(roles, &edit.global_positions)) * back_target;
        edit.turn_chain_until(&roles.back, &shoulders, 8, |positions| {
            let have = DQuat::from_mat3(&shoulder_frame(roles, positions, hips_centre));
            secant.step(canonical(want * have.inverse()).to_scaled_axis())
        });
        // Neck: the head's place over the shoulders, by turning the neck's joints, then its
        // orientation in the shoulder frame, by turning the head. A rig without neck joints
        // (the head on the chest) shares the turn with nothing: the head turns in place.
        // Several neck joints (the CMU rig's two) each take a share of the turn about their
        // own place, which turns the head about the neck's base by less than the whole: one
        // turn left the Xia identities' head pitch where the neutral walk holds it (none of
        // the strut's 18° forward), so the turn is repeated as the back's is, until the head
        // points at its place.
        let shoulders_frame = shoulder_frame(
            roles,
            &edit.global_positions,
            pelvis_centre(roles, &edit.global_positions),
        );
        let shoulder_centre = 0.5
            * (edit.global_positions[roles.arms[0].upper_arm]
                + edit.global_positions[roles.arms[1].upper_arm]);
        let head_place =
            shoulder_centre + shoulders_frame * (p.get(Field::HeadPosition) * body.arm_length);
        if let Some(&base) = roles.neck.first()
            && let Some(to) = (head_place - edit.global_positions[base]).try_normalize()
        {
            let mut secant = SecantSteps::default();
            edit.turn_chain_until(&roles.neck, &[roles.head], 8, |positions| {
                let from = (positions[roles.head] - positions[base]).try_normalize()?;
                secant.step(rotation_arc(from, to).to_scaled_axis())
            });
        }
        let head_target =
            DQuat::from_mat3(&shoulders_frame) * from_rotation_vector(p.get(Field::NeckRotation));
        let correction = canonical(head_target * edit.global_rotations[roles.head].inverse());
        edit.rotate(roles.head, correction);
        // Feet targets, and a pelvis low enough for the legs to reach them.
        let pelvis = pelvis_frame(roles, &edit.global_positions);
        let pelvis_q = DQuat::from_mat3(&pelvis);
        let mut styled_feet = [DVec3::ZERO; 2];
        let mut footprints = [DVec3::ZERO; 2];
        let foot_targets: [(DVec3, DQuat); 2] = std::array::from_fn(|s| {
            let leg = &roles.legs[s];
            let foot = Effector::foot(s);
            let styled = edit.global_positions[leg.thigh]
                + pelvis * (p.get(foot.position()) * body.leg_length)
                + input.swing_shift[s];
            let styled_q = pelvis_q * from_rotation_vector(p.get(foot.orientation()));
            let styled = self.above_ground(s, styled, styled_q, input_feet[s], &edit);
            let w = input.planted[s].clamp(0.0, 1.0);
            // A planted foot stays on its footprint but turns as the style turns it (a
            // toe-out, a flat foot): a turn held through the stance does not slide it. The
            // ground is checked again for the turned toe.
            let rotation = styled_q.normalize();
            let footprint =
                self.pivoted_footprint(s, input_feet[s], input.on_toe[s], rotation, &edit);
            styled_feet[s] = styled;
            footprints[s] = footprint + input.footprint_shift[s];
            let at = styled.lerp(footprints[s], w);
            (
                self.above_ground(s, at, rotation, (at, rotation), &edit),
                rotation,
            )
        });
        // How far the hips must come down for each leg to reach its target (see
        // [`DROP_SOFTNESS`]), eased in as the input's own legs would need it eased.
        let drop = self.drop_for(&edit, &foot_targets, input_ease, reach, drop_weights);
        ReachPose {
            edit,
            foot_targets,
            drop,
            styled_feet,
            footprints,
            input_ease,
            reach,
            drop_weights,
            landing: input.landing,
        }
    }

    /// How far the hips must come down in `edit` for the legs to reach `foot_targets`,
    /// eased in before a leg reaches its limit less `input_ease` (see [`DROP_SOFTNESS`]).
    fn drop_for(
        &self,
        edit: &PoseEdit,
        foot_targets: &FootTargets,
        input_ease: f64,
        reach: [f64; 2],
        weights: [f64; 2],
    ) -> f64 {
        let wanted = drop_needs(
            self.roles,
            edit,
            foot_targets.map(|(target, _)| target),
            reach,
            weights,
        );
        let hard = smooth_max(&wanted, 0.0);
        let soft = smooth_max(&wanted, DROP_SOFTNESS * self.body.leg_length) - input_ease;
        hard.max(soft)
    }

    /// Moves the footprint of foot `side` of `reach` by `shift`, and the foot's target and
    /// the hips' drop with it, as far as the foot is planted.
    fn shift_footprint(
        &self,
        input: &InputFrame,
        reach: &mut ReachPose,
        side: usize,
        shift: DVec3,
    ) {
        if shift == DVec3::ZERO {
            return;
        }
        reach.footprints[side] += shift;
        self.retarget_foot(reach, side, input.planted[side]);
    }

    /// Works the hips' drop of `reach` out again from its feet's targets and weights.
    fn redrop(&self, reach: &mut ReachPose) {
        reach.drop = self.drop_for(
            &reach.edit,
            &reach.foot_targets,
            reach.input_ease,
            reach.reach,
            reach.drop_weights,
        );
    }

    /// Gives `reach` the feet's `landing` shares ([`InputFrame::landing`]) and the hips'
    /// drop that goes with them, the feet `planted` as given.
    fn set_landing(&self, reach: &mut ReachPose, planted: [f64; 2], landing: [f64; 2]) {
        reach.landing = landing;
        reach.drop_weights = drop_weights(planted, landing);
        self.redrop(reach);
    }

    /// Puts the target of foot `side` of `reach` as far towards its footprint as `planted`
    /// (0 where the style puts it, 1 on the footprint), and the hips' drop with it.
    fn retarget_foot(&self, reach: &mut ReachPose, side: usize, planted: f64) {
        self.place_foot(reach, side, planted);
        reach.drop_weights[side] = drop_weight(planted, reach.landing[side]);
        self.redrop(reach);
    }

    /// [`FrameApplier::retarget_foot`] without the hips' drop, for a caller that works the
    /// drop out afterwards ([`FrameApplier::set_landing`]).
    fn place_foot(&self, reach: &mut ReachPose, side: usize, planted: f64) {
        let rotation = reach.foot_targets[side].1;
        let w = planted.clamp(0.0, 1.0);
        let at = reach.styled_feet[side].lerp(reach.footprints[side], w);
        reach.foot_targets[side].0 =
            self.above_ground(side, at, rotation, (at, rotation), &reach.edit);
    }

    /// Whether the style has lifted foot `side` of `reach` off its footprint: the styled foot
    /// stands higher above the footprint than the contact detector's exit height
    /// ([`ContactParams::height_off`]), at which the input's own foot would have left the
    /// ground. The footprint is the input's foot turned as the style turns it, so this is the
    /// whole foot's lift, not a heel the style raises on a toe that stays down. Beyond scale
    /// 1 the height grows with the scale: an exaggerated style raises its feet further, not
    /// at other moments (at scale 2 a walk's change on a run lifted most of the run's
    /// stances, whose feet then slid with the styled ones).
    fn is_lifted(&self, reach: &ReachPose, side: usize) -> bool {
        let lift = reach.styled_feet[side].y - reach.footprints[side].y;
        lift > ContactParams::default().height_off
            * self.body.leg_length
            * self.options.scale.abs().max(1.0)
    }

    /// Moves each foot of `reach` not fully planted by `gap` (per foot, see `swing_gaps`)
    /// from where the style puts it, as far as it is not planted. The hips' drop stays as
    /// the styled feet asked it: a foot in the air need not be reached exactly, and lowering
    /// the hips for one moved off its styled place (by up to half a metre on dash → run)
    /// jolted the whole body.
    pub fn move_swing(&self, input: &InputFrame, reach: &mut ReachPose<'a>, gap: [DVec3; 2]) {
        for s in [LEFT, RIGHT] {
            let w = input.planted[s].clamp(0.0, 1.0);
            if w >= 1.0 || gap[s] == DVec3::ZERO {
                continue;
            }
            let rotation = reach.foot_targets[s].1;
            let at = (reach.styled_feet[s] + gap[s]).lerp(reach.footprints[s], w);
            reach.foot_targets[s].0 =
                self.above_ground(s, at, rotation, (at, rotation), &reach.edit);
        }
    }

    /// The second half of [`FrameApplier::apply_posture`]: the hips lowered as the reach
    /// asks, the legs and arms solved. Returns the local translations and rotations.
    pub fn finish_pose(
        &self,
        input: &InputFrame,
        p: &Posture,
        reach: ReachPose<'a>,
    ) -> (Vec<DVec3>, Vec<DQuat>) {
        let roles = self.roles;
        let body = &self.body;
        let p = *p;
        let ReachPose {
            mut edit,
            foot_targets,
            drop,
            reach: leg_share,
            drop_weights,
            ..
        } = reach;
        if drop > 0.0 {
            edit.translate(self.carrier, DVec3::new(0.0, -drop, 0.0));
        }
        // A planted foot still out of reach (further off horizontally than the leg is long)
        // pulls the hips towards it: lowering them cannot help, and reaching short would
        // drag the foot off its footprint. The pull grows with the shortfall and with how
        // planted the foot is, so it eases in and out with the contact.
        // Towards each planted foot's target, by its shortfall and how planted it is.
        let pull_towards = |edit: &PoseEdit, s: usize| {
            let w = input.planted[s].clamp(0.0, 1.0);
            let leg = &roles.legs[s];
            let to = foot_targets[s].0 - edit.global_positions[leg.thigh];
            let short = to.length() - leg_reach(edit, leg, leg_share[s]);
            if short > 0.0 && w > 0.0 {
                to.normalize_or_zero() * (short * w)
            } else {
                DVec3::ZERO
            }
        };
        let pull = pull_towards(&edit, LEFT) + pull_towards(&edit, RIGHT);
        if pull != DVec3::ZERO {
            edit.translate(self.carrier, pull);
            // Pulled towards both feet, the hips may have left the more planted one out of
            // reach (a foot easing onto a footprint far ahead while the other stands): that
            // one is then reached after all, as far as it is planted.
            let s = if input.planted[LEFT] >= input.planted[RIGHT] {
                LEFT
            } else {
                RIGHT
            };
            let again = pull_towards(&edit, s);
            if again != DVec3::ZERO {
                edit.translate(self.carrier, again);
            }
        }
        let f = body_frames(roles, &edit.global_positions);
        let (knee_axis, elbow_axis) = (-f.pelvis.x_axis, f.shoulders.x_axis);
        for (s, (target, rotation)) in foot_targets.iter().enumerate() {
            let leg = &roles.legs[s];
            // A foot that has just left the ground (not yet on its way to land, see
            // [`landing_shares`]) and that the style holds past the leg's reach is not
            // reached by lowering the hips: the leg straightens towards it, and it is brought
            // in smoothly as a hand is ([`LEG_AIR_SOFTNESS`]); as far as the foot counts
            // towards the drop, its target stands.
            let target = if drop_weights[s] >= 1.0 {
                *target
            } else {
                let g = &edit.global_positions;
                let reach = leg_reach(&edit, leg, leg_share[s]);
                let own = (g[leg.foot] - g[leg.thigh]).length();
                let from = (reach * (1.0 - LEG_AIR_SOFTNESS)).max(own);
                soft_reach(g[leg.thigh], *target, from, reach).lerp(*target, drop_weights[s])
            };
            two_bone(&mut edit, leg.thigh, leg.knee, leg.foot, target, knee_axis);
            edit.set_global_rotation(leg.foot, *rotation);
        }
        // Hands in the shoulder frame.
        let shoulder_q = DQuat::from_mat3(&f.shoulders);
        for s in 0..2 {
            let arm = &roles.arms[s];
            let hand = Effector::hand(s);
            let shoulder = edit.global_positions[arm.upper_arm];
            let target = shoulder + f.shoulders * (p.get(hand.position()) * body.arm_length);
            // The arm's own reach and how far its hand now is (the input's: the arm's own
            // joints are still the input's here), so that the input's own pose is kept.
            let g = &edit.global_positions;
            let reach = limb_length(g, arm.upper_arm, arm.elbow, arm.hand);
            let own = (g[arm.hand] - g[arm.upper_arm]).length();
            let target = soft_reach(
                shoulder,
                target,
                (reach * (1.0 - ARM_REACH_SOFTNESS)).max(own),
                reach,
            );
            let elbow = shoulder + f.shoulders * (p.get(Field::elbow(s)) * body.arm_length);
            two_bone_toward(
                &mut edit,
                arm.upper_arm,
                arm.elbow,
                arm.hand,
                target,
                elbow_axis,
                Some(elbow),
            );
            let rotation = shoulder_q * from_rotation_vector(p.get(hand.orientation()));
            let rotation = self.within_wrist_limit(s, &edit, rotation);
            edit.set_global_rotation(arm.hand, rotation.normalize());
        }
        (edit.local_translations, edit.local_rotations)
    }
}

/// A hand asked further than this share of its arm's length short of the arm's full reach
/// (and further than the input's own hand) is brought in smoothly ([`soft_reach`]): an arm
/// asked past its reach otherwise locks straight at once, which kinks the hand's path and
/// leaves the elbow no bend to point with. The bows hang their arms nearly straight, and
/// the styled ones popped there (identity peaks about twice the input's; the guide's style
/// on the bow up to 4.3 times): 1.48 → 1.37 on the identity, 1.91 → 1.05 on guide → bow.
/// A twentieth keeps the elbow of an arm asked to its full reach about a tenth of the arm's
/// length off the shoulder–hand line ([`crate::motion::ik::TOWARD_CLEAR`]), where the
/// elbow's direction is followed fully.
pub const ARM_REACH_SOFTNESS: f64 = 0.05;

/// A foot just lifted (see `landing_shares`) and asked further than this share of its
/// leg's length short of the leg's reach (and further than the input's own foot) is brought
/// in smoothly ([`soft_reach`]), as a hand is ([`ARM_REACH_SOFTNESS`]). Such a foot no
/// longer lowers the hips, so the leg straightens towards it instead, and locked straight
/// at once it snapped the knee: the masculine run on its own base peaked at 1.94 times the
/// input's p99 acceleration (1.84 with the hips lowered; with this, 1.84).
pub const LEG_AIR_SOFTNESS: f64 = 0.05;

/// The input keytimes a whole clip is styled over: for cyclic features on a cyclic input that
/// is not a one-cycle loop, the given cycle extended both ways by the input's own alternating
/// strikes, so that every cycle is styled; otherwise the keytimes as given. Returns the keys
/// the feature segment of the first input segment, and the index at which the input's own
/// keytimes start among them.
fn tiled_keys(
    features: &StyleFeatures,
    input: &Analysis,
    is_loop: bool,
) -> (Vec<usize>, usize, usize) {
    let segments = features.segment_count();
    // Tiling follows strikes, so it applies to the strike-to-strike segments of automatic
    // cycles (two per cycle) only.
    if !(features.base.cyclic && input.cyclic)
        || is_loop
        || segments != 2
        || input.keys.len() != segments + 1
    {
        return (input.keys.clone(), 0, 0);
    }
    // Strike events of both feet in time order; the cycle's own keys alternate L, R, L.
    let mut events: Vec<(usize, usize)> = (0..2)
        .flat_map(|side| {
            input
                .contacts
                .strikes(side)
                .into_iter()
                .map(move |f| (f, side))
        })
        .collect();
    events.sort();
    let first = input.keys[0];
    let last = *input.keys.last().expect("keys");
    let mut keys = input.keys.clone();
    let mut offset = 0;
    let mut own = 0;
    // Forward: alternate feet after the cycle.
    // The cycle ends on a left strike: next comes the right, then the left, …
    let mut side = 0i64;
    let mut at = last;
    for &(f, s) in events.iter().filter(|e| e.0 > last) {
        if s as i64 != 1 - side || f <= at {
            continue;
        }
        keys.push(f);
        at = f;
        side = s as i64;
    }
    // Backward: the foot before the cycle's first (left) strike is the right, and so on.
    let mut side = 0i64;
    let mut at = first;
    for &(f, s) in events.iter().rev().filter(|e| e.0 < first) {
        if s as i64 != 1 - side || f >= at {
            continue;
        }
        keys.insert(0, f);
        own += 1;
        offset = (offset + segments - 1) % segments;
        at = f;
        side = s as i64;
    }
    (keys, offset, own)
}

/// A styled clip and where the input's keytimes ended up in it.
#[derive(Clone, Debug)]
pub struct Styled {
    pub clip: Clip,
    /// The output frames of the input's (tiled) keytimes. For a styled loop they are those of
    /// the cycle as unrolled from the output's first frame, so some may lie past its end.
    pub keys: Vec<usize>,
    /// Whether the output is a one-cycle loop.
    pub is_loop: bool,
    /// A loop's period in frames: its frame count, or one less when, like its input, its
    /// last frame repeats the first one cycle on.
    pub period: Option<usize>,
    /// Where in `keys` the input's own keytimes start (the rest came from tiling).
    pub own_keys: usize,
    /// Per output frame, the (fractional) frame of the input's analysed clip it was made
    /// from (for a loop, at the same moment of the cycle).
    pub source_times: Vec<f64>,
}

/// How an input loops, when it is one repetition of a loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Looping {
    /// Frames per repetition.
    pub period: usize,
    /// Frames of the clip as read: `period + 1` when its last frame repeats its first.
    pub source_frames: usize,
}

/// Half-width (one standard deviation) of the smoothing of the output's time map, seconds.
/// Each segment has its own stretch, so the raw map from output to input time has a corner
/// at every keytime, which every joint would feel as a jolt of velocity; smoothing over a
/// few hundredths of a second rounds the corners off, well below the length of a step.
pub const TIME_SMOOTHING: f64 = 0.04;

/// A planted foot holds its footprint fully within this many seconds of the input's contact
/// (one frame at 30 fps), and eases off over [`PLANT_EASE`] beyond it.
pub const PLANT_HOLD: f64 = 1.0 / 30.0;

/// Seconds over which a foot eases between its footprint and its styled swing.
pub const PLANT_EASE: f64 = 0.1;

/// How far (leg lengths) a planted ankle rises above its toe, each over its own ground,
/// while the foot passes from standing on its ankle to standing on its toe (see
/// [`FrameApplier::toe_share`]).
pub const PIVOT_RISE: f64 = 0.03;

/// The share of its input's clearance above the ground a styled foot keeps at least.
pub const CLEARANCE_KEPT: f64 = 0.5;

/// Duration ratios a segment may take at scale 1: a styled segment may be up to this many
/// times slower or faster than its input. A rest before or after an action only shrinks by
/// it: it grows by the seconds the example adds, within the take's bounds
/// ([`MAX_TAKE_RATIO`]).
pub const MAX_DURATION_RATIO: f64 = 3.0;

/// A styled take (not a loop) lasts at least this share of its input's duration at any
/// scale ...
pub const MIN_TAKE_RATIO: f64 = 0.5;

/// ... and at most this multiple.
pub const MAX_TAKE_RATIO: f64 = 2.5;

/// Where each output frame comes from: its time in the input's analysed clip.
struct TimePlan {
    /// Input time per output frame.
    times: Vec<f64>,
    /// The input's (tiled) keytimes the plan follows, and their output times.
    keys: Vec<usize>,
    out_keys: Vec<f64>,
    /// For a loop: the output frames of one cycle (the plan has one more, which repeats the
    /// first one cycle on).
    cycle: Option<usize>,
}

/// The scaled time warp of one feature segment: blended with the identity, kept monotone.
///
/// Only the paper's transfer paces a segment inside by the warp; the others stretch it
/// evenly by its duration ratio alone. The warp times the example's own events within a
/// segment (when its foot rolls, when its arm turns back), and the paper's trajectory deltas
/// are aligned with it; the statistics' change has no events to align, and the example's
/// pacing moved onto another motion's events hurries them where they are fastest: dash →
/// run with the statistics' change, 1.41 times the input's p99 acceleration paced by the
/// warps against 1.12 paced evenly (signature +0.174 against +0.211, body statistics +0.159
/// against +0.158), cycle durations alike.
fn scaled_warp(features: &StyleFeatures, feature: usize, options: ApplyOptions) -> Vec<f64> {
    let w = &features.time_warps[feature];
    let r = w.len();
    let paced = options.parts.temporal && options.transfer == Transfer::Paper;
    let mut out: Vec<f64> = (0..r)
        .map(|k| {
            let t = k as f64 / (r - 1) as f64;
            if paced {
                (t + options.scale * (w[k] - t)).clamp(0.0, 1.0)
            } else {
                t
            }
        })
        .collect();
    for k in 1..r {
        out[k] = out[k].max(out[k - 1]);
    }
    out[r - 1] = 1.0;
    out
}

impl TimePlan {
    /// Plans the output: each input segment between `keys` stretched by its duration ratio
    /// (bounded by [`MAX_DURATION_RATIO`]) and paced inside by its time warp; the frames
    /// before the first and after the last keytime of a take as they are. The resulting
    /// map from output to input time is smoothed over [`TIME_SMOOTHING`] seconds.
    #[allow(clippy::too_many_arguments)]
    fn new(
        features: &StyleFeatures,
        keys: &[usize],
        offset: usize,
        is_loop: bool,
        input_frames: usize,
        frame_time: f64,
        options: ApplyOptions,
    ) -> TimePlan {
        let segments = features.segment_count();
        let warps: Vec<Vec<f64>> = (0..segments)
            .map(|i| scaled_warp(features, i, options))
            .collect();
        let rests = !features.base.cyclic && segments >= 3;
        let mut lengths: Vec<f64> = keys
            .windows(2)
            .enumerate()
            .map(|(i, w)| {
                let input = (w[1] - w[0]) as f64;
                let feature = (offset + i) % segments;
                if !options.parts.temporal {
                    return input;
                }
                if rests && (feature == 0 || feature == segments - 1) {
                    // A rest before or after an action: how long the example rests longer
                    // or shorter says more than a ratio of two short pauses. Only its
                    // shortening is bounded by the ratio: a rest of a few frames that the
                    // example holds for a second would otherwise be cut to three times its
                    // length, and the example's whole second of movement squeezed into it.
                    // How long the take may grow is bounded for the take as a whole below.
                    let added = features.reference.segment_seconds[feature]
                        - features.base.segment_seconds[feature];
                    (input + options.scale * added / frame_time).max(input / MAX_DURATION_RATIO)
                } else {
                    let ratio = features.duration_ratios[feature]
                        .clamp(1.0 / MAX_DURATION_RATIO, MAX_DURATION_RATIO)
                        .powf(options.scale);
                    input * ratio.clamp(0.05, 20.0)
                }
            })
            .collect();
        let first = keys[0] as f64;
        let last = *keys.last().expect("keys") as f64;
        let lead = if is_loop { 0.0 } else { first };
        let tail = if is_loop {
            0.0
        } else {
            (input_frames - 1) as f64 - last
        };
        // A take as a whole stays within documented bounds of its input's duration.
        if !is_loop {
            let input_total = (input_frames - 1).max(1) as f64;
            let keyed: f64 = lengths.iter().sum();
            let total = lead + keyed + tail;
            let wanted = total.clamp(MIN_TAKE_RATIO * input_total, MAX_TAKE_RATIO * input_total);
            if (wanted - total).abs() > 1e-9 && keyed > 0.0 {
                let stretch = ((wanted - lead - tail) / keyed).max(0.05);
                lengths.iter_mut().for_each(|l| *l *= stretch);
            }
        }
        let styled: f64 = lengths.iter().sum();
        let (count, cycle) = if is_loop {
            let cycle = (styled.round() as usize).max(1);
            (cycle + 1, Some(cycle))
        } else {
            ((lead + styled + tail).floor() as usize + 1, None)
        };
        // A loop's cycle is `cycle` whole frames long: its segments are stretched to fit.
        let fit = cycle.map_or(1.0, |c| c as f64 / styled.max(1e-9));
        let lengths: Vec<f64> = lengths.iter().map(|l| l * fit).collect();
        let styled = styled * fit;
        let time_in = |x: f64| -> f64 {
            let mut x = x;
            for (i, &len) in lengths.iter().enumerate() {
                if x < len || i == lengths.len() - 1 {
                    let u = if len > 0.0 {
                        (x / len).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    let t = invert_curve(&warps[(offset + i) % segments], u);
                    return keys[i] as f64 + t * (keys[i + 1] - keys[i]) as f64;
                }
                x -= len;
            }
            last
        };
        let raw: Vec<f64> = (0..count)
            .map(|f| {
                let tau = f as f64;
                if !is_loop && tau < lead {
                    tau
                } else if !is_loop && tau - lead >= styled {
                    last + (tau - lead - styled)
                } else {
                    time_in(tau - lead)
                }
            })
            .collect();
        let sigma = TIME_SMOOTHING / frame_time;
        let times = match cycle {
            Some(c) => {
                let mut t = gaussian(&raw[..c], sigma, Some(last - first));
                t.push(t[0] + (last - first));
                t
            }
            None => gaussian(&raw, sigma, None),
        };
        let max_time = (input_frames - 1) as f64;
        let mut out_keys = vec![lead];
        for len in &lengths {
            out_keys.push(out_keys.last().expect("one") + len);
        }
        TimePlan {
            times: times.into_iter().map(|t| t.clamp(0.0, max_time)).collect(),
            keys: keys.to_vec(),
            out_keys,
            cycle,
        }
    }

    /// Where input time `time` is in the segment structure.
    fn segment_time(&self, time: f64, offset: usize, segments: usize) -> SegmentTime {
        let (first, last) = (self.keys[0] as f64, *self.keys.last().expect("keys") as f64);
        if time < first {
            return SegmentTime::Before {
                feature: offset % segments,
            };
        }
        let last_segment = self.keys.len().saturating_sub(2);
        if time > last {
            return SegmentTime::After {
                input: last_segment,
                feature: (offset + last_segment) % segments,
            };
        }
        let i = self
            .keys
            .partition_point(|&k| (k as f64) <= time)
            .clamp(1, self.keys.len() - 1)
            - 1;
        let (a, b) = (self.keys[i] as f64, self.keys[i + 1] as f64);
        SegmentTime::In {
            input: i,
            feature: (offset + i) % segments,
            t: if b > a { (time - a) / (b - a) } else { 0.0 },
        }
    }
}

/// The steps of an iterative turn of a chain towards a target (see
/// [`PoseEdit::turn_chain_until`]): turning a chain about its own joints, not about the point
/// its error is measured from, achieves only part of each correction, so each step is the
/// error divided by the part the last step achieved (a secant step), which converges in a
/// few rounds.
struct SecantSteps {
    gain: f64,
    last: Option<(DVec3, DVec3)>,
}

impl Default for SecantSteps {
    fn default() -> Self {
        SecantSteps {
            gain: 1.0,
            last: None,
        }
    }
}

impl SecantSteps {
    /// The next turn for an `error` (a rotation vector), or none once it is negligible.
    fn step(&mut self, error: DVec3) -> Option<DQuat> {
        if error.length() < 1e-7 {
            return None;
        }
        if let Some((before, applied)) = self.last {
            let achieved = (before - error).dot(applied) / applied.length_squared().max(1e-300);
            if (0.05..2.0).contains(&achieved) {
                self.gain = achieved;
            }
        }
        let step = error / self.gain;
        self.last = Some((error, step));
        Some(DQuat::from_scaled_axis(step))
    }
}

/// How far a leg reaches from its hip: `share` of its length, a little short of straight (a
/// straight leg has no defined knee bend).
fn leg_reach(edit: &PoseEdit, leg: &crate::body::roles::Leg, share: f64) -> f64 {
    let g = &edit.global_positions;
    share * limb_length(g, leg.thigh, leg.knee, leg.foot)
}

/// The length of a two-bone limb from `root` through `mid` to `end`, at `positions`: how far
/// it reaches straight.
fn limb_length(positions: &[DVec3], root: usize, mid: usize, end: usize) -> f64 {
    (positions[mid] - positions[root]).length() + (positions[end] - positions[mid]).length()
}

/// The share of its length a styled leg may always reach; where the input's own leg is
/// straighter at that moment, or the style's own (the target posture's foot off its hip),
/// as far as that (up to [`LEG_REACH_MOST`]). The CMU walk
/// straightens its legs to 0.999 at every step, and a cap of 0.995 alone bent the styled
/// knees 3.6° more than the actor's own on the Xia identity (its body statistics −0.37; as
/// far as the input's, +0.22). A cap that follows the input's moment by moment, rather than
/// the straightest the input ever gets, leaves a straight leg when the input's does: a
/// whole-clip cap of 0.998–0.999 pinned styled legs at it through heel-off, and the knees
/// snapped out of straight (cross-skeleton peaks 1.72 → 2.2).
///
/// Outside a gait the style's own reach counts as well: an action holds a stance, and a
/// style that straightens its legs where the input bends them (the actors' styled bows,
/// made on straight knees) is not held to the input's bend. The active bow on its own base
/// stood on knees 11.7° more bent than the actor's (now 9.5°: the leg stops at
/// [`LEG_REACH_MOST`]; body statistics +0.64 → +0.69, the happy and masculine bows +0.82 →
/// +0.86 and +0.78 → +0.82). A gait straightens its legs
/// at its own moments (heel strike, toe-off), and there the style's straighter leg, held
/// as far as it reaches, snapped the knees out of straight: the dash's styles on the run
/// rose to 1.06–1.22 times the input's p99 acceleration from 0.89–1.10.
const LEG_REACH: f64 = 0.995;

/// The most a styled leg may reach, where the input's own is that straight: just short of
/// where the two-bone solve itself stops (1 − its reach margin).
const LEG_REACH_MOST: f64 = 0.999;

/// Over how much of a leg length the hips' drop for an out-of-reach foot eases in. A hard
/// `max(0, need)` starts the drop with a kink in the hips' path, and a leg held near
/// straight there (`LEG_REACH`) turns the kink into a jolt of the knee, whose
/// place off the hip–ankle line changes fastest near straight. A smooth maximum (the
/// log-sum-exp at this width) starts it gently, lowering the hips a little before a leg
/// reaches its limit, by at most ln 3 ≈ 1.1 times this; less the same easing of the input's
/// own pose, so that the input itself is not lowered, and never less than the hard need, so
/// that a foot always reaches. On the 28 Bandai cases the worst p99 acceleration ratio went
/// from 1.67 (a happy walk onto the run: its knees) to 1.14.
pub const DROP_SOFTNESS: f64 = 0.01;

/// How far the hips must come down for each leg to reach its foot's place in `feet`
/// (negative: with room to spare), after a zero: what the drop is the (smooth) maximum of.
///
/// A foot `h` off the hip horizontally and `v` below it is reached by a leg of reach `R` once
/// the hips come down by `v − √(R² − h²)`, which steepens without bound as `h` nears `R`
/// and then is impossible: the need jumped from the whole height of the hip above the foot
/// to nothing as a foot passed the edge of its reach (the hips fell by 42 cm for one frame
/// of a walk's swing laid on a run). Past the point where the hips would come down twice as
/// fast as the foot moves off ([`DROP_STEEPEST`] of the reach), the need is taken as there:
/// continuous, and a foot further off is left to the pull towards it (planted) or to fall
/// short (in the air).
///
/// A need counts as far as the foot's `weights` say ([`drop_weights`]): a foot that has just
/// left the ground is leaving, and the hips do not come down for it. A style's foot held
/// out behind past the leg's reach after toe-off (the paper's time-varying deltas of one
/// dash laid on another's cycle ask for 1.07 of the leg) lowered the hips by 16 cm in the
/// flight of the masculine dash on its own base, whose body statistics scored +0.49 (now
/// +0.69); a foot reaching for its next footprint still lowers them, as a walk's does
/// before heel strike.
fn drop_needs(
    roles: &Roles,
    edit: &PoseEdit,
    feet: [DVec3; 2],
    share: [f64; 2],
    weights: [f64; 2],
) -> [f64; 3] {
    let mut needs = [0.0; 3];
    for (s, foot) in feet.iter().enumerate() {
        let leg = &roles.legs[s];
        let to = *foot - edit.global_positions[leg.thigh];
        let reach = leg_reach(edit, leg, share[s]);
        let horizontal = DVec3::new(to.x, 0.0, to.z)
            .length()
            .min(DROP_STEEPEST * reach);
        needs[s + 1] = -to.y - (reach * reach - horizontal * horizontal).sqrt();
        if needs[s + 1] > 0.0 {
            needs[s + 1] *= weights[s].clamp(0.0, 1.0);
        }
    }
    needs
}

/// The share of a leg's reach off the hip horizontally beyond which lowering the hips stops
/// counting as a way to reach a foot: where `d/dh (v − √(R² − h²)) = h / √(R² − h²)` is two,
/// `h = 2R/√5`.
const DROP_STEEPEST: f64 = 0.894_427_190_999_915_9;

/// The log-sum-exp smooth maximum of `values` at `width` (the hard maximum for a width of
/// zero); never below the largest, and within `width · ln(n)` of it. Negative infinities
/// count for nothing.
fn smooth_max(values: &[f64], width: f64) -> f64 {
    let hard = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if width.is_nan() || width <= 0.0 || !hard.is_finite() {
        return hard;
    }
    hard + width
        * values
            .iter()
            .map(|v| ((v - hard) / width).exp())
            .sum::<f64>()
            .ln()
}

/// How many frames from frame `f` the nearest frame at most `reach` away is whose flag for
/// foot `side` is set (0 for `f` itself), if any.
fn frames_to_nearest(flags: &[[bool; 2]], f: i64, side: usize, reach: i64) -> Option<i64> {
    let n = flags.len() as i64;
    (0..=reach).find(|&d| {
        [f - d, f + d]
            .iter()
            .any(|&g| (0..n).contains(&g) && flags[g as usize][side])
    })
}

/// How planted each foot is at each output frame: fully within [`PLANT_HOLD`] seconds of an
/// output frame whose input time is in contact, easing off over [`PLANT_EASE`], so that a
/// styled swing foot meets and leaves its footprint without a jump.
fn planted_weights(input: &Analysis, times: &[f64], frame_time: f64) -> Vec<[f64; 2]> {
    let n_in = input.contacts.frame_count();
    // Per output frame, whether each foot's input is in contact: each is looked at from
    // every frame within reach.
    let contacts: Vec<[bool; 2]> = times
        .iter()
        .map(|&time| {
            let i = (time.round().max(0.0) as usize).min(n_in - 1);
            [LEFT, RIGHT].map(|side| input.contacts.feet[side][i])
        })
        .collect();
    let reach = ((PLANT_HOLD + PLANT_EASE) / frame_time).ceil() as i64;
    let n = times.len() as i64;
    (0..n)
        .map(|f| {
            std::array::from_fn(|side| match frames_to_nearest(&contacts, f, side, reach) {
                Some(d) => {
                    let seconds = d as f64 * frame_time;
                    1.0 - smoothstep((seconds - PLANT_HOLD) / PLANT_EASE)
                }
                None => 0.0,
            })
        })
        .collect()
}

/// Brings each planted foot's footprint down to where the style puts the ankle, where the
/// input's ankle stands higher: by how much higher, smoothed over [`EDIT_SMOOTHING`] as
/// every change the style makes is (the styled ankle carries the per-frame solve's corners),
/// never raised, and never through the ground (the target's ground check holds the ankle
/// and toe). A loop's first `cycle` frames go round.
///
/// The footprint is the input's foot at that moment, so where the input's ankle is up and
/// the style's is not (the neutral walk's heel leaving the ground before the strut's, a
/// heel strike's ankle still coming down as the plant eases in) the planted leg stood on
/// the input's raised ankle: bent at the knee where the actor's is straight (the Xia strut
/// on its own base: a mean knee of 155.5° against the actor's 160.1°; now 157.1°), the
/// leg snapping at landing (p99 acceleration 1.69 times the input's; now 1.57), and the
/// foot off the ground in stance (the Bandai identity's stance hover 4.6 % → 2.7 %, the
/// Bandai styles on the Xia walk 6.4 % → 1.6 %). Raising a footprint to a styled ankle
/// higher than it is another matter: a style's lift is released ([`lift_releases`]), a
/// heel it raises on its toe is the pivot's ([`FrameApplier::pivoted_footprint`]).
/// Lowered frame by frame, unsmoothed, 4 of the 18 cross-skeleton cases moved at more
/// than 1.3 times their input's p99 acceleration (3 before, 1 smoothed); smoothed over
/// 0.015–0.05 s the eval's means differ by less than 0.02.
fn lower_footprints_to_style(
    applier: &FrameApplier,
    reaches: &mut [ReachPose],
    planted: &[[f64; 2]],
    cycle: Option<usize>,
    frame_time: f64,
) {
    let n = reaches.len().min(planted.len());
    let raw: Vec<[f64; 2]> = (0..n)
        .map(|f| {
            [LEFT, RIGHT].map(|s| {
                if planted[f][s] > 0.0 {
                    (reaches[f].footprints[s].y - reaches[f].styled_feet[s].y).max(0.0)
                } else {
                    0.0
                }
            })
        })
        .collect();
    let lowering = smooth_per_foot(raw, EDIT_SMOOTHING, frame_time, cycle, (0.0, f64::INFINITY));
    for (f, reach) in reaches.iter_mut().take(n).enumerate() {
        for side in [LEFT, RIGHT] {
            if planted[f][side] > 0.0 && lowering[f][side] > 0.0 {
                reach.footprints[side].y -= lowering[f][side];
                applier.retarget_foot(reach, side, planted[f][side]);
            }
        }
    }
}

/// `lifted` (per output frame and foot) kept only where it reaches an end of the foot's
/// plant (a run of frames in which `planted` is above zero): the style lifting the foot
/// before the input's contact ends, or setting it down after the input's has begun. A lift
/// in the middle of a plant, with the foot down on either side, is not the style's step but
/// another action's timing laid over this one's (a walk's swing deltas over a run's
/// stance); a plant lifted throughout, or up to a clip's first or last frame (where the
/// contact's own end is not seen), is left to the input's contact too.
fn at_contact_ends(lifted: &[[bool; 2]], planted: &[[f64; 2]]) -> Vec<[bool; 2]> {
    let n = lifted.len().min(planted.len());
    let mut out = vec![[false; 2]; n];
    for side in [LEFT, RIGHT] {
        let mut f = 0;
        while f < n {
            if planted[f][side] <= 0.0 {
                f += 1;
                continue;
            }
            let start = f;
            while f < n && planted[f][side] > 0.0 {
                f += 1;
            }
            let end = f;
            let down: Vec<usize> = (start..end).filter(|&g| !lifted[g][side]).collect();
            let (Some(&first), Some(&last)) = (down.first(), down.last()) else {
                continue;
            };
            if start > 0 {
                (start..first).for_each(|g| out[g][side] = true);
            }
            if end < n {
                (last + 1..end).for_each(|g| out[g][side] = true);
            }
        }
    }
    out
}

/// Per output frame and foot, how planted the foot may still be where the style lifts it
/// (`lifted`, see [`FrameApplier::is_lifted`]): not at all where it is lifted, fully from
/// [`PLANT_EASE`] seconds away from the nearest lifted frame, a smoothstep between. The foot
/// so leaves its footprint as the style's rises and lands no earlier than the style's lands.
///
/// The input's contacts alone held a foot that the style had already lifted: on the
/// masculine run applied to its own base the styled foot stood a quarter of a leg above its
/// footprint while the input's toe was still down, and then caught up within a tenth of a
/// second, the leg snapping at 2.5 times the input's p99 acceleration (the actor's take:
/// 1.5; now 1.8). The detector's exit height is where a foot counts as lifted: lower, at its
/// entry height, feet were released for the styles' ordinary heel roll (the Xia
/// identities' new sliding 0.6 % → 3 %).
fn lift_releases(lifted: &[[bool; 2]], frame_time: f64) -> Vec<[f64; 2]> {
    let reach = (PLANT_EASE / frame_time).ceil() as i64;
    let n = lifted.len() as i64;
    (0..n)
        .map(|f| {
            std::array::from_fn(|side| {
                frames_to_nearest(lifted, f, side, reach)
                    .map_or(1.0, |d| smoothstep(d as f64 * frame_time / PLANT_EASE))
            })
        })
        .collect()
}

/// The input side of the output frame at input time `time`: joint transforms, heading and
/// absolute pelvis interpolated between the neighbouring input frames, footprints too.
fn input_frame_at<'b>(
    input: &Analysis,
    roles: &Roles,
    time: f64,
    planted: [f64; 2],
    local_t: &'b mut [DVec3],
    local_r: &'b mut [DQuat],
) -> InputFrame<'b> {
    let n_in = input.clip.frame_count();
    let i = (time.floor().max(0.0) as usize).min(n_in - 1);
    let j = (i + 1).min(n_in - 1);
    let a = (time - i as f64).clamp(0.0, 1.0);
    let (ti, tj) = (
        input.clip.local_translations(i),
        input.clip.local_translations(j),
    );
    let (qi, qj) = (input.clip.local_rotations(i), input.clip.local_rotations(j));
    for k in 0..local_t.len() {
        local_t[k] = ti[k].lerp(tj[k], a);
        local_r[k] = qi[k].slerp(qj[k], a).normalize();
    }
    let track = &input.track;
    let (va, vb) = (i.saturating_sub(1), (i + 1).min(n_in - 1));
    let velocity = if vb > va {
        (track.pelvis_absolute[vb] - track.pelvis_absolute[va])
            / ((vb - va) as f64 * input.clip.frame_time())
    } else {
        DVec3::ZERO
    };
    let footprints = std::array::from_fn(|side| {
        let foot = roles.legs[side].foot;
        let (pi, pj) = (
            input.poses.global_positions(i)[foot],
            input.poses.global_positions(j)[foot],
        );
        let (ri, rj) = (
            input.poses.global_rotations(i)[foot],
            input.poses.global_rotations(j)[foot],
        );
        (pi.lerp(pj, a), ri.slerp(rj, a).normalize())
    });
    InputFrame {
        local_translations: local_t,
        local_rotations: local_r,
        heading: track.headings[i].slerp(track.headings[j], a),
        pelvis_absolute: track.pelvis_absolute[i].lerp(track.pelvis_absolute[j], a),
        pelvis_absolute_velocity: velocity,
        planted,
        footprints,
        footprint_shift: [DVec3::ZERO; 2],
        swing_shift: [DVec3::ZERO; 2],
        // Worked out over the whole clip (see [`toe_shares`]).
        on_toe: [0.0; 2],
        landing: [1.0; 2],
    }
}

/// Per output frame and foot, the footprint shift to hold: the mean of `shifts` over each run
/// of output frames in which the input's foot is in contact, so that a planted foot moves as
/// the style moves it on average over its stance and does not slide within it. Between two
/// contacts the shift passes from one mean to the next as the input's foot goes on its way
/// between them (`paths`: the input's foot per output frame, of which the horizontal path
/// length counts; a smoothstep in time where the foot hardly moves). The shift so moves
/// with the foot: not while it lifts and lands slowly near the ground, where moving it on
/// would read as sliding, most where it moves fastest, and never against it (in time, a
/// shorter stride took the shift back just as the foot moved on, and the foot stalled in
/// mid-air). It never jumps: a contact broken for a frame by the detector's noise costs a
/// small, smooth change, not a pop. Before the first contact and after the last the nearest
/// holds. In a loop (`seam` given: the frames are one cycle and
/// the frame that repeats the first, and the shift one cycle on is the first's moved by
/// `seam`, what a changed stride adds over a cycle) the contacts go round: a contact across
/// the seam is one contact whose two ends share their mean, and the shift passes from the
/// last contact to the first across the seam.
fn held_footprint_shifts(
    input: &Analysis,
    times: &[f64],
    shifts: &[[DVec3; 2]],
    seam: Option<DVec3>,
    paths: &[[DVec3; 2]],
) -> Vec<[DVec3; 2]> {
    let n_in = input.contacts.frame_count();
    let n = times.len().min(shifts.len());
    let mut out = vec![[DVec3::ZERO; 2]; n];
    if n_in == 0 {
        return out;
    }
    for side in LEFT..=RIGHT {
        let contact = |f: usize| {
            input.contacts.feet[side][(times[f].round().max(0.0) as usize).min(n_in - 1)]
        };
        // Runs of contact frames: first, last, sum of shifts, frames.
        let mut runs: Vec<(usize, usize, DVec3, usize)> = Vec::new();
        let mut f = 0;
        while f < n {
            if !contact(f) {
                f += 1;
                continue;
            }
            let start = f;
            let mut sum = DVec3::ZERO;
            while f < n && contact(f) {
                sum += shifts[f][side];
                f += 1;
            }
            runs.push((start, f - 1, sum, f - start));
        }
        let mut means: Vec<DVec3> = runs.iter().map(|r| r.2 / r.3 as f64).collect();
        if let (Some(seam), Some(first), Some(last)) = (seam, runs.first(), runs.last())
            && runs.len() > 1
            && first.0 == 0
            && last.1 == n - 1
        {
            let shared = (first.2 + last.2 - seam * last.3 as f64) / (first.3 + last.3) as f64;
            means[0] = shared;
            *means.last_mut().expect("two runs") = shared + seam;
        }
        // Each contact with its mean; in a loop also the last contact one cycle before and
        // the first one cycle after, so that the shift passes smoothly across the seam.
        let mut held: Vec<(i64, i64, DVec3)> = runs
            .iter()
            .zip(&means)
            .map(|(r, m)| (r.0 as i64, r.1 as i64, *m))
            .collect();
        if let (Some(seam), Some(&first), Some(&last)) = (seam, held.first(), held.last()) {
            let cycle = (n - 1) as i64;
            held.insert(0, (last.0 - cycle, last.1 - cycle, last.2 - seam));
            held.push((first.0 + cycle, first.1 + cycle, first.2 + seam));
        }
        // The input's foot at output frame `g`, horizontal; in a loop, a frame before the
        // first or past the cycle is one cycle's travel away from its own.
        let at = |f: usize| {
            let p = paths.get(f).map_or(DVec3::ZERO, |p| p[side]);
            DVec3::new(p.x, 0.0, p.z)
        };
        let cycle = seam
            .filter(|_| n > 1)
            .map(|_| ((n - 1) as i64, at(n - 1) - at(0)));
        let path = |g: i64| -> DVec3 {
            match cycle {
                Some((frames, on)) => {
                    at(g.rem_euclid(frames) as usize) + on * g.div_euclid(frames) as f64
                }
                None => at(g.clamp(0, n as i64 - 1) as usize),
            }
        };
        // Per gap between contact `r` and the next, how far along its way the input's foot
        // is at each of its frames (0 at the end of the one, 1 at the start of the next):
        // the shift goes with the foot, so a foot in the air carries it at its own pace (none
        // while it lifts and lands) and never stalls against it.
        let progress: Vec<Vec<f64>> = held
            .windows(2)
            .map(|pair| {
                let (end, next) = (pair[0].1, pair[1].0);
                let mut along = vec![0.0];
                for k in end..next {
                    let step = (path(k + 1) - path(k)).length();
                    along.push(along.last().expect("one") + step);
                }
                let total = along.last().copied().unwrap_or(0.0);
                along
                    .iter()
                    .enumerate()
                    .map(|(k, a)| {
                        if total > 1e-9 {
                            a / total
                        } else {
                            smoothstep(k as f64 / (next - end).max(1) as f64)
                        }
                    })
                    .collect()
            })
            .collect();
        let mut r = 0;
        for (g, o) in out.iter_mut().enumerate() {
            let g = g as i64;
            while r + 1 < held.len() && held[r + 1].0 <= g {
                r += 1;
            }
            let (start, end, mean) = held[r];
            o[side] = if g < start || g <= end || r + 1 == held.len() {
                mean
            } else {
                let next_mean = held[r + 1].2;
                mean.lerp(next_mean, progress[r][(g - end) as usize])
            };
        }
    }
    out
}

/// One output pose: local translations and rotations.
type Pose = (Vec<DVec3>, Vec<DQuat>);

/// The joints whose translations carry the body's travel: each root (a joint with no
/// parent) that has position channels, else the joint that moves the pelvis (a rig whose
/// root is a fixed reference joint without channels travels by its hips). A translation
/// given to a joint without position channels would be lost in the written file.
fn travel_carriers(skeleton: &Skeleton, roles: &Roles) -> Vec<usize> {
    let mut carriers: Vec<usize> = (0..skeleton.joint_count())
        .filter(|&j| skeleton.parents()[j].is_none())
        .map(|root| {
            if skeleton.channels(root).iter().any(|c| !c.is_rotation()) {
                root
            } else {
                translation_carrier(skeleton, roles.pelvis)
            }
        })
        .collect();
    carriers.sort_unstable();
    carriers.dedup();
    carriers
}

/// The input time a styled loop starts at: its input's first frame, a whole number of
/// periods on, so that it lies within the styled cycle.
fn loop_phase_zero(keys: &[usize], looping: Looping) -> f64 {
    let period = looping.period as f64;
    (keys[0] as f64 / period).ceil() * period
}

/// The output frame of the styled cycle (`times[..cycle]`) a re-phased loop starts from.
fn loop_start(times: &[f64], cycle: usize, keys: &[usize], looping: Looping) -> usize {
    let phase_zero = loop_phase_zero(keys, looping);
    times[..cycle.min(times.len())]
        .iter()
        .position(|&t| t >= phase_zero - 1e-9)
        .unwrap_or(0)
}

/// Per output frame, how far a changed stride moves the body from the input's place
/// (horizontal, world): zero at `anchor` (the frame the output starts from), and from there
/// the input's own horizontal travel between frames, times `stride − 1`, summed. Following
/// the input's path this way keeps its turns; only how far along it the body has come
/// changes.
fn stride_offsets(absolute: &[DVec3], stride: f64, anchor: usize) -> Vec<DVec3> {
    let n = absolute.len();
    let mut out = vec![DVec3::ZERO; n];
    if stride == 1.0 || n == 0 {
        return out;
    }
    let anchor = anchor.min(n - 1);
    let step = |a: DVec3, b: DVec3| {
        let d = b - a;
        DVec3::new(d.x, 0.0, d.z) * (stride - 1.0)
    };
    for f in anchor + 1..n {
        out[f] = out[f - 1] + step(absolute[f - 1], absolute[f]);
    }
    for f in (0..anchor).rev() {
        out[f] = out[f + 1] - step(absolute[f], absolute[f + 1]);
    }
    out
}

/// A styled loop re-phased to start where its input starts: the styled cycle runs from the
/// input's first keytime; the frames from the one made from the input's first frame (one
/// period on) come first, the rest follow as the next repetition, and the whole is moved
/// back to where the input's first frame stands. `frames` holds one cycle plus the frame
/// that repeats the first one cycle on.
fn rephase_loop(
    skeleton: &Skeleton,
    roles: &Roles,
    frames: Vec<Pose>,
    times: &[f64],
    keys: &[usize],
    looping: Looping,
    input: &Analysis,
) -> (Vec<Pose>, usize) {
    let cycle = frames.len() - 1;
    let carriers = travel_carriers(skeleton, roles);
    let period = looping.period as f64;
    let phase_zero = loop_phase_zero(keys, looping);
    let start = loop_start(times, cycle, keys, looping);
    let travel: Vec<DVec3> = carriers
        .iter()
        .map(|&r| frames[cycle].0[r] - frames[0].0[r])
        .collect();
    // Back to the input's first frame: by the input's own travel over those periods.
    let reps = (phase_zero / period).round() as usize;
    let back: Vec<DVec3> = carriers
        .iter()
        .map(|&r| {
            let at = |f: usize| {
                input
                    .clip
                    .local_translations(f.min(input.clip.frame_count() - 1))[r]
            };
            at(0) - at(reps * looping.period)
        })
        .collect();
    // The frames moved into place rather than copied: the cycle from `start` on, then, one
    // repetition on, its frames before `start` and `start` itself again. The closing frame
    // has given its travel and goes.
    let mut out = frames;
    out.truncate(cycle);
    out.rotate_left(start);
    out.push(out[0].clone());
    for (k, (t, _)) in out.iter_mut().enumerate() {
        let wrapped = start + k >= cycle;
        for (i, &r) in carriers.iter().enumerate() {
            if wrapped {
                t[r] += travel[i];
            }
            t[r] += back[i];
        }
    }
    (out, start)
}

/// Applies `features` to the analysed input clip. For a one-cycle loop (`looping` given and
/// the keytimes running past its end) the output is the styled cycle, itself a loop that
/// starts at the input's first frame and place and, like the input, repeats its first frame
/// at the end when the input does; otherwise the whole clip, every cycle styled, the frames
/// before the first and after the last keytime carried by the nearest key delta. The output
/// has the input's frame time.
///
/// # Errors
/// [`ApplyError::KeyCount`] if the input's keytimes do not match the features';
/// [`ApplyError::Scale`] for a non-finite scale.
pub fn apply_clip(
    features: &StyleFeatures,
    skeleton: &Skeleton,
    roles: &Roles,
    input: &Analysis,
    looping: Option<Looping>,
    options: ApplyOptions,
) -> Result<Styled, ApplyError> {
    if !options.scale.is_finite() {
        return Err(ApplyError::Scale(options.scale));
    }
    // Onto another kind of action (a walk's style on a bow, a bow's on a run) the keytimes
    // name different events, so nothing timed by them carries over; the shift of the mean
    // posture does, over the input's own keys and timing.
    let options = if is_other_kind(features, input) {
        if options.transfer != Transfer::Shift || features.statistics.is_none() {
            return Err(ApplyError::KeyCount {
                features: features.keytime_count(),
                input: input.keys.len(),
            });
        }
        ApplyOptions {
            parts: Parts {
                temporal: false,
                stride: false,
                ..options.parts
            },
            ..options
        }
    } else {
        options
    };
    // Only cyclic motion is styled as a loop: an action that starts and ends at rest may
    // well read as one repetition of a loop, but its segments do not go round.
    let looping =
        looping.filter(|l| input.cyclic && input.keys.last().copied().unwrap_or(0) >= l.period);
    let is_loop = looping.is_some();
    let (keys, offset, own) = tiled_keys(features, input, is_loop);
    let plan = TimePlan::new(
        features,
        &keys,
        offset,
        is_loop,
        input.clip.frame_count(),
        input.clip.frame_time(),
        options,
    );
    let parallel = plan.times.len() >= PARALLEL_FROM;
    let style = move || {
        style_clip(
            features, skeleton, roles, input, looping, options, plan, offset, own,
        )
    };
    if !parallel {
        return Ok(style());
    }
    // The passes run on all cores, and a caller outside the thread pool (the CLI, an
    // engine) would hand each of them over to it and sleep until it is done: on a short
    // clip that handing over cost as much as a pass. Entered once, the pool's own thread
    // runs the whole styling and joins each pass itself.
    Ok(rayon::scope(|_| style()))
}

/// [`apply_clip`] once its input's time is planned over its tiled keys ([`tiled_keys`]:
/// `offset` is the feature segment of the first input segment, `own` where the input's own
/// keytimes start among the keys).
#[allow(clippy::too_many_arguments)]
fn style_clip(
    features: &StyleFeatures,
    skeleton: &Skeleton,
    roles: &Roles,
    input: &Analysis,
    looping: Option<Looping>,
    options: ApplyOptions,
    plan: TimePlan,
    offset: usize,
    own: usize,
) -> Styled {
    let applier = FrameApplier::new(features, skeleton, roles, input, &plan.keys, options);
    let segments = features.segment_count();
    let frame_time = input.clip.frame_time();
    let planted = planted_weights(input, &plan.times, frame_time);
    let joints = skeleton.joint_count();
    // Two passes: the footprint shift held through a contact is the mean over it of what
    // each frame's target asks, so every target comes first. The first pass keeps each
    // frame's interpolated input pose, which the second then styles.
    let n = plan.times.len();
    // A short clip's passes are not split: they run on the calling thread.
    let task = if n < PARALLEL_FROM {
        n.max(1)
    } else {
        FRAMES_PER_TASK
    };
    let mut input_t = vec![DVec3::ZERO; n * joints];
    let mut input_r = vec![DQuat::IDENTITY; n * joints];
    // Frames are made independently of one another, so each pass runs on all cores.
    let first: Vec<(InputFrame, Posture, [DVec3; 2])> = plan
        .times
        .par_iter()
        .with_min_len(task)
        .zip(
            input_t
                .par_chunks_exact_mut(joints)
                .zip(input_r.par_chunks_exact_mut(joints)),
        )
        .enumerate()
        .map(|(f, (&time, (t, r)))| {
            let frame = input_frame_at(input, roles, time, planted[f], t, r);
            let (target, shift) = applier
                .target_and_footprint_shifts(&frame, plan.segment_time(time, offset, segments));
            let frame = InputFrame {
                local_translations: &[],
                local_rotations: &[],
                ..frame
            };
            (frame, target, shift)
        })
        .collect();
    let mut inputs = Vec::with_capacity(n);
    let mut targets = Vec::with_capacity(n);
    let mut shifts = Vec::with_capacity(n);
    for (frame, target, shift) in first {
        inputs.push(frame);
        targets.push(target);
        shifts.push(shift);
    }
    // A gait takes the example's stride (with its timing, or alone where the input keeps
    // its own): the body goes that much further per cycle along the input's path, and each
    // planted foot with it. Only a gait: an action's travel (a kick's sway of the hips) is
    // not a stride, and scaled by a walk's it drifted the whole body.
    let stride = match features.stride_ratio() {
        Some(r) if options.parts.stride && input.cyclic => r
            .powf(options.scale)
            .clamp(1.0 / MAX_STRIDE_RATIO, MAX_STRIDE_RATIO),
        _ => 1.0,
    };
    let anchor = match (looping, plan.cycle) {
        (Some(looping), Some(cycle)) => loop_start(&plan.times, cycle, &plan.keys, looping),
        _ => 0,
    };
    let absolute: Vec<DVec3> = inputs.iter().map(|i| i.pelvis_absolute).collect();
    let travel = stride_offsets(&absolute, stride, anchor);
    let moved: Vec<[DVec3; 2]> = travel.iter().map(|&t| [t, t]).collect();
    let seam = plan.cycle.map(|cycle| travel[cycle.min(n - 1)] - travel[0]);
    let paths: Vec<[DVec3; 2]> = inputs
        .iter()
        .map(|i| i.footprints.map(|(at, _)| at))
        .collect();
    let held_width = held_footprint_shifts(
        input,
        &plan.times,
        &shifts,
        seam.map(|_| DVec3::ZERO),
        &paths,
    );
    let held_travel = held_footprint_shifts(input, &plan.times, &moved, seam, &paths);
    // The body is carried along by the stride's change from the joints that carry its
    // travel, so that a root on the ground (a rig's root-motion joint) travels with it, not
    // only the hips.
    let carriers = travel_carriers(skeleton, roles);
    for (f, t) in input_t.chunks_exact_mut(joints).enumerate() {
        for &carrier in &carriers {
            t[carrier] += travel[f];
        }
    }
    let cycle = plan.cycle.filter(|_| looping.is_some());
    let on_toe = toe_shares(
        &applier, roles, &inputs, &input_t, joints, cycle, frame_time,
    );
    let landing = landing_shares(&planted, cycle);
    let mut styled_frames: Vec<InputFrame> = input_t
        .chunks_exact(joints)
        .zip(input_r.chunks_exact(joints))
        .enumerate()
        .map(|(f, (t, r))| InputFrame {
            local_translations: t,
            local_rotations: r,
            pelvis_absolute: inputs[f].pelvis_absolute + travel[f],
            footprint_shift: [LEFT, RIGHT].map(|s| held_width[f][s] + held_travel[f][s]),
            swing_shift: [LEFT, RIGHT].map(|s| held_travel[f][s] - travel[f]),
            on_toe: on_toe[f],
            landing: landing[f],
            ..inputs[f].clone()
        })
        .collect();
    // Each pose is made in two halves, keeping the feet's targets between them, where a
    // gait's swing feet are moved to make up their gaps as they swing (see
    // [`swing_gaps`]); then the edit is smoothed in time and the planted feet put back on
    // those targets (see [`EDIT_SMOOTHING`]).
    let mut reaches: Vec<ReachPose> = styled_frames
        .par_iter()
        .with_min_len(task)
        .zip(&targets)
        .map(|(frame, target)| applier.reach_pose(frame, target))
        .collect();
    // Where the style lifts a foot that the input still stands on (a masculine run's early
    // lift), the foot goes with the style (see [`lift_releases`]); the hips' drop follows
    // with the landing shares below.
    let lifted: Vec<[bool; 2]> = reaches
        .iter()
        .map(|r| [LEFT, RIGHT].map(|s| applier.is_lifted(r, s)))
        .collect();
    let release = lift_releases(&at_contact_ends(&lifted, &planted), frame_time);
    let mut planted = planted;
    for (f, (frame, reach)) in styled_frames.iter_mut().zip(reaches.iter_mut()).enumerate() {
        for side in [LEFT, RIGHT] {
            let released = planted[f][side].min(release[f][side]);
            if released < planted[f][side] {
                planted[f][side] = released;
                frame.planted[side] = released;
                applier.place_foot(reach, side, released);
            }
        }
    }
    // Which feet are on their way to land, now that the released ones are known to leave.
    let landing = landing_shares(&planted, cycle);
    for ((frame, reach), (&landing, &planted)) in styled_frames
        .iter_mut()
        .zip(reaches.iter_mut())
        .zip(landing.iter().zip(&planted))
    {
        frame.landing = landing;
        applier.set_landing(reach, planted, landing);
    }
    lower_footprints_to_style(&applier, &mut reaches, &planted, cycle, frame_time);
    stand_on_styled_toes(&applier, &styled_frames, &mut reaches, cycle);
    // A gait's swing goes from one footprint to the next; an action's free foot (a kick,
    // a step aside) goes where the style puts it.
    let gaps = if applier.gait {
        let gaps: Vec<[DVec3; 2]> = reaches
            .iter()
            .map(|r| [LEFT, RIGHT].map(|s| r.footprints[s] - r.styled_feet[s]))
            .collect();
        swing_gaps(&gaps, &planted, cycle)
    } else {
        vec![[DVec3::ZERO; 2]; reaches.len()]
    };
    let (feet, mut frames): (Vec<FootTargets>, Vec<Pose>) = reaches
        .into_par_iter()
        .with_min_len(task)
        .zip(&styled_frames)
        .zip(&targets)
        .zip(gaps)
        .map(|(((mut reach, frame), target), gap)| {
            applier.move_swing(frame, &mut reach, gap);
            (
                reach.foot_targets,
                applier.finish_pose(frame, target, reach),
            )
        })
        .unzip();
    let feet = smooth_feet(&feet, cycle, frame_time);
    // Then, frame by frame, the edit smoothed and the planted feet put back (one pass).
    let smoothing = EditSmoothing::new(&frames, &input_t, &input_r, cycle, frame_time);
    if let Some(first) = frames.first() {
        let replanting = Replanting::new(skeleton, roles, first);
        frames
            .par_iter_mut()
            .enumerate()
            .zip(&feet)
            .zip(&planted)
            .with_min_len(task)
            .for_each_init(
                || replanting.start.clone(),
                |edit, (((f, frame), targets), weights)| {
                    if let Some(smoothing) = &smoothing {
                        smoothing.smooth(f, frame, &input_t, &input_r);
                    }
                    replanting.replant(edit, frame, targets, weights);
                },
            );
    }
    let mut source_times = plan.times.clone();
    let mut out_keys: Vec<usize> = plan.out_keys.iter().map(|k| k.round() as usize).collect();
    let mut period = None;
    if let (Some(looping), Some(cycle)) = (looping, plan.cycle) {
        // The frame one cycle on is the first again, moved on by the input's own travel over
        // a period (its horizontal part times the stride): styled on its own it could differ (the input's contacts near the end of
        // its repeated clip are less certain), and the loop would not close.
        let k = input.keys[0].min(input.clip.frame_count().saturating_sub(1 + looping.period));
        let mut closing = frames[0].clone();
        for &r in &carriers {
            let d = input.clip.local_translations(k + looping.period)[r]
                - input.clip.local_translations(k)[r];
            closing.0[r] += DVec3::new(d.x * stride, d.y, d.z * stride);
        }
        frames[cycle] = closing;
        let (rephased, start) = rephase_loop(
            skeleton,
            roles,
            frames,
            &plan.times,
            &plan.keys,
            looping,
            input,
        );
        frames = rephased;
        source_times = (0..=cycle)
            .map(|k| plan.times[(start + k) % cycle])
            .collect();
        out_keys = out_keys.iter().map(|k| k + cycle - start).collect();
        // Like the input: a closing frame that repeats the first only if the input has one.
        if looping.source_frames <= looping.period {
            frames.pop();
            source_times.pop();
        }
        period = Some(cycle);
    }
    let mut translations = Vec::with_capacity(frames.len() * joints);
    let mut rotations = Vec::with_capacity(frames.len() * joints);
    for (t, q) in frames {
        translations.extend(t);
        rotations.extend(q);
    }
    Styled {
        clip: Clip::new(frame_time, joints, translations, rotations)
            .expect("whole frames of the input's joints"),
        keys: out_keys,
        is_loop: looping.is_some(),
        period,
        own_keys: own,
        source_times,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::style::features::MotionInfo;

    // A foot the style lifts is not planted where it is lifted, eases back in over
    // `PLANT_EASE` seconds either side, and is untouched further off; the other foot is left
    // alone. The same seconds give the same weights at any frame rate.
    #[test]
    fn a_lifted_foot_is_released_over_the_plant_ease_in_seconds() {
        for fps in [30.0, 120.0] {
            let frame_time = 1.0 / fps;
            let n = (fps as usize) + 1;
            let lifted_at = |f: usize| (fps * 0.4) as usize <= f && f <= (fps * 0.6) as usize;
            let lifted: Vec<[bool; 2]> = (0..n).map(|f| [lifted_at(f), false]).collect();
            let release = lift_releases(&lifted, frame_time);
            for (f, r) in release.iter().enumerate() {
                assert_eq!(r[RIGHT], 1.0, "{fps} fps frame {f}: the other foot");
                let seconds = f as f64 * frame_time;
                let away = (0.4 - seconds).max(seconds - 0.6).max(0.0);
                let want = smoothstep(away / PLANT_EASE);
                assert!(
                    (r[LEFT] - want).abs() < 1e-9,
                    "{fps} fps frame {f} ({seconds:.3} s): {} against {want}",
                    r[LEFT]
                );
            }
            assert_eq!(release[(fps * 0.5) as usize][LEFT], 0.0);
            assert_eq!(release[0][LEFT], 1.0);
        }
    }

    // Only a lift that reaches an end of a plant is the style's: the middle of a stance lifted
    // with the foot down either side, a plant lifted throughout, and the clip's first and
    // last frames are left to the input's contact.
    #[test]
    fn only_lifts_at_the_ends_of_a_plant_count() {
        let planted: Vec<[f64; 2]> = [0.0, 0.5, 1.0, 1.0, 1.0, 1.0, 1.0, 0.5, 0.0, 1.0, 1.0]
            .iter()
            .map(|&w| [w, w])
            .collect();
        // Left: lifted at the plant's first frame and its last two, and mid-stance (frame 4).
        // Right: lifted throughout the first plant, and up to the clip's last frame.
        let lifted: Vec<[bool; 2]> = [
            [false, false],
            [true, true],
            [false, true],
            [false, true],
            [true, true],
            [false, true],
            [true, true],
            [true, true],
            [false, false],
            [false, false],
            [true, true],
        ]
        .to_vec();
        let kept = at_contact_ends(&lifted, &planted);
        let left: Vec<bool> = kept.iter().map(|k| k[LEFT]).collect();
        let right: Vec<bool> = kept.iter().map(|k| k[RIGHT]).collect();
        assert_eq!(
            left,
            [
                false, true, false, false, false, false, true, true, false, false, false
            ]
        );
        assert_eq!(right, [false; 11]);
    }

    // A foot in the air counts towards the hips' drop the further it is on its way to its
    // next plant: nothing just after it lifts, all of it just before it lands; all of it
    // before its first plant (it is on its way there), none after its last.
    #[test]
    fn a_foot_lowers_the_hips_as_it_lands_not_as_it_leaves() {
        let planted: Vec<[f64; 2]> = [0.0, 1.0, 1.0, 0.5, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0]
            .iter()
            .map(|&w| [w, 1.0])
            .collect();
        let shares = landing_shares(&planted, None);
        let left: Vec<f64> = shares.iter().map(|s| s[LEFT]).collect();
        let swing = |g: f64| smoothstep((g - 2.0) / 5.0);
        let want = [
            1.0,
            1.0,
            1.0,
            swing(3.0),
            swing(4.0),
            swing(5.0),
            swing(6.0),
            1.0,
            0.0,
            0.0,
        ];
        for (f, (got, want)) in left.iter().zip(want).enumerate() {
            assert!(
                (got - want).abs() < 1e-12,
                "frame {f}: {got} against {want}"
            );
        }
        assert!(left[3] < left[4] && left[4] < left[5] && left[5] < left[6]);
        assert!(shares.iter().all(|s| s[RIGHT] == 1.0), "the planted foot");
        // A weight is the larger of how planted the foot is and how near it is to land.
        assert_eq!(drop_weights([0.5, 0.0], [0.2, 0.0]), [0.5, 0.0]);
        assert_eq!(drop_weights([0.0, 0.0], [0.7, 1.0]), [0.7, 1.0]);
    }

    // In a loop the swing from the last plant of the cycle goes round the seam to the first.
    #[test]
    fn a_loops_swing_lands_across_the_seam() {
        // Cycle of 6 frames (plants at 1 and 2), then a frame repeating the first.
        let planted: Vec<[f64; 2]> = [0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0]
            .iter()
            .map(|&w| [w, w])
            .collect();
        let shares = landing_shares(&planted, Some(6));
        // From the plant at 2 to the next at 1 + 6 = 7: frames 3, 4, 5 and (7 - 1) = 6 ≡ 0.
        let swing = |g: f64| smoothstep((g - 2.0) / 5.0);
        for (f, g) in [(3, 3.0), (4, 4.0), (5, 5.0), (0, 6.0)] {
            assert!((shares[f][LEFT] - swing(g)).abs() < 1e-12, "frame {f}");
        }
        assert_eq!(shares[6], shares[0], "the repeated frame");
        // A foot never planted counts fully, as before there were landing shares.
        assert!(
            landing_shares(&[[0.0; 2]; 5], None)
                .iter()
                .all(|s| *s == [1.0; 2])
        );
        assert!(landing_shares(&[], Some(4)).is_empty());
    }

    #[test]
    fn nothing_lifted_releases_nothing() {
        assert!(
            lift_releases(&[[false; 2]; 10], 1.0 / 30.0)
                .iter()
                .all(|r| *r == [1.0; 2])
        );
        assert!(lift_releases(&[], 1.0 / 30.0).is_empty());
    }

    /// Non-cyclic features over four segments (onset rest, two action segments, closing
    /// rest), the example's first rest `rest_seconds` long where the base's is 4 frames.
    fn action_features(rest_seconds: f64) -> StyleFeatures {
        let frame_time = 1.0 / 30.0;
        let info = |segment_seconds: Vec<f64>| MotionInfo {
            name: "action".into(),
            keytimes: vec![0, 4, 32, 58, 85],
            frame_time,
            frames: 86,
            cyclic: false,
            leg_length: 90.0,
            arm_length: 55.0,
            segment_seconds,
        };
        let base_seconds = vec![4.0 * frame_time, 28.0 * frame_time, 0.9, 0.9];
        let mut reference_seconds = base_seconds.clone();
        reference_seconds[0] = rest_seconds;
        StyleFeatures {
            resolution: 2,
            key_deltas: vec![vec![0.0; posture::POSTURE_LEN]; 5],
            time_warps: vec![vec![0.0, 1.0]; 4],
            duration_ratios: base_seconds
                .iter()
                .zip(&reference_seconds)
                .map(|(b, r)| r / b)
                .collect(),
            trajectory_deltas: vec![ndarray::Array2::zeros((2, posture::POSTURE_LEN)); 4],
            base: info(base_seconds),
            reference: info(reference_seconds),
            statistics: None,
            rest: None,
            base_descriptors: None,
            wrists: None,
        }
    }

    // Regression: a guide whose onset rest is 4 frames against the musical example's 42 had
    // that rest cut to 12 frames (three times its length), and the example's 1.4 s of
    // movement before the gesture squeezed into 0.4 s: the hips jolted at 20 times the
    // input's acceleration.
    #[test]
    fn a_short_rest_the_example_holds_longer_takes_the_seconds_it_adds() {
        let keys = [0, 4, 32, 58, 85];
        let plan = |rest_seconds: f64| {
            TimePlan::new(
                &action_features(rest_seconds),
                &keys,
                0,
                false,
                86,
                1.0 / 30.0,
                ApplyOptions::default(),
            )
        };
        // 42 frames of rest where the base has 4: the output's rest is 42 frames long.
        let held = plan(1.4);
        assert!(
            (held.out_keys[1] - 42.0).abs() < 1e-9,
            "{:?}",
            held.out_keys
        );
        // The rest of the action keeps its length.
        assert!((held.out_keys[4] - held.out_keys[1] - 81.0).abs() < 1e-9);
        // A shorter rest is still bounded by the ratio: not below a third of its input.
        let cut = plan(0.0);
        assert!((cut.out_keys[1] - 4.0 / MAX_DURATION_RATIO).abs() < 1e-9);
        // And the take as a whole by its bounds: a rest of a minute does not make a minute.
        let long = plan(60.0);
        let frames = long.times.len() as f64;
        assert!(frames <= MAX_TAKE_RATIO * 85.0 + 1.0, "{frames}");
    }

    // Regression: the dash's warps paced the neutral run's segments by the dash's own
    // events, and with the statistics' change (no trajectory deltas to align) the styled
    // runs jolted at 1.41 times the input's p99 acceleration (1.12 paced evenly).
    #[test]
    fn only_the_papers_transfer_paces_a_segment_by_its_warp() {
        let mut features = action_features(4.0 / 30.0);
        // The second segment's first half takes three quarters of its time.
        features.resolution = 3;
        features.time_warps = vec![vec![0.0, 0.5, 1.0]; 4];
        features.time_warps[1] = vec![0.0, 0.75, 1.0];
        let keys = [0, 4, 32, 58, 85];
        let midway = |transfer: Transfer| {
            let plan = TimePlan::new(
                &features,
                &keys,
                0,
                false,
                86,
                1.0 / 30.0,
                ApplyOptions {
                    transfer,
                    ..ApplyOptions::default()
                },
            );
            // The input time half way through the second segment's output.
            let (a, b) = (plan.out_keys[1], plan.out_keys[2]);
            let f = ((a + b) / 2.0).round() as usize;
            (plan.times[f] - 4.0) / 28.0
        };
        // The warp takes the segment's first half to three quarters of the way through its
        // output time: half way through the output, a third of the input.
        let paced = midway(Transfer::Paper);
        assert!((paced - 1.0 / 3.0).abs() < 0.05, "the paper's way: {paced}");
        for transfer in [Transfer::Statistics, Transfer::Shift] {
            let even = midway(transfer);
            assert!((even - 0.5).abs() < 0.05, "{transfer:?}: {even}");
        }
    }

    #[test]
    fn a_swing_leaves_a_still_gap_and_meets_it_again_through_the_styled_path_at_mid_swing() {
        let g = DVec3::new(0.1, 0.5, -0.2);
        let flat = DVec3::new(0.1, 0.0, -0.2);
        // The left foot swings over frames 3..=7, between plants at 2 and 8.
        let planted: Vec<[f64; 2]> = (0..11)
            .map(|f| {
                if (3..8).contains(&f) {
                    [0.4, 1.0]
                } else {
                    [1.0, 1.0]
                }
            })
            .collect();
        let out = swing_gaps(&vec![[g, g]; 11], &planted, None);
        for (f, pair) in out.iter().enumerate() {
            assert_eq!(pair[RIGHT], DVec3::ZERO, "frame {f}: planted throughout");
            if !(3..8).contains(&f) {
                assert_eq!(pair[LEFT], DVec3::ZERO, "frame {f}: planted");
            }
        }
        // Along the ground only; none at mid-swing; the same way out as back.
        let x: Vec<f64> = out
            .iter()
            .map(|p| p[LEFT].dot(flat) / flat.length_squared())
            .collect();
        assert!(
            out.iter()
                .all(|p| p[LEFT].y == 0.0 && p[LEFT].cross(flat).length() < 1e-12)
        );
        assert!(x[5].abs() < 1e-12, "{x:?}");
        for k in 1..3 {
            assert!((x[5 - k] - x[5 + k]).abs() < 1e-12, "{x:?}");
        }
        assert!(x[3] > x[4] && x[4] > 0.0 && x[3] < 1.0, "{x:?}");
    }

    #[test]
    fn a_swing_passes_from_the_lifting_gap_to_the_landing_gap_at_their_own_rates() {
        // The gap grows by 0.1 a frame into the lift and stands still at the landing.
        let gaps: Vec<[DVec3; 2]> = (0..12)
            .map(|f| {
                let x = if f <= 2 {
                    0.1 * f as f64
                } else if f >= 8 {
                    1.0
                } else {
                    0.5
                };
                [DVec3::new(x, 0.0, 0.0), DVec3::ZERO]
            })
            .collect();
        let planted: Vec<[f64; 2]> = (0..12)
            .map(|f| [if (3..8).contains(&f) { 0.0 } else { 1.0 }, 1.0])
            .collect();
        let out = swing_gaps(&gaps, &planted, None);
        let x: Vec<f64> = out.iter().map(|p| p[LEFT].x).collect();
        // From 0.2 at frame 2 (the plant), rising at 0.1 a frame: over the half swing of
        // three frames, the cubic from (0.2, 0.1 a frame) to (0, 0) at frame 5.
        let at = |t: f64| {
            hermite(
                t,
                (DVec3::X * 0.2, DVec3::X * 0.3),
                (DVec3::ZERO, DVec3::ZERO),
            )
            .x
        };
        assert!((x[3] - at(1.0 / 3.0)).abs() < 1e-12, "{x:?}");
        assert!((x[4] - at(2.0 / 3.0)).abs() < 1e-12, "{x:?}");
        assert!(x[5].abs() < 1e-12, "{x:?}");
        // Still at the landing: up to 1.0 at frame 8 with no rate.
        let up = |t: f64| hermite(t, (DVec3::ZERO, DVec3::ZERO), (DVec3::X, DVec3::ZERO)).x;
        assert!((x[6] - up(1.0 / 3.0)).abs() < 1e-12, "{x:?}");
        assert!((x[7] - up(2.0 / 3.0)).abs() < 1e-12, "{x:?}");
    }

    #[test]
    fn a_hand_bent_past_its_limit_comes_back_to_it_and_keeps_its_twist() {
        let along = DVec3::new(0.0, -1.0, 0.0);
        let forearm = DVec3::new(0.0, -1.0, 0.0);
        let limit = 30f64.to_radians();
        for (bend, twist) in [(10.0f64, 0.0f64), (50.0, 0.0), (80.0, 40.0), (170.0, -90.0)] {
            // Twisted about the hand's own line, then bent forward.
            let rotation = DQuat::from_rotation_x(bend.to_radians())
                * DQuat::from_rotation_y(twist.to_radians());
            let kept = bent_no_further(rotation, along, forearm, limit);
            let got = posture::angle_between(forearm, kept * along).to_degrees();
            assert!((got - bend.min(30.0)).abs() < 1e-9, "{bend}° → {got}°");
            // Only the bend is undone: the hand's turn relative to the bent-back line is the
            // turn it had.
            let back = DQuat::from_rotation_arc(kept * along, rotation * along);
            assert!(
                (back * kept).angle_between(rotation) < 1e-9,
                "{bend}°, {twist}°"
            );
            if bend <= 30.0 {
                assert_eq!(kept, rotation);
            }
        }
        // A limit of half a turn or more keeps every hand as it is.
        let r = DQuat::from_rotation_z(3.0);
        assert_eq!(bent_no_further(r, along, forearm, std::f64::consts::PI), r);
    }

    #[test]
    fn a_wrist_may_bend_as_far_as_the_inputs_own_and_the_examples_more() {
        use crate::body::analysis::AnalysedMotion;
        use crate::style::features::{WristBends, most_wrist_bends};
        use crate::synth::{GaitStyle, gait, humanoid};
        let skeleton = humanoid();
        let roles = crate::body::roles::Roles::find(&skeleton, None).unwrap();
        let hand = roles.arms[LEFT].hand;
        let mut clip = gait(&skeleton, &GaitStyle::neutral_walk(), 2.0, 30.0);
        let walk = AnalysedMotion::automatic("walk", skeleton.clone(), &clip).unwrap();
        // The left hand bent 25° forward in one frame of the keyed range, the right 35° in
        // one before it.
        let frame = (walk.analysis.keys[0] + walk.analysis.keys[1]) / 2;
        let turned =
            DQuat::from_rotation_x(-25f64.to_radians()) * clip.local_rotations(frame)[hand];
        clip.frame_mut(frame).1[hand] = turned;
        assert!(walk.analysis.keys[0] > 0);
        let right_hand = roles.arms[RIGHT].hand;
        let turned =
            DQuat::from_rotation_x(-35f64.to_radians()) * clip.local_rotations(0)[right_hand];
        clip.frame_mut(0).1[right_hand] = turned;
        let bent = AnalysedMotion::automatic("bent", skeleton, &clip).unwrap();
        let own = most_wrist_bends(&bent.analysis).map(f64::to_degrees);
        assert!(
            (own[LEFT] - 25.0).abs() < 0.5 && own[RIGHT] < 0.5,
            "{own:?}"
        );
        let limits = |f: &StyleFeatures| {
            wrist_limits(f, &bent.roles, &bent.analysis, 1.0).map(f64::to_degrees)
        };
        // The input's own most is over its whole take; where the example bends no further,
        // that is the limit.
        let f = bent.features_to(&walk).unwrap();
        let [left, right] = limits(&f);
        assert!((left - 25.0).abs() < 0.5, "{left}");
        assert!((right - 35.0).abs() < 0.5, "{right}");
        // The identity: the limit allows the reference's own most.
        let identity = walk.features_to(&bent).unwrap();
        let reference = identity.wrists.unwrap().reference.map(f64::to_degrees);
        let [left, _] =
            wrist_limits(&identity, &walk.roles, &walk.analysis, 1.0).map(f64::to_degrees);
        assert!(
            left >= reference[LEFT] - 1e-6,
            "{left} against {reference:?}"
        );
        // An example whose reference bends its wrist further at most lets the input's bend
        // further by the larger of the ratio (three times: 75°, twice: 50°) and the
        // difference (a wrist never bent, below); one that bends less leaves the input's own.
        for (base, reference, wanted) in
            [(10.0, 30.0, 75.0), (20.0, 40.0, 50.0), (30.0, 10.0, 25.0)]
        {
            let g = StyleFeatures {
                wrists: Some(WristBends {
                    base: [f64::to_radians(base); 2],
                    reference: [f64::to_radians(reference); 2],
                }),
                ..f.clone()
            };
            let [left, _] = limits(&g);
            assert!(
                (left - wanted).abs() < 1e-6,
                "{base}° → {reference}°: {left}°"
            );
        }
        let never = StyleFeatures {
            wrists: Some(WristBends {
                base: [0.0; 2],
                reference: [f64::to_radians(15.0); 2],
            }),
            ..f.clone()
        };
        let [_, right] = limits(&never);
        assert!((right - 35.0 - 15.0).abs() < 0.5, "{right}°");
        // At scale 0 the style adds nothing, nor does it to the limit.
        let at_zero = wrist_limits(&never, &bent.roles, &bent.analysis, 0.0).map(f64::to_degrees);
        assert!((at_zero[RIGHT] - 35.0).abs() < 0.5, "{at_zero:?}");
        // Features that do not know their wrists leave them unbounded.
        let old = StyleFeatures { wrists: None, ..f };
        assert_eq!(limits(&old), [180.0; 2]);
    }

    #[test]
    fn a_hermite_meets_its_ends_and_their_rates() {
        let (a, da, b, db) = (
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(-1.0, 0.5, 0.0),
            DVec3::new(4.0, 0.0, -2.0),
            DVec3::new(0.0, 2.0, 1.0),
        );
        let h = |t: f64| hermite(t, (a, da), (b, db));
        assert!((h(0.0) - a).length() < 1e-12 && (h(1.0) - b).length() < 1e-12);
        let e = 1e-6;
        assert!(((h(e) - h(0.0)) / e - da).length() < 1e-4);
        assert!(((h(1.0) - h(1.0 - e)) / e - db).length() < 1e-4);
    }

    #[test]
    fn a_swing_across_a_loops_seam_goes_round_and_the_repeated_frame_follows() {
        let g = DVec3::new(0.0, 0.0, 0.3);
        // A cycle of 8 frames and its repeat; the foot swings over frames 6, 7, 0, 1, between
        // plants at 5 and 2, so its mid-swing falls between frames 7 and 0.
        let planted: Vec<[f64; 2]> = (0..9)
            .map(|f| [if (2..6).contains(&(f % 8)) { 1.0 } else { 0.0 }, 1.0])
            .collect();
        let out = swing_gaps(&vec![[g, DVec3::ZERO]; 9], &planted, Some(8));
        let z: Vec<f64> = out.iter().map(|p| p[LEFT].z).collect();
        assert!(out[2..6].iter().all(|p| p[LEFT] == DVec3::ZERO), "{z:?}");
        assert!(
            (z[7] - z[0]).abs() < 1e-12 && (z[6] - z[1]).abs() < 1e-12,
            "{z:?}"
        );
        assert!(z[6] > z[7] && z[7] > 0.0 && z[6] < 0.3, "{z:?}");
        assert_eq!(out[8], out[0]);
    }

    #[test]
    fn a_foot_never_planted_is_never_moved() {
        let g = DVec3::new(1.0, 0.0, 1.0);
        let out = swing_gaps(&[[g, g]; 5], &[[0.5, 0.0]; 5], None);
        assert!(
            out.iter()
                .all(|p| p[LEFT] == DVec3::ZERO && p[RIGHT] == DVec3::ZERO)
        );
        assert!(swing_gaps(&[], &[], Some(4)).is_empty());
    }

    #[test]
    fn smooth_max_is_the_hard_max_at_zero_width_and_close_above_it_otherwise() {
        assert_eq!(smooth_max(&[0.0, -1.0, 2.0], 0.0), 2.0);
        assert_eq!(smooth_max(&[0.0, f64::NEG_INFINITY], 0.1), 0.0);
        assert_eq!(smooth_max(&[f64::NEG_INFINITY; 2], 0.1), f64::NEG_INFINITY);
        // Two equal values: ln 2 widths above; one far below the other: the other.
        let w = 0.01;
        assert!((smooth_max(&[0.3, 0.3], w) - (0.3 + w * 2f64.ln())).abs() < 1e-12);
        assert!((smooth_max(&[0.0, -1.0], w)).abs() < 1e-12);
        for values in [[0.0, 0.004, -0.002], [0.0, -0.3, 0.2], [0.0, 0.01, 0.01]] {
            let hard = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let soft = smooth_max(&values, w);
            assert!(
                soft >= hard && soft <= hard + w * 3f64.ln() + 1e-12,
                "{values:?}"
            );
        }
        // Smooth: no kink where a need crosses zero.
        let at = |x: f64| smooth_max(&[0.0, x], w);
        let slope = |x: f64| (at(x + 1e-6) - at(x - 1e-6)) / 2e-6;
        assert!((slope(1e-4) - slope(-1e-4)).abs() < 0.02);
    }

    // Regression: on the Xia walk (120 fps) each frame's solve had corners (a foot's target
    // raised clear of the ground and then not, a leg at its limit and then not), and the
    // output jolted at 2.6 times the input's p99 acceleration against the truth's 0.9.
    #[test]
    fn a_corner_in_the_edit_is_rounded_and_what_it_leaves_alone_is_kept() {
        let frame_time = 1.0 / 120.0;
        let n = 60;
        let ramp = |f: usize| (f as f64 - 30.0).max(0.0);
        let mut input_t = Vec::new();
        let mut input_r = Vec::new();
        let mut frames = Vec::new();
        for f in 0..n {
            let walk = DVec3::new(0.0, 1.0, 0.1 * f as f64);
            let swing = DQuat::from_rotation_x(0.3 * (f as f64 * 0.2).sin());
            input_t.extend([walk, DVec3::new(0.0, -0.5, 0.0)]);
            input_r.extend([swing, swing.inverse()]);
            // Joint 0 is edited from frame 30 on, with a corner there; joint 1 is not.
            frames.push((
                vec![
                    walk + DVec3::new(0.01 * ramp(f), 0.0, 0.0),
                    input_t[2 * f + 1],
                ],
                vec![
                    swing * DQuat::from_rotation_y(0.02 * ramp(f)),
                    input_r[2 * f + 1],
                ],
            ));
        }
        let smoothing = EditSmoothing::new(&frames, &input_t, &input_r, None, frame_time)
            .expect("enough frames");
        for (f, frame) in frames.iter_mut().enumerate() {
            smoothing.smooth(f, frame, &input_t, &input_r);
        }
        let shift = |f: usize| frames[f].0[0].x - input_t[2 * f].x;
        let turn = |f: usize| {
            (input_r[2 * f].inverse() * frames[f].1[0])
                .to_scaled_axis()
                .y
        };
        let bend = |g: &dyn Fn(usize) -> f64| {
            (1..n - 1)
                .map(|f| (g(f - 1) - 2.0 * g(f) + g(f + 1)).abs())
                .fold(0.0, f64::max)
        };
        // The raw corner is a jump of 0.01 and 0.02 in slope over one frame.
        assert!(bend(&shift) < 0.004, "{}", bend(&shift));
        assert!(bend(&turn) < 0.008, "{}", bend(&turn));
        // Away from the corner a straight edit stays as it was.
        assert!((shift(50) - 0.2).abs() < 1e-9 && (turn(10)).abs() < 1e-9);
        for f in 0..n {
            assert_eq!(frames[f].0[1], input_t[2 * f + 1]);
            assert_eq!(frames[f].1[1], input_r[2 * f + 1]);
        }
    }

    #[test]
    fn a_foot_on_its_toe_comes_down_by_what_the_turn_lifts_the_toe() {
        // A 0.2-long foot pointing along +z, its heel raised 30°: the toe is 0.1 below the
        // ankle. Flattened by the style, the toe would be level with the ankle, 0.1 up.
        let toe = DVec3::new(0.0, 0.0, 0.2);
        let on_toe = DQuat::from_rotation_x(30f64.to_radians());
        assert!(((on_toe * toe).y + 0.1).abs() < 1e-12);
        assert!((toe_lift(on_toe, DQuat::IDENTITY, toe) - 0.1).abs() < 1e-12);
        // Whatever the turn, the ankle brought down by the lift puts the toe at the input's
        // height; a turn about the vertical lifts nothing.
        for (a, b) in [(0.3, -0.2), (-0.5, 0.4), (0.1, 1.2)] {
            let styled = DQuat::from_rotation_y(b) * DQuat::from_rotation_x(a);
            let ankle = DVec3::new(0.3, 0.25, -1.0);
            let lowered = ankle - DVec3::new(0.0, toe_lift(on_toe, styled, toe), 0.0);
            assert!(((lowered + styled * toe).y - (ankle + on_toe * toe).y).abs() < 1e-12);
        }
        let twist = DQuat::from_rotation_y(0.7) * on_toe;
        assert!(toe_lift(on_toe, twist, toe).abs() < 1e-12);
    }
}
