//! Cross-effector use of style features (§8 of the paper, its future work): one effector's
//! deltas applied to another, so that a right-hand example serves a left-hand input
//! ([`mirrored`]) and a punch style serves a kick ([`remapped`]).
//!
//! # Mirroring
//!
//! Every posture number lives in a body frame built from joint positions (X to the body's
//! left, Y up, Z forward), in a heading frame (a turn about Y), or in a motion-direction frame
//! (Z along a displacement, Y up made perpendicular, X = Y × Z). Mirroring a motion across its
//! sagittal plane, the reflection `S: x → −x`, maps each of these frames `F` to `S F S` (the
//! hip and shoulder lines run from the new right to the new left joint, which are the old left
//! and right mirrored; a mirrored displacement gives the mirrored motion frame). So, in every
//! frame alike:
//!
//! - a position or velocity `(x, y, z)` becomes `(−x, y, z)`;
//! - a rotation `Q` becomes `S Q S`, whose rotation vector (an axial vector) is
//!   `(x, −y, −z)`;
//! - the left and right hand and foot fields exchange.
//!
//! This holds for postures and for their differences, so for key and trajectory deltas and
//! for the statistics' means alike; spreads only exchange sides. Applying a mirrored set to a
//! mirrored input gives the mirror of what the set does to the input (the crate's tests check
//! it on generated clips).
//!
//! A gait's keytimes start at a left heel strike (left, right, left). Mirrored, the left
//! strike is the right one: the mirrored cycle starts at what was its middle key. So for
//! cyclic features the two segments (time warps, duration ratios, trajectory deltas) swap,
//! the middle key delta becomes the first and last, and the shared first-and-last one becomes
//! the middle. The descriptive keytimes keep their first and last frames and swap their
//! segment lengths, so that mirroring twice gives the features back exactly.
//!
//! # Hands onto feet
//!
//! [`remapped`] exchanges the arms and the legs: the hand deltas drive the feet and the foot
//! deltas the hands, on the same side; an exchange across sides is a mirror as well. Hand
//! positions are stored in arm lengths from the shoulder in the shoulder frame and feet in leg
//! lengths from the hip in the pelvis frame, so a delta moves the other limb by the same share
//! of its own length: a punch that reaches a tenth of an arm further becomes a kick that
//! reaches a tenth of a leg further. No further scaling is needed, and the two bodies' limb
//! lengths in [`MotionInfo`] stay as they are (they describe the example).
//!
//! For actions the effector deltas are in each segment's motion-direction frame, so "further
//! along the strike" carries over to whichever way the kick goes. Orientation deltas have no
//! counterpart: a wrist's turn is not an ankle's (a punch's fist rolling over would roll the
//! foot onto its side), so the remapped hand and foot orientation deltas are zero and their
//! statistics are made to show no change. Trunk, pelvis and neck fields are the whole body's
//! and are kept. The trunk is not an effector: remapping from or onto it is an error.

use ndarray::Array2;

use crate::body::descriptors::Descriptors;
use crate::body::posture::{FIELDS, Field, FieldKind, Mover, POSTURE_LEN};
use crate::style::features::{MotionInfo, StyleFeatures};
use crate::style::statistics::Statistics;

/// Why a feature set cannot be remapped.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RemapError {
    #[error("the trunk is not an end effector: only hands and feet remap (asked {from} → {to})")]
    Trunk {
        from: &'static str,
        to: &'static str,
    },
}

/// A stored set used for another effector than its own: its deltas taken `from` one hand
/// or foot `to` another ([`remapped`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Remapping {
    pub from: Mover,
    pub to: Mover,
}

/// As `{"from": "left_hand", "to": "right_hand", "mirror": true, "limb_exchange": false}`:
/// effectors by name, as everywhere else in styledb's JSON.
impl serde::Serialize for Remapping {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("Remapping", 4)?;
        s.serialize_field("from", self.from.name())?;
        s.serialize_field("to", self.to.name())?;
        s.serialize_field("mirror", &self.is_mirror())?;
        s.serialize_field("limb_exchange", &self.is_limb_exchange())?;
        s.end()
    }
}

impl Remapping {
    /// Whether the sides differ (left ↔ right).
    pub fn is_mirror(self) -> bool {
        side(self.from) != side(self.to)
    }

    /// Whether a hand becomes a foot or a foot a hand.
    pub fn is_limb_exchange(self) -> bool {
        is_hand(self.from) != is_hand(self.to)
    }

    /// "mirrored", "remapped" or "mirrored and remapped", and from what to what, for a
    /// person: `mirrored from left_hand to right_hand`.
    pub fn to_phrase(self) -> String {
        let how = match (self.is_mirror(), self.is_limb_exchange()) {
            (true, false) => "mirrored",
            (false, true) => "remapped",
            _ => "mirrored and remapped",
        };
        format!("{how} from {} to {}", self.from.name(), self.to.name())
    }
}

/// The side of a hand or foot: 0 left, 1 right; `None` for the trunk.
fn side(mover: Mover) -> Option<usize> {
    match mover {
        Mover::LeftHand | Mover::LeftFoot => Some(0),
        Mover::RightHand | Mover::RightFoot => Some(1),
        Mover::Trunk => None,
    }
}

fn is_hand(mover: Mover) -> bool {
    matches!(mover, Mover::LeftHand | Mover::RightHand)
}

/// The mover on the other side of the body (the trunk is its own mirror).
pub fn mirrored_mover(mover: Mover) -> Mover {
    match mover {
        Mover::LeftHand => Mover::RightHand,
        Mover::RightHand => Mover::LeftHand,
        Mover::LeftFoot => Mover::RightFoot,
        Mover::RightFoot => Mover::LeftFoot,
        Mover::Trunk => Mover::Trunk,
    }
}

/// The mover on the other limb of the same side: a hand's foot, a foot's hand.
fn exchanged_mover(mover: Mover) -> Mover {
    match mover {
        Mover::LeftHand => Mover::LeftFoot,
        Mover::LeftFoot => Mover::LeftHand,
        Mover::RightHand => Mover::RightFoot,
        Mover::RightFoot => Mover::RightHand,
        Mover::Trunk => Mover::Trunk,
    }
}

/// Where [`remapped`]`(_, from, to)` takes the deltas of `mover`: `from` goes to `to`, and
/// every other mover goes where the same mirror and limb exchange take it.
///
/// # Errors
/// [`RemapError::Trunk`] if `from` or `to` is the trunk.
pub fn remapped_mover(mover: Mover, from: Mover, to: Mover) -> Result<Mover, RemapError> {
    let (mirror, exchange) = remap_steps(from, to)?;
    let mut m = mover;
    if mirror {
        m = mirrored_mover(m);
    }
    if exchange {
        m = exchanged_mover(m);
    }
    Ok(m)
}

/// A travel direction `(x, z)` in the body frame (as descriptors store it), mirrored.
pub fn mirrored_direction(direction: [f64; 2]) -> [f64; 2] {
    [-direction[0], direction[1]]
}

/// Per-mover values in [`Mover::ALL`] order (as descriptors store activities), mirrored.
pub fn mirrored_activity(activity: [f64; 5]) -> [f64; 5] {
    Mover::ALL.map(|m| activity[mirrored_mover(m).index()])
}

/// Per-mover values in [`Mover::ALL`] order (as descriptors store activities) of an example
/// remapped from `from` to `to`: each mover's value goes where [`remapped_mover`] takes it.
/// Hands are measured in arm lengths and feet in leg lengths, so the values carry over as
/// they are.
///
/// # Errors
/// [`RemapError::Trunk`] if `from` or `to` is the trunk.
pub fn remapped_activity(
    activity: [f64; 5],
    from: Mover,
    to: Mover,
) -> Result<[f64; 5], RemapError> {
    let mut out = [0.0; 5];
    for m in Mover::ALL {
        out[remapped_mover(m, from, to)?.index()] = activity[m.index()];
    }
    Ok(out)
}

/// A travel direction `(x, z)` in the body frame of an example remapped from `from` to `to`:
/// mirrored when the sides differ, as it is otherwise (exchanging limbs does not move the
/// body).
///
/// # Errors
/// [`RemapError::Trunk`] if `from` or `to` is the trunk.
pub fn remapped_direction(
    direction: [f64; 2],
    from: Mover,
    to: Mover,
) -> Result<[f64; 2], RemapError> {
    let (mirror, _) = remap_steps(from, to)?;
    Ok(if mirror {
        mirrored_direction(direction)
    } else {
        direction
    })
}

/// Whether going from `from` to `to` mirrors and whether it exchanges arms and legs.
fn remap_steps(from: Mover, to: Mover) -> Result<(bool, bool), RemapError> {
    match (side(from), side(to)) {
        (Some(a), Some(b)) => Ok((a != b, is_hand(from) != is_hand(to))),
        _ => Err(RemapError::Trunk {
            from: from.name(),
            to: to.name(),
        }),
    }
}

/// The field on the other side of the body (pelvis, trunk and neck fields are their own).
fn mirrored_field(field: Field) -> Field {
    match field {
        Field::LeftHandPosition => Field::RightHandPosition,
        Field::LeftHandOrientation => Field::RightHandOrientation,
        Field::RightHandPosition => Field::LeftHandPosition,
        Field::RightHandOrientation => Field::LeftHandOrientation,
        Field::LeftFootPosition => Field::RightFootPosition,
        Field::LeftFootOrientation => Field::RightFootOrientation,
        Field::RightFootPosition => Field::LeftFootPosition,
        Field::RightFootOrientation => Field::LeftFootOrientation,
        Field::LeftElbowPosition => Field::RightElbowPosition,
        Field::RightElbowPosition => Field::LeftElbowPosition,
        Field::LeftShoulderPosition => Field::RightShoulderPosition,
        Field::RightShoulderPosition => Field::LeftShoulderPosition,
        other => other,
    }
}

/// The field of the other limb on the same side.
fn exchanged_field(field: Field) -> Field {
    match field {
        Field::LeftHandPosition => Field::LeftFootPosition,
        Field::LeftFootPosition => Field::LeftHandPosition,
        Field::RightHandPosition => Field::RightFootPosition,
        Field::RightFootPosition => Field::RightHandPosition,
        Field::LeftHandOrientation => Field::LeftFootOrientation,
        Field::LeftFootOrientation => Field::LeftHandOrientation,
        Field::RightHandOrientation => Field::RightFootOrientation,
        Field::RightFootOrientation => Field::RightHandOrientation,
        other => other,
    }
}

fn is_effector_orientation(field: Field) -> bool {
    matches!(
        field,
        Field::LeftHandOrientation
            | Field::RightHandOrientation
            | Field::LeftFootOrientation
            | Field::RightFootOrientation
    )
}

/// Whether an exchange of arms and legs leaves `field` without a counterpart (the elbows
/// and the shoulders: the posture has no knees, and no hips over a pelvic girdle), so that
/// it is not carried over.
fn has_no_counterpart(field: Field) -> bool {
    matches!(field, Field::LeftElbowPosition | Field::RightElbowPosition) || field.is_shoulder()
}

/// The signs a mirror gives a field's three numbers: a vector negates x, a rotation vector
/// (axial) negates y and z.
fn mirror_signs(field: Field) -> [f64; 3] {
    match field.kind() {
        FieldKind::Vector => [-1.0, 1.0, 1.0],
        FieldKind::Rotation => [1.0, -1.0, -1.0],
    }
}

/// Posture numbers (a posture or a delta) mirrored; `signed = false` only exchanges sides
/// (for spreads, which have no sign). Anything but a whole posture is returned as it is: a
/// validated feature set has no such rows, and a remap must not panic on one that was not.
fn mirror_numbers(values: &[f64], signed: bool) -> Vec<f64> {
    if values.len() != POSTURE_LEN {
        return values.to_vec();
    }
    let mut out = vec![0.0; POSTURE_LEN];
    for field in FIELDS {
        let signs = if signed {
            mirror_signs(field)
        } else {
            [1.0; 3]
        };
        let to = mirrored_field(field).start();
        for (k, sign) in signs.iter().enumerate() {
            out[to + k] = sign * values[field.start() + k];
        }
    }
    out
}

/// Posture numbers with arms and legs exchanged; effector orientations, and the elbows and
/// shoulders, which have no counterpart, set to `orientation`.
fn exchange_numbers(values: &[f64], orientation: f64) -> Vec<f64> {
    if values.len() != POSTURE_LEN {
        return values.to_vec();
    }
    let mut out = vec![0.0; POSTURE_LEN];
    for field in FIELDS {
        let to = exchanged_field(field).start();
        for k in 0..3 {
            out[to + k] = if is_effector_orientation(field) || has_no_counterpart(field) {
                orientation
            } else {
                values[field.start() + k]
            };
        }
    }
    out
}

fn map_rows(a: &Array2<f64>, f: impl Fn(&[f64]) -> Vec<f64>) -> Array2<f64> {
    let mut out = a.clone();
    for mut row in out.rows_mut() {
        let mapped = f(&row.to_vec());
        row.iter_mut().zip(mapped).for_each(|(v, m)| *v = m);
    }
    out
}

/// Whether mirroring moves the cycle's start to its middle key: a gait of the automatic
/// keytimes' shape (left strike, right strike, left strike).
fn swaps_segments(f: &StyleFeatures) -> bool {
    f.base.cyclic
        && f.key_deltas.len() == 3
        && f.time_warps.len() == 2
        && f.duration_ratios.len() == 2
        && f.trajectory_deltas.len() == 2
}

fn swapped_info(info: &MotionInfo) -> MotionInfo {
    let mut out = info.clone();
    if let [a, b, c] = info.keytimes[..] {
        // First and last frames kept, segment lengths swapped; `b ≤ c` keeps it in range.
        if a <= b && b <= c {
            out.keytimes = vec![a, a + (c - b), c];
        }
    }
    if info.segment_seconds.len() == 2 {
        out.segment_seconds = vec![info.segment_seconds[1], info.segment_seconds[0]];
    }
    out
}

/// The features mirrored across the body's sagittal plane: what the example does with its
/// right hand, done with the left (see the module documentation). An involution:
/// `mirrored(&mirrored(f)) == f` (for a gait, one whose cycle closes, as extraction makes it).
pub fn mirrored(features: &StyleFeatures) -> StyleFeatures {
    let f = features;
    let mut out = f.clone();
    out.key_deltas = f
        .key_deltas
        .iter()
        .map(|k| mirror_numbers(k, true))
        .collect();
    out.trajectory_deltas = f
        .trajectory_deltas
        .iter()
        .map(|q| map_rows(q, |r| mirror_numbers(r, true)))
        .collect();
    out.statistics = f.statistics.as_ref().map(|(base, reference)| {
        let mirror = |s: &Statistics| Statistics {
            mean: mirror_numbers(&s.mean, true),
            spread: mirror_numbers(&s.spread, false),
        };
        (mirror(base), mirror(reference))
    });
    // Mirrored joint rotations are measured from the mirror image of the reference's rest
    // pose: they compare with an input's where its rig is laid out like that image (a rig
    // whose rest pose is symmetric is).
    out.rest = f.rest.map(|r| r.mirrored());
    out.wrists = f.wrists.map(|w| crate::style::features::WristBends {
        base: [w.base[1], w.base[0]],
        reference: [w.reference[1], w.reference[0]],
    });
    out.base_descriptors = f.base_descriptors.as_ref().map(|d| Descriptors {
        activity: mirrored_activity(d.activity),
        primary_effector: d
            .primary_effector
            .and_then(Mover::from_index)
            .map(|m| mirrored_mover(m).index()),
        direction: mirrored_direction(d.direction),
        ..d.clone()
    });
    if swaps_segments(f) {
        let k = &out.key_deltas;
        // The closing key is shared by the cycle's first and last: their mean is it.
        let ends: Vec<f64> = k[0].iter().zip(&k[2]).map(|(a, b)| 0.5 * (a + b)).collect();
        out.key_deltas = vec![k[1].clone(), ends, k[1].clone()];
        out.time_warps.swap(0, 1);
        out.duration_ratios.swap(0, 1);
        out.trajectory_deltas.swap(0, 1);
        out.base = swapped_info(&f.base);
        out.reference = swapped_info(&f.reference);
    }
    out
}

/// Arms and legs exchanged (see the module documentation).
fn exchanged(features: &StyleFeatures) -> StyleFeatures {
    let f = features;
    let mut out = f.clone();
    out.key_deltas = f
        .key_deltas
        .iter()
        .map(|k| exchange_numbers(k, 0.0))
        .collect();
    out.trajectory_deltas = f
        .trajectory_deltas
        .iter()
        .map(|q| map_rows(q, |r| exchange_numbers(r, 0.0)))
        .collect();
    // Orientation means zero in both and spreads zero in both: no shift, a ratio of one.
    out.statistics = f.statistics.as_ref().map(|(base, reference)| {
        let exchange = |s: &Statistics| Statistics {
            mean: exchange_numbers(&s.mean, 0.0),
            spread: exchange_numbers(&s.spread, 0.0),
        };
        (exchange(base), exchange(reference))
    });
    // Exchanged statistics put a hand's means in a foot's fields: their values compare with
    // no input's, so the set is not anchored at all, and its hands, which were feet, say
    // nothing of how far a wrist bends.
    out.rest = None;
    out.wrists = None;
    out
}

/// The features of an example whose primary effector is `from`, made to drive `to` instead:
/// a mirror when the sides differ, an exchange of arms and legs when one is a hand and the
/// other a foot (see the module documentation), both for a right-hand punch onto a left-foot
/// kick. `from == to` gives the features as they are. Every other effector goes where
/// [`remapped_mover`] says.
///
/// Remapping there and back gives the features again, but for the hand and foot orientation
/// deltas when arms and legs were exchanged, which have no counterpart and become zero.
///
/// # Errors
/// [`RemapError::Trunk`] if `from` or `to` is the trunk.
pub fn remapped(
    features: &StyleFeatures,
    from: Mover,
    to: Mover,
) -> Result<StyleFeatures, RemapError> {
    let (mirror, exchange) = remap_steps(from, to)?;
    let mut out = if mirror {
        mirrored(features)
    } else {
        features.clone()
    };
    if exchange {
        out = exchanged(&out);
    }
    // The base as it would have been, acted that way round: what moved `from` moves `to`.
    out.base_descriptors = match &features.base_descriptors {
        Some(d) => Some(Descriptors {
            activity: remapped_activity(d.activity, from, to)?,
            primary_effector: d
                .primary_effector
                .and_then(Mover::from_index)
                .map(|m| remapped_mover(m, from, to).map(Mover::index))
                .transpose()?,
            direction: remapped_direction(d.direction, from, to)?,
            ..d.clone()
        }),
        None => None,
    };
    Ok(out)
}

/// The hand or foot whose position deltas are largest (the sum of squares over the key and
/// trajectory deltas): the effector a feature set's style mostly moves, which is what
/// [`remapped`] needs as its `from` when the example's primary effector is not at hand (a
/// feature file does not record it). `None` when no hand or foot moves at all.
pub fn strongest_effector(features: &StyleFeatures) -> Option<Mover> {
    let energy = |field: Field| -> f64 {
        let of = |row: &[f64]| -> f64 {
            row.get(field.range())
                .map_or(0.0, |v| v.iter().map(|x| x * x).sum())
        };
        let keys: f64 = features.key_deltas.iter().map(|k| of(k)).sum();
        let paths: f64 = features
            .trajectory_deltas
            .iter()
            .flat_map(|q| q.rows().into_iter().map(|r| of(&r.to_vec())))
            .sum();
        keys + paths
    };
    Mover::ALL
        .into_iter()
        .filter(|&m| m != Mover::Trunk)
        .map(|m| (m, energy(m.field())))
        .filter(|&(_, e)| e.is_finite() && e > 0.0)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(m, _)| m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn movers_map_as_the_body_does() {
        use Mover::*;
        assert_eq!(remapped_mover(RightHand, RightHand, LeftFoot), Ok(LeftFoot));
        assert_eq!(remapped_mover(LeftHand, RightHand, LeftFoot), Ok(RightFoot));
        assert_eq!(remapped_mover(RightFoot, RightHand, LeftFoot), Ok(LeftHand));
        assert_eq!(remapped_mover(Trunk, RightHand, LeftFoot), Ok(Trunk));
        assert_eq!(remapped_mover(LeftFoot, LeftHand, LeftHand), Ok(LeftFoot));
        assert!(remapped_mover(LeftFoot, Trunk, LeftHand).is_err());
        for m in Mover::ALL {
            assert_eq!(mirrored_mover(mirrored_mover(m)), m);
        }
        let a = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(mirrored_activity(a), [2.0, 1.0, 4.0, 3.0, 5.0]);
        assert_eq!(mirrored_direction([0.5, 0.8]), [-0.5, 0.8]);
        // A right-hand example onto a left foot: its right hand's activity is the left
        // foot's, its left foot's the right hand's; the trunk keeps its own.
        let r = remapped_activity(a, RightHand, LeftFoot).unwrap();
        assert_eq!(r, [4.0, 3.0, 2.0, 1.0, 5.0]);
        assert_eq!(
            remapped_activity(a, LeftHand, LeftFoot).unwrap(),
            [3.0, 4.0, 1.0, 2.0, 5.0]
        );
        assert_eq!(
            remapped_direction([0.5, 0.8], RightHand, LeftFoot),
            Ok([-0.5, 0.8])
        );
        assert_eq!(
            remapped_direction([0.5, 0.8], RightHand, RightFoot),
            Ok([0.5, 0.8])
        );
        assert!(remapped_activity(a, Trunk, LeftFoot).is_err());
    }

    #[test]
    fn a_mirror_negates_lateral_positions_and_the_other_rotation_components() {
        let values: Vec<f64> = (0..POSTURE_LEN).map(|k| k as f64 + 1.0).collect();
        let m = mirror_numbers(&values, true);
        let at = |v: &[f64], f: Field| [v[f.start()], v[f.start() + 1], v[f.start() + 2]];
        // The right hand's position (7, 8, 9) is the mirrored left hand's, x negated.
        assert_eq!(at(&m, Field::LeftHandPosition), [-7.0, 8.0, 9.0]);
        // The left foot's orientation (16, 17, 18) is the right foot's, y and z negated.
        assert_eq!(at(&m, Field::RightFootOrientation), [16.0, -17.0, -18.0]);
        assert_eq!(at(&m, Field::PelvisAbsoluteVelocity), [-25.0, 26.0, 27.0]);
        assert_eq!(at(&m, Field::BackRotation), [34.0, -35.0, -36.0]);
        // Spreads only change sides.
        let s = mirror_numbers(&values, false);
        assert_eq!(at(&s, Field::LeftHandPosition), [7.0, 8.0, 9.0]);
        // A row that is not a posture is left alone rather than panicking.
        assert_eq!(mirror_numbers(&[1.0, 2.0], true), vec![1.0, 2.0]);
    }

    #[test]
    fn exchanging_limbs_moves_positions_and_drops_orientations() {
        let values: Vec<f64> = (0..POSTURE_LEN).map(|k| k as f64 + 1.0).collect();
        let x = exchange_numbers(&values, 0.0);
        let at = |v: &[f64], f: Field| [v[f.start()], v[f.start() + 1], v[f.start() + 2]];
        assert_eq!(at(&x, Field::RightFootPosition), [7.0, 8.0, 9.0]);
        assert_eq!(at(&x, Field::RightHandPosition), [19.0, 20.0, 21.0]);
        assert_eq!(at(&x, Field::LeftFootOrientation), [0.0; 3]);
        assert_eq!(at(&x, Field::NeckRotation), [37.0, 38.0, 39.0]);
    }

    #[test]
    fn the_trunk_does_not_remap() {
        let e = remap_steps(Mover::Trunk, Mover::RightFoot).unwrap_err();
        assert!(e.to_string().contains("trunk → right foot"), "{e}");
    }
}
