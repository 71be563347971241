//! Clips mirrored across a skeleton's sagittal plane: a right-hand punch made a left-hand one.
//!
//! The plane comes from joint positions, never from the rig's joint axes: it passes through
//! the root's rest position, perpendicular to the rest-pose line from a right joint to its
//! left counterpart (the caller names the pair, the hips say). Each joint's counterpart is the
//! joint whose rest position is its mirror image and whose parent is its parent's counterpart
//! (joints on the plane are their own).
//!
//! With `S` the reflection, a clip's global transforms become `G'_j = S · G_σ(j) · S` where
//! `σ` swaps counterparts: global positions are mirrored and global rotations conjugated. In a
//! BVH clip the rest pose has every joint's axes aligned with its parent's, so this is, joint
//! by joint, a local rotation `S · R_σ(j) · S` (for a quaternion `(w, v)`: `(w, −S v)`, the
//! axis being an axial vector), a root translation `S t`, and the skeleton's own bones, which
//! the symmetric rest pose already mirrors.

use glam::{DMat3, DQuat, DVec3};

use crate::motion::kinematics::rest_positions;
use crate::motion::skeleton::{Clip, Skeleton};

/// How far a joint's mirror image may be from its counterpart's rest position, as a share of
/// the skeleton's size (root to the furthest joint): captured rigs are symmetric to about a
/// millimetre in a metre-sized body, and a counterpart further off than this is not one.
pub const SYMMETRY_TOLERANCE: f64 = 0.02;

/// Why a skeleton cannot be mirrored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MirrorError {
    #[error("joint index {0} is not in the skeleton")]
    NoJoint(usize),
    #[error("'{left}' and '{right}' are at the same rest position: they give no sagittal plane")]
    NoPlane { left: String, right: String },
    #[error(
        "joint '{0}' has no mirror image in the rest pose: the skeleton is not left-right \
         symmetric about the plane between the given joints"
    )]
    Unpaired(String),
}

/// A skeleton's sagittal plane and every joint's counterpart across it.
#[derive(Clone, Debug, PartialEq)]
pub struct Mirror {
    /// Unit normal of the plane, from the right joint towards the left one.
    pub normal: DVec3,
    /// Per joint, the joint it becomes in the mirrored clip.
    pub counterparts: Vec<usize>,
}

impl Mirror {
    /// The reflection across the plane (through the origin, for directions).
    pub fn reflection(&self) -> DMat3 {
        let n = self.normal;
        DMat3::IDENTITY - 2.0 * DMat3::from_cols(n * n.x, n * n.y, n * n.z)
    }

    /// The sagittal plane of `skeleton` between the joints `left` and `right` (a left and a
    /// right hip, say), and the counterparts it pairs.
    ///
    /// # Errors
    /// [`MirrorError`] if a joint index is out of range, the two joints coincide at rest, or
    /// a joint has no mirror image within [`SYMMETRY_TOLERANCE`].
    pub fn of(skeleton: &Skeleton, left: usize, right: usize) -> Result<Mirror, MirrorError> {
        let n = skeleton.joint_count();
        for j in [left, right] {
            if j >= n {
                return Err(MirrorError::NoJoint(j));
            }
        }
        let rest = rest_positions(skeleton);
        let names = skeleton.names();
        let parents = skeleton.parents();
        let normal =
            (rest[left] - rest[right])
                .try_normalize()
                .ok_or_else(|| MirrorError::NoPlane {
                    left: names[left].clone(),
                    right: names[right].clone(),
                })?;
        let origin = 0.5 * (rest[left] + rest[right]);
        // Relative to a point on the plane; the root need not be on it exactly.
        let centre = origin - normal * normal.dot(origin - rest[0]);
        let size = rest
            .iter()
            .map(|p| (*p - centre).length())
            .fold(0.0, f64::max)
            .max(1e-12);
        let mirror = |p: DVec3| p - 2.0 * normal * normal.dot(p - centre);
        let mut counterparts = vec![usize::MAX; n];
        // Depth-first order: a parent is paired before its children.
        for j in 0..n {
            let image = mirror(rest[j]);
            let parent_counterpart = parents[j].map(|p| counterparts[p]);
            let fits = |k: usize| {
                parents[k] == parent_counterpart
                    && (rest[k] - image).length() <= SYMMETRY_TOLERANCE * size
            };
            let found = if fits(j) {
                Some(j)
            } else {
                (0..n).filter(|&k| fits(k)).min_by(|&a, &b| {
                    (rest[a] - image)
                        .length()
                        .total_cmp(&(rest[b] - image).length())
                })
            };
            counterparts[j] = found.ok_or_else(|| MirrorError::Unpaired(names[j].clone()))?;
        }
        // A pairing must be its own inverse.
        if let Some(j) = (0..n).find(|&j| counterparts[counterparts[j]] != j) {
            return Err(MirrorError::Unpaired(names[j].clone()));
        }
        Ok(Mirror {
            normal,
            counterparts,
        })
    }

    /// `clip` mirrored: every joint does what its counterpart did, reflected.
    ///
    /// The clip must be of the skeleton this mirror was made for (same joint count); a clip
    /// with another count is returned unchanged rather than misread.
    pub fn clip(&self, skeleton: &Skeleton, clip: &Clip) -> Clip {
        let n = clip.joint_count();
        if n != self.counterparts.len() || n != skeleton.joint_count() {
            return clip.clone();
        }
        let s = self.reflection();
        let offsets = skeleton.offsets();
        let parents = skeleton.parents();
        let mut translations = Vec::with_capacity(clip.frame_count() * n);
        let mut rotations = Vec::with_capacity(clip.frame_count() * n);
        for f in 0..clip.frame_count() {
            let (t, q) = (clip.local_translations(f), clip.local_rotations(f));
            for j in 0..n {
                let k = self.counterparts[j];
                let positioned =
                    parents[j].is_none() || skeleton.channels(j).iter().any(|c| !c.is_rotation());
                translations.push(if positioned { s * t[k] } else { offsets[j] });
                let r = q[k];
                let axis = -(s * DVec3::new(r.x, r.y, r.z));
                rotations.push(DQuat::from_xyzw(axis.x, axis.y, axis.z, r.w));
            }
        }
        Clip::new(clip.frame_time(), n, translations, rotations)
            .expect("same frames and joints as a valid clip")
    }
}
