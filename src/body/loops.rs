//! Looping clips: recognising a clip that is one repetition of a loop (a one-cycle neutral
//! walk), and repeating it so that keytimes past its last frame index real frames.

use glam::DVec3;

use crate::body::roles::Roles;
use crate::motion::kinematics::{ClipPoses, forward_clip};
use crate::motion::skeleton::{Clip, Skeleton};

/// The loop period of a clip that is one repetition of a loop, `None` for any other clip.
///
/// A loop's last frame leads back into its first as smoothly as its frames follow each other
/// (period: all `N` frames), or repeats its first pose (period `N − 1`: the last frame *is*
/// the next repetition's first, as in the Bandai neutral loops). Poses are compared relative
/// to the pelvis, so root travel does not matter.
pub fn loop_period(roles: &Roles, poses: &ClipPoses) -> Option<usize> {
    let n = poses.frame_count();
    if n < 8 {
        return None;
    }
    let relative = |f: usize| -> Vec<DVec3> {
        let gp = poses.global_positions(f);
        let c = gp[roles.pelvis];
        gp.iter().map(|p| *p - c).collect()
    };
    let distance = |a: &[DVec3], b: &[DVec3]| -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (*x - *y).length())
            .sum::<f64>()
            / a.len() as f64
    };
    let mut steps: Vec<f64> = (0..n - 1)
        .map(|f| distance(&relative(f), &relative(f + 1)))
        .collect();
    steps.sort_by(f64::total_cmp);
    let typical = steps[steps.len() / 2];
    if typical.is_nan() || typical <= 0.0 {
        return None;
    }
    let wrap = distance(&relative(n - 1), &relative(0));
    if wrap < 0.2 * typical {
        Some(n - 1)
    } else if wrap < 2.5 * typical {
        Some(n)
    } else {
        None
    }
}

/// `clip` looped `times` times with period `period` (frames `0..period` repeated), each
/// repetition's root translations moved on by the travel of one period.
///
/// The travel is the roots' own (one period's worth), corrected horizontally so that the
/// lowest of `anchors` (pass the feet) carries on across the seam where it would have gone:
/// mocap loops are seldom closed exactly, and a planted foot that jumps at every seam would
/// read as a step.
///
/// # Panics
/// If `period` is 0 or more than the clip's frame count.
pub fn unroll(
    skeleton: &Skeleton,
    clip: &Clip,
    period: usize,
    times: usize,
    anchors: &[usize],
) -> Clip {
    unroll_with_poses(
        skeleton,
        clip,
        &forward_clip(skeleton, clip),
        period,
        times,
        anchors,
    )
    .0
}

/// As [`unroll`], given the clip's poses; returns the looped clip and its poses.
///
/// # Panics
/// If `period` is 0 or more than the clip's frame count.
pub fn unroll_with_poses(
    skeleton: &Skeleton,
    clip: &Clip,
    poses: &ClipPoses,
    period: usize,
    times: usize,
    anchors: &[usize],
) -> (Clip, ClipPoses) {
    let n = clip.frame_count();
    assert!(
        period > 0 && period <= n,
        "loop period {period} of a {n}-frame clip"
    );
    let joints = clip.joint_count();
    let roots: Vec<usize> = (0..joints)
        .filter(|&j| skeleton.parents()[j].is_none())
        .collect();
    let mut travel: Vec<DVec3> = roots
        .iter()
        .map(|&r| {
            let first = clip.local_translations(0)[r];
            if period < n {
                // The frame after the period is the next repetition's first.
                clip.local_translations(period)[r] - first
            } else if n >= 2 {
                let last = clip.local_translations(n - 1)[r];
                last - first + (last - clip.local_translations(n - 2)[r])
            } else {
                DVec3::ZERO
            }
        })
        .collect();
    if n >= 2 && !anchors.is_empty() && roots.len() == 1 {
        let at = |f: usize, j: usize| poses.global_positions(f)[j];
        let last = period - 1;
        let lowest = anchors
            .iter()
            .copied()
            .min_by(|&a, &b| at(last, a).y.total_cmp(&at(last, b).y))
            .expect("anchors is not empty");
        let expected = if period < n {
            at(period, lowest)
        } else {
            at(last, lowest) + (at(last, lowest) - at(last.saturating_sub(1), lowest))
        };
        // The root's turn is not corrected, so its travel moves the whole pose rigidly.
        let landed = at(0, lowest) + travel[0];
        let miss = expected - landed;
        travel[0] += DVec3::new(miss.x, 0.0, miss.z);
    }
    let mut t = Vec::with_capacity(period * joints * times);
    let mut q = Vec::with_capacity(period * joints * times);
    for rep in 0..times {
        for f in 0..period {
            let mut frame = clip.local_translations(f).to_vec();
            for (k, &r) in roots.iter().enumerate() {
                frame[r] += travel[k] * rep as f64;
            }
            t.extend(frame);
            q.extend_from_slice(clip.local_rotations(f));
        }
    }
    let tiled = poses.tiled(skeleton, period, times, &travel);
    (
        Clip::new(clip.frame_time(), joints, t, q).expect("repeated whole frames"),
        tiled,
    )
}

/// The joints whose continuity [`unroll`] keeps: ankles and toes.
pub fn foot_anchors(roles: &Roles) -> Vec<usize> {
    roles
        .legs
        .iter()
        .flat_map(|l| std::iter::once(l.foot).chain(l.toe))
        .collect()
}

/// The clip that `keys` index into: `clip` itself, or looped with `period` when the keys run
/// past its end. A looped clip runs one period past the last key: smoothing (the absolute
/// pelvis path, the time plan) and contact detection look a little beyond a frame, and at
/// the clip's end they see only one side, so a cycle ending at the end would not join its
/// own start when a styled loop closes.
pub fn covering_clip(
    skeleton: &Skeleton,
    roles: &Roles,
    clip: &Clip,
    keys: &[usize],
    period: Option<usize>,
) -> Clip {
    let last = keys.last().copied().unwrap_or(0);
    match period {
        Some(p) if last >= clip.frame_count() => {
            unroll(skeleton, clip, p, last / p + 2, &foot_anchors(roles))
        }
        _ => clip.clone(),
    }
}

/// As [`covering_clip`], given the clip's poses; returns the covering clip and its poses.
pub fn covering_clip_with_poses(
    skeleton: &Skeleton,
    roles: &Roles,
    clip: &Clip,
    poses: &ClipPoses,
    keys: &[usize],
    period: Option<usize>,
) -> (Clip, ClipPoses) {
    let last = keys.last().copied().unwrap_or(0);
    match period {
        Some(p) if last >= clip.frame_count() => {
            unroll_with_poses(skeleton, clip, poses, p, last / p + 2, &foot_anchors(roles))
        }
        _ => (clip.clone(), poses.clone()),
    }
}
