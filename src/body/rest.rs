//! The rest layout: which way each bone of the body model points when every joint rotation
//! is zero.
//!
//! Most of the posture is made of joint positions in body frames, which mean the same on any
//! rig. A few of its fields are a joint's own rotation in a body frame (the hands, the feet,
//! the pelvis, the head: [`crate::body::posture::Field::is_rest_relative`]), and a joint's
//! rotation is measured from the rig's rest pose: a BVH joint at zero rotation lies as the
//! rest offsets lay it, whatever that pose is (a T-pose standing up, or, as in the
//! Bandai-Namco files, every bone along one axis). The *difference* of two such rotations on
//! one rig does not depend on the rest pose, which is why the paper's deltas carry across
//! rigs; their *values* only compare between rigs whose rest poses lie the same way. Two
//! skeletons whose [`RestLayout`]s agree ([`RestLayout::is_like`]) give those fields the same
//! meaning.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::body::roles::Roles;
use crate::motion::kinematics::rest_positions;
use crate::motion::skeleton::Skeleton;

/// Two layouts are alike when no bone's rest direction differs by more than this (radians,
/// 20°). Another actor on the same rig template changes its bones' lengths, not the way they
/// lie; the Bandai-Namco and CMU templates differ by a right angle or more.
pub const REST_LAYOUT_TOLERANCE: f64 = 0.35;

/// The unit direction of each bone of the body model in the rest pose (world axes); a bone of
/// zero length has the zero vector. Sides are `[left, right]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RestLayout {
    /// From the middle of the hips to the middle of the shoulders.
    pub trunk: DVec3,
    /// From the right hip to the left.
    pub hips: DVec3,
    /// From the right shoulder to the left.
    pub shoulders: DVec3,
    /// From the top of the trunk (where the arms branch) to the head.
    pub neck: DVec3,
    pub upper_arms: [DVec3; 2],
    pub forearms: [DVec3; 2],
    pub thighs: [DVec3; 2],
    pub shins: [DVec3; 2],
    /// From the ankle to the ball of the foot (zero where the rig has no toe joint).
    pub feet: [DVec3; 2],
}

impl Default for RestLayout {
    /// A layout without bones: every direction zero (for synthetic tracks and tests).
    fn default() -> RestLayout {
        RestLayout {
            trunk: DVec3::ZERO,
            hips: DVec3::ZERO,
            shoulders: DVec3::ZERO,
            neck: DVec3::ZERO,
            upper_arms: [DVec3::ZERO; 2],
            forearms: [DVec3::ZERO; 2],
            thighs: [DVec3::ZERO; 2],
            shins: [DVec3::ZERO; 2],
            feet: [DVec3::ZERO; 2],
        }
    }
}

impl RestLayout {
    /// The rest layout of `skeleton`'s body model.
    pub fn of(skeleton: &Skeleton, roles: &Roles) -> RestLayout {
        let p = rest_positions(skeleton);
        let dir = |from: usize, to: usize| (p[to] - p[from]).normalize_or_zero();
        let mid = |a: usize, b: usize| 0.5 * (p[a] + p[b]);
        let [la, ra] = &roles.arms;
        let [ll, rl] = &roles.legs;
        let chest = roles.back.last().copied().unwrap_or(roles.pelvis);
        RestLayout {
            trunk: (mid(la.upper_arm, ra.upper_arm) - mid(ll.thigh, rl.thigh)).normalize_or_zero(),
            hips: dir(rl.thigh, ll.thigh),
            shoulders: dir(ra.upper_arm, la.upper_arm),
            neck: dir(chest, roles.head),
            upper_arms: roles.arms.each_ref().map(|a| dir(a.upper_arm, a.elbow)),
            forearms: roles.arms.each_ref().map(|a| dir(a.elbow, a.hand)),
            thighs: roles.legs.each_ref().map(|l| dir(l.thigh, l.knee)),
            shins: roles.legs.each_ref().map(|l| dir(l.knee, l.foot)),
            feet: roles
                .legs
                .each_ref()
                .map(|l| l.toe.map_or(DVec3::ZERO, |t| dir(l.foot, t))),
        }
    }

    /// The layout of the mirror image of this rig (left and right exchanged, reflected in the
    /// plane across its hips): a mirrored style's joint rotations are measured from it. A
    /// rig whose rest pose is symmetric is laid out like its mirror image.
    pub fn mirrored(&self) -> RestLayout {
        let across = self.hips.try_normalize().or(self.shoulders.try_normalize());
        let reflect = |v: DVec3| match across {
            Some(n) => v - n * (2.0 * v.dot(n)),
            None => v,
        };
        let sides = |[left, right]: [DVec3; 2]| [reflect(right), reflect(left)];
        RestLayout {
            trunk: reflect(self.trunk),
            // From right to left: the reflected left-to-right.
            hips: -reflect(self.hips),
            shoulders: -reflect(self.shoulders),
            neck: reflect(self.neck),
            upper_arms: sides(self.upper_arms),
            forearms: sides(self.forearms),
            thighs: sides(self.thighs),
            shins: sides(self.shins),
            feet: sides(self.feet),
        }
    }

    /// Every bone direction, in a fixed order.
    fn bones(&self) -> [DVec3; 14] {
        let [ua, ub] = self.upper_arms;
        let [fa, fb] = self.forearms;
        let [ta, tb] = self.thighs;
        let [sa, sb] = self.shins;
        let [ka, kb] = self.feet;
        [
            self.trunk,
            self.hips,
            self.shoulders,
            self.neck,
            ua,
            ub,
            fa,
            fb,
            ta,
            tb,
            sa,
            sb,
            ka,
            kb,
        ]
    }

    /// The largest angle (radians) between a bone's rest direction here and in `other`; π
    /// where a bone has a direction in one and none in the other.
    pub fn largest_angle_to(&self, other: &RestLayout) -> f64 {
        self.bones()
            .iter()
            .zip(other.bones())
            .map(|(a, b)| match (*a == DVec3::ZERO, b == DVec3::ZERO) {
                (true, true) => 0.0,
                (false, false) => a.angle_between(b),
                _ => std::f64::consts::PI,
            })
            .fold(0.0, f64::max)
    }

    /// Whether joint rotations measured on a rig with this rest layout mean the same as on one
    /// with `other` (within [`REST_LAYOUT_TOLERANCE`]).
    pub fn is_like(&self, other: &RestLayout) -> bool {
        self.largest_angle_to(other) <= REST_LAYOUT_TOLERANCE
    }

    /// Whether every direction is finite and of unit length or zero (for values read from a
    /// file).
    pub fn is_valid(&self) -> bool {
        self.bones()
            .iter()
            .all(|b| b.is_finite() && (*b == DVec3::ZERO || (b.length() - 1.0).abs() < 1e-6))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::humanoid;
    use glam::DQuat;

    fn layout_of(skeleton: &Skeleton) -> RestLayout {
        let roles = Roles::find(skeleton, None).expect("the sample humanoid's roles");
        RestLayout::of(skeleton, &roles)
    }

    /// The humanoid with every offset turned by `turn`: the same body, lying another way at
    /// rest (as a rig whose bones all run along one axis does).
    fn turned(turn: DQuat) -> Skeleton {
        let specs = humanoid()
            .to_joint_specs()
            .into_iter()
            .map(|mut j| {
                j.offset = turn * j.offset;
                j.end_site = j.end_site.map(|e| turn * e);
                j
            })
            .collect();
        Skeleton::new(specs).expect("a turned humanoid")
    }

    #[test]
    fn the_sample_humanoid_stands_up_with_its_arms_hanging_at_rest() {
        let rest = layout_of(&humanoid());
        assert!(rest.is_valid());
        assert!(rest.trunk.y > 0.95, "{:?}", rest.trunk);
        assert!(rest.shins[0].y < -0.95, "{:?}", rest.shins[0]);
        assert!(rest.hips.x > 0.95, "{:?}", rest.hips);
        assert!(rest.forearms[0].y < -0.95, "{:?}", rest.forearms[0]);
        assert!(rest.feet[0].z > 0.8, "{:?}", rest.feet[0]);
    }

    #[test]
    fn a_rig_is_laid_out_like_itself_and_like_another_of_its_proportions() {
        let rest = layout_of(&humanoid());
        assert_eq!(rest.largest_angle_to(&rest), 0.0);
        // Another actor on the same rig: bone lengths differ, directions do not.
        let specs = humanoid()
            .to_joint_specs()
            .into_iter()
            .map(|mut j| {
                j.offset *= 1.3;
                j
            })
            .collect();
        let taller = Skeleton::new(specs).unwrap();
        assert!(rest.is_like(&layout_of(&taller)));
        // A few degrees of another rest pose still compare.
        let slightly = turned(DQuat::from_rotation_y(0.1));
        assert!(rest.is_like(&layout_of(&slightly)));
    }

    #[test]
    fn a_rig_lying_another_way_at_rest_is_not_alike() {
        let rest = layout_of(&humanoid());
        let lying = layout_of(&turned(DQuat::from_rotation_z(
            -std::f64::consts::FRAC_PI_2,
        )));
        assert!(lying.is_valid());
        assert!((lying.largest_angle_to(&rest) - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
        assert!(!rest.is_like(&lying));
    }

    #[test]
    fn a_bone_missing_on_one_rig_makes_the_layouts_differ() {
        let rest = layout_of(&humanoid());
        let mut without_toes = rest;
        without_toes.feet = [DVec3::ZERO; 2];
        assert_eq!(rest.largest_angle_to(&without_toes), std::f64::consts::PI);
        assert!(!rest.is_like(&without_toes));
        assert!(without_toes.is_like(&without_toes));
        assert!(RestLayout::default().is_valid());
    }

    #[test]
    fn a_symmetric_rig_is_laid_out_like_its_mirror_image_and_a_lopsided_one_is_not() {
        let rest = layout_of(&humanoid());
        let mirror = rest.mirrored();
        assert!(mirror.is_valid());
        assert!(rest.largest_angle_to(&mirror) < 1e-9, "{mirror:?}");
        assert_eq!(mirror.mirrored(), rest);
        // One forearm raised at rest: the mirror image has it on the other side.
        let mut lopsided = rest;
        lopsided.forearms[0] = DVec3::X;
        assert!(!lopsided.is_like(&lopsided.mirrored()));
        // Lying along another axis, the mirror is taken across that rig's own hips.
        let lying = layout_of(&turned(DQuat::from_rotation_z(
            -std::f64::consts::FRAC_PI_2,
        )));
        assert!(lying.largest_angle_to(&lying.mirrored()) < 1e-9);
    }

    #[test]
    fn a_direction_that_is_not_a_unit_vector_is_invalid() {
        let mut rest = layout_of(&humanoid());
        rest.neck *= 0.5;
        assert!(!rest.is_valid());
        rest.neck = DVec3::new(f64::NAN, 0.0, 0.0);
        assert!(!rest.is_valid());
    }
}
