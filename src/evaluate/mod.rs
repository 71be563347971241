//! Measuring a style transfer against ground truth.
//!
//! # The metric
//!
//! A motion's *signature* is its abstract posture sampled at [`SAMPLES_PER_SEGMENT`] evenly
//! spaced normalised times in each keytime segment of one cycle (or of the action's
//! segments). Being sampled in normalised time, between keytimes that mark the same events,
//! it does not care how long a cycle takes, where a take starts, or how many cycles it has;
//! being made of postures, it does not care about the skeleton's proportions, its joint axes,
//! or where in the world the motion happens. The distance between two signatures is the root
//! mean square over samples and posture numbers of their [`posture::difference`] (limb
//! lengths for positions, radians for rotations), leaving out the absolute pelvis velocity,
//! which is travel, not pose.
//!
//! For a case (base, reference, input, truth) the transfer is scored by how much closer the
//! output's signature is to the truth's than the unchanged input's is:
//! `improvement = 1 − d(output, truth) / d(input, truth)` — 0 for no gain, 1 for a perfect
//! match, negative for harm. Timing is scored apart, by the cycle duration:
//! `|log(duration / truth duration)|`.
//!
//! The naive baseline adds to each joint's local rotation the mean rotation offset between
//! the reference and the base (time-aligned by keytimes), with no change of timing.

pub mod body_stats;
pub mod clean;

use glam::DQuat;
use serde::Serialize;

use crate::evaluate::body_stats::{BodyStats, Spreads, body_stats};

use crate::body::analysis::{AnalysedMotion, Analysis, analyse};
use crate::body::contacts::mean_leg_length;
use crate::body::posture::{self, Posture};
use crate::body::roles::Roles;
use crate::motion::skeleton::{Clip, Skeleton};
use crate::style::apply::{ApplyOptions, Styled};
use crate::style::features::{StyleFeatures, posture_at};

/// Forward lean of the trunk in one pose, in degrees: the tilt of the line from the middle of
/// the hips to the middle of the shoulders towards the pelvis frame's forward.
pub fn trunk_lean(roles: &Roles, positions: &[glam::DVec3]) -> f64 {
    let frames = crate::body::posture::body_frames(roles, positions);
    let shoulders = 0.5 * (positions[roles.arms[0].upper_arm] + positions[roles.arms[1].upper_arm]);
    let up = shoulders - frames.pelvis_centre;
    up.dot(frames.pelvis.z_axis).atan2(up.y).to_degrees()
}

/// The mean [`trunk_lean`] over a clip's frames.
pub fn mean_trunk_lean(skeleton: &Skeleton, roles: &Roles, clip: &Clip) -> f64 {
    mean_trunk_lean_of(
        roles,
        &crate::motion::kinematics::forward_clip(skeleton, clip),
    )
}

/// The mean [`trunk_lean`] over poses already computed.
pub fn mean_trunk_lean_of(roles: &Roles, poses: &crate::motion::kinematics::ClipPoses) -> f64 {
    let n = poses.frame_count().max(1);
    (0..poses.frame_count())
        .map(|f| trunk_lean(roles, poses.global_positions(f)))
        .sum::<f64>()
        / n as f64
}

/// Samples per keytime segment in a signature.
pub const SAMPLES_PER_SEGMENT: usize = 16;

/// The signature of the segments between `keys` of an analysed motion.
pub fn signature(a: &Analysis, keys: &[usize]) -> Vec<Posture> {
    let mut out = Vec::with_capacity(keys.len().saturating_sub(1) * SAMPLES_PER_SEGMENT);
    for w in keys.windows(2) {
        for k in 0..SAMPLES_PER_SEGMENT {
            let t = k as f64 / SAMPLES_PER_SEGMENT as f64;
            out.push(posture_at(&a.track, w[0] as f64 + t * (w[1] - w[0]) as f64));
        }
    }
    out
}

/// The distance between two signatures (see the module documentation).
///
/// # Panics
/// If the signatures differ in length.
pub fn distance(a: &[Posture], b: &[Posture]) -> f64 {
    assert_eq!(a.len(), b.len(), "signatures of different lengths");
    if a.is_empty() {
        return 0.0;
    }
    let mut sum = 0.0;
    let mut count = 0usize;
    for (x, y) in a.iter().zip(b) {
        let d = posture::difference(x, y);
        for (k, v) in d.iter().enumerate() {
            if !in_signature(posture::Field::of_index(k)) {
                continue;
            }
            sum += v * v;
            count += 1;
        }
    }
    (sum / count as f64).sqrt()
}

/// The mean local rotation offset of every joint from `base` to `reference`, time-aligned by
/// their keytimes (the naive baseline).
pub fn mean_rotation_offsets(base: &Analysis, reference: &Analysis) -> Vec<DQuat> {
    let joints = base.clip.joint_count();
    let mut sums = vec![glam::DVec4::ZERO; joints];
    let segments = base.keys.len().min(reference.keys.len()).saturating_sub(1);
    for s in 0..segments {
        for k in 0..SAMPLES_PER_SEGMENT {
            let t = k as f64 / SAMPLES_PER_SEGMENT as f64;
            let at = |keys: &[usize]| {
                (keys[s] as f64 + t * (keys[s + 1] - keys[s]) as f64).round() as usize
            };
            let qb = base.clip.local_rotations(at(&base.keys));
            let qr = reference.clip.local_rotations(at(&reference.keys));
            for j in 0..joints {
                let o = qr[j] * qb[j].inverse();
                let v = glam::DVec4::new(o.x, o.y, o.z, o.w);
                // Sign-align before summing: q and −q are the same rotation.
                sums[j] += if v.w < 0.0 { -v } else { v };
            }
        }
    }
    sums.into_iter()
        .map(|v| {
            let q = DQuat::from_xyzw(v.x, v.y, v.z, v.w);
            if q.length() > 1e-12 {
                q.normalize()
            } else {
                DQuat::IDENTITY
            }
        })
        .collect()
}

/// `clip` with `offsets` applied to every joint's local rotation in every frame.
pub fn apply_offsets(clip: &Clip, offsets: &[DQuat]) -> Clip {
    let n = clip.joint_count();
    let rotations = clip
        .all_local_rotations()
        .iter()
        .enumerate()
        .map(|(i, q)| (offsets[i % n] * *q).normalize())
        .collect();
    Clip::new(
        clip.frame_time(),
        n,
        clip.all_local_translations().to_vec(),
        rotations,
    )
    .expect("same shape")
}

/// Share of frames with a foot in contact in which the part of it on the ground (the lower of
/// ankle and toe: a foot rolls from heel to toe) moves horizontally faster than a tenth of a
/// leg length per second.
pub fn foot_sliding(skeleton: &Skeleton, roles: &Roles, a: &Analysis) -> f64 {
    let leg = mean_leg_length(skeleton, roles);
    let n = a.poses.frame_count();
    let (mut contact, mut sliding) = (0usize, 0usize);
    for side in 0..2 {
        let l = &roles.legs[side];
        let toe_floor = toe_floor(a, roles, side);
        for f in 1..n {
            if a.contacts.feet[side][f] && a.contacts.feet[side][f - 1] {
                contact += 1;
                // Each point's height is measured above its own planted height.
                let gp = a.poses.global_positions(f);
                let ankle_height = gp[l.foot].y - a.track.body.ankle_floor;
                let j = match l.toe {
                    Some(t) if gp[t].y - toe_floor < ankle_height => t,
                    _ => l.foot,
                };
                let d = a.poses.global_positions(f)[j] - a.poses.global_positions(f - 1)[j];
                let speed = glam::DVec3::new(d.x, 0.0, d.z).length() / a.clip.frame_time();
                if speed > clean::SLIDING_SPEED * leg {
                    sliding += 1;
                }
            }
        }
    }
    if contact == 0 {
        0.0
    } else {
        sliding as f64 / contact as f64
    }
}

/// The planted height of a foot's toe joint (its 5th percentile), or the ankle's without one.
fn toe_floor(a: &Analysis, roles: &Roles, side: usize) -> f64 {
    let l = &roles.legs[side];
    let j = l.toe.unwrap_or(l.foot);
    let mut ys: Vec<f64> = (0..a.poses.frame_count())
        .map(|f| a.poses.global_positions(f)[j].y)
        .collect();
    ys.sort_by(f64::total_cmp);
    ys.get(ys.len() / 20).copied().unwrap_or(0.0)
}

/// The largest relative change of any bone's length from the input `a` to the output `b`
/// (same skeleton), over all of `b`'s frames. Bones are the joints whose distance from their
/// parent is fixed in the input; a joint whose position channels move it (the one carrying
/// the travel) is not a bone.
pub fn bone_length_change(skeleton: &Skeleton, a: &Analysis, b: &Analysis) -> f64 {
    let length = |x: &Analysis, f: usize, j: usize, p: usize| {
        (x.poses.global_positions(f)[j] - x.poses.global_positions(f)[p]).length()
    };
    let mut worst: f64 = 0.0;
    for j in 0..skeleton.joint_count() {
        let Some(p) = skeleton.parents()[j] else {
            continue;
        };
        let lengths: Vec<f64> = (0..a.poses.frame_count())
            .map(|f| length(a, f, j, p))
            .collect();
        let (lo, hi) = lengths
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &l| {
                (lo.min(l), hi.max(l))
            });
        if hi - lo > 1e-6 * hi.max(1e-9) || hi < 1e-9 {
            continue;
        }
        for f in 0..b.poses.frame_count() {
            worst = worst.max((length(b, f, j, p) - hi).abs() / hi);
        }
    }
    worst
}

/// One posture field's share of a signature distance (of the squared differences).
#[derive(Clone, Debug, Serialize)]
pub struct FieldShare {
    pub field: &'static str,
    /// Share of d(input, truth)², and of d(output, truth)².
    pub input: f64,
    pub output: f64,
}

/// The numbers of one evaluated case. Distances and improvements need a truth; a case without
/// one (`-` in the cases file) has only the clean-motion measures and the agreement.
#[derive(Clone, Debug, Serialize)]
pub struct CaseResult {
    pub case: String,
    pub style: String,
    /// How the posture change was carried over.
    pub transfer: String,
    /// Signature distances to the truth.
    pub input_distance: Option<f64>,
    pub output_distance: Option<f64>,
    pub naive_distance: Option<f64>,
    /// `1 − d / d(input)` for ours and the naive baseline.
    pub improvement: Option<f64>,
    pub naive_improvement: Option<f64>,
    /// The ceiling: the improvement the actor's own other steady cycles of the truth's take
    /// would score against its scored cycle (how close another take of the very style gets),
    /// where the take has several.
    pub ceiling_improvement: Option<f64>,
    /// The same on the body statistics (see [`mod@body_stats`]), set by [`score_body_stats`].
    pub body_improvement: Option<f64>,
    pub naive_body_improvement: Option<f64>,
    /// Of the body statistics the example changes clearly, the share the output changes the
    /// same way (set by [`score_body_stats`]).
    pub agreement: Option<f64>,
    /// `|log(cycle duration / truth's)|` for the input and the output.
    pub input_timing_error: Option<f64>,
    pub output_timing_error: Option<f64>,
    /// Foot sliding (share of contact frames) of input and output, each over its own
    /// detected contacts.
    pub input_sliding: f64,
    pub output_sliding: f64,
    /// Share of the input's stance frames in which the output's foot slides and the input's
    /// does not ([`clean::stance_sliding`]): sliding the style added.
    pub new_sliding: f64,
    /// Largest relative bone-length change from input to output.
    pub bone_length_change: f64,
    /// p99 joint acceleration of the output over the input's ([`clean::p99_acceleration`]).
    pub acceleration_ratio: f64,
    /// The same for the truth against the input: how much the actor's own style changes it.
    pub truth_acceleration_ratio: Option<f64>,
    /// The same for the example's reference against its base: how much the style changes
    /// it where it was recorded, what a case without truth can be held to (a faster style
    /// plays the same movement faster, and its accelerations grow with the square).
    pub example_acceleration_ratio: f64,
    /// The largest joint acceleration of the output over the input's
    /// ([`clean::peak_acceleration`]): the worst single frame.
    pub peak_acceleration_ratio: f64,
    /// The same for the truth against the input (a long take has more frames to peak in).
    pub truth_peak_acceleration_ratio: Option<f64>,
    /// Deepest foot point below the input's ground, leg lengths.
    pub below_ground: f64,
    /// Share of the input's stance frames in which the output's foot hovers.
    pub stance_hover: f64,
    /// The same for the input itself, over its own frames: what its contact detection
    /// counts as stance while the foot is still (or already) that far up, which the output
    /// can only inherit (a run lands and lifts its feet in few frames: 0.15 of its stance).
    pub input_stance_hover: f64,
    /// Output duration over input duration (one cycle each for a loop).
    pub duration_ratio: f64,
    /// Each posture field's share of the signature distances.
    pub field_shares: Vec<FieldShare>,
    /// Body statistics of the clips (for [`score_body_stats`]).
    pub stats: CaseStats,
    /// Seconds to extract and to apply.
    pub extract_seconds: f64,
    pub apply_seconds: f64,
}

/// The body statistics of a case's clips over their keyed ranges.
#[derive(Clone, Debug, Serialize)]
pub struct CaseStats {
    pub base: BodyStats,
    pub reference: BodyStats,
    pub input: BodyStats,
    pub output: BodyStats,
    pub naive: BodyStats,
    pub truth: Option<BodyStats>,
}

/// Why a case could not be evaluated.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error(transparent)]
    Features(#[from] crate::style::features::FeatureError),
    #[error(transparent)]
    Apply(#[from] crate::style::apply::ApplyError),
    #[error("{0}: the output's keytimes {1:?} do not match the truth's {2:?}")]
    Keys(String, Vec<usize>, Vec<usize>),
}

/// The output of a styled input, analysed over the input's own cycle.
fn analyse_output(input: &AnalysedMotion, styled: &Styled) -> Analysis {
    let count = input.analysis.keys.len();
    let keys = styled.keys[styled.own_keys..styled.own_keys + count].to_vec();
    analyse(
        &input.skeleton,
        &input.roles,
        &styled.clip,
        &keys,
        styled.period,
        input.analysis.cyclic,
    )
}

/// The body statistics of an analysed motion over its keyed range.
fn stats_of(skeleton: &Skeleton, roles: &Roles, a: &Analysis) -> BodyStats {
    let (first, last) = (a.keys[0], *a.keys.last().expect("keys"));
    body_stats(
        skeleton,
        roles,
        &a.poses,
        a.clip.frame_time(),
        first..=last,
        a.keys.len() - 1,
    )
}

/// Each field's share of the squared signature distance of `a` from `b`.
fn field_shares(a: &[Posture], b: &[Posture]) -> [f64; posture::FIELDS.len()] {
    let mut sums = [0.0; posture::FIELDS.len()];
    for (x, y) in a.iter().zip(b) {
        let d = posture::difference(x, y);
        for (k, f) in posture::FIELDS.iter().enumerate() {
            if in_signature(*f) {
                sums[k] += d.get(*f).length_squared();
            }
        }
    }
    let total: f64 = sums.iter().sum();
    if total > 0.0 {
        sums.iter_mut().for_each(|v| *v /= total);
    }
    sums
}

/// Extracts, applies and measures one case; `truth` is the actor's own styled take of the
/// input action, when there is one.
///
/// # Errors
/// [`EvalError`] if extraction or application fails, or the truth's segments do not match.
#[allow(clippy::too_many_arguments)]
pub fn run_case(
    case: &str,
    style: &str,
    base: &AnalysedMotion,
    reference: &AnalysedMotion,
    input: &AnalysedMotion,
    truth: Option<&AnalysedMotion>,
    options: ApplyOptions,
) -> Result<(CaseResult, StyleFeatures, Styled), EvalError> {
    let started = std::time::Instant::now();
    let features = base.features_to(reference)?;
    let extract_seconds = started.elapsed().as_secs_f64();
    let (result, styled) = score_features(
        case,
        style,
        base,
        reference,
        input,
        truth,
        &features,
        options,
        extract_seconds,
    )?;
    Ok((result, features, styled))
}

/// Applies `features` (extracted, chosen from a library or blended) to the input and
/// measures the case; `base` and `reference` feed only the naive baseline and the body
/// statistics' agreement. `extract_seconds` is reported as the time the features took.
///
/// # Errors
/// [`EvalError`] if application fails, or the truth's segments do not match.
#[allow(clippy::too_many_arguments)]
pub fn score_features(
    case: &str,
    style: &str,
    base: &AnalysedMotion,
    reference: &AnalysedMotion,
    input: &AnalysedMotion,
    truth: Option<&AnalysedMotion>,
    features: &StyleFeatures,
    options: ApplyOptions,
    extract_seconds: f64,
) -> Result<(CaseResult, Styled), EvalError> {
    let started = std::time::Instant::now();
    let styled = input.styled(features, options)?;
    let apply_seconds = started.elapsed().as_secs_f64();
    let output = analyse_output(input, &styled);
    if let Some(truth) = truth
        && truth.analysis.keys.len() != input.analysis.keys.len()
    {
        return Err(EvalError::Keys(
            case.into(),
            input.analysis.keys.clone(),
            truth.analysis.keys.clone(),
        ));
    }
    // The naive baseline's offsets are local joint rotations: they mean something only on
    // the skeleton they came from. On another skeleton it leaves the input as it is.
    let same_skeleton = base.skeleton.names() == input.skeleton.names()
        && reference.skeleton.names() == input.skeleton.names();
    let naive_clip = if same_skeleton {
        let offsets = mean_rotation_offsets(&base.analysis, &reference.analysis);
        apply_offsets(&input.analysis.clip, &offsets)
    } else {
        input.analysis.clip.clone()
    };
    let naive = analyse(
        &input.skeleton,
        &input.roles,
        &naive_clip,
        &input.analysis.keys,
        None,
        input.analysis.cyclic,
    );
    let input_sig = signature(&input.analysis, &input.analysis.keys);
    let output_sig = signature(&output, &output.keys);
    let naive_sig = signature(&naive, &input.analysis.keys);
    let mut scores = None;
    if let Some(truth) = truth {
        let truth_sig = signature(&truth.analysis, &truth.analysis.keys);
        let d_in = distance(&input_sig, &truth_sig);
        let d_out = distance(&output_sig, &truth_sig);
        let d_naive = distance(&naive_sig, &truth_sig);
        let out_seconds = {
            let k = &output.keys;
            (k[k.len() - 1] - k[0]) as f64 * output.clip.frame_time()
        };
        let (shares_in, shares_out) = (
            field_shares(&input_sig, &truth_sig),
            field_shares(&output_sig, &truth_sig),
        );
        let shares = posture::FIELDS
            .iter()
            .enumerate()
            .filter(|(_, f)| in_signature(**f))
            .map(|(k, f)| FieldShare {
                field: f.name(),
                input: shares_in[k],
                output: shares_out[k],
            })
            .collect();
        scores = Some((
            d_in,
            d_out,
            d_naive,
            (input.keyed_seconds() / truth.keyed_seconds()).ln().abs(),
            (out_seconds / truth.keyed_seconds()).ln().abs(),
            shares,
        ));
    }
    let score = |d_in: f64, d: f64| if d_in > 0.0 { 1.0 - d / d_in } else { 0.0 };
    let leg = mean_leg_length(&input.skeleton, &input.roles);
    let frame_time = input.analysis.clip.frame_time();
    let input_frames = input.period.unwrap_or(input.source_clip.frame_count());
    let (sk, roles) = (&input.skeleton, &input.roles);
    // A motion's acceleration measure (p99 or peak), each in its own frame time and leg
    // length.
    type Acceleration = fn(&crate::motion::kinematics::ClipPoses, f64, f64) -> f64;
    let of = |measure: Acceleration, m: &AnalysedMotion| {
        measure(
            &m.analysis.poses,
            m.analysis.clip.frame_time(),
            mean_leg_length(&m.skeleton, &m.roles),
        )
    };
    let p99_of = |m: &AnalysedMotion| of(clean::p99_acceleration, m);
    let peak_of = |m: &AnalysedMotion| of(clean::peak_acceleration, m);
    let input_p99 = p99_of(input).max(1e-12);
    let input_peak = peak_of(input).max(1e-12);
    let result = CaseResult {
        case: case.into(),
        style: style.into(),
        transfer: format!("{:?}", options.transfer).to_lowercase(),
        input_distance: scores.as_ref().map(|s| s.0),
        output_distance: scores.as_ref().map(|s| s.1),
        naive_distance: scores.as_ref().map(|s| s.2),
        improvement: scores.as_ref().map(|s| score(s.0, s.1)),
        ceiling_improvement: truth.and_then(|t| {
            let d_in = scores.as_ref()?.0;
            let d = ceiling_distance(t)?;
            Some(score(d_in, d))
        }),
        naive_improvement: scores.as_ref().map(|s| score(s.0, s.2)),
        body_improvement: None,
        naive_body_improvement: None,
        agreement: None,
        input_timing_error: scores.as_ref().map(|s| s.3),
        output_timing_error: scores.as_ref().map(|s| s.4),
        input_sliding: foot_sliding(sk, roles, &input.analysis),
        output_sliding: foot_sliding(sk, roles, &output),
        new_sliding: clean::stance_sliding(
            sk,
            roles,
            &input.analysis,
            &output.poses,
            output.clip.frame_time(),
            &styled.source_times,
        ),
        bone_length_change: bone_length_change(sk, &input.analysis, &output),
        acceleration_ratio: clean::p99_acceleration(&output.poses, frame_time, leg) / input_p99,
        truth_acceleration_ratio: truth.map(|t| p99_of(t) / input_p99),
        example_acceleration_ratio: p99_of(reference) / p99_of(base).max(1e-12),
        peak_acceleration_ratio: clean::peak_acceleration(&output.poses, frame_time, leg)
            / input_peak,
        truth_peak_acceleration_ratio: truth.map(|t| peak_of(t) / input_peak),
        below_ground: clean::deepest_below_ground(sk, roles, &input.analysis, &output.poses),
        stance_hover: clean::stance_hover(
            sk,
            roles,
            &input.analysis,
            &output.poses,
            &styled.source_times,
        ),
        input_stance_hover: {
            let own: Vec<f64> = (0..input.analysis.poses.frame_count())
                .map(|f| f as f64)
                .collect();
            clean::stance_hover(sk, roles, &input.analysis, &input.analysis.poses, &own)
        },
        duration_ratio: styled.period.unwrap_or(styled.clip.frame_count()) as f64
            / input_frames.max(1) as f64,
        field_shares: scores.map(|s| s.5).unwrap_or_default(),
        stats: CaseStats {
            base: stats_of(&base.skeleton, &base.roles, &base.analysis),
            reference: stats_of(&reference.skeleton, &reference.roles, &reference.analysis),
            input: stats_of(sk, roles, &input.analysis),
            output: stats_of(sk, roles, &output),
            naive: stats_of(sk, roles, &naive),
            truth: truth.map(|t| stats_of(&t.skeleton, &t.roles, &t.analysis)),
        },
        extract_seconds,
        apply_seconds,
    };
    Ok((result, styled))
}

/// The mean signature distance of the other steady cycles of `truth`'s take from its keyed
/// cycle; `None` for an action or a take with one cycle.
fn ceiling_distance(truth: &AnalysedMotion) -> Option<f64> {
    let a = &truth.analysis;
    if !a.cyclic || a.keys.len() != 3 {
        return None;
    }
    let scored = signature(a, &a.keys);
    let others: Vec<f64> = crate::body::keytimes::steady_cycles(a)
        .iter()
        .filter(|c| c[0] != a.keys[0])
        .map(|c| distance(&signature(a, c), &scored))
        .collect();
    (!others.is_empty()).then(|| others.iter().sum::<f64>() / others.len() as f64)
}

/// Scores the body statistics of evaluated cases against each other: each statistic's spread
/// is taken over the distinct base, reference, input and truth clips of all `results`, then
/// every case gets its improvement on that measure and its agreement.
pub fn score_body_stats(results: &mut [CaseResult]) {
    let spreads = body_spreads(results);
    for r in results.iter_mut() {
        let s = &r.stats;
        if let Some(truth) = &s.truth {
            let d_in = spreads.distance(&s.input, truth);
            let score = |d: f64| if d_in > 0.0 { 1.0 - d / d_in } else { 0.0 };
            r.body_improvement = Some(score(spreads.distance(&s.output, truth)));
            r.naive_body_improvement = Some(score(spreads.distance(&s.naive, truth)));
        }
        r.agreement = spreads.agreement(&s.base, &s.reference, &s.input, &s.output);
    }
}

/// How far one body statistic is from the truth over the cases that have one: where the
/// body statistics' improvement comes from, and where it is lost.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StatisticError {
    pub name: &'static str,
    /// Mean distance of the input's value from the truth's, in the statistic's spread
    /// ([`Spreads`], as [`score_body_stats`] takes it).
    pub input: f64,
    /// The same for the output.
    pub output: f64,
    /// Cases in which the output is closer to the truth than the input.
    pub closer: usize,
    /// Cases with a truth.
    pub cases: usize,
}

/// Each body statistic's [`StatisticError`] over `results` (empty without a truth).
pub fn body_statistic_errors(results: &[CaseResult]) -> Vec<StatisticError> {
    let spreads = body_spreads(results);
    let with_truth: Vec<(&BodyStats, &BodyStats, &BodyStats)> = results
        .iter()
        .filter_map(|r| {
            let s = &r.stats;
            s.truth.as_ref().map(|t| (&s.input, &s.output, t))
        })
        .collect();
    if with_truth.is_empty() {
        return Vec::new();
    }
    let n = with_truth.len() as f64;
    body_stats::NAMES
        .iter()
        .enumerate()
        .map(|(k, &name)| {
            let off = |a: &BodyStats, t: &BodyStats| {
                (a.values[k] - t.values[k]).abs() / spreads.values[k]
            };
            StatisticError {
                name,
                input: with_truth.iter().map(|(i, _, t)| off(i, t)).sum::<f64>() / n,
                output: with_truth.iter().map(|(_, o, t)| off(o, t)).sum::<f64>() / n,
                closer: with_truth
                    .iter()
                    .filter(|(i, o, t)| off(o, t) < off(i, t))
                    .count(),
                cases: with_truth.len(),
            }
        })
        .collect()
}

/// Each body statistic's spread over the distinct base, reference, input and truth clips of
/// `results`.
fn body_spreads(results: &[CaseResult]) -> Spreads {
    let mut clips: Vec<&BodyStats> = Vec::new();
    for r in results.iter() {
        let s = &r.stats;
        for c in [
            Some(&s.base),
            Some(&s.reference),
            Some(&s.input),
            s.truth.as_ref(),
        ]
        .into_iter()
        .flatten()
        {
            if !clips.contains(&c) {
                clips.push(c);
            }
        }
    }
    Spreads::of(&clips)
}

/// Whether the signature compares `field`: the paper's fields but the travel (the absolute
/// pelvis velocity). The elbows, added to the posture later, are left out, so that the
/// signature reads as it always has and stays comparable across versions; the body
/// statistics see the arms whole.
pub const fn in_signature(field: posture::Field) -> bool {
    field.is_paper() && !field.is_travel()
}

/// Number of posture numbers the distance uses: three for each field [`in_signature`].
pub const DISTANCE_DIMENSIONS: usize = {
    let mut n = 0;
    let mut k = 0;
    while k < posture::FIELDS.len() {
        if in_signature(posture::FIELDS[k]) {
            n += 3;
        }
        k += 1;
    }
    n
};
