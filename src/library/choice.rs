//! Choosing what to apply to an input: the feature set of a style nearest the input by the
//! descriptor distance ([`crate::library::descriptors::distance`]), and which of its parts.
//!
//! # The rule
//!
//! - The nearest stored feature set of the style is applied, or the one pinned by id (it must
//!   be of the style asked for).
//! - When even the nearest is *far* ([`FAR`]: more than a mismatched primary effector's
//!   worth of distance on top of small differences), the trajectory deltas are left out, as
//!   the paper suggests (§8): time-varying deltas carry the example's own timing and path,
//!   which mean little for a different movement; key poses and timing still carry the
//!   style. A pinned feature set has no distance and is applied whole.
//! - An explicit choice of parts (`--only`) overrides the rule.
//!
//! `query`, `preview` and `demo` all choose through [`choose`], so they agree.

use crate::library::descriptors::Descriptors;
use crate::library::store::{Ranked, Store, StoreError};
use crate::style::apply::Parts;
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
    /// Whether the trajectory deltas were left out because the input is far.
    pub far: bool,
    pub features: StyleFeatures,
    /// The nearest candidates, nearest first.
    pub ranked: Vec<Ranked>,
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

/// The parts to apply for a chosen set at `distance` (see the module documentation), and
/// whether the far rule removed the trajectories.
pub fn parts_for(distance: Option<f64>, only: Option<Parts>) -> (Parts, bool) {
    if let Some(parts) = only {
        return (parts, false);
    }
    match distance {
        Some(d) if d > FAR => (
            Parts {
                trajectories: false,
                ..Parts::ALL
            },
            true,
        ),
        _ => (Parts::ALL, false),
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
    let (parts, far) = parts_for(distance, request.only);
    Ok(Choice {
        id,
        distance,
        parts,
        far,
        features: store.features(id)?,
        ranked,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn far_inputs_lose_the_trajectories_unless_parts_are_given() {
        assert_eq!(parts_for(Some(0.5), None), (Parts::ALL, false));
        assert_eq!(parts_for(None, None), (Parts::ALL, false));
        let (parts, far) = parts_for(Some(FAR + 0.1), None);
        assert!(far && !parts.trajectories && parts.keyposes && parts.temporal);
        let only = Parts {
            temporal: true,
            keyposes: false,
            trajectories: true,
        };
        assert_eq!(parts_for(Some(10.0), Some(only)), (only, false));
    }
}
