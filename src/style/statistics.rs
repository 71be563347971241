//! Posture statistics of a keyed range and the transfer of their change: the style as a shift
//! of each posture number's mean and a ratio of its spread (what AdaIN-style transfer does
//! with feature statistics), rather than as the example's own time-varying trajectory.
//!
//! The paper's trajectory deltas ΔQ(t) carry the example's timing and path: a walk's arm swing
//! laid over a run. A style that lowers the arms and swings them less carries across actions
//! as "lower by this much, swing this much less", which is what [`Statistics`] record: over
//! the keyed range of the base and of the reference, each field's mean posture and each
//! number's spread about it. Applied to an input, the output keeps the input's own movement
//! about its own mean, shifted by the example's change of mean and scaled by its change of
//! spread ([`transfer`]).
//!
//! Rotation fields are averaged as rotation vectors relative to the range's first posture,
//! so that a rig whose joint axes put a hand near half a turn from its body frame (where
//! rotation vectors flip) averages as well as any other.

use serde::{Deserialize, Serialize};

use crate::body::posture::{self, FIELDS, FieldKind, POSTURE_LEN, Posture, Rotated};

/// Spread ratios are bounded to this factor either way: a field that barely moves in the
/// base would otherwise give an unbounded ratio.
pub const MAX_SPREAD_RATIO: f64 = 2.0;

/// The mean posture of a range and each number's spread about it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Statistics {
    pub mean: Vec<f64>,
    pub spread: Vec<f64>,
}

impl Statistics {
    /// The statistics of `postures` (at least one).
    ///
    /// # Panics
    /// If `postures` is empty.
    pub fn of(postures: &[Posture]) -> Statistics {
        // Each posture is taken a difference of twice (from the first, from the mean).
        let rotated: Vec<Rotated> = postures.iter().map(|&p| Rotated::new(p)).collect();
        let mean = mean_of_rotated(&rotated);
        let rotated_mean = Rotated::new(mean);
        let n = postures.len() as f64;
        let mut spread = [0.0; POSTURE_LEN];
        for p in &rotated {
            let d = posture::rotated_difference(p, &rotated_mean);
            for (s, v) in spread.iter_mut().zip(d.iter()) {
                *s += v * v / n;
            }
        }
        Statistics {
            mean: mean.to_vec(),
            spread: spread.iter().map(|v| v.sqrt()).collect(),
        }
    }

    pub fn mean(&self) -> Posture {
        Posture::from_slice(&self.mean).unwrap_or_default()
    }

    /// The mean of [`Statistics::of`] alone, for a reader of no spread (an input's, which
    /// is anchored and shifted but never scaled by its own spread).
    ///
    /// # Panics
    /// If `postures` is empty.
    pub fn mean_of(postures: &[Posture]) -> Posture {
        let rotated: Vec<Rotated> = postures.iter().map(|&p| Rotated::new(p)).collect();
        mean_of_rotated(&rotated)
    }
}

/// The mean posture of `postures` (at least one): rotations averaged as rotation vectors
/// relative to the first.
fn mean_of_rotated(postures: &[Rotated]) -> Posture {
    let first = &postures[0];
    let n = postures.len() as f64;
    let mut mean_offset = Posture::ZERO;
    for p in postures {
        let d = posture::rotated_difference(p, first);
        for (m, v) in mean_offset.iter_mut().zip(d.iter()) {
            *m += v / n;
        }
    }
    posture::add(&first.posture, &mean_offset)
}

/// What a style changes in the statistics: per number, the shift of the mean (a posture
/// difference) and the ratio of the spreads.
#[derive(Clone, Debug, PartialEq)]
pub struct StatisticsChange {
    pub shift: Posture,
    pub ratio: [f64; POSTURE_LEN],
}

impl StatisticsChange {
    /// From `base` to `reference`.
    pub fn between(base: &Statistics, reference: &Statistics) -> StatisticsChange {
        let shift = posture::difference(&reference.mean(), &base.mean());
        let ratio = std::array::from_fn(|k| {
            let (b, r) = (base.spread[k], reference.spread[k]);
            if b > 1e-6 && r > 1e-6 {
                (r / b).clamp(1.0 / MAX_SPREAD_RATIO, MAX_SPREAD_RATIO)
            } else {
                1.0
            }
        });
        StatisticsChange { shift, ratio }
    }

    /// The same change with only the fields `keep` says kept: the others' means and
    /// spreads left as they are.
    pub fn only(self, keep: impl Fn(posture::Field) -> bool) -> StatisticsChange {
        let mut out = StatisticsChange {
            shift: Posture::ZERO,
            ratio: [1.0; POSTURE_LEN],
        };
        for f in FIELDS.into_iter().filter(|&f| keep(f)) {
            out.shift.set(f, self.shift.get(f));
            for k in f.range() {
                out.ratio[k] = self.ratio[k];
            }
        }
        out
    }

    /// The same change of the mean, with every spread kept as it is.
    pub fn without_spread(self) -> StatisticsChange {
        StatisticsChange {
            ratio: [1.0; POSTURE_LEN],
            ..self
        }
    }
}

/// How far, by default, the output's mean posture goes from the input's mean plus the
/// style's change towards the reference's own mean ([`anchor_correction`]).
///
/// A style's change of mean is measured between two takes of one action; applied to another
/// action, it assumes that the style changes that action as it changed the example's, on top
/// of everything in which the two actions differ. The actor's styled takes say otherwise:
/// over the 14 styles of the Bandai-Namco set, a styled backward walk holds its hands as the
/// same style's forward walk does (3–20° apart for most styles), while the neutral backward
/// walk turns them 100–125° from the neutral walk, and the change of the walks added to the
/// neutral backward walk leaves them further from the styled one than it was. Neither
/// estimate is right everywhere: the input plus the change is exact where a style adds to
/// an action, the reference's own mean where a style holds its posture whatever the
/// action. Halfway between them halves the larger error of the two, and where the input is
/// the base (the identity) both are the same.
pub const ANCHOR_WEIGHT: f64 = 0.5;

/// What an anchor may move, by what the example and the input have in common
/// ([`anchor_correction`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AnchorScope {
    /// The reference and the input are laid out alike at rest, so that their joint
    /// rotations compare ([`posture::Field::is_rest_relative`]).
    pub same_rest_layout: bool,
    /// The example and the input are both gaits (cyclic), whose arms are carried rather
    /// than acting: where the hands and elbows are is then part of the carriage.
    pub gaits: bool,
    /// The input is another action than the example's (its change is shifted onto it,
    /// [`crate::style::apply::Transfer::Shift`]): how far each hand and elbow reach from
    /// the shoulder, how bent the arm is, is the input's action's, and only the arm's
    /// direction is anchored.
    pub reach_kept: bool,
}

/// The correction that moves a style's change of mean (from `base` to `reference`), applied
/// to an input whose mean posture is `input_mean`, `weight` of the way towards the change that
/// would give the input the reference's own mean (see [`ANCHOR_WEIGHT`]): for vectors
/// `weight · (base − input)`, for rotations the difference of the rotation vectors of the
/// two changes slerped by `weight` and of the change alone.
///
/// What is anchored is the body's carriage: how the hands, feet, pelvis, back and head are
/// turned, where the pelvis rides over its path and where the head sits over the shoulders;
/// and, between gaits (`scope.gaits`), where the hands and elbows are (onto another action,
/// `scope.reach_kept`, only which way they lie from the shoulder). Left at zero: travel;
/// where the feet are, which the ground and the contacts hold (anchored, a walk's feet on a
/// run with its lower hips were asked to go through the ground); where the hands and elbows
/// are in any other action, whose arms do the action (anchored, a guide's hand places moved
/// a bow's arms so far that the elbows swung over within a few frames, peaks 1.8 → 2.5
/// times the input's acceleration; on the 14 guide → bow cases the p99 went from 1.11 to
/// 1.38 times the input's); where the shoulders are over the clavicles, whose length and
/// start are the rig's own (the CMU rig's clavicles start together at the top of the spine,
/// the Bandai-Namco rig's 5 cm to either side of it), so that one rig's shoulders are no
/// place for another's; and, unless `scope.same_rest_layout`, the joint rotations, whose
/// values do not compare between rigs laid out differently at rest
/// ([`posture::Field::is_rest_relative`]). Application anchors only sets that know their
/// reference's rest layout ([`crate::style::features::StyleFeatures::rest`]).
///
/// A gait's arms swing about where the style carries them, whatever the legs do: over the
/// Bandai-Namco set, a styled backward walk holds its hands where the same style's forward
/// walk holds them (the neutral backward walk clasps them behind the back, 0.45 arm
/// lengths behind the shoulders), and a styled run carries its hands nearer the styled
/// walk's than the neutral run plus the walks' change does. Anchoring the arms' places
/// between gaits took the 28 walk → run and walk-back cases from +0.177 to +0.202 on the
/// signature and from +0.106 to +0.138 on the body statistics (the thirteen, before they
/// read the wrists; so are the numbers below), and the 14 dash → run
/// cases from +0.211 to +0.243 and from +0.164 to +0.312, at the acceleration they had.
///
/// How bent an arm is, though, belongs to the action: a run carries its elbows bent
/// whatever the style (the neutral run's mean elbow angle 131°, the active, angry and sad
/// runs' 78–90°), and a walk's reference holds its arms straighter. Anchored whole, a
/// walk's style drew the run's hands out and down (the elbow angle further from the
/// actor's than the input's in 9 of the 14 runs, the hand height in 8). So onto another
/// action (the shift, for an input far from the example) only the arms' direction is
/// anchored, each hand and elbow kept at the distance from the shoulder that the input and
/// the change give it; near inputs (a dash's style on a run), whose examples bend their
/// arms as the input does, are anchored whole. On the 28 cases that took the body
/// statistics from +0.138 to +0.151 (runs +0.085 → +0.104, backward walks +0.190 → +0.199;
/// the not-confident backward walk, whose styled take keeps its hands behind the back, back
/// from −0.069 to +0.158), the signature from +0.202 to +0.201. Anchored in direction
/// alone on the near dash → run too, the body statistics fell from +0.312 to +0.182.
pub fn anchor_correction(
    base: &Statistics,
    reference: &Statistics,
    input_mean: &Posture,
    weight: f64,
    scope: AnchorScope,
) -> Posture {
    let (b, r) = (base.mean(), reference.mean());
    let change = posture::difference(&r, &b);
    let to_reference = posture::difference(&r, input_mean);
    let mut out = Posture::ZERO;
    for f in FIELDS {
        if !is_anchored(f, scope) {
            continue;
        }
        let (c, t) = (change.get(f), to_reference.get(f));
        let v = match f.kind() {
            FieldKind::Vector if scope.reach_kept && f.is_arm_position() => {
                // The place the change alone gives, turned towards the anchored one about
                // the shoulder, at its own distance from it.
                let own = input_mean.get(f) + c;
                let anchored = own + (t - c) * weight;
                match anchored.try_normalize() {
                    Some(direction) => direction * own.length() - own,
                    None => (t - c) * weight,
                }
            }
            FieldKind::Vector => (t - c) * weight,
            FieldKind::Rotation => {
                let blended = posture::from_rotation_vector(c)
                    .slerp(posture::from_rotation_vector(t), weight);
                posture::to_rotation_vector(blended) - c
            }
        };
        out.set(f, v);
    }
    out
}

/// Whether [`anchor_correction`] moves field `f` within `scope`.
pub fn is_anchored(f: posture::Field, scope: AnchorScope) -> bool {
    let limb_kept = f.is_limb_position() && !(scope.gaits && f.is_arm_position());
    !(f.is_travel()
        || limb_kept
        || f.is_shoulder()
        || (f.is_rest_relative() && !scope.same_rest_layout))
}

/// The posture delta that gives `input` (a posture of a range whose mean posture is
/// `input_mean`) the change `change`: its deviation from its mean scaled, the mean shifted.
/// Absolute travel is not changed.
pub fn transfer(input: &Posture, input_mean: &Posture, change: &StatisticsChange) -> Posture {
    let deviation = posture::difference(input, input_mean);
    let mut delta = Posture::ZERO;
    for f in FIELDS {
        if f.is_travel() {
            continue;
        }
        let d = deviation.get(f);
        let s = change.shift.get(f);
        let r = f.range();
        let scaled = glam::DVec3::new(
            d.x * (change.ratio[r.start] - 1.0),
            d.y * (change.ratio[r.start + 1] - 1.0),
            d.z * (change.ratio[r.start + 2] - 1.0),
        );
        // Vectors add; for rotations both parts are small and compose by left
        // multiplication, which to first order is also a sum.
        let value = match f.kind() {
            FieldKind::Vector | FieldKind::Rotation => s + scaled,
        };
        delta.set(f, value);
    }
    delta
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::posture::Field;
    use glam::DVec3;

    fn posture_with(field: Field, v: DVec3) -> Posture {
        let mut p = Posture::ZERO;
        p.set(field, v);
        p
    }

    /// Two gaits on rigs laid out alike: everything a scope can let through.
    const GAITS: AnchorScope = AnchorScope {
        same_rest_layout: true,
        gaits: true,
        reach_kept: false,
    };

    fn statistics_at(mean: Posture) -> Statistics {
        Statistics::of(&[mean])
    }

    #[test]
    fn a_change_kept_for_some_fields_leaves_the_others_alone() {
        let neck = |x: f64| posture_with(Field::NeckRotation, DVec3::new(x, 0.0, 0.0));
        let base = Statistics::of(&[neck(0.2), neck(0.3)]);
        let [mut a, mut b] = [neck(0.5), neck(0.8)];
        a.set(Field::LeftHandPosition, DVec3::new(0.1, 0.2, 0.3));
        b.set(Field::LeftHandPosition, DVec3::new(0.2, 0.2, 0.3));
        let reference = Statistics::of(&[a, b]);
        let change = StatisticsChange::between(&base, &reference);
        let neck_x = Field::NeckRotation.range().start;
        assert!(
            (change.ratio[neck_x] - 2.0).abs() < 1e-9,
            "{:?}",
            change.ratio
        );
        let kept = change.clone().only(|f| f == Field::NeckRotation);
        assert_eq!(
            kept.shift.get(Field::NeckRotation),
            change.shift.get(Field::NeckRotation)
        );
        assert_eq!(kept.shift.get(Field::LeftHandPosition), DVec3::ZERO);
        for f in FIELDS {
            for k in f.range() {
                let wanted = if f == Field::NeckRotation {
                    change.ratio[k]
                } else {
                    1.0
                };
                assert_eq!(kept.ratio[k], wanted, "{}", f.name());
            }
        }
    }

    #[test]
    fn an_input_that_is_the_base_is_not_anchored() {
        let base = statistics_at(posture_with(Field::NeckRotation, DVec3::new(0.2, 0.0, 0.0)));
        let reference = statistics_at(posture_with(Field::NeckRotation, DVec3::new(0.6, 0.1, 0.0)));
        let c = anchor_correction(&base, &reference, &base.mean(), ANCHOR_WEIGHT, GAITS);
        assert!(c.iter().all(|v| v.abs() < 1e-12), "{c:?}");
    }

    #[test]
    fn a_vector_field_is_anchored_by_the_weight_of_the_input_from_the_base() {
        let field = Field::PelvisRelativePosition;
        let base = statistics_at(posture_with(field, DVec3::new(0.1, -0.9, 0.0)));
        let reference = statistics_at(posture_with(field, DVec3::new(0.2, -0.8, 0.1)));
        let input = statistics_at(posture_with(field, DVec3::new(0.1, -0.7, 0.3)));
        for weight in [0.0, 0.5, 1.0] {
            let c = anchor_correction(&base, &reference, &input.mean(), weight, GAITS).get(field);
            let expected = DVec3::new(0.0, -0.2, -0.3) * weight;
            assert!((c - expected).length() < 1e-12, "{weight}: {c}");
        }
        // At weight 1 the change and the correction give the input the reference's mean.
        let change = posture::difference(&reference.mean(), &base.mean()).get(field);
        let c = anchor_correction(&base, &reference, &input.mean(), 1.0, GAITS).get(field);
        let out = input.mean().get(field) + change + c;
        assert!((out - reference.mean().get(field)).length() < 1e-12);
    }

    #[test]
    fn a_rotation_is_anchored_along_the_slerp_between_the_two_changes() {
        let field = Field::BackRotation;
        let base = statistics_at(posture_with(field, DVec3::new(0.0, 0.0, 0.0)));
        let reference = statistics_at(posture_with(field, DVec3::new(0.4, 0.0, 0.0)));
        let input = statistics_at(posture_with(field, DVec3::new(0.0, 0.6, 0.0)));
        let change = posture::difference(&reference.mean(), &base.mean()).get(field);
        // Weight 1: the change and the correction take the input to the reference's mean.
        let c = anchor_correction(&base, &reference, &input.mean(), 1.0, GAITS).get(field);
        let out = posture::add(&input.mean(), &posture_with(field, change + c)).get(field);
        assert!((out - reference.mean().get(field)).length() < 1e-9, "{out}");
        // Halfway: the rotation between the two changes is halved.
        let to_reference = posture::difference(&reference.mean(), &input.mean()).get(field);
        let half =
            anchor_correction(&base, &reference, &input.mean(), 0.5, GAITS).get(field) + change;
        let angle = |a: DVec3, b: DVec3| {
            posture::to_rotation_vector(
                posture::from_rotation_vector(a) * posture::from_rotation_vector(b).inverse(),
            )
            .length()
        };
        let whole = angle(to_reference, change);
        assert!((angle(half, change) - 0.5 * whole).abs() < 1e-9);
        assert!((angle(half, to_reference) - 0.5 * whole).abs() < 1e-9);
    }

    #[test]
    fn feet_shoulders_travel_other_rigs_joint_rotations_and_arms_outside_gaits_are_not_anchored() {
        let mut base = Posture::ZERO;
        let mut input = Posture::ZERO;
        for f in FIELDS {
            let v = match f.kind() {
                FieldKind::Vector => DVec3::new(0.1, 0.2, 0.3),
                FieldKind::Rotation => DVec3::new(0.0, 0.3, 0.0),
            };
            input.set(f, v);
            base.set(f, -v);
        }
        let (base, input) = (statistics_at(base), statistics_at(input));
        let reference = base.clone();
        for same_rest_layout in [true, false] {
            for gaits in [true, false] {
                let scope = AnchorScope {
                    same_rest_layout,
                    gaits,
                    reach_kept: false,
                };
                let c = anchor_correction(&base, &reference, &input.mean(), 0.5, scope);
                for f in FIELDS {
                    let arm = matches!(
                        f,
                        Field::LeftHandPosition
                            | Field::RightHandPosition
                            | Field::LeftElbowPosition
                            | Field::RightElbowPosition
                    );
                    let foot = matches!(f, Field::LeftFootPosition | Field::RightFootPosition);
                    let kept = f.is_travel()
                        || foot
                        || (arm && !gaits)
                        || f.is_shoulder()
                        || (f.is_rest_relative() && !same_rest_layout);
                    let moved = c.get(f).length() > 1e-3;
                    assert_eq!(moved, !kept, "{} ({scope:?})", f.name());
                    assert_eq!(is_anchored(f, scope), !kept, "{}", f.name());
                }
            }
        }
    }

    #[test]
    fn onto_another_action_an_arm_keeps_its_reach_and_turns_towards_the_reference() {
        let field = Field::LeftHandPosition;
        // The base hangs the hand straight down, the reference a little forward; the input
        // (a run) carries it bent, higher and forward.
        let base = statistics_at(posture_with(field, DVec3::new(0.0, -0.9, 0.0)));
        let reference = statistics_at(posture_with(field, DVec3::new(0.0, -0.9, 0.3)));
        let input = statistics_at(posture_with(field, DVec3::new(0.1, -0.5, 0.3)));
        let far = AnchorScope {
            reach_kept: true,
            ..GAITS
        };
        let change = posture::difference(&reference.mean(), &base.mean()).get(field);
        let own = input.mean().get(field) + change;
        let out = own + anchor_correction(&base, &reference, &input.mean(), 0.5, far).get(field);
        // The change alone's distance from the shoulder…
        assert!(
            (out.length() - own.length()).abs() < 1e-12,
            "{out} against {own}"
        );
        // …turned part of the way towards where the whole anchor puts it.
        let whole =
            own + anchor_correction(&base, &reference, &input.mean(), 0.5, GAITS).get(field);
        let angle = |a: DVec3, b: DVec3| a.angle_between(b);
        assert!(angle(out, whole) < 1e-9, "{out} {whole}");
        assert!(angle(own, out) > 0.05);
        // A foot is never anchored, far or near.
        let foot = Field::LeftFootPosition;
        let c = anchor_correction(
            &statistics_at(posture_with(foot, DVec3::new(0.0, -0.9, 0.0))),
            &statistics_at(posture_with(foot, DVec3::new(0.0, -0.9, 0.3))),
            &posture_with(foot, DVec3::new(0.1, -0.5, 0.3)),
            0.5,
            far,
        );
        assert_eq!(c.get(foot), DVec3::ZERO);
    }

    #[test]
    fn statistics_of_a_swing_have_its_mean_and_spread() {
        let swing: Vec<Posture> = [-1.0, 1.0, -1.0, 1.0]
            .iter()
            .map(|&x| posture_with(Field::LeftHandPosition, DVec3::new(0.0, 0.5, x)))
            .collect();
        let s = Statistics::of(&swing);
        let mean = s.mean().get(Field::LeftHandPosition);
        assert!(
            (mean - DVec3::new(0.0, 0.5, 0.0)).length() < 1e-12,
            "{mean}"
        );
        let z = Field::LeftHandPosition.start() + 2;
        assert!((s.spread[z] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn transferring_a_change_to_the_base_itself_gives_the_reference() {
        let base: Vec<Posture> = [-1.0, 1.0]
            .iter()
            .map(|&x| posture_with(Field::RightHandPosition, DVec3::new(0.0, 0.0, x)))
            .collect();
        // The reference swings half as far about a lower mean.
        let reference: Vec<Posture> = [-0.5, 0.5]
            .iter()
            .map(|&x| posture_with(Field::RightHandPosition, DVec3::new(0.0, -0.2, x)))
            .collect();
        let (sb, sr) = (Statistics::of(&base), Statistics::of(&reference));
        let change = StatisticsChange::between(&sb, &sr);
        for (b, r) in base.iter().zip(&reference) {
            let out = posture::add(b, &transfer(b, &sb.mean(), &change));
            let d = posture::difference(&out, r);
            assert!(
                d.iter().all(|v| v.abs() < 1e-12),
                "{:?}",
                d.get(Field::RightHandPosition)
            );
        }
    }

    #[test]
    fn the_shift_alone_moves_every_posture_by_the_same_delta() {
        let base: Vec<Posture> = [-1.0, 1.0]
            .iter()
            .map(|&x| posture_with(Field::LeftHandPosition, DVec3::new(0.0, 0.0, x)))
            .collect();
        let reference: Vec<Posture> = [-0.5, 0.5]
            .iter()
            .map(|&x| posture_with(Field::LeftHandPosition, DVec3::new(0.0, -0.2, x)))
            .collect();
        let (sb, sr) = (Statistics::of(&base), Statistics::of(&reference));
        let change = StatisticsChange::between(&sb, &sr).without_spread();
        assert!(change.ratio.iter().all(|&r| r == 1.0));
        for b in &base {
            let d = transfer(b, &sb.mean(), &change).get(Field::LeftHandPosition);
            assert!((d - DVec3::new(0.0, -0.2, 0.0)).length() < 1e-12, "{d}");
        }
    }

    #[test]
    fn spread_ratios_are_bounded() {
        let still = Statistics {
            mean: vec![0.0; POSTURE_LEN],
            spread: vec![0.01; POSTURE_LEN],
        };
        let wild = Statistics {
            mean: vec![0.0; POSTURE_LEN],
            spread: vec![1.0; POSTURE_LEN],
        };
        let change = StatisticsChange::between(&still, &wild);
        assert!(change.ratio.iter().all(|&r| r == MAX_SPREAD_RATIO));
    }
}
