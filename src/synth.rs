//! Procedural sample motions on a humanoid skeleton: the motions in `data/`, made by the
//! project itself (the shared motion capture may not be copied into the repository), and
//! fixtures whose answers are known (a style that only leans the trunk leans the trunk).
//!
//! The skeleton is a 170 cm adult in centimetres, Y up, facing +Z, with CMU-style joint names.
//! Gaits are driven by joint angles over a gait phase; the pelvis is then placed so that the
//! stance foot stays planted and its sole touches the ground, which gives real foot contacts
//! (and a real travel speed) without inverse kinematics. Punches and kicks are keyframed limb
//! motions, either side.

use std::f64::consts::{PI, TAU};

use glam::{DQuat, DVec3};

use crate::bvh::Channel;
use crate::motion::kinematics::forward_frame;
use crate::motion::signal::smoothstep;
use crate::motion::skeleton::{Clip, JointSpec, Skeleton};

/// Height of the ankle joint above the sole, and of the toe joint above its tip's sole.
const ANKLE_HEIGHT: f64 = 8.0;
const TOE_HEIGHT: f64 = 2.0;

/// Joint names of [`humanoid`], in depth-first order, with parent and rest offset (cm).
const JOINTS: [(&str, Option<&str>, [f64; 3]); 23] = [
    ("Hips", None, [0.0, 94.0, 0.0]),
    ("Spine", Some("Hips"), [0.0, 10.0, 0.0]),
    ("Spine1", Some("Spine"), [0.0, 15.0, 0.0]),
    ("Neck", Some("Spine1"), [0.0, 22.0, 0.0]),
    ("Head", Some("Neck"), [0.0, 10.0, 0.0]),
    ("LeftShoulder", Some("Spine1"), [2.0, 17.0, 0.0]),
    ("LeftArm", Some("LeftShoulder"), [15.0, 0.0, 0.0]),
    ("LeftForeArm", Some("LeftArm"), [0.0, -29.0, 0.0]),
    ("LeftHand", Some("LeftForeArm"), [0.0, -26.0, 0.0]),
    // Fingers are not animated; one joint keeps the hand from being a leaf without a tip.
    ("LeftHandEnd", Some("LeftHand"), [0.0, -9.0, 0.0]),
    ("RightShoulder", Some("Spine1"), [-2.0, 17.0, 0.0]),
    ("RightArm", Some("RightShoulder"), [-15.0, 0.0, 0.0]),
    ("RightForeArm", Some("RightArm"), [0.0, -29.0, 0.0]),
    ("RightHand", Some("RightForeArm"), [0.0, -26.0, 0.0]),
    ("RightHandEnd", Some("RightHand"), [0.0, -9.0, 0.0]),
    ("LeftUpLeg", Some("Hips"), [9.0, 0.0, 0.0]),
    ("LeftLeg", Some("LeftUpLeg"), [0.0, -44.0, 0.0]),
    ("LeftFoot", Some("LeftLeg"), [0.0, -42.0, 0.0]),
    ("LeftToeBase", Some("LeftFoot"), [0.0, -6.0, 13.0]),
    ("RightUpLeg", Some("Hips"), [-9.0, 0.0, 0.0]),
    ("RightLeg", Some("RightUpLeg"), [0.0, -44.0, 0.0]),
    ("RightFoot", Some("RightLeg"), [0.0, -42.0, 0.0]),
    ("RightToeBase", Some("RightFoot"), [0.0, -6.0, 13.0]),
];

/// End Sites: head top and toe tips.
const END_SITES: [(&str, [f64; 3]); 5] = [
    ("Head", [0.0, 18.0, 0.0]),
    ("LeftToeBase", [0.0, 0.0, 5.0]),
    ("RightToeBase", [0.0, 0.0, 5.0]),
    ("LeftHandEnd", [0.0, -8.0, 0.0]),
    ("RightHandEnd", [0.0, -8.0, 0.0]),
];

/// The sample humanoid: 23 joints, the root with six channels, the rest with three (ZXY).
pub fn humanoid() -> Skeleton {
    let index = |name: &str| JOINTS.iter().position(|j| j.0 == name);
    let rotations = [Channel::Zrotation, Channel::Xrotation, Channel::Yrotation];
    let specs = JOINTS
        .iter()
        .map(|(name, parent, offset)| {
            let mut channels = Vec::new();
            if parent.is_none() {
                channels.extend([Channel::Xposition, Channel::Yposition, Channel::Zposition]);
            }
            channels.extend(rotations);
            JointSpec {
                name: (*name).to_string(),
                parent: parent.and_then(index),
                offset: DVec3::from_array(*offset),
                channels,
                end_site: END_SITES
                    .iter()
                    .find(|e| e.0 == *name)
                    .map(|e| DVec3::from_array(e.1)),
            }
        })
        .collect();
    Skeleton::new(specs).expect("the built-in humanoid is valid")
}

/// The parameters of a procedural gait. Angles in degrees, lengths in centimetres.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitStyle {
    /// Seconds per full cycle (two steps).
    pub cycle_seconds: f64,
    /// Share of the cycle each foot is on the ground: above 0.5 walks, below runs.
    pub duty: f64,
    /// Hip flexion at heel strike; the leg sweeps to minus this at toe-off.
    pub hip_swing: f64,
    /// Height of the ankle's arc in swing.
    pub foot_lift: f64,
    /// Pelvis bob: highest at mid-stance when positive (walks), lowest when negative (runs,
    /// which are highest in flight).
    pub bounce: f64,
    /// Shoulder swing either way, and the elbow's mean bend.
    pub arm_swing: f64,
    pub elbow: f64,
    /// Forward lean of the trunk, spread over the two spine joints.
    pub trunk_lean: f64,
    /// Forward pitch of the head on the neck.
    pub head_pitch: f64,
    /// Clavicles dropped (positive) or raised (negative).
    pub shoulder_drop: f64,
    /// Side-to-side pelvis sway.
    pub sway: f64,
    /// Arms held away from the body.
    pub arm_abduction: f64,
}

impl GaitStyle {
    pub fn neutral_walk() -> GaitStyle {
        GaitStyle {
            cycle_seconds: 1.1,
            duty: 0.62,
            hip_swing: 22.0,
            foot_lift: 12.0,
            bounce: 1.5,
            arm_swing: 18.0,
            elbow: 15.0,
            trunk_lean: 2.0,
            head_pitch: 0.0,
            shoulder_drop: 0.0,
            sway: 2.0,
            arm_abduction: 6.0,
        }
    }

    /// Slower, trunk forward, head down, smaller arm swing.
    pub fn tired_walk() -> GaitStyle {
        GaitStyle {
            cycle_seconds: 1.45,
            hip_swing: 16.0,
            foot_lift: 8.0,
            bounce: 0.8,
            arm_swing: 7.0,
            elbow: 8.0,
            trunk_lean: 18.0,
            head_pitch: 14.0,
            shoulder_drop: 8.0,
            sway: 3.5,
            ..GaitStyle::neutral_walk()
        }
    }

    /// Quicker, bouncing, large arm swing, upright.
    pub fn happy_walk() -> GaitStyle {
        GaitStyle {
            cycle_seconds: 0.9,
            hip_swing: 26.0,
            foot_lift: 16.0,
            bounce: 3.5,
            arm_swing: 38.0,
            elbow: 45.0,
            trunk_lean: -2.0,
            head_pitch: -6.0,
            shoulder_drop: -4.0,
            ..GaitStyle::neutral_walk()
        }
    }

    /// Chest out, leaning back, chin up, measured stride.
    pub fn proud_walk() -> GaitStyle {
        GaitStyle {
            cycle_seconds: 1.2,
            hip_swing: 25.0,
            arm_swing: 22.0,
            trunk_lean: -8.0,
            head_pitch: -10.0,
            shoulder_drop: -6.0,
            arm_abduction: 10.0,
            ..GaitStyle::neutral_walk()
        }
    }

    /// Slow, short steps, head hanging, arms limp.
    pub fn sad_walk() -> GaitStyle {
        GaitStyle {
            cycle_seconds: 1.55,
            hip_swing: 14.0,
            foot_lift: 6.0,
            bounce: 0.6,
            arm_swing: 4.0,
            elbow: 5.0,
            trunk_lean: 10.0,
            head_pitch: 26.0,
            shoulder_drop: 10.0,
            arm_abduction: 3.0,
            ..GaitStyle::neutral_walk()
        }
    }

    pub fn neutral_run() -> GaitStyle {
        GaitStyle {
            cycle_seconds: 0.7,
            duty: 0.36,
            hip_swing: 34.0,
            foot_lift: 30.0,
            bounce: -4.0,
            arm_swing: 32.0,
            elbow: 85.0,
            trunk_lean: 8.0,
            head_pitch: -4.0,
            shoulder_drop: 0.0,
            sway: 1.5,
            arm_abduction: 10.0,
        }
    }

    /// This style with only the trunk leaned `degrees` further forward: the known answer for
    /// tests of style transfer.
    pub fn with_extra_lean(&self, degrees: f64) -> GaitStyle {
        GaitStyle {
            trunk_lean: self.trunk_lean + degrees,
            ..self.clone()
        }
    }
}

fn rx(deg: f64) -> DQuat {
    DQuat::from_rotation_x(deg.to_radians())
}

fn rz(deg: f64) -> DQuat {
    DQuat::from_rotation_z(deg.to_radians())
}

fn ry(deg: f64) -> DQuat {
    DQuat::from_rotation_y(deg.to_radians())
}

/// Indices of the joints the generator drives.
struct Rig {
    hips: usize,
    spine: [usize; 2],
    neck: usize,
    head: usize,
    clavicle: [usize; 2],
    arm: [usize; 2],
    forearm: [usize; 2],
    thigh: [usize; 2],
    shin: [usize; 2],
    foot: [usize; 2],
    toe: [usize; 2],
}

impl Rig {
    fn of(skeleton: &Skeleton) -> Rig {
        let f = |n: &str| {
            skeleton
                .find(n)
                .unwrap_or_else(|| panic!("synth needs the humanoid skeleton (no joint {n})"))
        };
        Rig {
            hips: f("Hips"),
            spine: [f("Spine"), f("Spine1")],
            neck: f("Neck"),
            head: f("Head"),
            clavicle: [f("LeftShoulder"), f("RightShoulder")],
            arm: [f("LeftArm"), f("RightArm")],
            forearm: [f("LeftForeArm"), f("RightForeArm")],
            thigh: [f("LeftUpLeg"), f("RightUpLeg")],
            shin: [f("LeftLeg"), f("RightLeg")],
            foot: [f("LeftFoot"), f("RightFoot")],
            toe: [f("LeftToeBase"), f("RightToeBase")],
        }
    }
}

/// Local rotations of the upper body at cycle phase `phase` (0 = left heel strike), and the
/// pelvis rotation; the legs are left for [`leg_ik`].
fn upper_body_pose(rig: &Rig, style: &GaitStyle, phase: f64, rotations: &mut [DQuat]) {
    rotations.fill(DQuat::IDENTITY);
    let lean = style.trunk_lean;
    // The pelvis turns with the legs and pitches with a quarter of the lean.
    let yaw = 4.0 * (TAU * phase).cos();
    rotations[rig.hips] = ry(yaw) * rx(0.25 * lean);
    for s in &rig.spine {
        rotations[*s] = rx(0.375 * lean) * ry(-0.5 * yaw);
    }
    rotations[rig.neck] = rx(0.5 * style.head_pitch);
    rotations[rig.head] = rx(0.5 * style.head_pitch);
    for side in 0..2 {
        let sign = if side == 0 { 1.0 } else { -1.0 };
        let p = (phase + 0.5 * side as f64).fract();
        // Arms swing against the legs: the left arm is furthest forward at right heel strike.
        let swing = -style.arm_swing * (TAU * p).cos();
        rotations[rig.clavicle[side]] = rz(-sign * style.shoulder_drop);
        rotations[rig.arm[side]] = rx(-swing) * rz(sign * style.arm_abduction);
        let elbow = style.elbow + 0.3 * style.arm_swing * (0.5 - 0.5 * (TAU * p).cos());
        rotations[rig.forearm[side]] = rx(-elbow);
    }
}

/// Analytic two-bone leg: the thigh rotation (in the pelvis's frame) and knee flexion that put
/// the ankle at `target`, given relative to the hip joint in the pelvis's frame, for a leg
/// hanging along -Y at rest with the knee bending backwards. Out-of-reach targets are
/// approached as closely as the leg allows.
fn leg_ik(target: DVec3, thigh: f64, shin: f64) -> (DQuat, f64) {
    let reach = (thigh + shin) * 0.9999;
    let shortest = (thigh - shin).abs() + 1e-6;
    let d = target.length().clamp(shortest, reach);
    let cos_inner = ((thigh * thigh + shin * shin - d * d) / (2.0 * thigh * shin)).clamp(-1.0, 1.0);
    let knee = PI - cos_inner.acos();
    let bent = DVec3::new(0.0, -thigh - shin * knee.cos(), -shin * knee.sin());
    let direction = if target.length() > 1e-9 {
        target.normalize()
    } else {
        DVec3::NEG_Y
    };
    (DQuat::from_rotation_arc(bent.normalize(), direction), knee)
}

/// `cycles` gait cycles at `fps` on [`humanoid`] (or any skeleton with its joint names),
/// travelling along +Z from near the origin.
///
/// The pelvis moves forward at the speed the step length and stance time imply, bobbing by
/// [`GaitStyle::bounce`]; each foot is planted flat for the stance share of its cycle and
/// swings in an arc to its next footprint; two-bone IK sets hips and knees. So contacts are
/// exact: a planted ankle does not move.
///
/// # Panics
/// If the skeleton lacks one of the humanoid's joint names, or `fps` or `cycles` is not
/// positive.
pub fn gait(skeleton: &Skeleton, style: &GaitStyle, cycles: f64, fps: f64) -> Clip {
    assert!(fps > 0.0 && cycles > 0.0, "fps and cycles must be positive");
    let rig = Rig::of(skeleton);
    let n = skeleton.joint_count();
    let offsets = skeleton.offsets();
    let thigh = offsets[rig.shin[0]].length();
    let shin = offsets[rig.foot[0]].length();
    let leg = thigh + shin;
    let frames = (cycles * style.cycle_seconds * fps).round() as usize + 1;
    let dt = 1.0 / fps;
    let period = style.cycle_seconds;
    let half_step = 0.9 * leg * style.hip_swing.to_radians().sin();
    let speed = 2.0 * half_step / (style.duty * period);
    // The highest hip that still reaches a footprint half a step away, a little bent.
    let top_hip = ANKLE_HEIGHT + ((0.985 * leg).powi(2) - half_step * half_step).sqrt();
    let hip_below_pelvis = -offsets[rig.thigh[0]].y;
    let mut translations = Vec::with_capacity(frames * n);
    let mut rotations = Vec::with_capacity(frames * n);
    let mut local_r = vec![DQuat::IDENTITY; n];
    for f in 0..frames {
        let t = f as f64 * dt;
        let phase = (t / period).fract();
        upper_body_pose(&rig, style, phase, &mut local_r);
        let pelvis_z = |time: f64| speed * time;
        let bob = style.bounce * (2.0 * TAU * (phase - 0.5 * style.duty)).cos();
        let pelvis = DVec3::new(
            style.sway * (TAU * phase).sin(),
            top_hip + hip_below_pelvis - style.bounce.abs() + bob,
            pelvis_z(t),
        );
        let pelvis_rotation = local_r[rig.hips];
        for side in 0..2 {
            let p = (phase + 0.5 * side as f64).fract();
            let strike = t - p * period;
            let plant_z = pelvis_z(strike) + half_step;
            let x = offsets[rig.thigh[side]].x;
            let (ankle, pitch) = if p < style.duty {
                (DVec3::new(x, ANKLE_HEIGHT, plant_z), 0.0)
            } else {
                let s = (p - style.duty) / (1.0 - style.duty);
                let z = plant_z + speed * period * smoothstep(s);
                let y = ANKLE_HEIGHT + style.foot_lift * (PI * s).sin();
                (DVec3::new(x, y, z), 15.0 * (PI * s).sin())
            };
            let hip = pelvis + pelvis_rotation * offsets[rig.thigh[side]];
            let target = pelvis_rotation.inverse() * (ankle - hip);
            let (thigh_rotation, knee) = leg_ik(target, thigh, shin);
            local_r[rig.thigh[side]] = thigh_rotation;
            local_r[rig.shin[side]] = DQuat::from_rotation_x(knee);
            let shin_global = pelvis_rotation * thigh_rotation * local_r[rig.shin[side]];
            local_r[rig.foot[side]] = shin_global.inverse() * rx(pitch);
        }
        let mut local_t = offsets.to_vec();
        local_t[rig.hips] = pelvis;
        translations.extend(local_t);
        rotations.extend_from_slice(&local_r);
    }
    Clip::new(dt, n, translations, rotations).expect("generated arrays are whole frames")
}

/// Height of the sole under the ankle or under the toe joint, whichever is lower.
fn sole_height(rig: &Rig, positions: &[DVec3], side: usize) -> f64 {
    (positions[rig.foot[side]].y - ANKLE_HEIGHT).min(positions[rig.toe[side]].y - TOE_HEIGHT)
}

/// `clip` played backwards: from a forward walk, a backward walk with the same contacts.
pub fn reversed(clip: &Clip) -> Clip {
    let n = clip.joint_count();
    let frames = clip.frame_count();
    let mut t = Vec::with_capacity(frames * n);
    let mut q = Vec::with_capacity(frames * n);
    for f in (0..frames).rev() {
        t.extend_from_slice(clip.local_translations(f));
        q.extend_from_slice(clip.local_rotations(f));
    }
    Clip::new(clip.frame_time(), n, t, q).expect("same frames, reordered")
}

/// Which punch [`punch`] makes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PunchKind {
    /// The hand driven straight forward at shoulder height.
    Straight,
    /// The same line with a wind-up, a trunk twist and a longer reach.
    Strong,
    /// The hand driven upward from the waist.
    Uppercut,
}

/// Which side of the body strikes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

impl Side {
    /// The index of the side in the generator's and the roles' pairs (0 left, 1 right).
    fn index(self) -> usize {
        match self {
            Side::Left => 0,
            Side::Right => 1,
        }
    }

    /// The sign that mirrors a turn about Y or Z for this side: the generator's right-side
    /// angles are its reference, and on this skeleton (symmetric about x = 0, every joint's
    /// axes along the world's at rest) a mirror keeps turns about X and negates the others.
    fn sign(self) -> f64 {
        match self {
            Side::Left => -1.0,
            Side::Right => 1.0,
        }
    }
}

/// The smooth weights of a strike over normalised time `t`: the guard (raised from the start
/// by `onset`, lowered after `release`) and the strike itself (from `onset` to `peak_at`, held,
/// retracted over 0.2 after `release`).
fn strike_weights(t: f64, onset: f64, peak_at: f64, release: f64) -> (f64, f64) {
    let guard = smoothstep(t / onset) * (1.0 - smoothstep((t - release) / (1.0 - release - 0.1)));
    let strike =
        smoothstep((t - onset) / (peak_at - onset)) * (1.0 - smoothstep((t - release) / 0.2));
    (guard, strike)
}

/// Lowers the pelvis of every frame by whatever the knee bend lifted the soles of `feet`
/// (the planted ones) off the ground.
fn plant(skeleton: &Skeleton, rig: &Rig, clip: &mut Clip, feet: &[usize]) {
    let n = skeleton.joint_count();
    let mut gp = vec![DVec3::ZERO; n];
    let mut gr = vec![DQuat::IDENTITY; n];
    for f in 0..clip.frame_count() {
        let (t, q) = clip.frame_mut(f);
        forward_frame(skeleton, t, q, &mut gp, &mut gr);
        let sole = feet
            .iter()
            .map(|&s| sole_height(rig, &gp, s))
            .fold(f64::INFINITY, f64::min);
        t[rig.hips].y -= sole;
    }
}

/// A right-hand punch from a guard stance: rest → onset → peak → release → rest, 2 s at `fps`.
///
/// # Panics
/// If the skeleton lacks one of the humanoid's joint names or `fps` is not positive.
pub fn punch(skeleton: &Skeleton, kind: PunchKind, fps: f64) -> Clip {
    punch_with(skeleton, kind, Side::Right, fps)
}

/// A punch with the hand of `side`: the left one is the right one's exact mirror image.
///
/// # Panics
/// As [`punch`].
pub fn punch_with(skeleton: &Skeleton, kind: PunchKind, side: Side, fps: f64) -> Clip {
    assert!(fps > 0.0, "fps must be positive");
    let rig = Rig::of(skeleton);
    let n = skeleton.joint_count();
    let frames = (2.0 * fps).round() as usize + 1;
    // (shoulder flexion, shoulder abduction, elbow, trunk twist bringing the striking
    // shoulder forward) at the guard and at the peak, and the peak's share of the clip.
    let (guard, peak, peak_at) = match kind {
        PunchKind::Straight => ([40.0, 10.0, 110.0, 0.0], [85.0, 8.0, 5.0, 10.0], 0.45),
        PunchKind::Strong => ([30.0, 14.0, 120.0, -12.0], [92.0, 6.0, 0.0, 28.0], 0.5),
        PunchKind::Uppercut => ([30.0, 10.0, 110.0, 0.0], [105.0, 5.0, 95.0, 15.0], 0.45),
    };
    let (hit, hold) = (side.index(), 1 - side.index());
    let sign = side.sign();
    let onset = 0.25;
    let release = peak_at + 0.2;
    let mut translations = Vec::with_capacity(frames * n);
    let mut rotations = Vec::with_capacity(frames * n);
    for f in 0..frames {
        let t = f as f64 / (frames - 1) as f64;
        // Raise the guard, strike, hold briefly, return.
        let (w_guard, w_strike) = strike_weights(t, onset, peak_at, release);
        let mix = |k: usize| guard[k] * w_guard + (peak[k] - guard[k]) * w_strike;
        let mut r = vec![DQuat::IDENTITY; n];
        r[rig.arm[hit]] = rx(-mix(0)) * rz(-sign * mix(1));
        r[rig.forearm[hit]] = rx(-mix(2));
        // The other arm holds a guard throughout.
        let up = smoothstep(t / onset) * (1.0 - smoothstep((t - 0.8) / 0.2));
        r[rig.arm[hold]] = rx(-40.0 * up) * rz(sign * 10.0);
        r[rig.forearm[hold]] = rx(-110.0 * up);
        for leg in 0..2 {
            r[rig.shin[leg]] = rx(6.0 * w_guard);
            r[rig.thigh[leg]] = rx(-3.0 * w_guard);
            r[rig.foot[leg]] = rx(-3.0 * w_guard);
        }
        // The twist is in the spine so that the planted feet stay put.
        r[rig.spine[0]] = ry(sign * 0.6 * mix(3)) * rx(4.0 * w_strike);
        r[rig.spine[1]] = ry(sign * 0.4 * mix(3));
        translations.extend_from_slice(skeleton.offsets());
        rotations.extend(r);
    }
    let mut clip = Clip::new(1.0 / fps, n, translations, rotations).expect("whole frames");
    plant(skeleton, &rig, &mut clip, &[0, 1]);
    clip
}

/// Which kick [`kick`] makes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KickKind {
    /// A front kick: the knee chambered, the leg snapped out forward at hip height.
    Front,
    /// The kick's counterpart of [`PunchKind::Strong`]: a deeper wind-up (the thigh lower,
    /// the knee more bent), a trunk leaning back into it, and a higher, fully straight leg.
    Strong,
}

/// A front kick with the foot of `side`, standing on the other: rest → onset → peak →
/// release → rest, 2 s at `fps`, timed as [`punch`] is. The arms keep a low guard, small
/// enough that the kicking foot is what moves most.
///
/// # Panics
/// If the skeleton lacks one of the humanoid's joint names or `fps` is not positive.
pub fn kick(skeleton: &Skeleton, kind: KickKind, side: Side, fps: f64) -> Clip {
    assert!(fps > 0.0, "fps must be positive");
    let rig = Rig::of(skeleton);
    let n = skeleton.joint_count();
    let frames = (2.0 * fps).round() as usize + 1;
    // (hip flexion, hip abduction, knee, trunk lean back) chambered and at the peak, and the
    // peak's share of the clip: the same shape as the punches' table.
    let (chamber, peak, peak_at) = match kind {
        KickKind::Front => ([70.0, 4.0, 100.0, 0.0], [80.0, 3.0, 5.0, 6.0], 0.45),
        KickKind::Strong => ([60.0, 6.0, 110.0, -4.0], [88.0, 2.0, 0.0, 14.0], 0.5),
    };
    let (hit, stand) = (side.index(), 1 - side.index());
    let sign = side.sign();
    let onset = 0.25;
    let release = peak_at + 0.2;
    let mut translations = Vec::with_capacity(frames * n);
    let mut rotations = Vec::with_capacity(frames * n);
    for f in 0..frames {
        let t = f as f64 / (frames - 1) as f64;
        let (w_chamber, w_strike) = strike_weights(t, onset, peak_at, release);
        let mix = |k: usize| chamber[k] * w_chamber + (peak[k] - chamber[k]) * w_strike;
        let mut r = vec![DQuat::IDENTITY; n];
        // The knee bends backwards, the opposite way to an elbow.
        r[rig.thigh[hit]] = rx(-mix(0)) * rz(sign * mix(1));
        r[rig.shin[hit]] = rx(mix(2));
        r[rig.foot[hit]] = rx(25.0 * w_strike);
        r[rig.shin[stand]] = rx(8.0 * w_chamber);
        r[rig.thigh[stand]] = rx(-4.0 * w_chamber);
        r[rig.foot[stand]] = rx(-4.0 * w_chamber);
        let up = smoothstep(t / onset) * (1.0 - smoothstep((t - 0.8) / 0.2));
        for arm in 0..2 {
            let s = if arm == 0 { 1.0 } else { -1.0 };
            r[rig.arm[arm]] = rx(-15.0 * up) * rz(s * 12.0 * up);
            r[rig.forearm[arm]] = rx(-45.0 * up);
        }
        // The trunk leans back against the kick, in the spine so that the stance foot stays.
        r[rig.spine[0]] = rx(-0.6 * mix(3));
        r[rig.spine[1]] = rx(-0.4 * mix(3));
        translations.extend_from_slice(skeleton.offsets());
        rotations.extend(r);
    }
    let mut clip = Clip::new(1.0 / fps, n, translations, rotations).expect("whole frames");
    plant(skeleton, &rig, &mut clip, &[stand]);
    clip
}

/// Every sample motion in `data/`, by file stem: neutral, tired, happy, proud and sad walks,
/// a neutral run, a backward walk, a trunk-lean-only walk (the known-answer style), the three
/// right-hand punches, the straight and strong punches with the left hand (the right ones'
/// mirror images), and right-foot front and strong kicks. All at 30 fps on [`humanoid`].
pub fn samples() -> Vec<(&'static str, Clip)> {
    let skeleton = humanoid();
    let fps = 30.0;
    let walk = |style: GaitStyle| gait(&skeleton, &style, 3.0, fps);
    vec![
        ("walk_neutral", walk(GaitStyle::neutral_walk())),
        ("walk_tired", walk(GaitStyle::tired_walk())),
        ("walk_happy", walk(GaitStyle::happy_walk())),
        ("walk_proud", walk(GaitStyle::proud_walk())),
        ("walk_sad", walk(GaitStyle::sad_walk())),
        (
            "walk_lean15",
            walk(GaitStyle::neutral_walk().with_extra_lean(15.0)),
        ),
        (
            "run_neutral",
            gait(&skeleton, &GaitStyle::neutral_run(), 3.0, fps),
        ),
        (
            "walkback_neutral",
            reversed(&walk(GaitStyle::neutral_walk())),
        ),
        ("punch_straight", punch(&skeleton, PunchKind::Straight, fps)),
        ("punch_strong", punch(&skeleton, PunchKind::Strong, fps)),
        ("punch_uppercut", punch(&skeleton, PunchKind::Uppercut, fps)),
        (
            "punch_left_straight",
            punch_with(&skeleton, PunchKind::Straight, Side::Left, fps),
        ),
        (
            "punch_left_strong",
            punch_with(&skeleton, PunchKind::Strong, Side::Left, fps),
        ),
        (
            "kick_front",
            kick(&skeleton, KickKind::Front, Side::Right, fps),
        ),
        (
            "kick_strong",
            kick(&skeleton, KickKind::Strong, Side::Right, fps),
        ),
    ]
}
