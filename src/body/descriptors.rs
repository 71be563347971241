//! Motion descriptors (§8 of the paper): what a query compares to pick the stored features
//! extracted from the motion closest to an input.
//!
//! - **cyclic**: locomotion (alternating foot strikes) or not;
//! - **primary effector**: the hand, foot or trunk that moves most (its activity: the RMS of
//!   its movement about its mean over the keyed range, in limb lengths, the trunk in radians).
//!   For cyclic locomotion it is derived from the legs: the more active foot. Locomotion is
//!   what the legs do; which of the four limbs happens to move most in a walk is a near tie
//!   between an arm swing and a stride (the two Bandai neutral walks read left hand and right
//!   foot, a run right hand), and a descriptor that flips on a near tie makes the distance
//!   between two walks as large as between a walk and a wave;
//! - **direction**: the pelvis's travel over the keyed range in the body's own frame
//!   (`(x, z)`: +z forward, +x to the left; a backward walk is about `(0, −1)`), a unit vector,
//!   or zero when it travels less than a tenth of a leg length per second;
//! - **speed**: that travel in leg lengths per second;
//! - **action**: a label the user gives (`walk`, `run`, …), if any.
//!
//! # Distance
//!
//! `100·[cyclic differs] + 3·[primary effector differs] + (1 − cos angle between the
//! directions) + |ln((speed_a + 0.1)/(speed_b + 0.1))| + 0.5·[both labelled, labels differ]`:
//! a cyclic mismatch outweighs everything, then what moves, then where it goes, then how fast.
//! A zero direction counts as perpendicular to any other but zero: two motions that stay in
//! place agree on their direction. [`distance_terms`] gives each term
//! ([`Terms`]) and [`distance`] is their sum.
//!
//! Two cyclic motions never differ in their effector: both are the legs' (see above), and
//! which foot leads is a matter of where the take starts, not of what moves. Comparing them
//! side-free this way also holds for feature sets stored before the rule, whose cyclic rows
//! may name a hand.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::body::analysis::Analysis;
use crate::body::keytimes::EFFECTOR_NAMES;
use crate::body::posture::Mover;

/// Travel slower than this (leg lengths per second) has no direction.
const STILL: f64 = 0.1;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Descriptors {
    pub cyclic: bool,
    /// 0 left hand, 1 right hand, 2 left foot, 3 right foot, 4 trunk.
    pub primary_effector: Option<usize>,
    /// Activity of each of the five, in that order.
    pub activity: [f64; 5],
    /// Unit `(x, z)` travel direction in the body frame, or zero.
    pub direction: [f64; 2],
    /// Leg lengths per second.
    pub speed: f64,
    pub action: Option<String>,
}

impl Descriptors {
    /// Checks every number: a finite, non-negative speed, a direction of at most unit
    /// length (zero for a motion that stays in place), finite activities and an effector
    /// that exists. The action label is the caller's to check, as its rules are the
    /// library's.
    ///
    /// # Errors
    /// A message saying which descriptor is wrong and its value.
    pub fn check_numbers(&self) -> Result<(), String> {
        if !self.speed.is_finite() || self.speed < 0.0 {
            return Err(format!(
                "the speed is {:e} leg lengths per second (a joint position or offset too large?)",
                self.speed
            ));
        }
        for (axis, v) in ["x", "z"].iter().zip(self.direction) {
            if !v.is_finite() || v.abs() > 1.0 + 1e-9 {
                return Err(format!("the travel direction's {axis} is {v:e}"));
            }
        }
        let [x, z] = self.direction;
        if x.hypot(z) > 1.0 + 1e-9 {
            return Err(format!(
                "the travel direction ({x:e}, {z:e}) is longer than a unit vector"
            ));
        }
        for (e, v) in self.activity.iter().enumerate() {
            if !v.is_finite() {
                return Err(format!(
                    "the activity of the {} is {v:e}",
                    EFFECTOR_NAMES[e]
                ));
            }
        }
        if let Some(e) = self.primary_effector
            && e >= EFFECTOR_NAMES.len()
        {
            return Err(format!("primary effector {e} does not exist"));
        }
        Ok(())
    }
}

/// The name of a stored effector index (`left hand`, …, `trunk`), none for none or an index
/// that is no effector.
pub fn effector_name(index: Option<usize>) -> Option<&'static str> {
    index.and_then(Mover::from_index).map(Mover::name)
}

/// Descriptors as reports show them: the primary effector by name. The stored form keeps
/// the index, so that libraries written before stay readable.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DescriptorsView<'a> {
    pub cyclic: bool,
    pub primary_effector: Option<&'static str>,
    pub activity: [f64; 5],
    pub direction: [f64; 2],
    pub speed: f64,
    pub action: Option<&'a str>,
}

impl Descriptors {
    pub fn view(&self) -> DescriptorsView<'_> {
        DescriptorsView {
            cyclic: self.cyclic,
            primary_effector: effector_name(self.primary_effector),
            activity: self.activity,
            direction: self.direction,
            speed: self.speed,
            action: self.action.as_deref(),
        }
    }
}

/// Describes an analysed motion over its keyed range.
pub fn describe(a: &Analysis, action: Option<&str>) -> Descriptors {
    let n = a.track.postures.len();
    let (start, end) = match (a.keys.first(), a.keys.last()) {
        (Some(&s), Some(&e)) if e > s && e < n => (s, e),
        _ => (0, n.saturating_sub(1)),
    };
    let frames = end - start + 1;
    let mut activity = [0.0; 5];
    for (mover, slot) in Mover::ALL.iter().zip(activity.iter_mut()) {
        let at = |f: usize| a.track.postures[f].get(mover.field());
        let mean = (start..=end).map(at).sum::<DVec3>() / frames as f64;
        let var = (start..=end)
            .map(|f| (at(f) - mean).length_squared())
            .sum::<f64>()
            / frames as f64;
        *slot = var.sqrt();
    }
    // Locomotion's primary movers are the legs (see the module documentation).
    let movers: &[Mover] = if a.cyclic {
        &[Mover::LeftFoot, Mover::RightFoot]
    } else {
        &Mover::ALL
    };
    let primary_effector = movers
        .iter()
        .map(|m| m.index())
        .max_by(|&x, &y| activity[x].total_cmp(&activity[y]))
        .filter(|&e| activity[e] > 1e-6);
    let seconds = (end - start).max(1) as f64 * a.clip.frame_time();
    let travel = a.track.pelvis_absolute[end] - a.track.pelvis_absolute[start];
    // The travel in the body's frame, averaged over the range.
    let mut local = DVec3::ZERO;
    for f in start..=end {
        let m = a.track.frames[f].pelvis;
        local += m.transpose() * DVec3::new(travel.x, 0.0, travel.z);
    }
    local /= frames as f64;
    let speed = DVec3::new(travel.x, 0.0, travel.z).length() / seconds / a.track.body.leg_length;
    let flat = DVec3::new(local.x, 0.0, local.z);
    let direction = if speed >= STILL {
        flat.try_normalize().map_or([0.0, 0.0], |d| [d.x, d.z])
    } else {
        [0.0, 0.0]
    };
    Descriptors {
        cyclic: a.cyclic,
        primary_effector,
        activity,
        direction,
        speed,
        action: action.map(str::to_string),
    }
}

/// The terms of the distance between two descriptor sets (see the module documentation);
/// [`Terms::total`] is the distance.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Terms {
    /// 100 when one is cyclic and the other not.
    pub cyclic: f64,
    /// 3 when the primary effectors differ (never between two cyclic motions).
    pub effector: f64,
    /// `1 − cos` of the angle between the travel directions.
    pub direction: f64,
    /// `|ln((speed_a + 0.1)/(speed_b + 0.1))|`.
    pub speed: f64,
    /// 0.5 when both are labelled and the labels differ.
    pub action: f64,
}

impl Terms {
    /// The distance: the sum of the terms.
    pub fn total(&self) -> f64 {
        self.cyclic + self.effector + self.direction + self.speed + self.action
    }
}

/// Each term of the distance between two descriptor sets.
pub fn distance_terms(a: &Descriptors, b: &Descriptors) -> Terms {
    let cyclic = if a.cyclic == b.cyclic { 0.0 } else { 100.0 };
    let same_effector = (a.cyclic && b.cyclic) || a.primary_effector == b.primary_effector;
    let effector = if same_effector { 0.0 } else { 3.0 };
    let cos = a.direction[0] * b.direction[0] + a.direction[1] * b.direction[1];
    let still = |d: &[f64; 2]| d[0] == 0.0 && d[1] == 0.0;
    // Two motions that both stay where they are go the same way: nowhere.
    let direction = if still(&a.direction) && still(&b.direction) {
        0.0
    } else {
        (1.0 - cos).max(0.0)
    };
    let speed = ((a.speed + 0.1) / (b.speed + 0.1)).ln().abs();
    let action = match (&a.action, &b.action) {
        (Some(x), Some(y)) if x != y => 0.5,
        _ => 0.0,
    };
    Terms {
        cyclic,
        effector,
        direction,
        speed,
        action,
    }
}

/// The distance between two descriptor sets: the sum of [`distance_terms`].
pub fn distance(a: &Descriptors, b: &Descriptors) -> f64 {
    distance_terms(a, b).total()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk(effector: usize, speed: f64) -> Descriptors {
        Descriptors {
            cyclic: true,
            primary_effector: Some(effector),
            activity: [0.0; 5],
            direction: [0.0, 1.0],
            speed,
            action: None,
        }
    }

    #[test]
    fn two_cyclic_motions_share_their_effector_whatever_was_stored() {
        // A set stored before the legs rule may name a hand for a walk.
        let t = distance_terms(&walk(Mover::LeftHand.index(), 1.0), &walk(3, 1.0));
        assert_eq!(t.effector, 0.0);
        let mut bow = walk(Mover::Trunk.index(), 0.0);
        bow.cyclic = false;
        let mut wave = bow.clone();
        wave.primary_effector = Some(Mover::RightHand.index());
        assert_eq!(distance_terms(&bow, &wave).effector, 3.0);
    }

    /// Regression: two bows (no travel, so no direction) were a whole unit apart, beyond
    /// the far threshold, so a bow's features applied to the bow itself were treated as far.
    #[test]
    fn motions_that_stay_in_place_agree_on_their_direction() {
        let mut bow = walk(Mover::Trunk.index(), 0.0);
        bow.cyclic = false;
        bow.direction = [0.0, 0.0];
        assert_eq!(distance(&bow, &bow), 0.0);
        let mut step = bow.clone();
        step.direction = [0.0, 1.0];
        assert_eq!(distance_terms(&bow, &step).direction, 1.0);
    }

    #[test]
    fn the_distance_is_the_sum_of_its_terms() {
        let mut back = walk(2, 2.0);
        back.direction = [0.0, -1.0];
        back.action = Some("walk-back".into());
        let mut a = walk(3, 1.0);
        a.action = Some("walk".into());
        let t = distance_terms(&a, &back);
        assert_eq!(t.direction, 2.0);
        assert_eq!(t.action, 0.5);
        assert!((t.speed - (2.1f64 / 1.1).ln()).abs() < 1e-12);
        assert_eq!(distance(&a, &back), t.total());
        assert_eq!(distance(&a, &a), 0.0);
    }
}
