//! Choosing what to apply to an input: the feature set of a style nearest the input by the
//! descriptor distance ([`crate::library::descriptors::distance`]), and which of its parts.
//!
//! # The rule
//!
//! - The nearest stored feature set of the style is applied, or the one pinned by id (it must
//!   be of the style asked for).
//! - When even the nearest is *far* ([`FAR`]: more than a mismatched primary effector's
//!   worth of distance on top of small differences), the paper's key-pose and trajectory
//!   deltas are replaced by the change of the posture statistics
//!   ([`crate::style::statistics`]): time-varying deltas carry the example's own timing and
//!   path, which mean little for a different movement (the paper, §8, suggests leaving them
//!   out), while "this much lower, swinging this much less" carries over. On the 28 Bandai
//!   walk → run and walk → backward-walk cases the statistics give −0.020 mean improvement
//!   against the paper's −0.065; on the example's own action (the identity) the paper's
//!   +0.873 against +0.488, so near inputs keep the paper's. A far input also keeps its own
//!   timing: a walk's change of tempo says little about a run's (on those cases the cycle
//!   duration's error to the truth grows from 0.139 to 0.184 with it, and both quality
//!   measures are a little better without: +0.005 against −0.006 on the signature, +0.074
//!   against +0.065 on the body statistics). A pinned feature set has no distance and is
//!   applied the paper's way.
//! - An explicit choice of parts (`--only`) overrides the rule.
//!
//! `query`, `preview` and `demo` all choose through [`choose`], so they agree.

use crate::library::descriptors::Descriptors;
use crate::library::store::{Ranked, Store, StoreError};
use crate::style::apply::{ApplyOptions, Parts, Transfer};
use crate::style::features::StyleFeatures;

/// Beyond this descriptor distance the input is far from every example of the style.
pub const FAR: f64 = 2.0;

/// What to choose for.
#[derive(Clone, Debug)]
pub struct ChoiceRequest<'a> {
    pub style: &'a str,
    /// The input's descriptors.
    pub input: &'a Descriptors,
    /// Use this feature set instead of the nearest.
    pub pinned: Option<i64>,
    /// Apply exactly these parts instead of the rule's.
    pub only: Option<Parts>,
    /// How many ranked candidates to keep for an explanation (at least one is ranked).
    pub top: usize,
}

/// What [`choose`] chose.
#[derive(Clone, Debug)]
pub struct Choice {
    pub id: i64,
    /// The chosen set's descriptor distance from the input (none when pinned).
    pub distance: Option<f64>,
    pub parts: Parts,
    pub transfer: Transfer,
    /// Whether the input is far from the chosen set (so the statistics are transferred).
    pub far: bool,
    pub features: StyleFeatures,
    /// The nearest candidates, nearest first.
    pub ranked: Vec<Ranked>,
}

impl Choice {
    /// How to apply the chosen set at `scale`: its parts and transfer as the rule chose them.
    pub fn options(&self, scale: f64) -> ApplyOptions {
        ApplyOptions {
            scale,
            parts: self.parts,
            transfer: self.transfer,
        }
    }
}

/// Why nothing could be chosen.
#[derive(Debug, thiserror::Error)]
pub enum ChoiceError {
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error("feature set {id} is of style '{found}', not '{wanted}'")]
    WrongStyle {
        id: i64,
        found: String,
        wanted: String,
    },
}

/// How to apply a set at descriptor `distance` from the input (see the module
/// documentation): the parts, the transfer, and whether the input is far. Parts given in
/// `only` are applied the paper's way, as asked.
pub fn plan_for(distance: Option<f64>, only: Option<Parts>) -> (Parts, Transfer, bool) {
    if let Some(parts) = only {
        return (parts, Transfer::Paper, false);
    }
    match distance {
        Some(d) if d > FAR => (
            Parts {
                temporal: false,
                ..Parts::ALL
            },
            Transfer::Statistics,
            true,
        ),
        _ => (Parts::ALL, Transfer::Paper, false),
    }
}

/// Chooses a feature set of `request.style` for the input and decodes it.
///
/// # Errors
/// [`ChoiceError::Store`] when the style has no feature sets or the library cannot be read;
/// [`ChoiceError::WrongStyle`] when the pinned set is of another style.
pub fn choose(store: &Store, request: &ChoiceRequest) -> Result<Choice, ChoiceError> {
    let ranked = store.rank(request.style, request.input, request.top.max(1))?;
    let (id, distance) = match request.pinned {
        Some(id) => {
            let row = store.row(id)?;
            if row.style != request.style {
                return Err(ChoiceError::WrongStyle {
                    id,
                    found: row.style,
                    wanted: request.style.to_string(),
                });
            }
            (id, None)
        }
        None => (ranked[0].id, Some(ranked[0].distance)),
    };
    let (parts, transfer, far) = plan_for(distance, request.only);
    Ok(Choice {
        id,
        distance,
        parts,
        transfer,
        far,
        features: store.features(id)?,
        ranked,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn far_inputs_get_the_statistics_unless_parts_are_given() {
        assert_eq!(
            plan_for(Some(0.5), None),
            (Parts::ALL, Transfer::Paper, false)
        );
        assert_eq!(plan_for(None, None), (Parts::ALL, Transfer::Paper, false));
        let (parts, transfer, far) = plan_for(Some(FAR + 0.1), None);
        assert!(far && transfer == Transfer::Statistics && !parts.temporal);
        let only = Parts {
            temporal: true,
            keyposes: false,
            trajectories: true,
        };
        assert_eq!(
            plan_for(Some(10.0), Some(only)),
            (only, Transfer::Paper, false)
        );
    }
}
