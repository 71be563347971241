//! Forward kinematics: local joint transforms → global (model-space) positions and rotations.
//!
//! One forward loop over the flat skeleton: because parents come first, a joint's parent is
//! already final when the joint is reached. Root motion needs no special case: whatever joint
//! carries the travel (`joint_Root` in the Bandai loops, `Hips` in the styled takes) moves its
//! whole subtree.

use glam::{DQuat, DVec3};

use crate::motion::skeleton::{Clip, Skeleton};

thread_local! {
    /// How many times [`forward_clip`] ran on this thread: lets a test show that a command
    /// analyses each motion once.
    static FORWARD_CLIP_CALLS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// How many times [`forward_clip`] has run on the calling thread.
pub fn forward_clip_calls() -> usize {
    FORWARD_CLIP_CALLS.with(std::cell::Cell::get)
}

/// Global joint positions and rotations of every frame of a clip, frame-major.
#[derive(Clone, Debug, PartialEq)]
pub struct ClipPoses {
    joint_count: usize,
    global_positions: Vec<DVec3>,
    global_rotations: Vec<DQuat>,
}

impl ClipPoses {
    pub fn frame_count(&self) -> usize {
        self.global_positions
            .len()
            .checked_div(self.joint_count)
            .unwrap_or(0)
    }

    pub fn joint_count(&self) -> usize {
        self.joint_count
    }

    /// Global joint positions of frame `frame`.
    ///
    /// # Panics
    /// If `frame >= frame_count()`.
    pub fn global_positions(&self, frame: usize) -> &[DVec3] {
        let n = self.joint_count;
        &self.global_positions[frame * n..(frame + 1) * n]
    }

    /// Global joint rotations of frame `frame`.
    ///
    /// # Panics
    /// If `frame >= frame_count()`.
    pub fn global_rotations(&self, frame: usize) -> &[DQuat] {
        let n = self.joint_count;
        &self.global_rotations[frame * n..(frame + 1) * n]
    }

    /// Every frame's global positions, frame-major.
    pub fn all_global_positions(&self) -> &[DVec3] {
        &self.global_positions
    }

    /// The poses of frames `0..period` repeated `times` times, each repetition moved on by
    /// `travel[k]` per repetition for the joints under the `k`-th root of `skeleton`: exactly
    /// the forward kinematics of a clip looped that way (a root's translation moves its whole
    /// subtree rigidly), without running it again.
    ///
    /// # Panics
    /// If `period` exceeds the frame count or `travel` has fewer entries than roots.
    pub fn tiled(
        &self,
        skeleton: &Skeleton,
        period: usize,
        times: usize,
        travel: &[DVec3],
    ) -> ClipPoses {
        assert!(period <= self.frame_count(), "period past the poses");
        let n = self.joint_count;
        let parents = skeleton.parents();
        // The index among the roots of each joint's root.
        let mut root_of = vec![0usize; n];
        let mut roots = 0usize;
        for j in 0..n {
            root_of[j] = match parents[j] {
                None => {
                    roots += 1;
                    roots - 1
                }
                Some(p) => root_of[p],
            };
        }
        assert!(travel.len() >= roots, "one travel per root");
        let mut global_positions = Vec::with_capacity(period * times * n);
        let mut global_rotations = Vec::with_capacity(period * times * n);
        for rep in 0..times {
            for f in 0..period {
                let gp = self.global_positions(f);
                global_positions.extend((0..n).map(|j| gp[j] + travel[root_of[j]] * rep as f64));
                global_rotations.extend_from_slice(self.global_rotations(f));
            }
        }
        ClipPoses {
            joint_count: n,
            global_positions,
            global_rotations,
        }
    }
}

/// Forward kinematics of one frame into caller-provided buffers.
///
/// # Panics
/// If any slice is shorter than `skeleton.joint_count()`.
pub fn forward_frame(
    skeleton: &Skeleton,
    local_translations: &[DVec3],
    local_rotations: &[DQuat],
    global_positions: &mut [DVec3],
    global_rotations: &mut [DQuat],
) {
    let n = skeleton.joint_count();
    let parents = skeleton.parents();
    let (lt, lr) = (&local_translations[..n], &local_rotations[..n]);
    let (gp, gr) = (&mut global_positions[..n], &mut global_rotations[..n]);
    for j in 0..n {
        match parents[j] {
            None => {
                gp[j] = lt[j];
                gr[j] = lr[j];
            }
            Some(p) => {
                gp[j] = gp[p] + gr[p] * lt[j];
                gr[j] = gr[p] * lr[j];
            }
        }
    }
}

/// Forward kinematics of every frame of `clip`.
///
/// # Panics
/// If `clip` was built for another joint count than `skeleton`'s.
pub fn forward_clip(skeleton: &Skeleton, clip: &Clip) -> ClipPoses {
    FORWARD_CLIP_CALLS.with(|c| c.set(c.get() + 1));
    let n = skeleton.joint_count();
    assert_eq!(
        clip.joint_count(),
        n,
        "clip and skeleton joint counts differ"
    );
    let frames = clip.frame_count();
    let mut global_positions = vec![DVec3::ZERO; frames * n];
    let mut global_rotations = vec![DQuat::IDENTITY; frames * n];
    for f in 0..frames {
        forward_frame(
            skeleton,
            clip.local_translations(f),
            clip.local_rotations(f),
            &mut global_positions[f * n..(f + 1) * n],
            &mut global_rotations[f * n..(f + 1) * n],
        );
    }
    ClipPoses {
        joint_count: n,
        global_positions,
        global_rotations,
    }
}

/// Global positions of the End Sites of one frame: `(joint, position)` for each joint that
/// has one.
pub fn end_site_positions(
    skeleton: &Skeleton,
    global_positions: &[DVec3],
    global_rotations: &[DQuat],
) -> Vec<(usize, DVec3)> {
    skeleton
        .end_sites()
        .iter()
        .enumerate()
        .filter_map(|(j, e)| {
            e.map(|offset| (j, global_positions[j] + global_rotations[j] * offset))
        })
        .collect()
}

/// Global positions of the rest pose: offsets only, every rotation the identity.
pub fn rest_positions(skeleton: &Skeleton) -> Vec<DVec3> {
    let n = skeleton.joint_count();
    let mut gp = vec![DVec3::ZERO; n];
    let mut gr = vec![DQuat::IDENTITY; n];
    forward_frame(
        skeleton,
        skeleton.offsets(),
        &vec![DQuat::IDENTITY; n],
        &mut gp,
        &mut gr,
    );
    gp
}
