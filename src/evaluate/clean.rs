//! Clean-motion measures: does a styled output move as cleanly as its input?
//!
//! Each compares the output with the input it was made from, on the same skeleton, from world
//! joint positions; all lengths are in leg lengths and all times in seconds, so 30 and 120 fps
//! clips and large and small bodies read alike.
//!
//! - **Acceleration** ([`p99_acceleration`]): the 99th percentile over frames and joints of
//!   the second difference of world joint positions, over leg length and frame time². A pop
//!   or jitter raises it far above the input's; a style changes it little (the actor's own
//!   styled takes are 0.7–1.1× their neutral take's).
//! - **Peak acceleration** ([`peak_acceleration`]): the largest of those, the single worst
//!   joint and frame: a one-frame pop that the percentile averages away.
//! - **Below the ground** ([`deepest_below_ground`]): how far the output's lowest ankle or toe
//!   point goes under the input's ground (each point's planted height in the input).
//! - **Stance hover** ([`stance_hover`]): the share of the input's stance frames in which the
//!   output's foot is more than [`HOVER`] leg lengths above the ground.
//! - **New sliding** ([`stance_sliding`]): the share of the input's stance frames in which the
//!   output's foot slides (its part on the ground moves faster than [`SLIDING_SPEED`]) while
//!   the input's, at the same moment, does not. The output's own contact detection would
//!   count a foot rolling onto its heel a few frames earlier as sliding stance; held to the
//!   input's stance, only sliding the style added is counted.

use crate::body::analysis::Analysis;
use crate::body::contacts::mean_leg_length;
use crate::body::measure::percentile;
use crate::body::roles::Roles;
use crate::motion::kinematics::ClipPoses;
use crate::motion::skeleton::Skeleton;

/// A stance foot further above its ground than this share of leg length hovers.
pub const HOVER: f64 = 0.02;

/// A foot on the ground moving horizontally faster than this many leg lengths per second
/// slides (as [`crate::evaluate::foot_sliding`] counts it).
pub const SLIDING_SPEED: f64 = 0.1;

/// Joint acceleration magnitudes over `poses`, in leg lengths per second², for every joint
/// of every frame that has both neighbours.
fn accelerations(poses: &ClipPoses, frame_time: f64, leg_length: f64) -> Vec<f64> {
    let n = poses.frame_count();
    if n < 3 {
        return Vec::new();
    }
    let scale = 1.0 / (leg_length * frame_time * frame_time);
    let mut values = Vec::with_capacity((n - 2) * poses.joint_count());
    for f in 1..n - 1 {
        let (a, b, c) = (
            poses.global_positions(f - 1),
            poses.global_positions(f),
            poses.global_positions(f + 1),
        );
        for j in 0..poses.joint_count() {
            values.push((a[j] - 2.0 * b[j] + c[j]).length() * scale);
        }
    }
    values
}

/// The 99th percentile of joint acceleration magnitudes over `poses`, in leg lengths per
/// second², over every joint and every frame that has both neighbours.
pub fn p99_acceleration(poses: &ClipPoses, frame_time: f64, leg_length: f64) -> f64 {
    let mut values = accelerations(poses, frame_time, leg_length);
    if values.is_empty() {
        return 0.0;
    }
    percentile(&mut values, 0.99)
}

/// The largest joint acceleration over `poses`, as [`p99_acceleration`]: the one worst
/// frame, which the 99th percentile does not see (a pop of one joint in one frame of a
/// 100-frame clip of 25 joints is one value in 2,500).
pub fn peak_acceleration(poses: &ClipPoses, frame_time: f64, leg_length: f64) -> f64 {
    accelerations(poses, frame_time, leg_length)
        .into_iter()
        .fold(0.0, f64::max)
}

/// The points of a foot that touch the ground: the ankle, and the toe when there is one.
fn foot_points(roles: &Roles, side: usize) -> Vec<usize> {
    let leg = &roles.legs[side];
    std::iter::once(leg.foot).chain(leg.toe).collect()
}

/// The planted height of joint `j` in `a`: its 5th percentile over the clip.
pub fn planted_height(a: &Analysis, j: usize) -> f64 {
    let mut ys: Vec<f64> = (0..a.poses.frame_count())
        .map(|f| a.poses.global_positions(f)[j].y)
        .collect();
    percentile(&mut ys, 0.05)
}

/// The ground under each foot point of the input: `(joint, planted height)` per side.
pub fn ground(input: &Analysis, roles: &Roles) -> [Vec<(usize, f64)>; 2] {
    std::array::from_fn(|side| {
        foot_points(roles, side)
            .into_iter()
            .map(|j| (j, planted_height(input, j)))
            .collect()
    })
}

/// The deepest any foot point of `output` goes below the input's ground, in leg lengths
/// (0 when none does).
pub fn deepest_below_ground(
    skeleton: &Skeleton,
    roles: &Roles,
    input: &Analysis,
    output: &ClipPoses,
) -> f64 {
    let leg = mean_leg_length(skeleton, roles);
    let ground = ground(input, roles);
    let mut deepest: f64 = 0.0;
    for f in 0..output.frame_count() {
        let gp = output.global_positions(f);
        for &(j, floor) in ground.iter().flatten() {
            deepest = deepest.max((floor - gp[j].y) / leg);
        }
    }
    deepest
}

/// The share of the input's stance frames (by foot) in which the output's foot hovers more
/// than [`HOVER`] leg lengths above the ground: its lowest point, each point measured above
/// its own planted height. `source_times[f]` is the input frame (fractional, in `input`'s
/// clip) that output frame `f` was made from.
pub fn stance_hover(
    skeleton: &Skeleton,
    roles: &Roles,
    input: &Analysis,
    output: &ClipPoses,
    source_times: &[f64],
) -> f64 {
    let leg = mean_leg_length(skeleton, roles);
    let ground = ground(input, roles);
    let n_in = input.contacts.frame_count();
    let (mut stance, mut hovering) = (0usize, 0usize);
    for (f, &time) in source_times.iter().enumerate().take(output.frame_count()) {
        let i = (time.round().max(0.0) as usize).min(n_in.saturating_sub(1));
        let gp = output.global_positions(f);
        for (side, points) in ground.iter().enumerate() {
            if !input.contacts.feet[side][i] {
                continue;
            }
            stance += 1;
            let lowest = points
                .iter()
                .map(|&(j, floor)| gp[j].y - floor)
                .fold(f64::INFINITY, f64::min);
            if lowest > HOVER * leg {
                hovering += 1;
            }
        }
    }
    if stance == 0 {
        0.0
    } else {
        hovering as f64 / stance as f64
    }
}

/// The share of the input's stance frames (by foot, both ends of a frame step in stance) in
/// which the output's foot slides while the input's does not: its part on the ground (the
/// lower of ankle and toe above their planted heights) moves horizontally faster than
/// [`SLIDING_SPEED`] leg lengths per second of output time, while the input's, over the
/// input frame step the output was made from and played at the output's pace (its
/// displacement over the input time the output step covers, per output second), moves
/// slower. `source_times` as for
/// [`stance_hover`]; `output_frame_time` is the output's frame time in seconds.
pub fn stance_sliding(
    skeleton: &Skeleton,
    roles: &Roles,
    input: &Analysis,
    output: &ClipPoses,
    output_frame_time: f64,
    source_times: &[f64],
) -> f64 {
    let limit = SLIDING_SPEED * mean_leg_length(skeleton, roles);
    let ground = ground(input, roles);
    let n_in = input.contacts.frame_count().min(input.poses.frame_count());
    if n_in < 2 || output_frame_time <= 0.0 {
        return 0.0;
    }
    // The foot point lowest above its own ground in a pose.
    let on_ground = |points: &[(usize, f64)], gp: &[glam::DVec3]| {
        points
            .iter()
            .min_by(|a, b| (gp[a.0].y - a.1).total_cmp(&(gp[b.0].y - b.1)))
            .map(|&(j, _)| j)
    };
    let horizontal = |d: glam::DVec3| glam::DVec3::new(d.x, 0.0, d.z).length();
    let (mut stance, mut sliding) = (0usize, 0usize);
    let frames = output.frame_count().min(source_times.len());
    for f in 1..frames {
        let index = |t: f64| (t.round().max(0.0) as usize).min(n_in - 1);
        let (i0, i1) = (index(source_times[f - 1]), index(source_times[f]));
        let (a, b) = (output.global_positions(f - 1), output.global_positions(f));
        for (side, points) in ground.iter().enumerate() {
            let feet = &input.contacts.feet[side];
            if !(feet[i0] && feet[i1]) {
                continue;
            }
            let Some(j) = on_ground(points, b) else {
                continue;
            };
            stance += 1;
            let out_speed = horizontal(b[j] - a[j]) / output_frame_time;
            // The input's frame step around the middle of the input times this output step
            // was made from.
            let middle = 0.5 * (source_times[f - 1] + source_times[f]);
            let t0 = (middle.floor().max(0.0) as usize).min(n_in - 2);
            let (ia, ib) = (
                input.poses.global_positions(t0),
                input.poses.global_positions(t0 + 1),
            );
            // The input's foot over the same step, at the output's pace: over the input
            // time this output step covers, per second of output time. A style that speeds
            // the motion up plays the input's own slow creep of a planted foot faster, which
            // is the input's creep, not sliding the style added.
            // A loop's source times go round at its seam: there the step is its
            // neighbours'.
            let step = |g: usize| source_times[g] - source_times[g - 1];
            let covered = [f, f + 1, f - 1]
                .into_iter()
                .filter(|&g| g >= 1 && g < frames)
                .map(step)
                .find(|&d| d >= 0.0)
                .unwrap_or(1.0);
            let in_speed = on_ground(points, ib)
                .map(|k| horizontal(ib[k] - ia[k]) * covered / output_frame_time)
                .unwrap_or(0.0);
            if out_speed > limit && in_speed <= limit {
                sliding += 1;
            }
        }
    }
    if stance == 0 {
        0.0
    } else {
        sliding as f64 / stance as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_99th_percentile_of_nothing_is_zero_and_of_one_value_that_value() {
        assert_eq!(percentile(&mut [], 0.99), 0.0);
        assert_eq!(percentile(&mut [3.0], 0.99), 3.0);
        let mut v: Vec<f64> = (0..101).map(f64::from).collect();
        v.reverse();
        assert_eq!(percentile(&mut v, 0.99), 99.0);
    }

    #[test]
    fn a_one_frame_pop_is_the_peak_and_not_the_99th_percentile() {
        use crate::motion::kinematics::forward_clip;
        use crate::motion::skeleton::{Clip, JointSpec};
        use glam::{DQuat, DVec3};
        let skeleton = Skeleton::new(vec![JointSpec {
            name: "root".into(),
            parent: None,
            offset: DVec3::ZERO,
            channels: Vec::new(),
            end_site: None,
        }])
        .unwrap();
        // A steady glide of 1000 frames, one of them 3 cm off its path.
        let (frames, dt) = (1000, 0.01);
        let t: Vec<DVec3> = (0..frames)
            .map(|f| DVec3::new(f as f64, 0.0, if f == 500 { 0.03 } else { 0.0 }))
            .collect();
        let clip = Clip::new(dt, 1, t, vec![DQuat::IDENTITY; frames]).unwrap();
        let poses = forward_clip(&skeleton, &clip);
        let leg = 0.9;
        // The pop's three second differences are 0.03, 0.06 and 0.03: 3 of 998 values.
        assert!(p99_acceleration(&poses, dt, leg) < 1e-9);
        let peak = peak_acceleration(&poses, dt, leg);
        assert!((peak - 0.06 / (leg * dt * dt)).abs() < 1e-6, "{peak}");
    }

    /// A steady drift of the whole body over the ground: `speed` leg lengths per second
    /// added to the root's translation, frame by frame.
    fn drifted(
        clip: &crate::motion::skeleton::Clip,
        speed: f64,
        leg: f64,
    ) -> crate::motion::skeleton::Clip {
        let joints = clip.joint_count();
        let mut t = clip.all_local_translations().to_vec();
        for (f, frame) in t.chunks_exact_mut(joints).enumerate() {
            frame[0].x += speed * leg * clip.frame_time() * f as f64;
        }
        crate::motion::skeleton::Clip::new(
            clip.frame_time(),
            joints,
            t,
            clip.all_local_rotations().to_vec(),
        )
        .unwrap()
    }

    #[test]
    fn only_sliding_the_input_does_not_do_counts_as_new_and_at_any_frame_rate() {
        use crate::body::analysis::AnalysedMotion;
        use crate::motion::kinematics::forward_clip;
        use crate::synth::{GaitStyle, gait, humanoid};
        for fps in [30.0, 120.0] {
            let skeleton = humanoid();
            let clip = gait(&skeleton, &GaitStyle::neutral_walk(), 2.0, fps);
            let input = AnalysedMotion::automatic("walk", skeleton, &clip).unwrap();
            let (sk, roles, a) = (&input.skeleton, &input.roles, &input.analysis);
            let leg = mean_leg_length(sk, roles);
            let own: Vec<f64> = (0..clip.frame_count()).map(|f| f as f64).collect();
            let share = |speed: f64| {
                let poses = forward_clip(sk, &drifted(&clip, speed, leg));
                stance_sliding(sk, roles, a, &poses, clip.frame_time(), &own)
            };
            // The input itself adds none; a drift too slow to be sliding adds none but where
            // the input's foot already creeps at nearly the limit (landing, lifting).
            assert_eq!(share(0.0), 0.0, "{fps} fps");
            let slow = share(0.5 * SLIDING_SPEED);
            assert!(slow < 0.05, "{fps} fps: {slow:.3}");
            // A drift past it slides every planted foot, wherever the input's stands still.
            let sliding = share(3.0 * SLIDING_SPEED);
            assert!(sliding > 0.9, "{fps} fps: {sliding:.3}");
        }
    }

    // Regression: a style that speeds the motion up (the musical dash's tempo on the run,
    // 0.78 of its duration) played the input's own slow creep of a planted foot past the
    // limit, and that counted as sliding the style added: 0.125 of the run's stance frames.
    #[test]
    fn the_inputs_own_creep_played_faster_is_not_new_sliding() {
        use crate::body::analysis::AnalysedMotion;
        use crate::motion::kinematics::forward_clip;
        use crate::synth::{GaitStyle, gait, humanoid};
        let skeleton = humanoid();
        let still = gait(&skeleton, &GaitStyle::neutral_walk(), 2.0, 30.0);
        let leg = {
            let a = AnalysedMotion::automatic("walk", skeleton.clone(), &still).unwrap();
            mean_leg_length(&a.skeleton, &a.roles)
        };
        let creeping = drifted(&still, 0.8 * SLIDING_SPEED, leg);
        let faster = 1.4;
        let share = |input_clip: &crate::motion::skeleton::Clip, output_drift: Option<f64>| {
            let input = AnalysedMotion::automatic("walk", skeleton.clone(), input_clip).unwrap();
            let (sk, roles, a) = (&input.skeleton, &input.roles, &input.analysis);
            let output = match output_drift {
                Some(speed) => drifted(input_clip, speed, leg),
                None => input_clip.clone(),
            };
            let poses = forward_clip(sk, &output);
            // Every input frame, played `faster` times as fast.
            let own: Vec<f64> = (0..input_clip.frame_count()).map(|f| f as f64).collect();
            stance_sliding(sk, roles, a, &poses, input_clip.frame_time() / faster, &own)
        };
        // The creep at 0.8 of the limit, played 1.4 times as fast, is at 1.12 of it in the
        // output, as it is in the input at that pace.
        let own_creep = share(&creeping, None);
        assert!(own_creep < 0.05, "{own_creep:.3}");
        // A drift the style adds to a foot that stood still is sliding at any pace.
        let added = share(&still, Some(3.0 * SLIDING_SPEED / faster));
        assert!(added > 0.9, "{added:.3}");
    }
}
