//! Checks on a base/reference pair before features are extracted from it.
//!
//! Features are the difference between two takes of one body doing one action. Two bodies
//! with different skeletons (a Bandai walk against a Xia one) still give numbers, but they
//! mix the style with the difference between the rigs; so a pair must share its joints and
//! its proportions, unless the caller says otherwise.

use crate::library::validate::printable;
use crate::motion::skeleton::Skeleton;

/// How far a bone's share of the skeleton's size may differ between base and reference:
/// relative to the longer of the two, plus an absolute slack of this much of the size for
/// short bones (fingers, toes), whose lengths are noisy.
pub const BONE_TOLERANCE: f64 = 0.10;
pub const BONE_SLACK: f64 = 0.01;

/// Why a base and a reference do not share a skeleton.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SkeletonMismatch {
    #[error("the base has {base} joints and the reference {reference}{first}")]
    JointCount {
        base: usize,
        reference: usize,
        /// `; first difference: …` or nothing.
        first: String,
    },
    #[error("joint {index} is '{base}' in the base and '{reference}' in the reference")]
    Name {
        index: usize,
        base: String,
        reference: String,
    },
    #[error(
        "joint '{name}' hangs from '{base}' in the base and from '{reference}' in the reference"
    )]
    Parent {
        name: String,
        base: String,
        reference: String,
    },
    #[error(
        "bone '{name}' is {base_share:.1}% of the skeleton in the base ({base_length:.3}) and \
         {reference_share:.1}% in the reference ({reference_length:.3})"
    )]
    Proportion {
        name: String,
        base_length: f64,
        reference_length: f64,
        base_share: f64,
        reference_share: f64,
    },
}

/// The bones that describe a body's proportions: every joint's offset from its parent, but
/// not a root's, nor that of a joint with position channels (the channels replace it; the
/// Bandai `Hips` offset is where the take starts, not a bone).
fn bone_lengths(s: &Skeleton) -> Vec<Option<f64>> {
    (0..s.joint_count())
        .map(|j| {
            let positioned = s.channels(j).iter().any(|c| !c.is_rotation());
            (s.parents()[j].is_some() && !positioned).then(|| s.offsets()[j].length())
        })
        .collect()
}

/// Checks that `base` and `reference` have the same joints (names, order, parents) and the
/// same proportions within [`BONE_TOLERANCE`]; the overall size may differ.
///
/// # Errors
/// A [`SkeletonMismatch`] saying what differs first.
pub fn check_same_skeleton(base: &Skeleton, reference: &Skeleton) -> Result<(), SkeletonMismatch> {
    let (bn, rn) = (base.names(), reference.names());
    let name = |names: &[String], p: Option<usize>| {
        p.map_or_else(
            || "nothing (a root)".to_string(),
            |p| printable(&names[p]).into_owned(),
        )
    };
    let first_name_difference = bn
        .iter()
        .zip(rn)
        .enumerate()
        .find(|(_, (a, b))| a != b)
        .map(|(index, (a, b))| SkeletonMismatch::Name {
            index,
            base: printable(a).into_owned(),
            reference: printable(b).into_owned(),
        });
    if bn.len() != rn.len() {
        return Err(SkeletonMismatch::JointCount {
            base: bn.len(),
            reference: rn.len(),
            first: first_name_difference
                .map(|d| format!("; first difference: {d}"))
                .unwrap_or_default(),
        });
    }
    if let Some(d) = first_name_difference {
        return Err(d);
    }
    for j in 0..bn.len() {
        let (pb, pr) = (base.parents()[j], reference.parents()[j]);
        if pb != pr {
            return Err(SkeletonMismatch::Parent {
                name: printable(&bn[j]).into_owned(),
                base: name(bn, pb),
                reference: name(rn, pr),
            });
        }
    }
    let (lb, lr) = (bone_lengths(base), bone_lengths(reference));
    let total = |l: &[Option<f64>]| l.iter().flatten().sum::<f64>();
    let (tb, tr) = (total(&lb), total(&lr));
    if !(tb > 0.0 && tr > 0.0 && tb.is_finite() && tr.is_finite()) {
        return Ok(());
    }
    let mut worst: Option<(f64, usize)> = None;
    for j in 0..bn.len() {
        let (Some(a), Some(b)) = (lb[j], lr[j]) else {
            continue;
        };
        let (sa, sb) = (a / tb, b / tr);
        let excess = (sa - sb).abs() - (BONE_TOLERANCE * sa.max(sb) + BONE_SLACK);
        if excess > 0.0 && worst.is_none_or(|(w, _)| excess > w) {
            worst = Some((excess, j));
        }
    }
    match worst {
        None => Ok(()),
        Some((_, j)) => Err(SkeletonMismatch::Proportion {
            name: printable(&bn[j]).into_owned(),
            base_length: lb[j].unwrap_or_default(),
            reference_length: lr[j].unwrap_or_default(),
            base_share: 100.0 * lb[j].unwrap_or_default() / tb,
            reference_share: 100.0 * lr[j].unwrap_or_default() / tr,
        }),
    }
}

/// The style scales documented to work: −2 (the opposite style, twice) to 3. Far outside
/// this, applied values run to the limits of `f64` (`--scale 1e308` wrote numbers near
/// 1e308) and the output is no motion at all.
pub const SCALE_RANGE: std::ops::RangeInclusive<f64> = -2.0..=3.0;

/// Parses a style scale and checks it is in [`SCALE_RANGE`] (for command-line parsers).
///
/// # Errors
/// A message giving the range.
pub fn parse_scale(text: &str) -> Result<f64, String> {
    parse_within(text, &SCALE_RANGE, |value| {
        format!(
            "{value} is outside the style scales that work, {} to {}",
            SCALE_RANGE.start(),
            SCALE_RANGE.end()
        )
    })
}

/// The anchor weights that make sense: from none (the style's change alone, as the paper) to
/// the reference's own mean posture.
pub const ANCHOR_RANGE: std::ops::RangeInclusive<f64> = 0.0..=1.0;

/// Parses an anchor weight ([`crate::style::apply::ApplyOptions::anchor`]) and checks it is in
/// [`ANCHOR_RANGE`] (for command-line parsers).
///
/// # Errors
/// A message giving the range.
pub fn parse_anchor(text: &str) -> Result<f64, String> {
    parse_within(text, &ANCHOR_RANGE, |value| {
        format!(
            "{value} is outside the anchor weights, {} (the style's change alone) to {} (the reference's own mean posture)",
            ANCHOR_RANGE.start(),
            ANCHOR_RANGE.end()
        )
    })
}

/// A number read from `text` that lies in `range`; `outside` says why one does not.
fn parse_within(
    text: &str,
    range: &std::ops::RangeInclusive<f64>,
    outside: impl Fn(f64) -> String,
) -> Result<f64, String> {
    let value: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("'{}' is not a number", printable(text)))?;
    if range.contains(&value) {
        Ok(value)
    } else {
        Err(outside(value))
    }
}
