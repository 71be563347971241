//! The working types: a flat [`Skeleton`] (parents before children) and a [`Clip`] of local
//! translations and rotations per frame, built from and turned back into [`Bvh`].

use glam::{DQuat, DVec3};

use crate::bvh::{Bvh, BvhJoint, Channel};
use crate::motion::euler;

/// Why a skeleton or clip could not be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SkeletonError {
    #[error("skeleton has no joints")]
    Empty,
    #[error(
        "joint {index} '{name}' has parent {parent}, which is not an open ancestor in \
         depth-first order"
    )]
    ParentOrder {
        index: usize,
        name: String,
        parent: usize,
    },
    #[error("joint name '{name}' is used by joints {first} and {second}; names must be unique")]
    DuplicateName {
        name: String,
        first: usize,
        second: usize,
    },
    #[error("joint {index} has an empty name")]
    EmptyName { index: usize },
    #[error("joint '{name}' lists channel {channel} twice")]
    DuplicateChannel { name: String, channel: Channel },
    #[error("joint '{name}' has a non-finite offset or End Site")]
    NonFinite { name: String },
    #[error("{what}: expected {expected}, found {found}")]
    Mismatch {
        what: String,
        expected: usize,
        found: usize,
    },
    #[error("frame time {0} is not a positive number of seconds")]
    FrameTime(f64),
    #[error(
        "{frames} frames of {joints} joints is more than styledb holds in memory ({MAX_TRANSFORMS} joint transforms)"
    )]
    TooLarge { frames: usize, joints: usize },
}

/// The most joint transforms (frames × joints) a clip may hold: about 3 GB.
pub const MAX_TRANSFORMS: usize = 50_000_000;

/// A flat skeleton: joints in depth-first order, each with its parent, rest offset, channel
/// layout and optional End Site.
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    names: Vec<String>,
    parents: Vec<Option<usize>>,
    offsets: Vec<DVec3>,
    channels: Vec<Vec<Channel>>,
    end_sites: Vec<Option<DVec3>>,
    channel_starts: Vec<usize>,
    rotation_axes: Vec<Vec<usize>>,
    /// Each joint's children in order, and the joint of each name: kept so that
    /// [`Skeleton::children`] and [`Skeleton::find`] are O(1) rather than scans over all
    /// joints, which made role finding and `info` quadratic in the joint count.
    children: Vec<Vec<usize>>,
    by_name: std::collections::HashMap<String, usize>,
    /// Joint `j`'s subtree is `j..subtree_ends[j]` (joints are in depth-first order): kept
    /// because every IK edit of every output frame needs it.
    subtree_ends: Vec<usize>,
}

/// One joint's description, the input to [`Skeleton::new`].
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    pub name: String,
    pub parent: Option<usize>,
    pub offset: DVec3,
    pub channels: Vec<Channel>,
    pub end_site: Option<DVec3>,
}

impl Skeleton {
    /// Builds and validates a skeleton.
    ///
    /// # Errors
    /// [`SkeletonError`] if there are no joints, the joints are not in depth-first order (each
    /// parent an ancestor still open when its child comes), a name is
    /// empty or repeated, a channel is repeated, or an offset is not finite.
    pub fn new(joints: Vec<JointSpec>) -> Result<Skeleton, SkeletonError> {
        if joints.is_empty() {
            return Err(SkeletonError::Empty);
        }
        let mut seen = std::collections::HashMap::new();
        // The chain from the current root down to the previous joint: a joint's parent must
        // be on it, which is what depth-first order means.
        let mut open: Vec<usize> = Vec::new();
        for (index, joint) in joints.iter().enumerate() {
            match joint.parent {
                None => open.clear(),
                Some(parent) => {
                    while open.last().is_some_and(|&top| top != parent) {
                        open.pop();
                    }
                    if open.is_empty() {
                        return Err(SkeletonError::ParentOrder {
                            index,
                            name: joint.name.clone(),
                            parent,
                        });
                    }
                }
            }
            open.push(index);
            if joint.name.trim().is_empty() {
                return Err(SkeletonError::EmptyName { index });
            }
            if let Some(first) = seen.insert(joint.name.as_str(), index) {
                return Err(SkeletonError::DuplicateName {
                    name: joint.name.clone(),
                    first,
                    second: index,
                });
            }
            for (k, c) in joint.channels.iter().enumerate() {
                if joint.channels[..k].contains(c) {
                    return Err(SkeletonError::DuplicateChannel {
                        name: joint.name.clone(),
                        channel: *c,
                    });
                }
            }
            let finite = joint.offset.is_finite() && joint.end_site.is_none_or(|e| e.is_finite());
            if !finite {
                return Err(SkeletonError::NonFinite {
                    name: joint.name.clone(),
                });
            }
        }
        let mut channel_starts = Vec::with_capacity(joints.len());
        let mut start = 0;
        for joint in &joints {
            channel_starts.push(start);
            start += joint.channels.len();
        }
        let rotation_axes = joints
            .iter()
            .map(|j| {
                j.channels
                    .iter()
                    .filter(|c| c.is_rotation())
                    .map(|c| c.axis())
                    .collect()
            })
            .collect();
        let mut children = vec![Vec::new(); joints.len()];
        for (index, joint) in joints.iter().enumerate() {
            if let Some(p) = joint.parent {
                children[p].push(index);
            }
        }
        let by_name = joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.name.clone(), i))
            .collect();
        let mut subtree_ends: Vec<usize> = (1..=joints.len()).collect();
        for (index, joint) in joints.iter().enumerate().rev() {
            if let Some(p) = joint.parent {
                subtree_ends[p] = subtree_ends[p].max(subtree_ends[index]);
            }
        }
        Ok(Skeleton {
            children,
            by_name,
            subtree_ends,
            names: joints.iter().map(|j| j.name.clone()).collect(),
            parents: joints.iter().map(|j| j.parent).collect(),
            offsets: joints.iter().map(|j| j.offset).collect(),
            end_sites: joints.iter().map(|j| j.end_site).collect(),
            channels: joints.into_iter().map(|j| j.channels).collect(),
            channel_starts,
            rotation_axes,
        })
    }

    /// The skeleton of a BVH file.
    ///
    /// # Errors
    /// As [`Skeleton::new`].
    pub fn from_bvh(bvh: &Bvh) -> Result<Skeleton, SkeletonError> {
        Skeleton::new(
            bvh.joints
                .iter()
                .map(|j| JointSpec {
                    name: j.name.clone(),
                    parent: j.parent,
                    offset: DVec3::from_array(j.offset),
                    channels: j.channels.clone(),
                    end_site: j.end_site.map(DVec3::from_array),
                })
                .collect(),
        )
    }

    /// The joints as [`JointSpec`]s, to build an edited skeleton from.
    pub fn to_joint_specs(&self) -> Vec<JointSpec> {
        (0..self.joint_count())
            .map(|j| JointSpec {
                name: self.names[j].clone(),
                parent: self.parents[j],
                offset: self.offsets[j],
                channels: self.channels[j].clone(),
                end_site: self.end_sites[j],
            })
            .collect()
    }

    /// The joints in BVH form.
    pub fn to_bvh_joints(&self) -> Vec<BvhJoint> {
        (0..self.joint_count())
            .map(|j| BvhJoint {
                name: self.names[j].clone(),
                parent: self.parents[j],
                offset: self.offsets[j].to_array(),
                channels: self.channels[j].clone(),
                end_site: self.end_sites[j].map(|e| e.to_array()),
            })
            .collect()
    }

    pub fn joint_count(&self) -> usize {
        self.names.len()
    }

    pub fn names(&self) -> &[String] {
        &self.names
    }

    pub fn parents(&self) -> &[Option<usize>] {
        &self.parents
    }

    /// Per joint, the end of its subtree: joint `j` and everything below it are the joints
    /// `j..subtree_ends()[j]`.
    pub fn subtree_ends(&self) -> &[usize] {
        &self.subtree_ends
    }

    /// Rest offsets from each joint's parent (for a root, from the origin).
    pub fn offsets(&self) -> &[DVec3] {
        &self.offsets
    }

    pub fn end_sites(&self) -> &[Option<DVec3>] {
        &self.end_sites
    }

    /// The channels of `joint` in file order.
    pub fn channels(&self, joint: usize) -> &[Channel] {
        &self.channels[joint]
    }

    /// The axes (0 = X, 1 = Y, 2 = Z) of `joint`'s rotation channels in file order.
    pub fn rotation_axes(&self, joint: usize) -> &[usize] {
        &self.rotation_axes[joint]
    }

    /// Index of `joint`'s first value in a frame row.
    pub fn channel_start(&self, joint: usize) -> usize {
        self.channel_starts[joint]
    }

    /// Values per frame.
    pub fn channel_count(&self) -> usize {
        self.channels.iter().map(Vec::len).sum()
    }

    /// The index of the joint called `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// The joints whose parent is `joint`, in order.
    ///
    /// # Panics
    /// If `joint` is not a joint of this skeleton.
    pub fn children(&self, joint: usize) -> impl Iterator<Item = usize> + '_ {
        self.children[joint].iter().copied()
    }

    /// The joint's bone length: the length of its rest offset from the parent (0 for a root).
    pub fn bone_length(&self, joint: usize) -> f64 {
        if self.parents[joint].is_some() {
            self.offsets[joint].length()
        } else {
            0.0
        }
    }
}

/// Frames of local joint transforms: `frame_count × joint_count` translations and rotations.
///
/// Every joint has a translation and a rotation in every frame: a joint without position
/// channels carries its rest offset, one without rotation channels the identity.
#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    frame_time: f64,
    joint_count: usize,
    local_translations: Vec<DVec3>,
    local_rotations: Vec<DQuat>,
}

impl Clip {
    /// Builds a clip from flat, frame-major arrays.
    ///
    /// # Errors
    /// [`SkeletonError::Mismatch`] if the arrays are not whole frames of `joint_count` joints
    /// or differ in length; [`SkeletonError::FrameTime`] for a frame time that is not positive.
    pub fn new(
        frame_time: f64,
        joint_count: usize,
        local_translations: Vec<DVec3>,
        local_rotations: Vec<DQuat>,
    ) -> Result<Clip, SkeletonError> {
        if !(frame_time.is_finite() && frame_time > 0.0) {
            return Err(SkeletonError::FrameTime(frame_time));
        }
        if joint_count == 0 || local_translations.len() % joint_count != 0 {
            return Err(SkeletonError::Mismatch {
                what: "translations per clip".into(),
                expected: joint_count,
                found: local_translations.len(),
            });
        }
        if local_rotations.len() != local_translations.len() {
            return Err(SkeletonError::Mismatch {
                what: "rotations per clip".into(),
                expected: local_translations.len(),
                found: local_rotations.len(),
            });
        }
        Ok(Clip {
            frame_time,
            joint_count,
            local_translations,
            local_rotations,
        })
    }

    /// The motion of a BVH file on its skeleton.
    ///
    /// # Errors
    /// [`SkeletonError::Mismatch`] if `bvh` does not have `skeleton`'s channel layout or its
    /// values do not fill its frames.
    pub fn from_bvh(skeleton: &Skeleton, bvh: &Bvh) -> Result<Clip, SkeletonError> {
        let n = skeleton.channel_count();
        if bvh.channel_count() != n || bvh.joints.len() != skeleton.joint_count() {
            return Err(SkeletonError::Mismatch {
                what: "channels per frame".into(),
                expected: n,
                found: bvh.channel_count(),
            });
        }
        if Some(bvh.values.len()) != bvh.frame_count.checked_mul(n) {
            return Err(SkeletonError::Mismatch {
                what: format!("values for {} frames", bvh.frame_count),
                expected: bvh.frame_count.saturating_mul(n),
                found: bvh.values.len(),
            });
        }
        let joints = skeleton.joint_count();
        let frames = bvh.frame_count;
        let transforms = frames
            .checked_mul(joints)
            .filter(|&t| t <= MAX_TRANSFORMS)
            .ok_or(SkeletonError::TooLarge { frames, joints })?;
        let mut translations = Vec::with_capacity(transforms);
        let mut rotations = Vec::with_capacity(transforms);
        let mut angles = Vec::with_capacity(3);
        for f in 0..frames {
            let row = &bvh.values[f * n..(f + 1) * n];
            for j in 0..joints {
                let mut t = skeleton.offsets[j];
                angles.clear();
                let start = skeleton.channel_starts[j];
                for (k, c) in skeleton.channels[j].iter().enumerate() {
                    let v = row[start + k];
                    if c.is_rotation() {
                        angles.push(v.to_radians());
                    } else {
                        t[c.axis()] = v;
                    }
                }
                translations.push(t);
                rotations.push(euler::quat_from_angles(&skeleton.rotation_axes[j], &angles));
            }
        }
        Clip::new(bvh.frame_time, joints, translations, rotations)
    }

    /// The BVH form of this clip on `skeleton`'s channel layout.
    ///
    /// Euler angles are chosen near `hints` when given (the frames of a file with the same
    /// layout, so that re-writing what was read gives the same numbers), else near the previous
    /// frame's, so that curves do not jump by whole turns.
    ///
    /// # Errors
    /// [`SkeletonError::Mismatch`] if the clip has another joint count than `skeleton`.
    pub fn to_bvh(&self, skeleton: &Skeleton, hints: Option<&Bvh>) -> Result<Bvh, SkeletonError> {
        if self.joint_count != skeleton.joint_count() {
            return Err(SkeletonError::Mismatch {
                what: "joints in clip".into(),
                expected: skeleton.joint_count(),
                found: self.joint_count,
            });
        }
        let n = skeleton.channel_count();
        let hints = hints.filter(|h| {
            h.joints.len() == skeleton.joint_count()
                && h.joints
                    .iter()
                    .zip(&skeleton.channels)
                    .all(|(a, b)| &a.channels == b)
                && h.frame_count >= self.frame_count()
                && h.values.len() == h.frame_count * n
        });
        let frames = self.frame_count();
        let mut values = vec![0.0_f64; frames * n];
        let mut near = Vec::with_capacity(3);
        for f in 0..frames {
            for j in 0..self.joint_count {
                let i = f * self.joint_count + j;
                let start = skeleton.channel_starts[j];
                let axes = &skeleton.rotation_axes[j];
                near.clear();
                let mut have_near = true;
                for (k, c) in skeleton.channels[j].iter().enumerate() {
                    if !c.is_rotation() {
                        continue;
                    }
                    if let Some(h) = hints {
                        near.push(h.values[f * n + start + k].to_radians());
                    } else if f > 0 {
                        near.push(values[(f - 1) * n + start + k].to_radians());
                    } else {
                        have_near = false;
                    }
                }
                let angles = euler::angles_from_quat(
                    self.local_rotations[i],
                    axes,
                    have_near.then_some(near.as_slice()),
                );
                let mut r = 0;
                for (k, c) in skeleton.channels[j].iter().enumerate() {
                    values[f * n + start + k] = if c.is_rotation() {
                        r += 1;
                        angles[r - 1].to_degrees()
                    } else {
                        self.local_translations[i][c.axis()]
                    };
                }
            }
        }
        Ok(Bvh {
            joints: skeleton.to_bvh_joints(),
            frame_time: self.frame_time,
            frame_count: frames,
            values,
        })
    }

    pub fn frame_count(&self) -> usize {
        self.local_translations.len() / self.joint_count
    }

    pub fn joint_count(&self) -> usize {
        self.joint_count
    }

    /// Seconds per frame.
    pub fn frame_time(&self) -> f64 {
        self.frame_time
    }

    /// Seconds from the first frame to the last.
    pub fn duration(&self) -> f64 {
        self.frame_count().saturating_sub(1) as f64 * self.frame_time
    }

    /// The local translations of frame `frame`, one per joint.
    ///
    /// # Panics
    /// If `frame >= frame_count()`.
    pub fn local_translations(&self, frame: usize) -> &[DVec3] {
        let n = self.joint_count;
        &self.local_translations[frame * n..(frame + 1) * n]
    }

    /// The local rotations of frame `frame`, one per joint.
    ///
    /// # Panics
    /// If `frame >= frame_count()`.
    pub fn local_rotations(&self, frame: usize) -> &[DQuat] {
        let n = self.joint_count;
        &self.local_rotations[frame * n..(frame + 1) * n]
    }

    /// Mutable local translations and rotations of frame `frame`.
    ///
    /// # Panics
    /// If `frame >= frame_count()`.
    pub fn frame_mut(&mut self, frame: usize) -> (&mut [DVec3], &mut [DQuat]) {
        let n = self.joint_count;
        (
            &mut self.local_translations[frame * n..(frame + 1) * n],
            &mut self.local_rotations[frame * n..(frame + 1) * n],
        )
    }

    /// All local translations, frame-major.
    pub fn all_local_translations(&self) -> &[DVec3] {
        &self.local_translations
    }

    /// All local rotations, frame-major.
    pub fn all_local_rotations(&self) -> &[DQuat] {
        &self.local_rotations
    }
}
