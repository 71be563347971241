//! An independent measure of style: body statistics from world joint positions only.
//!
//! The posture signature ([`super::signature`]) lives in the very space the method edits, so a
//! gain there could be the method agreeing with itself. These statistics are computed from
//! world joint positions and the frame time alone — no posture, no joint rotation, no body
//! frame the method uses for its edits beyond the hip and shoulder lines — over the keyed
//! range of a clip (one cycle of locomotion, the whole action otherwise). One point is not a
//! joint: a wrist's turn moves no joint, so each hand carries a marker, one unit out from the
//! wrist towards the hand's far end ([`crate::body::measure::hand_line`]), placed by the hand
//! joint's world rotation (as a marker glued to the back of the hand would be). Without it
//! the measure was blind to the hands' turn, which is about 70 % of what the signature still
//! finds between a styled output and the actor's take.
//!
//! | statistic | what | unit |
//! | --- | --- | --- |
//! | `lean` | mean forward tilt of the hips→shoulders line | degrees |
//! | `sway` | spread of its sideways tilt | degrees |
//! | `head_pitch` | mean forward tilt of the shoulders→head line relative to the trunk | degrees |
//! | `pelvis_height` | mean hip-centre height above the planted ankles | leg lengths |
//! | `bounce` | spread of the hip-centre height | leg lengths |
//! | `arm_swing` | spread of the hands' forward position relative to the shoulders | arm lengths |
//! | `hand_height` | mean hand height relative to the hip centre | leg lengths |
//! | `hand_spread` | mean sideways distance of the hands from the body's middle | leg lengths |
//! | `elbow` | mean elbow angle | degrees |
//! | `wrist` | mean angle at the wrist between the elbow and the hand's marker | degrees |
//! | `hand_pitch` | mean forward tilt of the wrist→marker line from hanging straight down | degrees |
//! | `knee` | mean knee angle | degrees |
//! | `foot_lift` | highest ankle above its planted height, mean of both feet | leg lengths |
//! | `speed` | horizontal hip-centre travel over the range | leg lengths per second |
//! | `cadence` | keyed segments per second | 1/s |
//!
//! Two clips are compared by the root mean square of their differences, each statistic
//! divided by its spread among the clips evaluated together ([`Spreads`]), so that no unit
//! dominates.

use glam::DVec3;
use serde::Serialize;

use crate::body::contacts::{arm_length, mean_leg_length};
use crate::body::measure::percentile;
use crate::body::posture::body_frames;
use crate::body::roles::Roles;
use crate::motion::kinematics::ClipPoses;
use crate::motion::skeleton::Skeleton;

/// How many statistics there are.
pub const STAT_COUNT: usize = 15;

/// The statistics' names, in [`BodyStats::values`] order.
pub const NAMES: [&str; STAT_COUNT] = [
    "lean",
    "sway",
    "head_pitch",
    "pelvis_height",
    "bounce",
    "arm_swing",
    "hand_height",
    "hand_spread",
    "elbow",
    "wrist",
    "hand_pitch",
    "knee",
    "foot_lift",
    "speed",
    "cadence",
];

/// The statistics of one clip (see the module documentation).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BodyStats {
    pub values: [f64; STAT_COUNT],
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn spread(v: &[f64]) -> f64 {
    let m = mean(v);
    mean(&v.iter().map(|x| (x - m) * (x - m)).collect::<Vec<_>>()).sqrt()
}

fn angle_at(a: DVec3, joint: DVec3, b: DVec3) -> f64 {
    (a - joint).angle_between(b - joint).to_degrees()
}

fn horizontal(v: DVec3) -> DVec3 {
    DVec3::new(v.x, 0.0, v.z)
}

/// The statistics of frames `range` of `poses` (clamped to the clip; at least one frame).
pub fn body_stats(
    skeleton: &Skeleton,
    roles: &Roles,
    poses: &ClipPoses,
    frame_time: f64,
    range: std::ops::RangeInclusive<usize>,
    segments: usize,
) -> BodyStats {
    let n = poses.frame_count();
    let last = n.saturating_sub(1);
    let (start, end) = ((*range.start()).min(last), (*range.end()).min(last));
    let (start, end) = (start.min(end), end.max(start));
    let leg = mean_leg_length(skeleton, roles).max(1e-9);
    let arm = (0.5 * (arm_length(skeleton, roles, 0) + arm_length(skeleton, roles, 1))).max(1e-9);
    let mut ankles: Vec<f64> = (start..=end)
        .flat_map(|f| {
            let gp = poses.global_positions(f);
            [gp[roles.legs[0].foot].y, gp[roles.legs[1].foot].y]
        })
        .collect();
    let ankle_floor = percentile(&mut ankles, 0.05);
    let tips = [0, 1].map(|side| crate::body::measure::hand_line(skeleton, roles.arms[side].hand));
    let mut series = Series::default();
    let mut swing: [Vec<f64>; 2] = Default::default();
    let mut lift = [f64::NEG_INFINITY; 2];
    for f in start..=end {
        let gp = poses.global_positions(f);
        let gr = poses.global_rotations(f);
        let frames = body_frames(roles, gp);
        let centre = frames.pelvis_centre;
        let forward = horizontal(frames.pelvis.z_axis)
            .try_normalize()
            .unwrap_or(DVec3::Z);
        let lateral = DVec3::Y.cross(forward);
        let shoulders = 0.5 * (gp[roles.arms[0].upper_arm] + gp[roles.arms[1].upper_arm]);
        let trunk = shoulders - centre;
        series
            .lean
            .push(trunk.dot(forward).atan2(trunk.y).to_degrees());
        series
            .sway
            .push(trunk.dot(lateral).atan2(trunk.y).to_degrees());
        let neck = gp[roles.head] - shoulders;
        let tilt = |v: DVec3| v.dot(forward).atan2(v.y).to_degrees();
        series.head_pitch.push(tilt(neck) - tilt(trunk));
        series.pelvis_height.push((centre.y - ankle_floor) / leg);
        series.pelvis_y.push(centre.y / leg);
        for side in 0..2 {
            let a = &roles.arms[side];
            let (shoulder, elbow, hand) = (gp[a.upper_arm], gp[a.elbow], gp[a.hand]);
            swing[side].push((hand - shoulder).dot(forward) / arm);
            series.hand_height.push((hand.y - centre.y) / leg);
            series
                .hand_spread
                .push((hand - centre).dot(lateral).abs() / leg);
            series.elbow.push(angle_at(shoulder, elbow, hand));
            if let Some(offset) = tips[side] {
                // A point on the hand, where the wrist's turn shows in a position.
                let tip = hand + gr[a.hand] * offset;
                series.wrist.push(angle_at(elbow, hand, tip));
                let pointing = tip - hand;
                series
                    .hand_pitch
                    .push(pointing.dot(forward).atan2(-pointing.y).to_degrees());
            }
            let l = &roles.legs[side];
            series
                .knee
                .push(angle_at(gp[l.thigh], gp[l.knee], gp[l.foot]));
            lift[side] = lift[side].max((gp[l.foot].y - ankle_floor) / leg);
        }
    }
    let seconds = ((end - start).max(1)) as f64 * frame_time;
    let travel = horizontal(
        body_frames(roles, poses.global_positions(end)).pelvis_centre
            - body_frames(roles, poses.global_positions(start)).pelvis_centre,
    )
    .length();
    BodyStats {
        values: [
            mean(&series.lean),
            spread(&series.sway),
            mean(&series.head_pitch),
            mean(&series.pelvis_height),
            spread(&series.pelvis_y),
            0.5 * (spread(&swing[0]) + spread(&swing[1])),
            mean(&series.hand_height),
            mean(&series.hand_spread),
            mean(&series.elbow),
            mean(&series.wrist),
            mean(&series.hand_pitch),
            mean(&series.knee),
            0.5 * (lift[0] + lift[1]),
            travel / leg / seconds,
            segments.max(1) as f64 / seconds,
        ],
    }
}

/// The per-frame values the statistics are taken over.
#[derive(Default)]
struct Series {
    lean: Vec<f64>,
    sway: Vec<f64>,
    head_pitch: Vec<f64>,
    pelvis_height: Vec<f64>,
    pelvis_y: Vec<f64>,
    hand_height: Vec<f64>,
    hand_spread: Vec<f64>,
    elbow: Vec<f64>,
    wrist: Vec<f64>,
    hand_pitch: Vec<f64>,
    knee: Vec<f64>,
}

/// The spread of each statistic among a set of clips: what one unit of difference means.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Spreads {
    pub values: [f64; STAT_COUNT],
}

impl Spreads {
    /// The standard deviation of each statistic over `clips`, with a floor so that a
    /// statistic that does not vary among them cannot dominate.
    pub fn of(clips: &[&BodyStats]) -> Spreads {
        Spreads {
            values: std::array::from_fn(|k| {
                let v: Vec<f64> = clips.iter().map(|c| c.values[k]).collect();
                let sd = spread(&v);
                let scale = mean(&v.iter().map(|x| x.abs()).collect::<Vec<_>>());
                sd.max(1e-3 * scale).max(1e-9)
            }),
        }
    }

    /// The root mean square of the spread-normalised differences of `a` and `b`.
    pub fn distance(&self, a: &BodyStats, b: &BodyStats) -> f64 {
        let sum: f64 = (0..STAT_COUNT)
            .map(|k| ((a.values[k] - b.values[k]) / self.values[k]).powi(2))
            .sum();
        (sum / STAT_COUNT as f64).sqrt()
    }

    /// Of the statistics that an example changes clearly (by more than half a spread from
    /// `base` to `reference`), the share that `input` → `output` changes the same way; `None`
    /// when the example changes none clearly.
    pub fn agreement(
        &self,
        base: &BodyStats,
        reference: &BodyStats,
        input: &BodyStats,
        output: &BodyStats,
    ) -> Option<f64> {
        let (mut clear, mut same) = (0usize, 0usize);
        for k in 0..STAT_COUNT {
            let example = (reference.values[k] - base.values[k]) / self.values[k];
            if example.abs() <= 0.5 {
                continue;
            }
            clear += 1;
            if (output.values[k] - input.values[k]) * example > 0.0 {
                same += 1;
            }
        }
        (clear > 0).then(|| same as f64 / clear as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_stats_are_at_distance_zero_and_a_spread_away_at_one_over_the_root_of_their_count()
    {
        let a = BodyStats {
            values: [1.0; STAT_COUNT],
        };
        let mut b = a.clone();
        let spreads = Spreads::of(&[&a, &b]);
        assert_eq!(spreads.distance(&a, &b), 0.0);
        b.values[3] += spreads.values[3];
        assert!((spreads.distance(&a, &b) - (1.0 / STAT_COUNT as f64).sqrt()).abs() < 1e-12);
    }

    /// The rest pose of `skeleton` (one frame), with `turn` given to joint `turned`.
    fn rest_with(skeleton: &Skeleton, turned: usize, turn: glam::DQuat) -> ClipPoses {
        let mut rotations = vec![glam::DQuat::IDENTITY; skeleton.joint_count()];
        rotations[turned] = turn;
        let clip = crate::motion::skeleton::Clip::new(
            1.0 / 30.0,
            skeleton.joint_count(),
            skeleton.offsets().to_vec(),
            rotations,
        )
        .unwrap();
        crate::motion::kinematics::forward_clip(skeleton, &clip)
    }

    fn value(stats: &BodyStats, name: &str) -> f64 {
        stats.values[NAMES.iter().position(|n| *n == name).unwrap()]
    }

    #[test]
    fn a_hand_bent_at_the_wrist_shows_in_the_wrist_angle_and_the_hand_pitch() {
        let skeleton = crate::synth::humanoid();
        let roles = Roles::find(&skeleton, None).unwrap();
        let hand = roles.arms[0].hand;
        let stats = |turn: glam::DQuat| {
            let poses = rest_with(&skeleton, hand, turn);
            body_stats(&skeleton, &roles, &poses, 1.0 / 30.0, 0..=0, 1)
        };
        // At rest the humanoid's arms and hands hang straight down.
        let straight = stats(glam::DQuat::IDENTITY);
        assert!((value(&straight, "wrist") - 180.0).abs() < 1e-6);
        assert!(value(&straight, "hand_pitch").abs() < 1e-6);
        // The left hand tipped 30° forward: its wrist at 150°, the right's at 180°.
        let tipped = stats(glam::DQuat::from_rotation_x(-30f64.to_radians()));
        assert!((value(&tipped, "wrist") - 165.0).abs() < 1e-6, "{tipped:?}");
        assert!(
            (value(&tipped, "hand_pitch") - 15.0).abs() < 1e-6,
            "{tipped:?}"
        );
        // Turned about the forearm's own line, the hand shows no bend.
        let twisted = stats(glam::DQuat::from_rotation_y(1.0));
        assert!((value(&twisted, "wrist") - 180.0).abs() < 1e-6);
    }

    #[test]
    fn the_hands_marker_is_its_far_end_or_else_the_forearms_line() {
        let skeleton = crate::synth::humanoid();
        let roles = Roles::find(&skeleton, None).unwrap();
        let with_far_end = |offset: glam::DVec3| {
            let mut specs = skeleton.to_joint_specs();
            for spec in &mut specs {
                if spec.name == "LeftHandEnd" {
                    spec.offset = offset;
                    spec.end_site = Some(glam::DVec3::ZERO);
                }
            }
            Skeleton::new(specs).unwrap()
        };
        let wrist_at_rest = |s: &Skeleton| {
            let poses = rest_with(s, roles.arms[0].hand, glam::DQuat::IDENTITY);
            // The mean of both wrists; the right one is straight.
            2.0 * value(
                &body_stats(s, &roles, &poses, 1.0 / 30.0, 0..=0, 1),
                "wrist",
            ) - 180.0
        };
        // The humanoid's hand ends down its forearm's line.
        assert!((wrist_at_rest(&skeleton) - 180.0).abs() < 1e-6);
        // A hand whose far end points across the palm is bent at rest by a quarter turn.
        let across = with_far_end(glam::DVec3::new(5.0, 0.0, 0.0));
        assert!((wrist_at_rest(&across) - 90.0).abs() < 1e-6);
        // A hand ending at the wrist (as the Bandai-Namco walk's do) reads the forearm's line.
        let none = with_far_end(glam::DVec3::ZERO);
        assert!((wrist_at_rest(&none) - 180.0).abs() < 1e-6);
    }

    #[test]
    fn agreement_counts_only_clear_changes() {
        let spreads = Spreads {
            values: [1.0; STAT_COUNT],
        };
        let zero = BodyStats {
            values: [0.0; STAT_COUNT],
        };
        let mut reference = zero.clone();
        reference.values[0] = 2.0;
        reference.values[1] = -3.0;
        reference.values[2] = 0.2;
        let mut output = zero.clone();
        output.values[0] = 0.1;
        output.values[1] = 0.5;
        assert_eq!(
            spreads.agreement(&zero, &reference, &zero, &output),
            Some(0.5)
        );
        assert_eq!(spreads.agreement(&zero, &zero, &zero, &output), None);
    }
}
