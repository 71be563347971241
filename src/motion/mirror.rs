//! Clips mirrored across the body's sagittal plane: a right-hand punch made a left-hand one.
//!
//! Nothing here reads a rig's joint axes. The plane is vertical, through the middle of two
//! joints the caller names (the hips) in the clip's first frame, perpendicular to the line
//! between them. Each joint's counterpart is the joint of the other side's name (`Left…` ↔
//! `Right…`, `…_L` ↔ `…_R`, `LThumb` ↔ `RThumb`, …; a joint without one is its own), checked
//! against the skeleton: a counterpart hangs from its parent's counterpart and has a bone of
//! the same length.
//!
//! A mirrored frame puts every joint where the reflection `S` puts its counterpart. Rotations
//! follow from that, not from the rig's axes (which, in a capture rig, need not be symmetric
//! at rest: a Bandai skeleton's rest pose has the spine along +X and its hips side by side
//! along Y but its shoulders along Z). Joint `j`'s global rotation becomes
//! `S · G_k · S_x · A_j` (`k` its counterpart): `A_j` is a fixed rotation that takes `j`'s own
//! bones at rest onto the mirror images, by `S_x: X → −X` of the rest frame, of `k`'s, and
//! the two reflections make a proper rotation. Where the rest pose is symmetric about X = 0
//! (as the generator's is) and the plane is X = 0, `A_j` is the identity and the local
//! rotations are simply `S · R_k · S` (for a quaternion `(w, v)`: `(w, −S v)`, the axis being
//! an axial vector). Posture differences, which is what styles are made of,
//! do not depend on `A_j` at all. Translations are set so that positions come out mirrored
//! exactly; joints without position channels keep their skeleton's bones.

use glam::{DMat3, DQuat, DVec3};

use crate::motion::kinematics::{ClipPoses, forward_clip};
use crate::motion::skeleton::{Clip, Skeleton};

/// How much longer a joint's bone may be than its counterpart's, as a share of the longer
/// (plus one thousandth of the skeleton's size for short bones): captured rigs differ side to
/// side by up to about 4 % (a Xia shin), and a counterpart further off is not one. Such a rig
/// mirrors with its own bones, so its positions are mirrored to within that difference.
pub const SYMMETRY_TOLERANCE: f64 = 0.05;

/// Why a skeleton cannot be mirrored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MirrorError {
    #[error("joint index {0} is not in the skeleton")]
    NoJoint(usize),
    #[error("'{left}' and '{right}' are the same joint: they give no sagittal plane")]
    NoPlane { left: String, right: String },
    #[error(
        "joint '{joint}' and its counterpart '{counterpart}' {why}: the skeleton is not \
         left-right symmetric"
    )]
    Asymmetric {
        joint: String,
        counterpart: String,
        why: String,
    },
}

/// A vertical plane: the points `p` with `normal · (p − point) = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Unit and horizontal.
    pub normal: DVec3,
    pub point: DVec3,
}

impl Plane {
    /// The reflection of directions (a matrix of determinant −1).
    pub fn reflection(&self) -> DMat3 {
        let n = self.normal;
        DMat3::IDENTITY - 2.0 * DMat3::from_cols(n * n.x, n * n.y, n * n.z)
    }

    /// The mirror image of a point.
    pub fn reflect(&self, p: DVec3) -> DVec3 {
        p - 2.0 * self.normal * self.normal.dot(p - self.point)
    }

    /// `S · q · S`: a rotation seen in the mirror.
    pub fn reflect_rotation(&self, q: DQuat) -> DQuat {
        let axis = -(self.reflection() * DVec3::new(q.x, q.y, q.z));
        DQuat::from_xyzw(axis.x, axis.y, axis.z, q.w)
    }
}

/// The name of the other side's joint, if `name` has a side: `Left`/`Right` anywhere (any
/// case), `_L`/`_R`, `.L`/`.R`, `_l`/`_r` at the end, `L_`/`R_` at the start, or a leading
/// `L`/`R` before a capital (`LHipJoint`, CMU's).
pub fn other_side(name: &str) -> Option<String> {
    for (a, b) in [("Left", "Right"), ("left", "right"), ("LEFT", "RIGHT")] {
        if name.contains(a) {
            return Some(name.replace(a, b));
        }
        if name.contains(b) {
            return Some(name.replace(b, a));
        }
    }
    for (a, b) in [("_L", "_R"), (".L", ".R"), ("_l", "_r")] {
        if let Some(stem) = name.strip_suffix(a) {
            return Some(format!("{stem}{b}"));
        }
        if let Some(stem) = name.strip_suffix(b) {
            return Some(format!("{stem}{a}"));
        }
    }
    for (a, b) in [("L_", "R_"), ("l_", "r_")] {
        if let Some(stem) = name.strip_prefix(a) {
            return Some(format!("{b}{stem}"));
        }
        if let Some(stem) = name.strip_prefix(b) {
            return Some(format!("{a}{stem}"));
        }
    }
    let mut chars = name.chars();
    match (chars.next(), chars.next()) {
        (Some('L'), Some(c)) if c.is_ascii_uppercase() => Some(format!("R{}", &name[1..])),
        (Some('R'), Some(c)) if c.is_ascii_uppercase() => Some(format!("L{}", &name[1..])),
        _ => None,
    }
}

/// A skeleton's left–right pairing and the two joints whose line sets the mirror plane.
#[derive(Clone, Debug, PartialEq)]
pub struct Mirror {
    /// Per joint, the joint it becomes in the mirrored clip.
    pub counterparts: Vec<usize>,
    /// The joints (a left and a right hip, say) whose line is the plane's normal.
    pub left: usize,
    pub right: usize,
    /// Per joint, `A_j` (see the module documentation).
    corrections: Vec<DQuat>,
}

/// The rotation taking the directions `from` onto `to` (pairs of equal length): the shortest
/// arc for one, the frame of the first two that are not parallel for more.
fn fit(from: &[DVec3], to: &[DVec3]) -> DQuat {
    let pairs: Vec<(DVec3, DVec3)> = from
        .iter()
        .zip(to)
        .filter_map(|(a, b)| Some((a.try_normalize()?, b.try_normalize()?)))
        .collect();
    let Some(&(a0, b0)) = pairs.first() else {
        return DQuat::IDENTITY;
    };
    let second = pairs
        .iter()
        .skip(1)
        .find(|(a, b)| a.cross(a0).length() > 1e-3 && b.cross(b0).length() > 1e-3);
    match second {
        None => DQuat::from_rotation_arc(a0, b0),
        Some(&(a1, b1)) => {
            let frame = |x: DVec3, y: DVec3| {
                let z = x.cross(y).normalize();
                DMat3::from_cols(x, z.cross(x), z)
            };
            let m = frame(b0, b1) * frame(a0, a1).transpose();
            DQuat::from_mat3(&m).normalize()
        }
    }
}

impl Mirror {
    /// The pairing of `skeleton`'s joints by their names, checked against its bones, with
    /// `left` and `right` (a left and a right hip) for the plane.
    ///
    /// # Errors
    /// [`MirrorError`] if a joint index is out of range, the two joints are one, or a
    /// counterpart does not hang from its parent's counterpart or has a bone of another
    /// length (beyond [`SYMMETRY_TOLERANCE`]).
    pub fn of(skeleton: &Skeleton, left: usize, right: usize) -> Result<Mirror, MirrorError> {
        let n = skeleton.joint_count();
        for j in [left, right] {
            if j >= n {
                return Err(MirrorError::NoJoint(j));
            }
        }
        let names = skeleton.names();
        if left == right {
            return Err(MirrorError::NoPlane {
                left: names[left].clone(),
                right: names[right].clone(),
            });
        }
        let parents = skeleton.parents();
        let offsets = skeleton.offsets();
        let counterparts: Vec<usize> = (0..n)
            .map(|j| {
                other_side(&names[j])
                    .and_then(|other| skeleton.find(&other))
                    .unwrap_or(j)
            })
            .collect();
        let size = offsets.iter().map(|o| o.length()).sum::<f64>().max(1e-12);
        let positioned = |j: usize| {
            parents[j].is_none() || skeleton.channels(j).iter().any(|c| !c.is_rotation())
        };
        for j in 0..n {
            let k = counterparts[j];
            let asymmetric = |why: String| MirrorError::Asymmetric {
                joint: names[j].clone(),
                counterpart: names[k].clone(),
                why,
            };
            if counterparts[k] != j {
                return Err(asymmetric("are not each other's".into()));
            }
            if parents[k] != parents[j].map(|p| counterparts[p]) {
                return Err(asymmetric(
                    "hang from joints that are not counterparts".into(),
                ));
            }
            let (a, b) = (offsets[j].length(), offsets[k].length());
            if !positioned(j) && (a - b).abs() > SYMMETRY_TOLERANCE * a.max(b) + 1e-3 * size {
                return Err(asymmetric(format!("have bones of {a:.4} and {b:.4}")));
            }
        }
        // A_j takes j's rest bones onto the mirror images (by S_x: X → −X, a reflection of
        // the rest frame, which is the skeleton's own) of its counterpart's.
        let s_x = DMat3::from_diagonal(DVec3::new(-1.0, 1.0, 1.0));
        let corrections = (0..n)
            .map(|j| {
                let k = counterparts[j];
                let mut pairs: Vec<(DVec3, DVec3)> = skeleton
                    .children(j)
                    .map(|c| (offsets[c], s_x * offsets[counterparts[c]]))
                    .collect();
                if let (Some(a), Some(b)) = (skeleton.end_sites()[j], skeleton.end_sites()[k]) {
                    pairs.push((a, s_x * b));
                }
                // Longest first: the most reliable directions set the frame.
                pairs.sort_by(|x, y| y.0.length().total_cmp(&x.0.length()));
                let (from, to): (Vec<DVec3>, Vec<DVec3>) = pairs.into_iter().unzip();
                fit(&from, &to)
            })
            .collect();
        Ok(Mirror {
            counterparts,
            left,
            right,
            corrections,
        })
    }

    /// The mirror plane of `clip`: vertical, through the middle of the two joints in its
    /// first frame, perpendicular to their horizontal line (the world's X where they are
    /// one above the other).
    pub fn plane(&self, poses: &ClipPoses) -> Plane {
        if poses.frame_count() == 0 || self.left.max(self.right) >= poses.joint_count() {
            return Plane {
                normal: DVec3::X,
                point: DVec3::ZERO,
            };
        }
        let gp = poses.global_positions(0);
        let line = gp[self.left] - gp[self.right];
        let normal = DVec3::new(line.x, 0.0, line.z)
            .try_normalize()
            .unwrap_or(DVec3::X);
        Plane {
            normal,
            point: 0.5 * (gp[self.left] + gp[self.right]),
        }
    }

    /// `clip` mirrored: every joint where its counterpart was, reflected. A clip of another
    /// joint count than the skeleton's is returned unchanged rather than misread.
    pub fn clip(&self, skeleton: &Skeleton, clip: &Clip) -> Clip {
        let n = clip.joint_count();
        if n != self.counterparts.len() || n != skeleton.joint_count() {
            return clip.clone();
        }
        let poses = forward_clip(skeleton, clip);
        let plane = self.plane(&poses);
        let s_x = DMat3::from_diagonal(DVec3::new(-1.0, 1.0, 1.0));
        // Two reflections make a rotation (about Y, twice the angle between the planes).
        let between = DQuat::from_mat3(&(plane.reflection() * s_x)).normalize();
        let parents = skeleton.parents();
        let offsets = skeleton.offsets();
        let positioned = |j: usize| {
            parents[j].is_none() || skeleton.channels(j).iter().any(|c| !c.is_rotation())
        };
        let mut translations = Vec::with_capacity(clip.frame_count() * n);
        let mut rotations = Vec::with_capacity(clip.frame_count() * n);
        let mut globals = vec![DQuat::IDENTITY; n];
        for f in 0..clip.frame_count() {
            let (gp, gr) = (poses.global_positions(f), poses.global_rotations(f));
            for j in 0..n {
                let k = self.counterparts[j];
                // S_w · G_k · S_x · A_j = (S_w · G_k · S_w) · (S_w · S_x) · A_j: built from
                // quaternions so that their signs follow the input's from frame to frame
                // (a sign flip would send interpolation the long way round).
                globals[j] =
                    (plane.reflect_rotation(gr[k]) * between * self.corrections[j]).normalize();
                let (parent_rotation, parent_position) = match parents[j] {
                    Some(p) => (globals[p], plane.reflect(gp[self.counterparts[p]])),
                    None => (DQuat::IDENTITY, DVec3::ZERO),
                };
                let local = (parent_rotation.inverse() * globals[j]).normalize();
                let translation = if positioned(j) {
                    parent_rotation.inverse() * (plane.reflect(gp[k]) - parent_position)
                } else {
                    offsets[j]
                };
                translations.push(translation);
                rotations.push(local);
            }
        }
        Clip::new(clip.frame_time(), n, translations, rotations)
            .expect("same frames and joints as a valid clip")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn side_names_swap_in_every_convention() {
        for (a, b) in [
            ("LeftArm", "RightArm"),
            ("left_foot", "right_foot"),
            ("Hand_L", "Hand_R"),
            ("hand.L", "hand.R"),
            ("L_toe", "R_toe"),
            ("LHipJoint", "RHipJoint"),
            ("foot_l", "foot_r"),
        ] {
            assert_eq!(other_side(a).as_deref(), Some(b), "{a}");
            assert_eq!(other_side(b).as_deref(), Some(a), "{b}");
        }
        for name in ["Hips", "Spine1", "Head", "LowerBack", "Lx"] {
            assert_eq!(other_side(name), None, "{name}");
        }
    }

    #[test]
    fn a_mirrored_rotation_keeps_its_angle_and_mirrors_its_axis() {
        let plane = Plane {
            normal: DVec3::X,
            point: DVec3::ZERO,
        };
        let q = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
        let m = plane.reflect_rotation(q);
        let s = plane.reflection();
        // S·R·S applied to a vector is S(R(S v)).
        let v = DVec3::new(0.3, -0.5, 0.9);
        assert!((m * v - s * (q * (s * v))).length() < 1e-12);
        assert!(
            (plane.reflect(DVec3::new(2.0, 1.0, 3.0)) - DVec3::new(-2.0, 1.0, 3.0)).length()
                < 1e-12
        );
    }
}
