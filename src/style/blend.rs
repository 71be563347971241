//! Blending feature sets in feature space: several examples of a style (or of several styles)
//! made into one [`StyleFeatures`].
//!
//! A feature set is a set of *changes* from a base motion: time warps (a change of timing
//! from the identity warp), duration ratios, key-pose and trajectory deltas, and the change
//! of the posture statistics (a shift of the mean and a ratio of the spread). The blend is
//! the weighted sum of the changes:
//!
//! - key deltas, trajectory deltas and the statistics' shift: `Σ wᵢ·xᵢ` per number (rotation
//!   fields are small rotation vectors, which add like vectors to first order, as eq. 6 of the
//!   paper already assumes);
//! - time warps: `t + Σ wᵢ·(warpᵢ(t) − t)`, then kept in [0, 1], non-decreasing, from 0 to 1;
//! - duration ratios and spread ratios: `exp(Σ wᵢ·ln rᵢ)` (a change of scale sums in logs);
//! - the rests a non-cyclic action adds before and after it: `Σ wᵢ·(added seconds)ᵢ`.
//!
//! With weights summing to one this is a weighted mean; weights summing to two give twice the
//! mean change, as `--scale 2` would, and the scale of application multiplies on top of it.
//!
//! Each posture number's blended value is also multiplied by its factor in `keep` (1 keeps
//! it, 0 drops it): what a caller uses to shrink the numbers on which the examples disagree
//! (see [`crate::library::choice`]). [`agreement`] gives the usual factors.
//!
//! Only sets of the same structure blend: the same number of keytimes and segments and the
//! same resolution, so that key `j` and segment `s` mean the same event in each. The blend
//! takes the base and reference descriptions of its heaviest set (what the application reads
//! of them: cyclic or not, the segments' seconds) with the reference's seconds moved by the
//! blended change.

use ndarray::Array2;

use crate::body::posture::{self, POSTURE_LEN, Posture};
use crate::style::features::StyleFeatures;
use crate::style::statistics::{Statistics, StatisticsChange};

/// Why sets could not be blended.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BlendError {
    #[error("nothing to blend")]
    Empty,
    #[error("blend weight {0} is not a finite number")]
    Weight(f64),
    #[error(
        "feature set {index} has {found} ({keys} keytimes, {segments} segments) and the first \
         {wanted}: only sets of the same segments blend"
    )]
    Structure {
        index: usize,
        found: String,
        wanted: String,
        keys: usize,
        segments: usize,
    },
}

/// One set's structure, for messages and comparison.
fn structure(f: &StyleFeatures) -> (usize, usize, usize) {
    (f.keytime_count(), f.segment_count(), f.resolution)
}

/// Whether two sets have the same segment structure and so can be blended.
pub fn same_structure(a: &StyleFeatures, b: &StyleFeatures) -> bool {
    structure(a) == structure(b) && a.trajectory_deltas.len() == b.trajectory_deltas.len()
}

/// The statistics change of a set, none for a set of an old format without statistics.
fn change(f: &StyleFeatures) -> Option<StatisticsChange> {
    f.statistics
        .as_ref()
        .map(|(b, r)| StatisticsChange::between(b, r))
}

/// What a set changes on average per posture number: its statistics' shift of the mean, or,
/// for a set without statistics, the mean of its key deltas.
pub fn mean_change(f: &StyleFeatures) -> [f64; POSTURE_LEN] {
    if let Some(c) = change(f) {
        return *c.shift.as_array();
    }
    let n = f.key_deltas.len().max(1) as f64;
    std::array::from_fn(|k| {
        f.key_deltas
            .iter()
            .map(|d| d.get(k).copied().unwrap_or(0.0))
            .sum::<f64>()
            / n
    })
}

/// Per posture number, how far the weighted sets agree on the sign of their [`mean_change`]:
/// `|Σ wᵢ·xᵢ| / Σ |wᵢ|·|xᵢ|`, 1 when all change it the same way, 0 when their changes
/// cancel, and 1 for a number nobody changes. Weights should be non-negative.
pub fn agreement(sets: &[(&StyleFeatures, f64)]) -> [f64; POSTURE_LEN] {
    let changes: Vec<([f64; POSTURE_LEN], f64)> =
        sets.iter().map(|(f, w)| (mean_change(f), *w)).collect();
    std::array::from_fn(|k| {
        let signed: f64 = changes.iter().map(|(c, w)| w * c[k]).sum();
        let size: f64 = changes.iter().map(|(c, w)| w.abs() * c[k].abs()).sum();
        if size > 1e-12 {
            (signed.abs() / size).clamp(0.0, 1.0)
        } else {
            1.0
        }
    })
}

/// The weighted blend of `sets` (see the module documentation), each posture number
/// multiplied by its factor in `keep`.
///
/// # Errors
/// [`BlendError::Empty`] without sets, [`BlendError::Weight`] for a weight that is not
/// finite, [`BlendError::Structure`] when the sets' segments differ.
pub fn blend(
    sets: &[(&StyleFeatures, f64)],
    keep: &[f64; POSTURE_LEN],
) -> Result<StyleFeatures, BlendError> {
    let (first, _) = *sets.first().ok_or(BlendError::Empty)?;
    for (index, (f, w)) in sets.iter().enumerate() {
        if !w.is_finite() {
            return Err(BlendError::Weight(*w));
        }
        if !same_structure(first, f) {
            let (keys, segments, _) = structure(f);
            let (k0, s0, _) = structure(first);
            return Err(BlendError::Structure {
                index,
                found: format!("{} → {}", f.base.name, f.reference.name),
                wanted: format!("{k0} keytimes, {s0} segments"),
                keys,
                segments,
            });
        }
    }
    let heaviest = sets
        .iter()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .map_or(first, |(f, _)| *f);
    let weighted_sum = |value: &dyn Fn(&StyleFeatures) -> f64| -> f64 {
        sets.iter().map(|(f, w)| w * value(f)).sum()
    };

    let key_deltas = (0..first.keytime_count())
        .map(|j| {
            (0..POSTURE_LEN)
                .map(|k| {
                    keep[k] * weighted_sum(&|f| f.key_deltas[j].get(k).copied().unwrap_or(0.0))
                })
                .collect()
        })
        .collect();
    let trajectory_deltas = (0..first.trajectory_deltas.len())
        .map(|s| {
            let shape = first.trajectory_deltas[s].dim();
            Array2::from_shape_fn(shape, |(t, k)| {
                let factor = keep.get(k).copied().unwrap_or(1.0);
                factor
                    * weighted_sum(&|f| f.trajectory_deltas[s].get((t, k)).copied().unwrap_or(0.0))
            })
        })
        .collect();
    let time_warps = (0..first.segment_count())
        .map(|s| blend_warp(sets, s))
        .collect();
    let duration_ratios = (0..first.segment_count())
        .map(|s| weighted_sum(&|f| f.duration_ratios[s].max(1e-9).ln()).exp())
        .collect();

    let base = heaviest.base.clone();
    let mut reference = heaviest.reference.clone();
    reference.segment_seconds = base
        .segment_seconds
        .iter()
        .enumerate()
        .map(|(s, &seconds)| {
            let added = weighted_sum(&|f| {
                f.reference.segment_seconds.get(s).copied().unwrap_or(0.0)
                    - f.base.segment_seconds.get(s).copied().unwrap_or(0.0)
            });
            (seconds + added).max(0.0)
        })
        .collect();
    reference.name = sets
        .iter()
        .map(|(f, w)| format!("{w:.3}·{}", f.reference.name))
        .collect::<Vec<_>>()
        .join(" + ");

    Ok(StyleFeatures {
        resolution: first.resolution,
        key_deltas,
        time_warps,
        duration_ratios,
        trajectory_deltas,
        base,
        reference,
        statistics: blend_statistics(sets, heaviest, keep),
        // The blended reference statistics are the heaviest set's base moved by every
        // set's change: their joint rotations are measured as on the heaviest's rig only if
        // every set's was laid out alike.
        rest: heaviest.rest.filter(|r| {
            sets.iter()
                .all(|(f, _)| f.rest.is_some_and(|other| r.is_like(&other)))
        }),
        // The blend's base is the heaviest set's (above), and so is what kind of motion it is.
        base_descriptors: heaviest.base_descriptors.clone(),
        // Its wrists too, bent further by every set's change of how far they bend at most.
        wrists: blend_wrists(sets, heaviest),
    })
}

/// The blend's wrist bends: the heaviest set's base's, and the reference's moved from them by
/// every set's change, weighted; none unless every set knows its own.
fn blend_wrists(
    sets: &[(&StyleFeatures, f64)],
    heaviest: &StyleFeatures,
) -> Option<crate::style::features::WristBends> {
    let base = heaviest.wrists?.base;
    let mut reference = base;
    // A set of weight zero adds nothing, and has no say.
    for (f, w) in sets.iter().filter(|(_, w)| *w != 0.0) {
        let own = f.wrists?;
        for (r, (to, from)) in reference.iter_mut().zip(own.reference.iter().zip(own.base)) {
            *r += w * (to - from);
        }
    }
    Some(crate::style::features::WristBends {
        base,
        reference: reference.map(|b| b.clamp(0.0, std::f64::consts::PI)),
    })
}

/// The blended time warp of segment `s`: the identity plus the weighted changes, made a warp
/// again (within [0, 1], non-decreasing, from 0 to 1).
fn blend_warp(sets: &[(&StyleFeatures, f64)], s: usize) -> Vec<f64> {
    let n = sets[0].0.time_warps[s].len();
    let mut warp: Vec<f64> = (0..n)
        .map(|i| {
            let t = if n > 1 {
                i as f64 / (n - 1) as f64
            } else {
                0.0
            };
            let change: f64 = sets
                .iter()
                .map(|(f, w)| w * (f.time_warps[s].get(i).copied().unwrap_or(t) - t))
                .sum();
            (t + change).clamp(0.0, 1.0)
        })
        .collect();
    if let Some(first) = warp.first_mut() {
        *first = 0.0;
    }
    for i in 1..n {
        warp[i] = warp[i].max(warp[i - 1]);
    }
    if let Some(last) = warp.last_mut()
        && n > 1
    {
        *last = 1.0;
    }
    warp
}

/// The blended statistics: the heaviest set's base statistics and, as the reference, those
/// moved by the blended change, so that [`StatisticsChange::between`] them is the blend. None
/// when a set has no statistics (an old format): a blend of what only some sets have would
/// weigh those alone.
fn blend_statistics(
    sets: &[(&StyleFeatures, f64)],
    heaviest: &StyleFeatures,
    keep: &[f64; POSTURE_LEN],
) -> Option<(Statistics, Statistics)> {
    let changes: Vec<(StatisticsChange, f64)> = sets
        .iter()
        .map(|(f, w)| change(f).map(|c| (c, *w)))
        .collect::<Option<_>>()?;
    let (base, _) = heaviest.statistics.as_ref()?;
    let mut shift = Posture::ZERO;
    for (k, v) in shift.iter_mut().enumerate() {
        *v = keep[k] * changes.iter().map(|(c, w)| w * c.shift[k]).sum::<f64>();
    }
    let mean = posture::add(&base.mean(), &shift);
    let spread = (0..POSTURE_LEN)
        .map(|k| {
            let log_ratio: f64 = changes.iter().map(|(c, w)| w * c.ratio[k].ln()).sum();
            base.spread.get(k).copied().unwrap_or(0.0) * (keep[k] * log_ratio).exp()
        })
        .collect();
    Some((
        base.clone(),
        Statistics {
            mean: mean.to_vec(),
            spread,
        },
    ))
}

/// Small feature sets with known changes, for the tests of the blend and of what uses it.
#[cfg(test)]
pub(crate) mod fixtures {
    use super::*;
    use crate::style::features::{MotionInfo, RESOLUTION};

    pub(crate) fn info(name: &str) -> MotionInfo {
        MotionInfo {
            name: name.into(),
            keytimes: vec![0, 10, 20],
            frame_time: 1.0 / 30.0,
            frames: 21,
            cyclic: true,
            leg_length: 1.0,
            arm_length: 1.0,
            segment_seconds: vec![1.0 / 3.0; 2],
        }
    }

    /// The descriptors of a gait's base: cyclic, forward at `speed` leg lengths a second.
    pub(crate) fn gait_descriptors(speed: f64) -> crate::body::descriptors::Descriptors {
        crate::body::descriptors::Descriptors {
            cyclic: true,
            primary_effector: Some(3),
            activity: [0.1; 5],
            direction: [0.0, 1.0],
            speed,
            action: None,
        }
    }

    /// A set that moves one number by `delta` everywhere and slows both segments by `ratio`.
    pub(crate) fn set(k: usize, delta: f64, ratio: f64) -> StyleFeatures {
        let mut key = vec![0.0; POSTURE_LEN];
        key[k] = delta;
        let mut trajectory = Array2::zeros((RESOLUTION, POSTURE_LEN));
        trajectory.column_mut(k).fill(delta);
        let still = Statistics {
            mean: vec![0.0; POSTURE_LEN],
            spread: vec![1.0; POSTURE_LEN],
        };
        let mut moved = still.clone();
        moved.mean[k] = delta;
        let warp = (0..RESOLUTION)
            .map(|i| (i as f64 / (RESOLUTION - 1) as f64).powf(ratio))
            .collect();
        StyleFeatures {
            resolution: RESOLUTION,
            key_deltas: vec![key; 3],
            time_warps: vec![warp; 2],
            duration_ratios: vec![ratio; 2],
            trajectory_deltas: vec![trajectory; 2],
            base: info("base"),
            reference: info("reference"),
            statistics: Some((still, moved)),
            rest: None,
            base_descriptors: None,
            wrists: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::fixtures::set;
    use super::*;
    use crate::body::posture::Field;

    const KEEP: [f64; POSTURE_LEN] = [1.0; POSTURE_LEN];

    #[test]
    fn a_blend_is_of_the_heaviest_sets_base_and_so_of_its_kind_of_motion() {
        let with = |speed: f64| StyleFeatures {
            base_descriptors: Some(super::fixtures::gait_descriptors(speed)),
            wrists: None,
            ..set(Field::LeftHandPosition.start(), 0.2, 1.5)
        };
        let (walk, run) = (with(1.5), with(3.0));
        let b = blend(&[(&walk, 0.3), (&run, 0.7)], &KEEP).unwrap();
        assert_eq!(b.base_descriptors, run.base_descriptors);
        // The weight's size counts, not its sign (a style taken away weighs too).
        let b = blend(&[(&walk, -0.8), (&run, 0.7)], &KEEP).unwrap();
        assert_eq!(b.base_descriptors, walk.base_descriptors);
    }

    #[test]
    fn a_blends_wrists_bend_as_the_heaviest_base_moved_by_each_sets_change() {
        use crate::style::features::WristBends;
        let with = |base: f64, reference: f64| StyleFeatures {
            wrists: Some(WristBends {
                base: [base, 0.5],
                reference: [reference, 0.5],
            }),
            ..set(0, 0.1, 1.0)
        };
        let (a, b) = (with(0.2, 0.5), with(0.4, 0.5));
        let w = blend(&[(&a, 0.75), (&b, 0.25)], &KEEP)
            .unwrap()
            .wrists
            .unwrap();
        assert_eq!(w.base, [0.2, 0.5], "the heaviest's base");
        let wanted = 0.2 + 0.75 * 0.3 + 0.25 * 0.1;
        assert!((w.reference[0] - wanted).abs() < 1e-12, "{w:?}");
        assert!((w.reference[1] - 0.5).abs() < 1e-12, "{w:?}");
        // One set that does not know its wrists leaves the blend's unknown, unless it weighs
        // nothing.
        let old = StyleFeatures {
            wrists: None,
            ..with(0.1, 0.2)
        };
        let w = blend(&[(&a, 1.0), (&old, 0.0)], &KEEP).unwrap().wrists;
        assert_eq!(w, a.wrists);
        assert!(
            blend(&[(&a, 0.5), (&old, 0.5)], &KEEP)
                .unwrap()
                .wrists
                .is_none()
        );
    }

    #[test]
    fn one_set_at_weight_one_blends_to_itself() {
        let a = set(Field::LeftHandPosition.start(), 0.2, 1.5);
        let b = blend(&[(&a, 1.0)], &KEEP).unwrap();
        assert_eq!(b.key_deltas, a.key_deltas);
        assert_eq!(b.trajectory_deltas, a.trajectory_deltas);
        for (x, y) in b.time_warps[0].iter().zip(&a.time_warps[0]) {
            assert!((x - y).abs() < 1e-12);
        }
        assert!((b.duration_ratios[0] - 1.5).abs() < 1e-12);
        let (s, r) = b.statistics.unwrap();
        let c = StatisticsChange::between(&s, &r);
        assert!((c.shift[Field::LeftHandPosition.start()] - 0.2).abs() < 1e-12);
    }

    #[test]
    fn the_blend_is_the_weighted_sum_of_the_changes() {
        let k = Field::BackRotation.start();
        let (a, b) = (set(k, 0.3, 2.0), set(k, 0.1, 0.5));
        let m = blend(&[(&a, 0.5), (&b, 0.5)], &KEEP).unwrap();
        assert!((m.key_deltas[1][k] - 0.2).abs() < 1e-12);
        assert!((m.trajectory_deltas[0][(5, k)] - 0.2).abs() < 1e-12);
        // Ratios 2 and 1/2 mix to no change of duration.
        assert!((m.duration_ratios[1] - 1.0).abs() < 1e-12);
        assert!(m.time_warps[0].windows(2).all(|w| w[1] >= w[0]));
        assert_eq!(m.time_warps[0][0], 0.0);
        assert_eq!(*m.time_warps[0].last().unwrap(), 1.0);
        // Weights summing to two double the mean change.
        let double = blend(&[(&a, 1.0), (&b, 1.0)], &KEEP).unwrap();
        assert!((double.key_deltas[0][k] - 0.4).abs() < 1e-12);
    }

    #[test]
    fn disagreeing_numbers_shrink_and_agreeing_ones_stay() {
        let (up, down) = (Field::LeftFootPosition.start(), Field::NeckRotation.start());
        let mut a = set(up, 0.2, 1.0);
        let mut b = set(up, 0.2, 1.0);
        // The two also move another number in opposite directions.
        for (f, v) in [(&mut a, 0.1), (&mut b, -0.1)] {
            if let Some((_, r)) = f.statistics.as_mut() {
                r.mean[down] = v;
            }
            f.key_deltas.iter_mut().for_each(|d| d[down] = v);
        }
        let sets = [(&a, 0.5), (&b, 0.5)];
        let keep = agreement(&sets);
        assert!((keep[up] - 1.0).abs() < 1e-12);
        assert!(keep[down].abs() < 1e-12);
        let m = blend(&sets, &keep).unwrap();
        assert!((m.key_deltas[0][up] - 0.2).abs() < 1e-12);
        assert!(m.key_deltas[0][down].abs() < 1e-12);
    }

    #[test]
    fn sets_of_different_segments_do_not_blend_and_weights_must_be_finite() {
        let a = set(0, 0.1, 1.0);
        let mut b = set(0, 0.1, 1.0);
        b.key_deltas.push(vec![0.0; POSTURE_LEN]);
        b.time_warps.push(b.time_warps[0].clone());
        b.duration_ratios.push(1.0);
        b.trajectory_deltas.push(b.trajectory_deltas[0].clone());
        assert!(matches!(
            blend(&[(&a, 0.5), (&b, 0.5)], &KEEP),
            Err(BlendError::Structure { index: 1, .. })
        ));
        assert!(matches!(
            blend(&[(&a, f64::NAN)], &KEEP),
            Err(BlendError::Weight(w)) if w.is_nan()
        ));
        assert_eq!(blend(&[], &KEEP), Err(BlendError::Empty));
    }
}
