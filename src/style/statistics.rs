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

use crate::body::posture::{self, FIELDS, FieldKind, POSTURE_LEN, Posture};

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
        let first = postures[0];
        let n = postures.len() as f64;
        let mut mean_offset = Posture::ZERO;
        for p in postures {
            let d = posture::difference(p, &first);
            for (m, v) in mean_offset.iter_mut().zip(d.iter()) {
                *m += v / n;
            }
        }
        let mean = posture::add(&first, &mean_offset);
        let mut spread = [0.0; POSTURE_LEN];
        for p in postures {
            let d = posture::difference(p, &mean);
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

    /// The same change of the mean, with every spread kept as it is.
    pub fn without_spread(self) -> StatisticsChange {
        StatisticsChange {
            ratio: [1.0; POSTURE_LEN],
            ..self
        }
    }
}

/// The posture delta that gives `input` (a posture of a range whose statistics are
/// `input_stats`) the change `change`: its deviation from its mean scaled, the mean shifted.
/// Absolute travel is not changed.
pub fn transfer(input: &Posture, input_stats: &Statistics, change: &StatisticsChange) -> Posture {
    let deviation = posture::difference(input, &input_stats.mean());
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
            let out = posture::add(b, &transfer(b, &sb, &change));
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
            let d = transfer(b, &sb, &change).get(Field::LeftHandPosition);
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
