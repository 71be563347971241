//! Choosing what to apply to an input: the feature sets of a style nearest the input by the
//! descriptor distance ([`crate::library::descriptors::distance`]), blended, and which of
//! their parts.
//!
//! # The rule
//!
//! - **Which sets**: the `k` nearest stored feature sets of the style ([`DEFAULT_BLEND`]
//!   unless asked otherwise), or the one pinned by id (it must be of the style asked for; a
//!   pinned set is applied alone, the paper's way). Of those, only sets with the nearest's
//!   segment structure (keytimes and segments) join: key `j` of a walk and of a bow are
//!   different events, so they cannot be blended key by key, and a set of another structure
//!   is skipped (it is also a cyclic mismatch, 100 away, so its weight would be nil anyway).
//!   Nor does a set more than [`FAR`] further from the input than the nearest: it is another
//!   movement than the nearest's (a backward walk is two further from a run than the forward
//!   walk), and even at the ninth of the weight its distance gives it, its disagreement
//!   shrank every field the two change in opposite ways (below): a library of the walk and
//!   the backward walk scored +0.082 / +0.010 on the runs, the walk alone +0.144 / +0.033.
//! - **Weights**: `wᵢ ∝ exp(−(dᵢ − d₀))`, `d₀` the nearest's distance, normalised to sum to
//!   one: each unit of descriptor distance (a reversed direction is two, a speed ratio of e
//!   is one) costs a factor e. The nearest always weighs most.
//! - **Shrink**: each posture number of the blend is multiplied by the agreement of the
//!   blended sets on the sign of their mean change of it
//!   ([`crate::style::blend::agreement`], weighted the same way): a number the style's
//!   examples change the same way in every action (a lower head in the walk, the run and the
//!   dash) is the style's and is kept; one they change in opposite ways (the stride, longer
//!   in one action and shorter in another) belongs to the actions and shrinks toward zero.
//!   One set agrees with itself, so `k = 1` is the nearest set as stored.
//! - **Far**: when even the nearest is *far* ([`FAR`]), the paper's key-pose and trajectory
//!   deltas are replaced by the shift of the posture statistics' mean
//!   ([`crate::style::statistics`], [`Transfer::Shift`]): time-varying deltas carry the
//!   example's own timing and path, which mean little for a different movement (the paper,
//!   §8, suggests leaving them out), while "this much lower, this much more bent" carries
//!   over. A far input also keeps its own timing and its own amplitudes: a walk's change of
//!   tempo or of swing says little about a run's, whose speed sets both, and scaling a run's
//!   swing by a walk's ratio scales its accelerations with it. It does take the example's
//!   stride, how far the body travels per cycle, at its own cadence: over the 28 cases
//!   below, the styled takes' stride over the neutral take's is nearer the example's ratio
//!   than one (mean error 0.19 against 0.26), while their cadence ratio is not (0.17
//!   against 0.13 for keeping the input's). With the stride the cases' body statistics went
//!   from +0.093 to +0.106 (backward walks +0.125 → +0.141), the library without the
//!   backward walk from +0.126 to +0.163, the p99 acceleration ratio from 1.00 to 0.96
//!   (worst 1.10 → 1.28, a longer stride), the signature (no travel in it) and new sliding
//!   unchanged. On the 28 Bandai walk → run
//!   and walk → backward-walk cases the shift alone against shift and spread ratio: signature
//!   +0.009 against +0.005, body statistics +0.066 against +0.075, p99 acceleration ratio
//!   1.18 against 1.50 (worst 1.81 against 2.29); dash → run and guide → bow: −0.061 against
//!   −0.077 and −0.096 against −0.194. Far is half a unit of distance: a speed ratio of
//!   e^0.5 ≈ 1.65 or a direction turned by 60°, the size of a change of gait (a run is 2.1
//!   times as fast as a walk, a dash only 1.55 times a run), and any mismatch of effector or
//!   cyclicity. The threshold was two when the effector flipped between walks and runs
//!   (three of distance on its own, so every walk → run was far); at half a unit the same
//!   walk → run inputs stay far.
//! - **Near**: an input within [`FAR`] of the nearest but more than [`NEAR`] from it is near
//!   the example without being its own motion (another take, another actor's walk, a dash
//!   for a run); it gets the change of the posture statistics, mean and spread
//!   ([`Transfer::Statistics`]), and the example's timing segment by segment (each stretched
//!   evenly by its duration ratio), not the paper's trajectory deltas and the warps' pacing
//!   within segments. Those carry the example's own timing of every joint, exact on the
//!   example's base but not on another motion's events: the styled foot rolled where the
//!   input's stood flat and came down late and hard. Measured before gaits anchored their
//!   arms' places ([`crate::style::statistics::AnchorScope`]): dash → run (0.47 apart), the
//!   paper's way against the statistics': signature +0.217 against +0.211, body statistics
//!   +0.143 against +0.158, p99 acceleration 2.34 against 1.12 times the input's (14
//!   against 2 of the 14 above 1.3); the Bandai walk styles on the CMU walk (0.22): 1.49
//!   against 1.08 (10 against 3 above 1.3), new sliding 0.069 against 0.015, peak 1.90
//!   against 0.74. The
//!   library without the run, whose runs are near its dashes: signature +0.309 against
//!   +0.287, body statistics +0.226 against +0.169 (the dashes' trajectories carried their
//!   sway and foot lift), p99 1.60 against 1.00, new sliding 0.061 against 0.000. Near ends
//!   at a tenth of a unit, a speed within about a tenth of the base's: the base itself is at
//!   0, the nearest other recording in the data (a second neutral walk of the same actor) at
//!   0.20.
//! - **Far sets in a blend**: a set more than [`FAR`] from the input itself (though within
//!   [`FAR`] of the nearest, so blended) lends the blend its change of mean posture but not
//!   its change of spread, as it would be applied alone (the far rule): a walk's change of
//!   swing scaled a run's in the blend of a dash and a walk on the neutral run. The library
//!   without the run, before gaits anchored their arms' places: body statistics
//!   +0.169 → +0.179, p99 acceleration 1.00 → 0.91 times the run's, signature +0.287
//!   either way. Where even the nearest is far the shift is
//!   applied, which reads no spread.
//! - An explicit choice of parts (`--only`) overrides the rule.
//!
//! Style mixing ([`choose_mix`]) chooses each style by this rule, then blends the styles'
//! choices with the user's weights ([`crate::style::blend::blend`], nothing shrunk: a mix is
//! meant to carry both). The weights must be finite; they are used as given, not normalised,
//! so weights summing to 2 apply twice the mean change (as `--scale 2` would) and the scale
//! of application still multiplies on top. The mix is far when any of its styles' choices
//! is.
//!
//! # Cross-effector use
//!
//! [`candidates`] gathers the sets a choice may use. For a non-cyclic input whose primary
//! effector is a hand or a foot, a stored non-cyclic set of another hand or foot is also
//! offered for the input's: mirrored (a right-hand punch for a left-hand one), remapped
//! (a punch for a kick) or both ([`crate::style::remap`]). It is compared with the input as
//! it would be after the remapping (primary effector the input's, travel direction mirrored
//! when the sides differ), so it loses the three of an effector mismatch and competes on
//! the rest; each stored set is offered once, in whichever version is nearer. The weights,
//! the shrink and the far rule then apply to it unchanged, and `query --explain` and
//! `--json` say which sets were remapped. Cyclic motions all move their legs the same way
//! (the primary effector of a gait is its legs'), so nothing is remapped for them.
//!
//! # Measured: the default `k`
//!
//! `styledb eval --library` reports, for each query, which single stored set applied alone
//! would have scored best, and how often the first choice is that one. On the Bandai
//! leave-one-action-out libraries (`examples/bandai-library-without-run.tsv` queried with the
//! 14 neutral-run cases, `…-without-walk-back.tsv` with the 14 walk-back cases; five actions
//! per style), mean improvement on the posture signature / the body statistics (with the
//! wrists, [`mod@crate::evaluate::body_stats`]; the styled wrists held to their limit,
//! [`crate::style::apply::wrist_limits`]):
//!
//! | | run | walk-back |
//! | --- | --- | --- |
//! | the walk pair alone (library of one action) | +0.133 / +0.101 | +0.270 / +0.214 |
//! | `k = 1` (the nearest: the dash for a run) | +0.250 / +0.296 | +0.270 / +0.214 |
//! | `k = 2` | +0.317 / +0.310 | +0.270 / +0.214 |
//! | `k = 3` | +0.317 / +0.310 | +0.270 / +0.214 |
//!
//! Measured earlier, on the thirteen body statistics before they read the wrists (which
//! gave the rows above +0.105, +0.302, +0.289 for the runs and +0.205 for the walk-backs):
//!
//! | | run | walk-back |
//! | --- | --- | --- |
//! | `k = 3` before gaits anchored their arms' places ([`crate::style::statistics::AnchorScope`]) | +0.287 / +0.179 | +0.230 / +0.163 |
//! | `k = 3` without the shrink (before far inputs took the stride) | +0.288 / +0.204 | +0.229 / +0.126 |
//! | `k = 3`, sets more than [`FAR`] beyond the nearest blended too (the rule before; before the stride) | +0.260 / +0.149 | +0.234 / +0.125 |
//!
//! (Measured with the near and far rules above; the numbers before them, with every set
//! applied the paper's way or shifted, were lower throughout.) By library size (the first
//! 1, 2, 3 and 5 actions of each style: walk, the other of run and walk-back, dash, bow,
//! guide), `k = 3`: runs +0.133 / +0.101, +0.133 / +0.101, +0.317 / +0.310,
//! +0.317 / +0.310; walk-backs +0.270 / +0.214 at every size (every other example is more
//! than [`FAR`] beyond the walk). Adding examples never lowers the mean on either measure.
//!
//! `k = 3` is the default: with the cut above, `k = 2` and `k = 3` are the same here (the
//! third nearest is further than [`FAR`] beyond the nearest, or non-cyclic), and 3 leaves
//! room for libraries with more near examples. The nearest set is the best single one in
//! 10 of 14 run cases on the signature (11 on the body statistics), and in 8 and 7 of the
//! 14 walk-back cases; a perfect choice of one set would score +0.332 / +0.323 on the runs
//! and +0.334 / +0.288 on the walk-backs. The dash alone scores worse than the blend of the
//! near ones on both measures (+0.250 / +0.296 against +0.317 / +0.310; on the thirteen
//! statistics without the wrists it had scored a little better on the body, +0.302 against
//! +0.289), so the blend, not the nearest, is applied. The shrink as defined cost the runs'
//! body statistics 0.025 (the row without it, measured before the stride); it is kept
//! because it is what keeps a style's action-specific changes from stacking up when the
//! examples are many and disagree, which
//! two examples rarely show.
//!
//! `query`, `preview`, `demo` and `sheet` all choose through [`choose`] (with
//! [`DEFAULT_BLEND`]), so they agree.

use crate::body::posture::Mover;
use crate::library::descriptors::{Descriptors, Terms, distance, distance_terms};
use crate::library::store::{Ranked, Store, StoreError};
use crate::style::apply::{ApplyOptions, Parts, Transfer};
use crate::style::blend::{self, BlendError};
use crate::style::features::StyleFeatures;
use crate::style::remap::{self, RemapError, Remapping, remapped_direction};

/// Beyond this descriptor distance the input is far from every example of the style.
pub const FAR: f64 = 0.5;

/// Within this descriptor distance the input moves as the example's base does, and gets the
/// paper's key poses, trajectories and time warps (see the module documentation).
pub const NEAR: f64 = 0.1;

/// How many of the nearest sets are blended by default.
pub const DEFAULT_BLEND: usize = 3;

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

/// One feature set that went into a choice.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Used {
    pub id: i64,
    pub style: String,
    /// Its descriptor distance from the input (none when pinned).
    pub distance: Option<f64>,
    pub terms: Option<Terms>,
    /// Its weight in the blend (1 for a set applied alone).
    pub weight: f64,
    /// Whether it was used for another effector than its own.
    pub remap: Option<Remapping>,
}

/// What [`choose`] chose.
#[derive(Clone, Debug)]
pub struct Choice {
    /// The nearest (or pinned) set: the one the others are blended with.
    pub id: i64,
    /// The nearest set's descriptor distance from the input (none when pinned).
    pub distance: Option<f64>,
    pub parts: Parts,
    pub transfer: Transfer,
    /// Whether the input is far from the chosen set (so the statistics are transferred).
    pub far: bool,
    /// What is applied: the blend of `used`.
    pub features: StyleFeatures,
    /// The sets blended, nearest first, with their weights.
    pub used: Vec<Used>,
    /// Sets among the `k` nearest left out of the blend: of other segments than the
    /// nearest's, or more than [`FAR`] further from the input.
    pub skipped: Vec<i64>,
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
            anchor: crate::style::statistics::ANCHOR_WEIGHT,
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
    #[error("blending: {0}")]
    Blend(#[from] BlendError),
    #[error("a blend needs at least one feature set")]
    NoBlend,
    #[error("remapping a stored set: {0}")]
    Remap(#[from] RemapError),
}

/// How to apply a set at descriptor `distance` from the input (see the module
/// documentation): the parts, the transfer, and whether the input is far. Parts given in
/// `only` are applied the paper's way, as asked; a pinned set (no distance) too.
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
            Transfer::Shift,
            true,
        ),
        Some(d) if d > NEAR => (Parts::ALL, Transfer::Statistics, false),
        _ => (Parts::ALL, Transfer::Paper, false),
    }
}

/// How far an input described by `input` is from feature sets taken from files, which no
/// query chose, each with its weight in the blend applied: the furthest set's descriptor
/// distance, each measured from the descriptors of its own base, for [`plan_for`] (far when
/// any is far, as for a mix of styles). A set of weight zero adds nothing to the blend and
/// has no say. `None` when a set that weighs carries no descriptors (a file from before
/// format 7), which then applies the paper's way, as every set did before the rule, and
/// when no set weighs. `apply` plans by this, so that features from a file carry over as
/// they would from the library.
pub fn furthest_distance(sets: &[(&StyleFeatures, f64)], input: &Descriptors) -> Option<f64> {
    sets.iter().filter(|(_, weight)| *weight != 0.0).try_fold(
        None,
        |furthest: Option<f64>, (set, _)| {
            let d = distance(set.base_descriptors.as_ref()?, input);
            Some(Some(furthest.map_or(d, |f| f.max(d))))
        },
    )?
}

/// What [`plan_for`]'s transfer means for the user, as a clause to follow the choice; none
/// for the paper's (the features as extracted).
pub fn transfer_note(transfer: Transfer) -> Option<&'static str> {
    match transfer {
        Transfer::Paper => None,
        Transfer::Statistics => Some(
            "near the examples but not their own motion: the change of their posture \
             statistics transferred, timed segment by segment",
        ),
        Transfer::Shift => Some(
            "far from the examples: the shift of their mean posture transferred, the input's \
             own timing kept (a gait takes their stride)",
        ),
    }
}

/// [`transfer_note`] for `features` applied by `transfer` to the motion analysed in
/// `input`: onto another kind of action, what carries to it
/// ([`crate::style::apply::OTHER_KIND_NOTE`]).
pub fn applied_note(
    transfer: Transfer,
    features: &StyleFeatures,
    input: &crate::body::analysis::Analysis,
) -> Option<&'static str> {
    if transfer == Transfer::Shift && crate::style::apply::is_other_kind(features, input) {
        Some(crate::style::apply::OTHER_KIND_NOTE)
    } else {
        transfer_note(transfer)
    }
}

/// The weights of sets at `distances` (nearest first): `exp(−(dᵢ − d₀))`, normalised.
pub fn weights(distances: &[f64]) -> Vec<f64> {
    let nearest = distances.iter().copied().fold(f64::INFINITY, f64::min);
    let raw: Vec<f64> = distances.iter().map(|d| (-(d - nearest)).exp()).collect();
    let sum: f64 = raw.iter().sum();
    raw.iter().map(|w| w / sum).collect()
}

/// The candidate sets of `style` for the input, nearest first, at least `count` of them when
/// the style has that many (see "Cross-effector use").
///
/// # Errors
/// [`StoreError::NoStyle`] when the library has no set of the style.
pub fn candidates(
    store: &Store,
    style: &str,
    input: &Descriptors,
    count: usize,
) -> Result<Vec<Ranked>, StoreError> {
    let count = count.max(1);
    let mut ranked = store.rank(style, input, count)?;
    let limb = |m: &Mover| *m != Mover::Trunk;
    let own = input.primary_effector.and_then(Mover::from_index);
    let Some(to) = own.filter(|m| !input.cyclic && limb(m)) else {
        return Ok(ranked);
    };
    for from in Mover::ALL.iter().copied().filter(|m| limb(m) && *m != to) {
        let remapping = Remapping { from, to };
        // A set of `from` remapped onto `to` is as far from the input as the set is from
        // the input taken back the other way.
        let mut back = input.clone();
        back.primary_effector = Some(from.index());
        back.direction = remapped_direction(input.direction, to, from).unwrap_or(input.direction);
        for mut r in store.rank(style, &back, count)? {
            if r.descriptors.primary_effector != Some(from.index()) || r.descriptors.cyclic {
                continue;
            }
            r.descriptors.primary_effector = Some(to.index());
            r.descriptors.direction = remapped_direction(r.descriptors.direction, from, to)
                .unwrap_or(r.descriptors.direction);
            r.terms = distance_terms(input, &r.descriptors);
            r.distance = r.terms.total();
            r.remap = Some(remapping);
            ranked.push(r);
        }
    }
    // Each stored set once, in whichever version is nearer.
    ranked.sort_by(|a, b| a.distance.total_cmp(&b.distance).then(a.id.cmp(&b.id)));
    let mut seen = std::collections::HashSet::new();
    ranked.retain(|r| seen.insert(r.id));
    ranked.truncate(count);
    Ok(ranked)
}

/// A candidate's feature set as the choice uses it: decoded, and remapped onto the input's
/// effector when the candidate says so.
///
/// # Errors
/// [`ChoiceError::Store`] when the set cannot be read; [`ChoiceError::Remap`] when its
/// remapping involves the trunk (candidates never ask that).
pub fn features_of(store: &Store, candidate: &Ranked) -> Result<StyleFeatures, ChoiceError> {
    let features = store.features(candidate.id)?;
    Ok(match candidate.remap {
        Some(m) => remap::remapped(&features, m.from, m.to)?,
        None => features,
    })
}

/// The blend of decoded candidates (nearest first) by the rule: which join, their weights
/// and the shrink. Returns the blend, the sets used with their weights, and those skipped.
///
/// # Errors
/// [`ChoiceError::Blend`] (not expected: the sets are filtered to one structure first).
pub fn blend_nearest(
    candidates: &[(&Ranked, StyleFeatures)],
    style: &str,
) -> Result<(StyleFeatures, Vec<Used>, Vec<i64>), ChoiceError> {
    let Some((first, nearest)) = candidates.first() else {
        return Err(BlendError::Empty.into());
    };
    let (joined, skipped): (Vec<_>, Vec<_>) = candidates.iter().partition(|(r, f)| {
        blend::same_structure(nearest, f) && r.distance - first.distance <= FAR
    });
    let distances: Vec<f64> = joined.iter().map(|(r, _)| r.distance).collect();
    let w = weights(&distances);
    // A set far from the input lends the blend its change of mean, not of spread (see
    // "Far sets in a blend").
    let shifts: Vec<Option<StyleFeatures>> = joined
        .iter()
        .map(|(r, f)| (r.distance > FAR).then(|| f.without_spread_change()))
        .collect();
    let sets: Vec<(&StyleFeatures, f64)> = joined
        .iter()
        .zip(&shifts)
        .zip(&w)
        .map(|(((_, f), shift), &w)| (shift.as_ref().unwrap_or(f), w))
        .collect();
    let keep = blend::agreement(&sets);
    let features = if sets.len() == 1 {
        nearest.clone()
    } else {
        blend::blend(&sets, &keep)?
    };
    let used = joined
        .iter()
        .zip(&w)
        .map(|((r, _), &weight)| Used {
            id: r.id,
            style: style.to_string(),
            distance: Some(r.distance),
            terms: Some(r.terms),
            weight,
            remap: r.remap,
        })
        .collect();
    Ok((features, used, skipped.iter().map(|(r, _)| r.id).collect()))
}

/// Chooses for the input with the [`DEFAULT_BLEND`] nearest sets (see [`choose_blended`]).
///
/// # Errors
/// As [`choose_blended`].
pub fn choose(store: &Store, request: &ChoiceRequest) -> Result<Choice, ChoiceError> {
    choose_blended(store, request, DEFAULT_BLEND)
}

/// Chooses feature sets of `request.style` for the input by the rule, blending the `k`
/// nearest, and decodes them.
///
/// # Errors
/// [`ChoiceError::Store`] when the style has no feature sets or the library cannot be read;
/// [`ChoiceError::WrongStyle`] when the pinned set is of another style;
/// [`ChoiceError::NoBlend`] for `k = 0`.
pub fn choose_blended(
    store: &Store,
    request: &ChoiceRequest,
    k: usize,
) -> Result<Choice, ChoiceError> {
    if k == 0 {
        return Err(ChoiceError::NoBlend);
    }
    let ranked = candidates(store, request.style, request.input, request.top.max(k))?;
    if let Some(id) = request.pinned {
        let row = store.row(id)?;
        if row.style != request.style {
            return Err(ChoiceError::WrongStyle {
                id,
                found: row.style,
                wanted: request.style.to_string(),
            });
        }
        let (parts, transfer, far) = plan_for(None, request.only);
        return Ok(Choice {
            id,
            distance: None,
            parts,
            transfer,
            far,
            features: store.features(id)?,
            used: vec![Used {
                id,
                style: row.style,
                distance: None,
                terms: None,
                weight: 1.0,
                remap: None,
            }],
            skipped: Vec::new(),
            ranked: ranked.into_iter().take(request.top.max(1)).collect(),
        });
    }
    let decoded: Vec<(&Ranked, StyleFeatures)> = ranked
        .iter()
        .take(k)
        .map(|r| Ok((r, features_of(store, r)?)))
        .collect::<Result<_, ChoiceError>>()?;
    let (features, used, skipped) = blend_nearest(&decoded, request.style)?;
    let (id, distance) = (ranked[0].id, ranked[0].distance);
    let (parts, transfer, far) = plan_for(Some(distance), request.only);
    Ok(Choice {
        id,
        distance: Some(distance),
        parts,
        transfer,
        far,
        features,
        used,
        skipped,
        ranked: ranked.into_iter().take(request.top.max(1)).collect(),
    })
}

/// Chooses for a mix of styles (`(style, weight)` pairs): each style by the rule with `k`
/// nearest, then their choices blended with the weights as given (see the module
/// documentation). The choice's `id` and `distance` are the heaviest style's.
///
/// # Errors
/// [`ChoiceError::Blend`] for a weight that is not finite or styles whose chosen sets differ
/// in segments; as [`choose_blended`] for each style.
pub fn choose_mix(
    store: &Store,
    mix: &[(&str, f64)],
    request: &ChoiceRequest,
    k: usize,
) -> Result<Choice, ChoiceError> {
    if let Some(&(_, w)) = mix.iter().find(|(_, w)| !w.is_finite()) {
        return Err(BlendError::Weight(w).into());
    }
    let choices: Vec<(Choice, f64)> = mix
        .iter()
        .map(|&(style, weight)| {
            let one = ChoiceRequest {
                style,
                ..request.clone()
            };
            Ok((choose_blended(store, &one, k)?, weight))
        })
        .collect::<Result<_, ChoiceError>>()?;
    let Some(heaviest) = choices
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.1.abs().total_cmp(&b.1.1.abs()))
        .map(|(i, _)| i)
    else {
        return Err(BlendError::Empty.into());
    };
    if choices.len() == 1 && choices[0].1 == 1.0 {
        return Ok(choices
            .into_iter()
            .next()
            .map(|(c, _)| c)
            .expect("one choice"));
    }
    let sets: Vec<(&StyleFeatures, f64)> = choices.iter().map(|(c, w)| (&c.features, *w)).collect();
    let features = blend::blend(&sets, &[1.0; crate::body::posture::POSTURE_LEN])?;
    // One transfer carries the whole mix: the one for the furthest of the styles' choices
    // (far when any is far, near when any is near).
    let furthest = choices
        .iter()
        .filter_map(|(c, _)| c.distance)
        .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.max(d))));
    let (parts, transfer, far) = plan_for(furthest, request.only);
    let used = choices
        .iter()
        .flat_map(|(c, w)| {
            c.used.iter().map(move |u| Used {
                weight: u.weight * w,
                ..u.clone()
            })
        })
        .collect();
    let skipped = choices
        .iter()
        .flat_map(|(c, _)| c.skipped.clone())
        .collect();
    let (id, ranked) = (choices[heaviest].0.id, choices[heaviest].0.ranked.clone());
    Ok(Choice {
        id,
        distance: choices[heaviest].0.distance,
        parts,
        transfer,
        far,
        features,
        used,
        skipped,
        ranked,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::posture::Field;
    use crate::style::statistics::StatisticsChange;

    /// A set that moves number `k`'s mean by `shift` and whose reference doubles its spread.
    fn spreading(k: usize, shift: f64) -> StyleFeatures {
        let mut f = crate::style::blend::fixtures::set(k, shift, 1.0);
        if let Some((_, reference)) = f.statistics.as_mut() {
            reference.spread[k] = 2.0;
        }
        f
    }

    fn ranked(id: i64, distance: f64) -> Ranked {
        Ranked {
            id,
            distance,
            terms: Terms::default(),
            descriptors: Descriptors {
                cyclic: true,
                primary_effector: None,
                activity: [0.0; 5],
                direction: [0.0, 1.0],
                speed: 1.0,
                action: None,
            },
            base: "base.bvh".into(),
            remap: None,
        }
    }

    // Regression: blended with a near dash, a walk's doubled swing scaled a run's as much as
    // the dash's did (the library without the run: body statistics +0.169, then +0.179).
    #[test]
    fn a_far_set_in_a_blend_lends_its_change_of_mean_but_not_of_spread() {
        let k = Field::LeftHandPosition.start();
        let (near, far) = (spreading(k, 0.1), spreading(k, 0.1));
        let change = |distances: [f64; 2]| {
            let candidates = [
                (&ranked(1, distances[0]), near.clone()),
                (&ranked(2, distances[1]), far.clone()),
            ];
            let (blended, used, _) = blend_nearest(&candidates, "style").unwrap();
            assert_eq!(used.len(), 2);
            let (b, r) = blended.statistics.unwrap();
            StatisticsChange::between(&b, &r)
        };
        // Both near: the two sets agree, so the blend doubles the spread as each does.
        let both = change([0.3, 0.4]);
        assert!((both.ratio[k] - 2.0).abs() < 1e-9, "{}", both.ratio[k]);
        // The second far from the input: only the near one's share of the spread change is
        // left, and the mean moves as before.
        let one = change([0.3, FAR + 0.2]);
        let w = weights(&[0.3, FAR + 0.2]);
        assert!(
            (one.ratio[k] - 2f64.powf(w[0])).abs() < 1e-9,
            "{}",
            one.ratio[k]
        );
        assert!((one.shift[k] - both.shift[k]).abs() < 1e-12);
    }

    #[test]
    fn far_inputs_get_the_statistics_unless_parts_are_given() {
        // The example's own motion and a pinned set: the paper's way.
        for d in [Some(0.0), Some(NEAR), None] {
            assert_eq!(plan_for(d, None), (Parts::ALL, Transfer::Paper, false));
        }
        // Near but another motion: the statistics' change, with the example's timing.
        for d in [NEAR + 1e-9, 0.3, FAR] {
            assert_eq!(
                plan_for(Some(d), None),
                (Parts::ALL, Transfer::Statistics, false)
            );
        }
        let (parts, transfer, far) = plan_for(Some(FAR + 0.1), None);
        // Far: the input's own timing, with the example's stride.
        assert!(far && transfer == Transfer::Shift && !parts.temporal && parts.stride);
        let only = Parts {
            temporal: true,
            keyposes: false,
            trajectories: true,
            stride: true,
        };
        assert_eq!(
            plan_for(Some(10.0), Some(only)),
            (only, Transfer::Paper, false)
        );
    }

    #[test]
    fn feature_files_are_as_far_from_an_input_as_the_furthest_base_and_unknown_without_one() {
        let walk = crate::style::blend::fixtures::gait_descriptors;
        let with_base = |speed: f64| StyleFeatures {
            base_descriptors: Some(walk(speed)),
            wrists: None,
            ..crate::style::blend::fixtures::set(0, 0.1, 1.0)
        };
        let input = walk(1.0);
        let (same, slower) = (with_base(1.0), with_base(0.5));
        assert_eq!(furthest_distance(&[(&same, 1.0)], &input), Some(0.0));
        let d = distance(&walk(0.5), &input);
        assert!(d > 0.0);
        assert_eq!(
            furthest_distance(&[(&same, 0.5), (&slower, 0.5)], &input),
            Some(d)
        );
        assert_eq!(
            furthest_distance(&[(&slower, 0.5), (&same, 0.5)], &input),
            Some(d)
        );
        // A negative weight (the style taken away) still weighs; a weight of zero does not.
        assert_eq!(
            furthest_distance(&[(&same, 1.0), (&slower, -0.5)], &input),
            Some(d)
        );
        assert_eq!(
            furthest_distance(&[(&same, 1.0), (&slower, 0.0)], &input),
            Some(0.0)
        );
        // A file that does not say what its base was leaves the distance unknown, unless it
        // weighs nothing, and so does having no file that weighs at all.
        let unknown = crate::style::blend::fixtures::set(0, 0.1, 1.0);
        assert_eq!(
            furthest_distance(&[(&same, 1.0), (&unknown, 1.0)], &input),
            None
        );
        assert_eq!(
            furthest_distance(&[(&same, 1.0), (&unknown, 0.0)], &input),
            Some(0.0)
        );
        assert_eq!(furthest_distance(&[], &input), None);
        assert_eq!(furthest_distance(&[(&same, 0.0)], &input), None);
        assert_eq!(plan_for(None, None), (Parts::ALL, Transfer::Paper, false));
    }
}
