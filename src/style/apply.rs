//! Applying style features to an input motion (§5.2 eq. 6, §5.3 eqs. 12–13, §6).
//!
//! Every output frame is an input pose (at a time the temporal features choose) turned into
//! its abstract posture, offset by the scaled postural features, and turned back into joint
//! rotations: the pelvis is placed and turned, the back and neck rotations are spread over
//! their chains, and hands and feet are put in place by two-bone IK that keeps the input's
//! elbow and knee directions. Feet the input has planted stay where the input put them.
//!
//! [`FrameApplier`] does one frame and is what an engine calls each tick; [`apply_clip`]
//! drives it over a whole clip, with the time warps.

use std::str::FromStr;

use glam::{DMat3, DQuat, DVec3};

use crate::body::posture::{
    self, Body, Effector, Field, Posture, body_frames, from_rotation_vector,
};
use crate::body::roles::Roles;
use crate::motion::ik::{PoseEdit, canonical, two_bone};
use crate::motion::skeleton::{Clip, Skeleton};
use crate::style::features::{
    Analysis, EFFECTORS, StyleFeatures, convert_effectors, invert_curve, motion_frames,
};

/// Which parts of the features to apply (`--only temporal,keyposes,trajectories`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Parts {
    /// The time warps and duration ratios T_i.
    pub temporal: bool,
    /// The key-pose deltas ΔP_j.
    pub keyposes: bool,
    /// The trajectory deltas ΔQ_i(t).
    pub trajectories: bool,
}

impl Parts {
    pub const ALL: Parts = Parts {
        temporal: true,
        keyposes: true,
        trajectories: true,
    };
}

impl Default for Parts {
    fn default() -> Self {
        Parts::ALL
    }
}

impl FromStr for Parts {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut parts = Parts {
            temporal: false,
            keyposes: false,
            trajectories: false,
        };
        for word in s.split(',').map(str::trim).filter(|w| !w.is_empty()) {
            match word {
                "temporal" => parts.temporal = true,
                "keyposes" => parts.keyposes = true,
                "trajectories" => parts.trajectories = true,
                other => {
                    return Err(format!(
                        "'{other}': the parts are temporal, keyposes and trajectories"
                    ));
                }
            }
        }
        Ok(parts)
    }
}

/// How strongly and which parts to apply.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ApplyOptions {
    /// The paper's s: 0 leaves the input as it is, 1 applies the style as extracted.
    pub scale: f64,
    pub parts: Parts,
}

impl Default for ApplyOptions {
    fn default() -> Self {
        ApplyOptions {
            scale: 1.0,
            parts: Parts::ALL,
        }
    }
}

/// Why features could not be applied.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ApplyError {
    #[error(
        "the features have {features} keytimes and the input {input}: the input needs keytimes \
         that match, or features of the same kind of action"
    )]
    KeyCount { features: usize, input: usize },
    #[error("scale {0} is not a finite number")]
    Scale(f64),
}

/// Where a frame is in the segment structure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SegmentTime {
    /// Before the first keytime.
    Before,
    /// Inside input segment `input` (which uses feature segment `feature`) at normalised
    /// input time `t`.
    In {
        input: usize,
        feature: usize,
        t: f64,
    },
    /// After the last keytime.
    After,
}

/// The input side of one frame for [`FrameApplier::apply`].
#[derive(Clone, Debug)]
pub struct InputFrame<'a> {
    pub local_translations: &'a [DVec3],
    pub local_rotations: &'a [DQuat],
    /// The input's heading (q_abs) and absolute pelvis position and velocity at this time.
    pub heading: DQuat,
    pub pelvis_absolute: DVec3,
    pub pelvis_absolute_velocity: DVec3,
    /// Per foot, how planted it is (0 free, 1 on its footprint).
    pub planted: [f64; 2],
    /// Per foot, the input's footprint: where the foot is (global position and rotation) at
    /// the input frame nearest this time. Interpolating a planted leg's joint angles would
    /// move the foot a little; the footprint does not.
    pub footprints: [(DVec3, DQuat); 2],
}

/// Applies features one frame at a time for one input motion.
#[derive(Clone, Debug)]
pub struct FrameApplier<'a> {
    features: &'a StyleFeatures,
    skeleton: &'a Skeleton,
    roles: &'a Roles,
    body: Body,
    /// The input's motion-direction frames per input segment.
    input_frames: Vec<[DMat3; EFFECTORS]>,
    options: ApplyOptions,
    /// The joint whose translation moves the pelvis.
    carrier: usize,
}

/// The nearest joint at or above `joint` that has position channels (else the root).
fn translation_carrier(skeleton: &Skeleton, joint: usize) -> usize {
    let mut at = joint;
    loop {
        if skeleton.channels(at).iter().any(|c| !c.is_rotation()) {
            return at;
        }
        match skeleton.parents()[at] {
            Some(p) => at = p,
            None => return at,
        }
    }
}

impl<'a> FrameApplier<'a> {
    /// Prepares to apply `features` to the motion analysed in `input`, whose segments are
    /// those between `input_keys`.
    pub fn new(
        features: &'a StyleFeatures,
        skeleton: &'a Skeleton,
        roles: &'a Roles,
        input: &Analysis,
        input_keys: &[usize],
        options: ApplyOptions,
    ) -> FrameApplier<'a> {
        FrameApplier {
            features,
            skeleton,
            roles,
            body: input.track.body.clone(),
            input_frames: motion_frames(&input.track, input_keys),
            options,
            carrier: translation_carrier(skeleton, roles.pelvis),
        }
    }

    /// The scaled posture delta at `at`, in the input's body frames.
    pub fn delta(&self, at: SegmentTime) -> Posture {
        let f = self.features;
        let parts = self.options.parts;
        let mut d = Posture::ZERO;
        let last_input = self.input_frames.len().saturating_sub(1);
        let (frames, feature_key) = match at {
            SegmentTime::Before => (0, Some((0, 0.0))),
            SegmentTime::After => (last_input, Some((f.keytime_count() - 1, 0.0))),
            SegmentTime::In { input, feature, t } => {
                let t = t.clamp(0.0, 1.0);
                if parts.keyposes {
                    for (k, v) in d.iter_mut().enumerate() {
                        *v +=
                            (1.0 - t) * f.key_deltas[feature][k] + t * f.key_deltas[feature + 1][k];
                    }
                }
                if parts.trajectories {
                    let q = &f.trajectory_deltas[feature];
                    let x = t * (f.resolution - 1) as f64;
                    let i = (x.floor() as usize).min(f.resolution - 2);
                    let a = x - i as f64;
                    for (k, v) in d.iter_mut().enumerate() {
                        *v += q[[i, k]] * (1.0 - a) + q[[i + 1, k]] * a;
                    }
                }
                (input.min(last_input), None)
            }
        };
        if let Some((key, _)) = feature_key
            && parts.keyposes
        {
            d.copy_from_slice(&f.key_deltas[key]);
        }
        if let Some(m) = self.input_frames.get(frames) {
            convert_effectors(&mut d, m, false);
        }
        // Absolute travel belongs to the input's footprints, not to the style.
        d.set(Field::PelvisAbsoluteVelocity, DVec3::ZERO);
        let s = self.options.scale;
        d.iter_mut().for_each(|v| *v *= s);
        d
    }

    /// The posture of `input` (computed with its heading and absolute pelvis).
    pub fn input_posture(&self, input: &InputFrame) -> Posture {
        let n = self.skeleton.joint_count();
        let mut gp = vec![DVec3::ZERO; n];
        let mut gr = vec![DQuat::IDENTITY; n];
        crate::motion::kinematics::forward_frame(
            self.skeleton,
            input.local_translations,
            input.local_rotations,
            &mut gp,
            &mut gr,
        );
        posture::posture_of(
            self.roles,
            &gp,
            &gr,
            &body_frames(self.roles, &gp),
            input.heading,
            input.pelvis_absolute,
            input.pelvis_absolute_velocity,
            &self.body,
        )
    }

    /// The posture the output should have at `at`: eq. 6.
    pub fn target_posture(&self, input: &InputFrame, at: SegmentTime) -> Posture {
        posture::add(&self.input_posture(input), &self.delta(at))
    }

    /// One output pose: the input frame offset by the features at `at`. Returns the local
    /// translations and rotations.
    pub fn apply(&self, input: &InputFrame, at: SegmentTime) -> (Vec<DVec3>, Vec<DQuat>) {
        let roles = self.roles;
        let body = &self.body;
        let p = self.target_posture(input, at);
        let mut edit = PoseEdit::new(
            self.skeleton,
            input.local_translations,
            input.local_rotations,
        );
        let input_feet = input.footprints;
        // Pelvis: orientation relative to the heading, then the hip centre's position.
        let pelvis_rotation =
            input.heading * from_rotation_vector(p.get(Field::PelvisRelativeOrientation));
        edit.set_global_rotation(roles.pelvis, pelvis_rotation.normalize());
        let centre_target = input.pelvis_absolute
            + input.heading * (p.get(Field::PelvisRelativePosition) * body.leg_length);
        let centre = body_frames(roles, &edit.global_positions).pelvis_centre;
        edit.translate(self.carrier, centre_target - centre);
        // Back: turn the chain until the shoulder frame sits on the pelvis frame as wanted.
        let back_target = from_rotation_vector(p.get(Field::BackRotation));
        // Turning the chain about its own joints, not the hip centre the shoulder frame is
        // measured from, achieves only part of each correction; dividing by the part last
        // achieved (a secant step) converges in a few rounds.
        let mut gain = 1.0;
        let mut last: Option<(DVec3, DVec3)> = None;
        for _ in 0..8 {
            let f = body_frames(roles, &edit.global_positions);
            let want = DQuat::from_mat3(&f.pelvis) * back_target;
            let have = DQuat::from_mat3(&f.shoulders);
            let error = canonical(want * have.inverse()).to_scaled_axis();
            if error.length() < 1e-7 {
                break;
            }
            if let Some((before, applied)) = last {
                let achieved = (before - error).dot(applied) / applied.length_squared().max(1e-300);
                if (0.05..2.0).contains(&achieved) {
                    gain = achieved;
                }
            }
            let step = error / gain;
            last = Some((error, step));
            edit.rotate_chain(&roles.back, DQuat::from_scaled_axis(step));
        }
        // Neck: the head's orientation in the shoulder frame.
        let f = body_frames(roles, &edit.global_positions);
        let head_target =
            DQuat::from_mat3(&f.shoulders) * from_rotation_vector(p.get(Field::NeckRotation));
        let mut neck: Vec<usize> = roles.neck.clone();
        neck.push(roles.head);
        let correction = canonical(head_target * edit.global_rotations[roles.head].inverse());
        edit.rotate_chain(&neck, correction);
        // Feet targets, and a pelvis low enough for the legs to reach them.
        let f = body_frames(roles, &edit.global_positions);
        let pelvis_q = DQuat::from_mat3(&f.pelvis);
        let foot_targets: [(DVec3, DQuat); 2] = std::array::from_fn(|s| {
            let leg = &roles.legs[s];
            let foot = Effector::foot(s);
            let styled = edit.global_positions[leg.thigh]
                + f.pelvis * (p.get(foot.position()) * body.leg_length);
            let styled_q = pelvis_q * from_rotation_vector(p.get(foot.orientation()));
            let w = input.planted[s].clamp(0.0, 1.0);
            (
                styled.lerp(input_feet[s].0, w),
                styled_q.slerp(input_feet[s].1, w).normalize(),
            )
        });
        let mut drop: f64 = 0.0;
        for (s, (target, _)) in foot_targets.iter().enumerate() {
            let leg = &roles.legs[s];
            let hip = edit.global_positions[leg.thigh];
            let reach = 0.995
                * ((edit.global_positions[leg.knee] - hip).length()
                    + (edit.global_positions[leg.foot] - edit.global_positions[leg.knee]).length());
            let to = *target - hip;
            let horizontal = DVec3::new(to.x, 0.0, to.z).length();
            if to.length() > reach && reach > horizontal {
                let vertical = -to.y;
                drop = drop.max(vertical - (reach * reach - horizontal * horizontal).sqrt());
            }
        }
        if drop > 0.0 {
            edit.translate(self.carrier, DVec3::new(0.0, -drop, 0.0));
        }
        let f = body_frames(roles, &edit.global_positions);
        let (knee_axis, elbow_axis) = (-f.pelvis.x_axis, f.shoulders.x_axis);
        for (s, (target, rotation)) in foot_targets.iter().enumerate() {
            let leg = &roles.legs[s];
            two_bone(&mut edit, leg.thigh, leg.knee, leg.foot, *target, knee_axis);
            edit.set_global_rotation(leg.foot, *rotation);
        }
        // Hands in the shoulder frame.
        let shoulder_q = DQuat::from_mat3(&f.shoulders);
        for s in 0..2 {
            let arm = &roles.arms[s];
            let hand = Effector::hand(s);
            let target = edit.global_positions[arm.upper_arm]
                + f.shoulders * (p.get(hand.position()) * body.arm_length);
            two_bone(
                &mut edit,
                arm.upper_arm,
                arm.elbow,
                arm.hand,
                target,
                elbow_axis,
            );
            let rotation = shoulder_q * from_rotation_vector(p.get(hand.orientation()));
            edit.set_global_rotation(arm.hand, rotation.normalize());
        }
        (edit.local_translations, edit.local_rotations)
    }
}

/// The input keytimes a whole clip is styled over: for cyclic features on a cyclic input that
/// is not a one-cycle loop, the given cycle extended both ways by the input's own alternating
/// strikes, so that every cycle is styled; otherwise the keytimes as given. Returns the keys
/// the feature segment of the first input segment, and the index at which the input's own
/// keytimes start among them.
fn tiled_keys(
    features: &StyleFeatures,
    input: &Analysis,
    is_loop: bool,
) -> (Vec<usize>, usize, usize) {
    let segments = features.segment_count();
    // Tiling follows strikes, so it applies to the strike-to-strike segments of automatic
    // cycles (two per cycle) only.
    if !(features.base.cyclic && input.cyclic)
        || is_loop
        || segments != 2
        || input.keys.len() != segments + 1
    {
        return (input.keys.clone(), 0, 0);
    }
    // Strike events of both feet in time order; the cycle's own keys alternate L, R, L.
    let mut events: Vec<(usize, usize)> = (0..2)
        .flat_map(|side| {
            input
                .contacts
                .strikes(side)
                .into_iter()
                .map(move |f| (f, side))
        })
        .collect();
    events.sort();
    let first = input.keys[0];
    let last = *input.keys.last().expect("keys");
    let mut keys = input.keys.clone();
    let mut offset = 0;
    let mut own = 0;
    // Forward: alternate feet after the cycle.
    // The cycle ends on a left strike: next comes the right, then the left, …
    let mut side = 0i64;
    let mut at = last;
    for &(f, s) in events.iter().filter(|e| e.0 > last) {
        if s as i64 != 1 - side || f <= at {
            continue;
        }
        keys.push(f);
        at = f;
        side = s as i64;
    }
    // Backward: the foot before the cycle's first (left) strike is the right, and so on.
    let mut side = 0i64;
    let mut at = first;
    for &(f, s) in events.iter().rev().filter(|e| e.0 < first) {
        if s as i64 != 1 - side || f >= at {
            continue;
        }
        keys.insert(0, f);
        own += 1;
        offset = (offset + segments - 1) % segments;
        at = f;
        side = s as i64;
    }
    (keys, offset, own)
}

/// A styled clip and where the input's keytimes ended up in it.
#[derive(Clone, Debug)]
pub struct Styled {
    pub clip: Clip,
    /// The output frames of the input's (tiled) keytimes. For a styled one-cycle loop the
    /// last is one past the end: the first frame of the loop's next repetition.
    pub keys: Vec<usize>,
    /// Whether the output is a one-cycle loop (its period is its frame count).
    pub is_loop: bool,
    /// Where in `keys` the input's own keytimes start (the rest came from tiling).
    pub own_keys: usize,
}

/// Applies `features` to the analysed input clip. For a one-cycle loop (`period` given) the
/// output is the styled cycle, itself a loop; otherwise the whole clip, every cycle styled,
/// the frames before the first and after the last keytime carried by the nearest key delta.
/// The output has the input's frame time.
///
/// # Errors
/// [`ApplyError::KeyCount`] if the input's keytimes do not match the features';
/// [`ApplyError::Scale`] for a non-finite scale.
pub fn apply_clip(
    features: &StyleFeatures,
    skeleton: &Skeleton,
    roles: &Roles,
    input: &Analysis,
    period: Option<usize>,
    options: ApplyOptions,
) -> Result<Styled, ApplyError> {
    if !options.scale.is_finite() {
        return Err(ApplyError::Scale(options.scale));
    }
    if input.keys.len() != features.keytime_count() {
        return Err(ApplyError::KeyCount {
            features: features.keytime_count(),
            input: input.keys.len(),
        });
    }
    let is_loop =
        period.is_some() && input.keys.last().copied().unwrap_or(0) >= period.unwrap_or(0);
    let (keys, offset, own) = tiled_keys(features, input, is_loop);
    let applier = FrameApplier::new(features, skeleton, roles, input, &keys, options);
    let segments = features.segment_count();
    let s = options.scale;
    let n_in = input.clip.frame_count();
    // Scaled time warps: blended with the identity, kept monotone.
    let warp = |feature: usize| -> Vec<f64> {
        let w = &features.time_warps[feature];
        let r = w.len();
        let mut out: Vec<f64> = (0..r)
            .map(|k| {
                let t = k as f64 / (r - 1) as f64;
                if options.parts.temporal {
                    (t + s * (w[k] - t)).clamp(0.0, 1.0)
                } else {
                    t
                }
            })
            .collect();
        for k in 1..r {
            out[k] = out[k].max(out[k - 1]);
        }
        out[r - 1] = 1.0;
        out
    };
    let warps: Vec<Vec<f64>> = (0..segments).map(warp).collect();
    // Output length of each input segment, in input frames.
    let lengths: Vec<f64> = keys
        .windows(2)
        .enumerate()
        .map(|(i, w)| {
            let ratio = if options.parts.temporal {
                features.duration_ratios[(offset + i) % segments].powf(s)
            } else {
                1.0
            };
            (w[1] - w[0]) as f64 * ratio.clamp(0.05, 20.0)
        })
        .collect();
    let first = keys[0] as f64;
    let last = *keys.last().expect("keys") as f64;
    let styled: f64 = lengths.iter().sum();
    let (lead, tail) = if is_loop {
        (0.0, 0.0)
    } else {
        (first, (n_in - 1) as f64 - last)
    };
    let total = lead + styled + tail;
    let out_frames = if is_loop {
        (styled.round() as usize).max(1)
    } else {
        total.floor() as usize + 1
    };
    // Map each output frame to an input time and a place in the segments.
    let mut times = Vec::with_capacity(out_frames);
    for f in 0..out_frames {
        let tau = f as f64;
        let (time, at) = if !is_loop && tau < lead {
            (tau, SegmentTime::Before)
        } else if tau - lead >= styled && !is_loop {
            (last + (tau - lead - styled), SegmentTime::After)
        } else {
            let mut x = tau - lead;
            let mut found = (last, SegmentTime::After);
            for (i, &len) in lengths.iter().enumerate() {
                if x < len || i == lengths.len() - 1 {
                    let u = if len > 0.0 {
                        (x / len).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    let feature = (offset + i) % segments;
                    let t = invert_curve(&warps[feature], u);
                    let time = keys[i] as f64 + t * (keys[i + 1] - keys[i]) as f64;
                    found = (
                        time,
                        SegmentTime::In {
                            input: i,
                            feature,
                            t,
                        },
                    );
                    break;
                }
                x -= len;
            }
            found
        };
        times.push((time.clamp(0.0, (n_in - 1) as f64), at));
    }
    // How planted each foot is at each output frame: fully on the input's contacts and the
    // frame either side of them (where a styled foot already reads as down), easing over the
    // next three, so that a styled swing foot meets and leaves its footprint without a jump.
    let contact_at =
        |side: usize, time: f64| input.contacts.feet[side][(time.round() as usize).min(n_in - 1)];
    const EASE: i64 = 4;
    let planted: Vec<[f64; 2]> = (0..out_frames)
        .map(|f| {
            std::array::from_fn(|side| {
                let distance = (0..=EASE)
                    .find(|&d| {
                        [f as i64 - d, f as i64 + d].iter().any(|&g| {
                            (0..out_frames as i64).contains(&g)
                                && contact_at(side, times[g as usize].0)
                        })
                    })
                    .unwrap_or(EASE + 1);
                (1.0 - (distance as f64 - 1.0) / (EASE - 1) as f64).clamp(0.0, 1.0)
            })
        })
        .collect();
    let joints = skeleton.joint_count();
    let mut translations = Vec::with_capacity(out_frames * joints);
    let mut rotations = Vec::with_capacity(out_frames * joints);
    let mut local_t = vec![DVec3::ZERO; joints];
    let mut local_r = vec![DQuat::IDENTITY; joints];
    for (f, &(time, at)) in times.iter().enumerate() {
        let i = (time.floor() as usize).min(n_in - 1);
        let j = (i + 1).min(n_in - 1);
        let a = time - i as f64;
        let (ti, tj) = (
            input.clip.local_translations(i),
            input.clip.local_translations(j),
        );
        let (qi, qj) = (input.clip.local_rotations(i), input.clip.local_rotations(j));
        for k in 0..joints {
            local_t[k] = ti[k].lerp(tj[k], a);
            local_r[k] = qi[k].slerp(qj[k], a).normalize();
        }
        let track = &input.track;
        let heading = track.headings[i].slerp(track.headings[j], a);
        let absolute = track.pelvis_absolute[i].lerp(track.pelvis_absolute[j], a);
        let (va, vb) = (i.saturating_sub(1), (i + 1).min(n_in - 1));
        let velocity = if vb > va {
            (track.pelvis_absolute[vb] - track.pelvis_absolute[va])
                / ((vb - va) as f64 * input.clip.frame_time())
        } else {
            DVec3::ZERO
        };
        let nearest = (time.round() as usize).min(n_in - 1);
        let footprints = std::array::from_fn(|side| {
            let foot = roles.legs[side].foot;
            (
                input.poses.global_positions(nearest)[foot],
                input.poses.global_rotations(nearest)[foot],
            )
        });
        let frame = InputFrame {
            local_translations: &local_t,
            local_rotations: &local_r,
            heading,
            pelvis_absolute: absolute,
            pelvis_absolute_velocity: velocity,
            planted: planted[f],
            footprints,
        };
        let (t, q) = applier.apply(&frame, at);
        translations.extend(t);
        rotations.extend(q);
    }
    let mut out_keys = Vec::with_capacity(keys.len());
    let mut at = lead;
    out_keys.push(at.round() as usize);
    for len in &lengths {
        at += len;
        out_keys.push(at.round() as usize);
    }
    Ok(Styled {
        clip: Clip::new(input.clip.frame_time(), joints, translations, rotations)
            .expect("whole frames of the input's joints"),
        keys: out_keys,
        is_loop,
        own_keys: own,
    })
}
