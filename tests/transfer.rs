//! Extracting style features and applying them: known answers on the sample motions, and
//! every style/action pair of the real data without errors.

mod common;

use common::{assert_close, output_analysis, sample, shared_data};
use glam::DVec3;
use styledb::apply::{ApplyOptions, Parts, Styled};
use styledb::body::analysis::AnalysedMotion;
use styledb::codec::{self, CodecError};
use styledb::evaluate::{bone_length_change, foot_sliding};
use styledb::features::StyleFeatures;
use styledb::kinematics::forward_clip;
use styledb::style::statistics::ANCHOR_WEIGHT;

fn prepare(path: &std::path::Path) -> AnalysedMotion {
    let m = styledb::read_motion(path).unwrap_or_else(|e| panic!("{e}"));
    AnalysedMotion::automatic(&path.display().to_string(), m.skeleton, &m.clip).unwrap()
}

fn features(base: &AnalysedMotion, reference: &AnalysedMotion) -> StyleFeatures {
    base.features_to(reference).unwrap()
}

fn styled(f: &StyleFeatures, input: &AnalysedMotion, options: ApplyOptions) -> Styled {
    input.styled(f, options).unwrap()
}

/// Mean forward tilt (degrees) of the line from the hips to the shoulders.
fn trunk_tilt(p: &AnalysedMotion, clip: &styledb::Clip) -> f64 {
    let poses = forward_clip(&p.skeleton, clip);
    let r = &p.roles;
    let n = poses.frame_count();
    (0..n)
        .map(|f| {
            let gp = poses.global_positions(f);
            let hips = 0.5 * (gp[r.legs[0].thigh] + gp[r.legs[1].thigh]);
            let shoulders = 0.5 * (gp[r.arms[0].upper_arm] + gp[r.arms[1].upper_arm]);
            let up = shoulders - hips;
            up.z.atan2(up.y).to_degrees()
        })
        .sum::<f64>()
        / n as f64
}

/// Share of the output's frame steps inside an input contact (both ends' input times between
/// two input frames in contact) in which that foot's ankle moves horizontally faster than a
/// tenth of a leg length per second: where the input plants a foot, the output must too.
fn sliding_where_input_plants(input: &AnalysedMotion, s: &Styled) -> f64 {
    let poses = forward_clip(&input.skeleton, &s.clip);
    let leg = styledb::contacts::mean_leg_length(&input.skeleton, &input.roles);
    let contacts = &input.analysis.contacts;
    let last = contacts.frame_count() - 1;
    let planted = |side: usize, t: f64| {
        let i = (t.floor().max(0.0) as usize).min(last);
        contacts.feet[side][i] && contacts.feet[side][(i + 1).min(last)]
    };
    let (mut steps, mut sliding) = (0usize, 0usize);
    for side in 0..2 {
        let ankle = input.roles.legs[side].foot;
        for f in 1..s.clip.frame_count() {
            if !(planted(side, s.source_times[f - 1]) && planted(side, s.source_times[f])) {
                continue;
            }
            steps += 1;
            let d = poses.global_positions(f)[ankle] - poses.global_positions(f - 1)[ankle];
            if DVec3::new(d.x, 0.0, d.z).length() / s.clip.frame_time() > 0.1 * leg {
                sliding += 1;
            }
        }
    }
    assert!(steps > 0, "no output frame falls inside an input contact");
    sliding as f64 / steps as f64
}

#[test]
fn a_trunk_lean_style_leans_the_output_trunk_by_that_angle() {
    let walk = prepare(&sample("walk_neutral.bvh"));
    let lean = prepare(&sample("walk_lean15.bvh"));
    let f = features(&walk, &lean);
    let wanted = trunk_tilt(&lean, &lean.analysis.clip) - trunk_tilt(&walk, &walk.analysis.clip);
    assert!(wanted > 8.0, "the sample leans by {wanted:.2}°");
    let base_tilt = trunk_tilt(&walk, &walk.analysis.clip);
    for input_file in ["run_neutral.bvh", "walkback_neutral.bvh", "walk_happy.bvh"] {
        let input = prepare(&sample(input_file));
        let input_tilt = trunk_tilt(&input, &input.analysis.clip);
        // The change alone leans the input by the style's angle; anchored, the mean lean
        // also goes `anchor` of the way from the input's own to the base's (the reference's
        // own lean, where the style adds its change).
        for anchor in [0.0, 0.5] {
            let options = ApplyOptions {
                anchor,
                ..ApplyOptions::default()
            };
            let out = styled(&f, &input, options);
            let got = trunk_tilt(&input, &out.clip) - input_tilt;
            let expected = wanted + anchor * (base_tilt - input_tilt);
            assert!(
                (got - expected).abs() < 1.0,
                "{input_file}, anchor {anchor}: the trunk leans {got:.2}° further, \
                 {expected:.2}° expected (the style {wanted:.2}°)"
            );
            // A lean-only style changes no timing.
            assert_eq!(
                out.clip.frame_count(),
                input.analysis.clip.frame_count(),
                "{input_file}"
            );
            // Half the scale, half the lean.
            let half = styled(
                &f,
                &input,
                ApplyOptions {
                    scale: 0.5,
                    ..options
                },
            );
            let got = trunk_tilt(&input, &half.clip) - input_tilt;
            assert!(
                (got - expected / 2.0).abs() < 1.0,
                "{input_file}, anchor {anchor}: at scale 0.5, {got:.2}°"
            );
        }
    }
}

#[test]
fn scale_zero_gives_back_the_input() {
    let walk = prepare(&sample("walk_neutral.bvh"));
    let tired = prepare(&sample("walk_tired.bvh"));
    let f = features(&walk, &tired);
    let input = prepare(&sample("run_neutral.bvh"));
    let out = styled(
        &f,
        &input,
        ApplyOptions {
            scale: 0.0,
            ..ApplyOptions::default()
        },
    );
    let a = forward_clip(&input.skeleton, &input.analysis.clip);
    let b = forward_clip(&input.skeleton, &out.clip);
    assert_eq!(a.frame_count(), b.frame_count());
    for f in 0..a.frame_count() {
        for (j, (x, y)) in a
            .global_positions(f)
            .iter()
            .zip(b.global_positions(f))
            .enumerate()
        {
            common::assert_vec_close(*x, *y, 1e-6, &format!("frame {f} joint {j}"));
        }
    }
}

#[test]
fn outputs_are_finite_with_bones_unchanged_and_feet_planted_for_any_scale() {
    let walk = prepare(&sample("walk_neutral.bvh"));
    let tired = prepare(&sample("walk_tired.bvh"));
    let happy = prepare(&sample("walk_happy.bvh"));
    let input = prepare(&sample("run_neutral.bvh"));
    for reference in [&tired, &happy] {
        let f = features(&walk, reference);
        for scale in [-2.0, -1.0, 0.5, 1.0, 2.0, 3.0] {
            let out = styled(
                &f,
                &input,
                ApplyOptions {
                    scale,
                    ..ApplyOptions::default()
                },
            );
            let what = format!("{} at scale {scale}", reference.name);
            assert!(out.clip.frame_count() > 0, "{what}");
            assert!(
                out.clip.all_local_rotations().iter().all(|q| q.is_finite())
                    && out
                        .clip
                        .all_local_translations()
                        .iter()
                        .all(|t| t.is_finite()),
                "{what}: non-finite output"
            );
            let a = output_analysis(&input, &out);
            let change = bone_length_change(&input.skeleton, &input.analysis, &a);
            assert!(change < 1e-9, "{what}: bone lengths changed by {change:e}");
            // Where the input plants a foot the output's stays put: the footprint is the
            // input's, whatever the scale.
            let planted = sliding_where_input_plants(&input, &out);
            assert!(
                planted < 0.02,
                "{what}: planted feet slide in {planted:.3} of the input's contact steps"
            );
            // The output's own contacts, as its contact detector finds them, also hardly
            // slide. They reach a frame or so past the input's at either end of a contact: a
            // time stretch plays the input's landing and lift-off slowly enough to read as
            // contact. At extreme scales a styled swing foot can be pushed down to skim the
            // ground (it keeps half its clearance), which reads as a sliding contact too.
            // And a swing foot makes up the gap to its footprint over the half swing before it
            // lands, so it glides the last few centimetres onto it slowing down (this run's
            // own foot lands at 1.3 leg lengths a second), and a frame or two of that read as
            // contact: the walk styles on this run slid in at most 0.077 of them (0.104
            // beyond) when the catch-up was made in the last tenth of a second, at 2.5 leg
            // lengths a second.
            let sliding = foot_sliding(&input.skeleton, &input.roles, &a);
            let allowed = if (-1.0..2.0).contains(&scale) {
                0.12
            } else {
                0.2
            };
            assert!(
                sliding < allowed,
                "{what}: feet slide in {sliding:.3} of contact frames"
            );
        }
    }
}

#[test]
fn temporal_features_change_timing_and_only_timing() {
    let walk = prepare(&sample("walk_neutral.bvh"));
    let tired = prepare(&sample("walk_tired.bvh"));
    let f = features(&walk, &tired);
    // The tired walk's cycle is 1.45 s against 1.1 s.
    for r in &f.duration_ratios {
        assert_close(*r, 1.45 / 1.1, 0.06, "duration ratio");
    }
    let input = prepare(&sample("run_neutral.bvh"));
    let n = input.analysis.clip.frame_count() as f64;
    let temporal = styled(
        &f,
        &input,
        ApplyOptions {
            parts: "temporal".parse::<Parts>().unwrap(),
            ..ApplyOptions::default()
        },
    );
    let frames = temporal.clip.frame_count() as f64;
    assert!(frames > 1.15 * n, "slower: {frames} frames from {n}");
    let posture_only = styled(
        &f,
        &input,
        ApplyOptions {
            parts: "keyposes,trajectories".parse::<Parts>().unwrap(),
            ..ApplyOptions::default()
        },
    );
    assert_eq!(posture_only.clip.frame_count() as f64, n);
    assert!("temporal,oops".parse::<Parts>().is_err());
}

#[test]
fn features_survive_the_codec_and_corrupt_bytes_are_errors() {
    let walk = prepare(&sample("walk_neutral.bvh"));
    let proud = prepare(&sample("walk_proud.bvh"));
    let f = features(&walk, &proud);
    let bytes = codec::encode(&f);
    assert_eq!(&bytes[..5], b"SFEAT");
    assert_eq!(bytes[5], codec::FORMAT_VERSION);
    assert_eq!(codec::decode(&bytes).unwrap(), f);
    let mut newer = bytes.clone();
    newer[5] = codec::FORMAT_VERSION + 1;
    assert!(matches!(
        codec::decode(&newer),
        Err(CodecError::Version { .. })
    ));
    assert!(matches!(codec::decode(b"GARBAGE"), Err(CodecError::Magic)));
    for cut in [6, 7, 50, bytes.len() / 2, bytes.len() - 1] {
        assert!(codec::decode(&bytes[..cut]).is_err(), "cut at {cut}");
    }
    // Flipped bytes anywhere: an error or a valid feature set, never a panic.
    for i in (6..bytes.len()).step_by(97) {
        let mut b = bytes.clone();
        b[i] ^= 0xA5;
        if let Ok(decoded) = codec::decode(&b) {
            codec::validate(&decoded).unwrap();
        }
    }
}

#[test]
fn the_output_keeps_the_input_skeleton_and_channel_layout() {
    let walk = prepare(&sample("walk_neutral.bvh"));
    let sad = prepare(&sample("walk_sad.bvh"));
    let f = features(&walk, &sad);
    let m = styledb::read_motion(sample("walkback_neutral.bvh")).unwrap();
    let input = prepare(&sample("walkback_neutral.bvh"));
    let out = styled(&f, &input, ApplyOptions::default());
    let bvh = out.clip.to_bvh(&m.skeleton, None).unwrap();
    assert_eq!(bvh.joints, m.source.joints);
    assert_eq!(bvh.frame_time, m.source.frame_time);
    let again = styledb::bvh::from_str(&styledb::bvh::to_string(&bvh).unwrap(), "x.bvh").unwrap();
    assert_eq!(again.joints, m.source.joints);
}

#[test]
fn punch_features_move_an_uppercut_along_its_own_direction() {
    // Strong vs straight punch: the hand reaches further along its path. On the uppercut the
    // path is upward, so the style should raise the hand at the peak more than push it forward.
    let straight = prepare(&sample("punch_straight.bvh"));
    let strong = prepare(&sample("punch_strong.bvh"));
    let f = features(&straight, &strong);
    let upper = prepare(&sample("punch_uppercut.bvh"));
    let out = styled(&f, &upper, ApplyOptions::default());
    assert!(out.clip.all_local_rotations().iter().all(|q| q.is_finite()));
    let hand = upper.roles.arms[1].hand;
    let peak_in = upper.analysis.keys[2];
    let peak_out = out.keys[2];
    let a = forward_clip(&upper.skeleton, &upper.analysis.clip);
    let b = forward_clip(&upper.skeleton, &out.clip);
    let moved: DVec3 = b.global_positions(peak_out)[hand] - a.global_positions(peak_in)[hand];
    assert!(
        moved.length() > 1.0,
        "the style moved the peak hand by {moved}"
    );
}

#[test]
fn every_shared_style_applies_to_every_locomotion_and_across_skeletons() {
    let Some(dir) =
        shared_data("every_shared_style_applies_to_every_locomotion_and_across_skeletons")
    else {
        return;
    };
    let bandai = dir.join("bandai-namco-1");
    let b = |name: &str| prepare(&bandai.join(format!("dataset-1_{name}.bvh")));
    let base = b("walk_normal_001");
    let inputs = [
        b("run_normal_001"),
        b("walk-back_normal_001"),
        b("dash_normal_001"),
        b("walk_normal_002"),
    ];
    let xia_walk = prepare(&dir.join("xia/neutral_01_000.bvh"));
    let styles = [
        "active",
        "angry",
        "childish",
        "chimpira",
        "feminine",
        "giant",
        "happy",
        "masculinity",
        "musical",
        "not-confident",
        "old",
        "proud",
        "sad",
        "tired",
    ];
    let check = |f: &StyleFeatures, input: &AnalysedMotion, what: &str| {
        let out = styled(f, input, ApplyOptions::default());
        assert!(out.clip.frame_count() > 1, "{what}");
        assert!(
            out.clip.all_local_rotations().iter().all(|q| q.is_finite())
                && out
                    .clip
                    .all_local_translations()
                    .iter()
                    .all(|t| t.is_finite()),
            "{what}: non-finite output"
        );
        let a = output_analysis(input, &out);
        let change = bone_length_change(&input.skeleton, &input.analysis, &a);
        assert!(change < 1e-9, "{what}: bones changed by {change:e}");
    };
    for style in styles {
        let f = features(&base, &b(&format!("walk_{style}_001")));
        for input in inputs.iter().chain([&xia_walk]) {
            check(&f, input, &format!("{style} on {}", input.name));
        }
    }
    // Xia styles onto Bandai motions, and the reverse direction already covered above.
    for style in ["sexy_01_000", "strutting_01_000"] {
        let f = features(&xia_walk, &prepare(&dir.join(format!("xia/{style}.bvh"))));
        for input in &inputs {
            check(&f, input, &format!("xia {style} on {}", input.name));
        }
    }
}

#[test]
fn applied_poses_have_the_posture_the_features_ask_for() {
    use styledb::apply::{FrameApplier, InputFrame, SegmentTime};
    let walk = prepare(&sample("walk_neutral.bvh"));
    let tired = prepare(&sample("walk_tired.bvh"));
    let f = features(&walk, &tired);
    let input = prepare(&sample("run_neutral.bvh"));
    let keys = input.analysis.keys.clone();
    let applier = FrameApplier::new(
        &f,
        &input.skeleton,
        &input.roles,
        &input.analysis,
        &keys,
        ApplyOptions::default(),
    );
    let track = &input.analysis.track;
    let mut worst = [0.0f64; styledb::posture::FIELDS.len()];
    let mut checked_elbows = 0;
    let mut clipped_wrists = 0;
    for frame in keys[0]..keys[2] {
        let seg = usize::from(frame >= keys[1]);
        let t = (frame - keys[seg]) as f64 / (keys[seg + 1] - keys[seg]) as f64;
        let at = SegmentTime::In {
            input: seg,
            feature: seg,
            t,
        };
        let foot = |s: usize| {
            let j = input.roles.legs[s].foot;
            (
                input.analysis.poses.global_positions(frame)[j],
                input.analysis.poses.global_rotations(frame)[j],
            )
        };
        let inp = InputFrame {
            local_translations: input.analysis.clip.local_translations(frame),
            local_rotations: input.analysis.clip.local_rotations(frame),
            heading: track.headings[frame],
            pelvis_absolute: track.pelvis_absolute[frame],
            pelvis_absolute_velocity: DVec3::ZERO,
            planted: [0.0, 0.0],
            footprints: [foot(0), foot(1)],
            footprint_shift: [DVec3::ZERO; 2],
            swing_shift: [DVec3::ZERO; 2],
            on_toe: [0.0; 2],
            landing: [1.0; 2],
        };
        let want = applier.target_posture(&inp, at);
        let (t_out, r_out) = applier.apply(&inp, at);
        let got = applier.input_posture(&InputFrame {
            local_translations: &t_out,
            local_rotations: &r_out,
            ..inp.clone()
        });
        let d = styledb::posture::difference(&got, &want);
        for (k, field) in styledb::posture::FIELDS.iter().enumerate() {
            let e = field.range().map(|i| d[i] * d[i]).sum::<f64>().sqrt();
            // A hand's turn that would bend its wrist past the limit is turned back to it.
            let side =
                (0..2).find(|&s| *field == styledb::posture::Effector::hand(s).orientation());
            if let Some(side) = side
                && e > 1e-5
            {
                let bend = styledb::posture::wrist_bend(&got, &track.body, side).unwrap();
                let limit = applier.wrist_limit(side);
                assert!(
                    (bend - limit).abs() < 1e-6,
                    "{}: off by {e:.2e} at a bend of {bend:.4} against the limit {limit:.4}",
                    field.name()
                );
                clipped_wrists += 1;
                continue;
            }
            worst[k] = worst[k].max(e);
        }
        // An elbow is not placed (its place follows from the hand's and the bones'): it is
        // turned about the line from shoulder to hand to point where the wanted one does,
        // exactly once that stands a tenth of the arm's length off the line.
        for side in 0..2 {
            let hand = want.get(styledb::posture::Effector::hand(side).position());
            let elbow = styledb::posture::Field::elbow(side);
            let Some(line) = hand.try_normalize() else {
                continue;
            };
            let off = |e: DVec3| e - line * e.dot(line);
            let (wanted, made) = (off(want.get(elbow)), off(got.get(elbow)));
            if wanted.length() >= 0.1 {
                let turn = wanted.angle_between(made);
                assert!(
                    turn < 1e-3,
                    "elbow {side} at frame {frame} off by {turn:.2e} rad"
                );
                checked_elbows += 1;
            }
        }
    }
    assert!(checked_elbows > 0, "no elbow stood clear of its arm's line");
    // The samples' wrists never bend, nor do the walks' change that, so the walk's hand
    // turns laid on the run's bent arms are all turned back; the rest is met.
    assert!(clipped_wrists > 0, "no wrist was held to its limit");
    for (k, field) in styledb::posture::FIELDS.iter().enumerate() {
        if field.name().contains("elbow") {
            continue;
        }
        // Hands and feet can be asked for more reach than the limb has (the pelvis is then
        // lowered or the limb straightened); everything else is met to rounding.
        let tol = if field.name().contains("hand_position") {
            0.05
        } else if field.name() == "head_position" {
            // The neck's joints turn the head towards its place; how far from the neck's
            // base it is stays the bones'.
            0.05
        } else if field.name().contains("shoulder_position") {
            // The clavicles are turned before the back, which carries them with the chest
            // while the shoulder frame turns about the hips: a few thousandths of an arm.
            0.01
        } else if field.name().contains("foot_position") {
            // Feet are also kept above the input's ground, with half their clearance.
            0.02
        } else if field.name() == "pelvis_relative_position" {
            0.01
        } else {
            1e-5
        };
        assert!(worst[k] <= tol, "{}: off by {:.2e}", field.name(), worst[k]);
    }
}

/// Regression: outside a take's keyed range the delta of the features' last key was held,
/// but a take's keys go round the example's cycle several times, so its first segment can
/// start and its last end on another key: the output jumped by the difference of the two
/// key poses on the frame after the last keytime (a Bandai angry walk onto the Xia walk moved
/// the left hand by half an arm length in one frame at 120 fps).
#[test]
fn a_take_holds_the_delta_of_the_keys_that_bound_its_keyed_range() {
    let Some(data) = shared_data("a_take_holds_the_delta_of_the_keys_that_bound_its_keyed_range")
    else {
        return;
    };
    let bandai = data.join("bandai-namco-1");
    let f = features(
        &prepare(&bandai.join("dataset-1_walk_normal_001.bvh")),
        &prepare(&bandai.join("dataset-1_walk_angry_001.bvh")),
    );
    let input = prepare(&data.join("xia/neutral_01_000.bvh"));
    assert!(input.looping().is_none(), "the Xia walk is a take");
    let only_keys = ApplyOptions {
        parts: Parts {
            temporal: false,
            keyposes: true,
            trajectories: false,
            stride: false,
        },
        ..ApplyOptions::default()
    };
    let out = styled(&f, &input, only_keys);
    let poses = forward_clip(&input.skeleton, &out.clip);
    let hand = input.roles.arms[0].hand;
    let step = |p: &styledb::kinematics::ClipPoses, frame: usize| {
        (p.global_positions(frame)[hand] - p.global_positions(frame - 1)[hand]).length()
    };
    let input_poses = &input.analysis.poses;
    let input_worst = (1..input_poses.frame_count())
        .map(|f| step(input_poses, f))
        .fold(0.0, f64::max);
    let worst = (1..out.clip.frame_count())
        .map(|f| step(&poses, f))
        .fold(0.0, f64::max);
    assert!(
        worst < 2.0 * input_worst,
        "the left hand moved {worst:.2} in one frame (the input's at most {input_worst:.2})"
    );
}

/// The three transfers parse by name, and the shift alone carries a style's mean lean onto
/// another action as the statistics do.
#[test]
fn the_shift_transfer_parses_and_carries_the_mean_lean() {
    use styledb::apply::Transfer;
    for (name, transfer) in [
        ("paper", Transfer::Paper),
        ("statistics", Transfer::Statistics),
        ("shift", Transfer::Shift),
    ] {
        assert_eq!(name.parse::<Transfer>(), Ok(transfer));
    }
    assert!("adain".parse::<Transfer>().unwrap_err().contains("shift"));
    let walk = prepare(&sample("walk_neutral.bvh"));
    let lean = prepare(&sample("walk_lean15.bvh"));
    let input = prepare(&sample("run_neutral.bvh"));
    let f = features(&walk, &lean);
    let options = |transfer| ApplyOptions {
        parts: Parts {
            temporal: false,
            ..Parts::ALL
        },
        transfer,
        ..ApplyOptions::default()
    };
    let shifted = styled(&f, &input, options(Transfer::Shift));
    let scaled = styled(&f, &input, options(Transfer::Statistics));
    let tilt_in = trunk_tilt(&input, &input.analysis.clip);
    let tilt_shift = trunk_tilt(&input, &shifted.clip);
    let tilt_scaled = trunk_tilt(&input, &scaled.clip);
    let wanted = trunk_tilt(&lean, &lean.analysis.clip) - trunk_tilt(&walk, &walk.analysis.clip);
    assert!(
        (tilt_shift - tilt_in - wanted).abs() < 0.25 * wanted,
        "shift leans {:.2}°, the style {wanted:.2}°",
        tilt_shift - tilt_in
    );
    assert!(
        (tilt_scaled - tilt_shift).abs() < 0.25 * wanted,
        "the mean lean is the shift's either way: {tilt_scaled:.2} against {tilt_shift:.2}"
    );
}

/// Onto another kind of action (a gait's style on a punch, a punch's on a walk) the keytimes
/// name different events: the shift of the mean posture applies, over the input's own
/// timing, to the trunk's and head's carriage alone; the limbs and the pelvis keep the
/// input's, and the transfers that read the keytimes refuse.
#[test]
fn onto_another_kind_of_action_only_the_trunks_carriage_is_shifted() {
    use styledb::apply::{ApplyError, Transfer};
    use styledb::body::posture::{FIELDS, Field};
    use styledb::features::keyed_mean;
    let walk = prepare(&sample("walk_neutral.bvh"));
    let lean = prepare(&sample("walk_lean15.bvh"));
    let punch = prepare(&sample("punch_straight.bvh"));
    let strong = prepare(&sample("punch_strong.bvh"));
    let shift = ApplyOptions {
        transfer: Transfer::Shift,
        ..ApplyOptions::default()
    };
    for (f, input) in [
        (features(&walk, &lean), &punch),
        (features(&punch, &strong), &walk),
    ] {
        assert!(styledb::apply::is_other_kind(&f, &input.analysis));
        for transfer in [Transfer::Paper, Transfer::Statistics] {
            let refused = input.styled(
                &f,
                ApplyOptions {
                    transfer,
                    ..ApplyOptions::default()
                },
            );
            assert!(
                matches!(refused, Err(ApplyError::KeyCount { .. })),
                "{transfer:?}: {:?}",
                refused.map(|s| s.clip.frame_count())
            );
        }
        let out = styled(&f, input, shift);
        // The input's own timing and keytimes.
        assert_eq!(out.clip.frame_count(), input.analysis.clip.frame_count());
        let own = &out.keys[out.own_keys..out.own_keys + input.analysis.keys.len()];
        assert_eq!(own, input.analysis.keys.as_slice());
        // Only the trunk's carriage moves, by the style's change of it.
        let change = {
            let (b, r) = f.statistics.as_ref().expect("statistics");
            styledb::body::posture::difference(&r.mean(), &b.mean())
        };
        let (before, after) = (
            keyed_mean(&input.analysis),
            keyed_mean(&output_analysis(input, &out)),
        );
        let moved = styledb::body::posture::difference(&after, &before);
        for field in FIELDS {
            let (got, wanted) = (moved.get(field), change.get(field));
            if field.is_trunk_carriage() {
                assert!(
                    (got - wanted).length() < 0.2 * wanted.length().max(0.05),
                    "{}: moved {got} for the style's {wanted}",
                    field.name()
                );
            } else if field != Field::PelvisAbsoluteVelocity {
                assert!(got.length() < 0.02, "{}: moved {got}", field.name());
            }
        }
    }
    // The walk's lean leans the punch.
    let out = styled(&features(&walk, &lean), &punch, shift);
    let wanted = trunk_tilt(&lean, &lean.analysis.clip) - trunk_tilt(&walk, &walk.analysis.clip);
    let got = trunk_tilt(&punch, &out.clip) - trunk_tilt(&punch, &punch.analysis.clip);
    assert!(
        wanted > 5.0 && (got - wanted).abs() < 0.25 * wanted,
        "the punch leans {got:.2}° for the style's {wanted:.2}°"
    );
}

/// A style that widens the step moves each planted foot outwards by half the change of the
/// feet's lateral separation and holds it there through the contact: the feet land wider
/// and do not slide. (Before, planted feet kept the input's footprints exactly, so a
/// style's step width was lost wherever a foot was down.)
#[test]
fn a_wider_step_moves_planted_feet_apart_without_sliding() {
    use styledb::apply::Transfer;
    use styledb::posture::Field;
    let walk = prepare(&sample("walk_neutral.bvh"));
    let mut f = features(&walk, &walk);
    // Each foot 0.05 leg lengths further out from its hip (X is the body's left).
    let out_by = 0.05;
    for key in &mut f.key_deltas {
        key[Field::LeftFootPosition.range().start] += out_by;
        key[Field::RightFootPosition.range().start] -= out_by;
    }
    let out = styled(
        &f,
        &walk,
        ApplyOptions {
            transfer: Transfer::Paper,
            ..ApplyOptions::default()
        },
    );
    let leg = styledb::contacts::mean_leg_length(&walk.skeleton, &walk.roles);
    let poses = forward_clip(&walk.skeleton, &out.clip);
    let input = &walk.analysis;
    let last = input.contacts.frame_count() - 1;
    for (side, outwards) in [(0, 1.0), (1, -1.0)] {
        let ankle = walk.roles.legs[side].foot;
        let (mut moved, mut frames) = (0.0, 0usize);
        for (frame, &time) in out.source_times.iter().enumerate() {
            let i = (time.round().max(0.0) as usize).min(last);
            if !input.contacts.feet[side][i] {
                continue;
            }
            let lateral = input.track.headings[i] * DVec3::X;
            let d = poses.global_positions(frame)[ankle] - input.poses.global_positions(i)[ankle];
            moved += d.dot(lateral) * outwards / leg;
            frames += 1;
        }
        assert!(frames > 0, "foot {side} is never planted");
        let moved = moved / frames as f64;
        assert_close(
            moved,
            out_by,
            0.01,
            &format!("foot {side} moved out (leg lengths)"),
        );
    }
    let planted = sliding_where_input_plants(&walk, &out);
    assert!(
        planted < 0.02,
        "planted feet slide in {planted:.3} of contact steps"
    );
}

/// A gait styled with its timing takes the example's stride: an example that travels a
/// fifth further per cycle makes the output travel a fifth further than its input, from
/// the input's start, with planted feet still planted; without the temporal part (or at
/// scale 0) the travel is the input's.
#[test]
fn a_longer_stride_carries_the_body_further_with_feet_planted() {
    use styledb::posture::Field;
    let walk = prepare(&sample("walk_neutral.bvh"));
    let mut f = features(&walk, &walk);
    let longer = 1.2;
    let (_, reference) = f.statistics.as_mut().expect("statistics");
    for k in Field::PelvisAbsoluteVelocity.range() {
        reference.mean[k] *= longer;
    }
    assert_close(f.stride_ratio().unwrap(), longer, 1e-9, "stride ratio");
    let hips = |clip: &styledb::Clip, frame: usize| {
        let poses = forward_clip(&walk.skeleton, clip);
        let gp = poses.global_positions(frame);
        let centre = (gp[walk.roles.legs[0].thigh] + gp[walk.roles.legs[1].thigh]) / 2.0;
        DVec3::new(centre.x, 0.0, centre.z)
    };
    let travel = |clip: &styledb::Clip| hips(clip, clip.frame_count() - 1) - hips(clip, 0);
    let source = &walk.source_clip;
    let out = styled(&f, &walk, ApplyOptions::default());
    assert_eq!(out.clip.frame_count(), source.frame_count(), "same timing");
    let (got, had) = (travel(&out.clip), travel(source));
    assert_close(got.length() / had.length(), longer, 0.02, "travel ratio");
    assert!(
        got.normalize().dot(had.normalize()) > 0.999,
        "along the input's path"
    );
    common::assert_vec_close(hips(&out.clip, 0), hips(source, 0), 1e-6, "the start");
    let planted = sliding_where_input_plants(&walk, &out);
    assert!(
        planted < 0.02,
        "planted feet slide in {planted:.3} of contact steps"
    );
    for options in [
        ApplyOptions {
            parts: Parts {
                temporal: false,
                stride: false,
                ..Parts::ALL
            },
            ..ApplyOptions::default()
        },
        ApplyOptions {
            scale: 0.0,
            ..ApplyOptions::default()
        },
    ] {
        let same = styled(&f, &walk, options);
        let ratio = travel(&same.clip).length() / had.length();
        assert_close(
            ratio,
            1.0,
            1e-6,
            "travel without the temporal part and the stride, or at scale 0",
        );
    }
    // The stride without the timing (what a far input gets): the input's frames, the
    // example's stride, feet still planted.
    let own_timing = styled(
        &f,
        &walk,
        ApplyOptions {
            parts: Parts {
                temporal: false,
                ..Parts::ALL
            },
            ..ApplyOptions::default()
        },
    );
    assert_eq!(own_timing.clip.frame_count(), source.frame_count());
    let ratio = travel(&own_timing.clip).length() / had.length();
    assert_close(ratio, longer, 0.02, "travel ratio with the input's timing");
    let planted = sliding_where_input_plants(&walk, &own_timing);
    assert!(
        planted < 0.02,
        "planted feet slide in {planted:.3} of contact steps with the input's timing"
    );
    // `--only temporal` brings the stride with the timing; `stride` alone is a part.
    let parts = |s: &str| s.parse::<Parts>().unwrap();
    assert!(parts("temporal").stride && !parts("keyposes").stride);
    assert!(parts("stride").stride && !parts("stride").temporal);
    // Regression: an action is no gait, and has no stride to change. A far kick (the plan a
    // walk's features get on it) scaled its hips' sway by the stride ratio, and the whole
    // body drifted along it.
    use styledb::apply::Transfer;
    let kick = {
        let m = styledb::read_motion(sample("kick_front.bvh")).unwrap();
        let given = styledb::body::analysis::GivenKeys {
            keys: vec![0, 30, 60],
            source: styledb::body::keytimes::KeySource::Flag,
        };
        let rig = styledb::roles::RigFile::default();
        AnalysedMotion::new("kick", m.skeleton, m.clip, &rig, Some(given)).unwrap()
    };
    assert!(!kick.analysis.cyclic);
    let far = ApplyOptions {
        parts: Parts {
            temporal: false,
            ..Parts::ALL
        },
        transfer: Transfer::Shift,
        ..ApplyOptions::default()
    };
    let (with, without) = (
        styled(&f, &kick, far),
        styled(
            &f,
            &kick,
            ApplyOptions {
                parts: Parts {
                    stride: false,
                    ..far.parts
                },
                ..far
            },
        ),
    );
    assert_eq!(with.clip, without.clip, "a kick takes no stride");
}

/// A changed stride carries a loop's ground root along with the body and keeps the seam
/// smooth. (The stride once went into the hips alone: the ground root of the Bandai rig
/// kept the input's travel, and where the re-phased loop wraps round it jumped back by the
/// stride's change, 57 cm in one frame for the tired run.)
#[test]
fn a_changed_stride_moves_the_ground_root_and_keeps_the_loop_seam_smooth() {
    let Some(data) =
        shared_data("a_changed_stride_moves_the_ground_root_and_keeps_the_loop_seam_smooth")
    else {
        return;
    };
    let bandai = data.join("bandai-namco-1");
    let input = prepare(&bandai.join("dataset-1_run_normal_001.bvh"));
    let f = features(
        &input,
        &prepare(&bandai.join("dataset-1_run_tired_001.bvh")),
    );
    let stride = f.stride_ratio().expect("a gait");
    assert!(
        stride < 0.9,
        "the tired run's stride is {stride:.2} of the normal's"
    );
    let out = styled(&f, &input, ApplyOptions::default());
    assert!(out.is_loop, "the run is styled as a loop");
    // Steps of the ground root and the hips along the direction of travel: forward all the
    // way round, the seam included, and no longer than twice the input's longest (the time
    // warp plays some of the input faster).
    let source = &input.source_clip;
    let last = source.frame_count() - 1;
    for joint in [0, input.roles.pelvis] {
        let at = |clip: &styledb::Clip, f: usize| {
            forward_clip(&input.skeleton, clip).global_positions(f)[joint]
        };
        let ahead = (at(source, last) - at(source, 0)).normalize();
        let steps = |clip: &styledb::Clip| -> Vec<f64> {
            let poses = forward_clip(&input.skeleton, clip);
            (1..clip.frame_count())
                .map(|f| {
                    (poses.global_positions(f)[joint] - poses.global_positions(f - 1)[joint])
                        .dot(ahead)
                })
                .collect()
        };
        let longest = steps(source).into_iter().fold(0.0, f64::max);
        for (f, step) in steps(&out.clip).into_iter().enumerate() {
            assert!(
                step > 0.0 && step < 2.0 * longest,
                "joint {joint}, output frame {}: a step of {step:.2} (the input's longest {longest:.2})",
                f + 1
            );
        }
    }
}

/// The hips come down gently for a foot out of reach. (The drop was the hard maximum of
/// zero and what each leg needed, so it started with a kink, and a leg held at the reach
/// limit turned it into a jolt of the knee: the Bandai happy walk's shift onto the normal
/// run had 1.67 times the run's p99 acceleration, the knees' at 10.8 against the run's 4.6.)
#[test]
fn the_hips_drop_for_an_out_of_reach_foot_without_jolting_the_knees() {
    use styledb::apply::Transfer;
    use styledb::evaluate::clean::p99_acceleration;
    let Some(data) =
        shared_data("the_hips_drop_for_an_out_of_reach_foot_without_jolting_the_knees")
    else {
        return;
    };
    let bandai = data.join("bandai-namco-1");
    let f = features(
        &prepare(&bandai.join("dataset-1_walk_normal_001.bvh")),
        &prepare(&bandai.join("dataset-1_walk_happy_001.bvh")),
    );
    let input = prepare(&bandai.join("dataset-1_run_normal_001.bvh"));
    // As the choice applies a walk's style to a run: the mean shift alone, the run's timing.
    let out = styled(
        &f,
        &input,
        ApplyOptions {
            parts: Parts {
                temporal: false,
                ..Parts::ALL
            },
            transfer: Transfer::Shift,
            ..ApplyOptions::default()
        },
    );
    let leg = styledb::contacts::mean_leg_length(&input.skeleton, &input.roles);
    let time = input.source_clip.frame_time();
    let had = p99_acceleration(
        &forward_clip(&input.skeleton, &input.source_clip),
        time,
        leg,
    );
    let got = p99_acceleration(&forward_clip(&input.skeleton, &out.clip), time, leg);
    assert!(
        got < 1.3 * had,
        "p99 acceleration {got:.2} against the input's {had:.2}"
    );
}

/// The hips never fall for a foot at the edge of its reach. (How far they must come down
/// for a foot to be reached steepens without bound as the foot nears the leg's reach off
/// the hip and then stops being possible, so the need jumped from the hip's whole height
/// above the foot to nothing: the synthetic walk's tired style laid, trajectories and all,
/// on the synthetic run dropped the hips by 42 cm for the run's second frame, a height
/// jolt of 0.79 leg lengths a frame squared against the run's own 0.016.)
#[test]
fn the_hips_never_fall_for_a_foot_at_the_edge_of_its_reach() {
    use styledb::apply::Transfer;
    let f = features(
        &prepare(&sample("walk_neutral.bvh")),
        &prepare(&sample("walk_tired.bvh")),
    );
    let input = prepare(&sample("run_neutral.bvh"));
    let out = styled(
        &f,
        &input,
        ApplyOptions {
            transfer: Transfer::Paper,
            ..ApplyOptions::default()
        },
    );
    let leg = styledb::contacts::mean_leg_length(&input.skeleton, &input.roles);
    let pelvis = input.roles.pelvis;
    let poses = forward_clip(&input.skeleton, &out.clip);
    let height = |f: usize| poses.global_positions(f)[pelvis].y / leg;
    let jolt = (1..poses.frame_count() - 1)
        .map(|f| (height(f - 1) - 2.0 * height(f) + height(f + 1)).abs())
        .fold(0.0, f64::max);
    assert!(
        jolt < 0.15,
        "the hips' height jolts by {jolt:.3} leg lengths a frame squared"
    );
}

/// A style means the same whatever a skeleton's joint axes: every joint's local frame
/// turned by a rotation of its own (offsets, rotations and end sites re-expressed, the
/// motion in the world unchanged) gives the same styled motion in the world, for the
/// input and for the example alike, with the paper's transfer and with the shift.
#[test]
fn a_style_means_the_same_whatever_the_joint_axes() {
    use glam::DQuat;
    use styledb::Skeleton;
    use styledb::apply::Transfer;
    fn reaxed(m: &AnalysedMotion) -> AnalysedMotion {
        let (s, c) = (&m.skeleton, &m.source_clip);
        let n = s.joint_count();
        let turn: Vec<DQuat> = (0..n)
            .map(|j| {
                let j = j as f64;
                DQuat::from_scaled_axis(DVec3::new(
                    0.7 * j.sin(),
                    1.3 * (3.0 * j).cos(),
                    0.4 + 0.1 * j,
                ))
            })
            .collect();
        let parent_turn = |j: usize| s.parents()[j].map_or(DQuat::IDENTITY, |p| turn[p]);
        let mut specs = s.to_joint_specs();
        for (j, spec) in specs.iter_mut().enumerate() {
            spec.offset = parent_turn(j).inverse() * spec.offset;
            spec.end_site = spec.end_site.map(|e| turn[j].inverse() * e);
        }
        let mut t = c.all_local_translations().to_vec();
        let mut q = c.all_local_rotations().to_vec();
        for f in 0..c.frame_count() {
            for j in 0..n {
                t[f * n + j] = parent_turn(j).inverse() * t[f * n + j];
                q[f * n + j] = (parent_turn(j).inverse() * q[f * n + j] * turn[j]).normalize();
            }
        }
        let clip = styledb::Clip::new(c.frame_time(), n, t, q).unwrap();
        AnalysedMotion::automatic(&m.name, Skeleton::new(specs).unwrap(), &clip).unwrap()
    }
    for (base, reference, input) in [
        ("walk_neutral.bvh", "walk_happy.bvh", "run_neutral.bvh"),
        (
            "punch_straight.bvh",
            "punch_strong.bvh",
            "punch_uppercut.bvh",
        ),
    ] {
        let (base, reference, input) = (
            prepare(&sample(base)),
            prepare(&sample(reference)),
            prepare(&sample(input)),
        );
        let f = features(&base, &reference);
        let f_reaxed = features(&reaxed(&base), &reaxed(&reference));
        let input_reaxed = reaxed(&input);
        let leg = styledb::contacts::mean_leg_length(&input.skeleton, &input.roles);
        // The change of style never depends on the joint axes. The anchoring of the mean
        // posture compares joint rotations' values, which only rigs laid out alike at rest
        // share: a re-axed rig lies otherwise at rest, so with one side re-axed the joint
        // rotations are not anchored (checked with the anchoring off), and with both re-axed
        // alike they are, to the same effect.
        for (transfer, anchor) in [
            (Transfer::Paper, 0.0),
            (Transfer::Shift, 0.0),
            (Transfer::Paper, ANCHOR_WEIGHT),
            (Transfer::Shift, ANCHOR_WEIGHT),
        ] {
            let options = ApplyOptions {
                transfer,
                anchor,
                ..ApplyOptions::default()
            };
            let world = |m: &AnalysedMotion, f: &StyleFeatures| {
                forward_clip(&m.skeleton, &styled(f, m, options).clip)
            };
            let plain = world(&input, &f);
            let others = if anchor == 0.0 {
                vec![
                    ("input", world(&input_reaxed, &f)),
                    ("example", world(&input, &f_reaxed)),
                ]
            } else {
                vec![("both", world(&input_reaxed, &f_reaxed))]
            };
            for (what, other) in others {
                assert_eq!(other.frame_count(), plain.frame_count(), "{what} re-axed");
                for k in 0..plain.frame_count() {
                    for (a, b) in plain
                        .global_positions(k)
                        .iter()
                        .zip(other.global_positions(k))
                    {
                        // Rounding only; a hand held to its wrist's limit lies along its
                        // forearm, whose line carries the legs' and arms' solves' rounding.
                        let apart = (*a - *b).length() / leg;
                        assert!(
                            apart < 1e-8,
                            "{} {transfer:?} anchor {anchor}, {what} re-axed: frame {k} \
                             {apart:e} leg lengths apart",
                            input.name
                        );
                    }
                }
            }
        }
    }
}

/// A style means the same in any unit: an input in metres (or inches) rather than
/// centimetres, styled with features from centimetres, is the same motion scaled.
#[test]
fn a_style_means_the_same_in_any_unit() {
    use styledb::Skeleton;
    fn scaled(m: &AnalysedMotion, k: f64) -> AnalysedMotion {
        let mut specs = m.skeleton.to_joint_specs();
        for spec in specs.iter_mut() {
            spec.offset *= k;
            spec.end_site = spec.end_site.map(|e| e * k);
        }
        let c = &m.source_clip;
        let t = c.all_local_translations().iter().map(|v| *v * k).collect();
        let clip = styledb::Clip::new(
            c.frame_time(),
            c.joint_count(),
            t,
            c.all_local_rotations().to_vec(),
        )
        .unwrap();
        AnalysedMotion::automatic(&m.name, Skeleton::new(specs).unwrap(), &clip).unwrap()
    }
    for (base, reference, input) in [
        ("walk_neutral.bvh", "walk_sad.bvh", "run_neutral.bvh"),
        (
            "punch_straight.bvh",
            "punch_strong.bvh",
            "punch_uppercut.bvh",
        ),
    ] {
        let f = features(&prepare(&sample(base)), &prepare(&sample(reference)));
        let input = prepare(&sample(input));
        let leg = styledb::contacts::mean_leg_length(&input.skeleton, &input.roles);
        let plain = forward_clip(
            &input.skeleton,
            &styled(&f, &input, ApplyOptions::default()).clip,
        );
        for k in [0.01, 2.54] {
            let other = scaled(&input, k);
            let out = forward_clip(
                &other.skeleton,
                &styled(&f, &other, ApplyOptions::default()).clip,
            );
            assert_eq!(
                out.frame_count(),
                plain.frame_count(),
                "{} at {k}",
                input.name
            );
            for f in 0..plain.frame_count() {
                for (a, b) in plain
                    .global_positions(f)
                    .iter()
                    .zip(out.global_positions(f))
                {
                    let apart = (*a - *b / k).length() / leg;
                    assert!(
                        apart < 1e-9,
                        "{} at {k}: frame {f} {apart:e} leg lengths apart",
                        input.name
                    );
                }
            }
        }
    }
}

/// A style behaves alike at 30 and at 120 frames per second: the same synthetic walks and
/// run sampled at both rates give styled motions that agree in the world (at the 30 fps
/// frames) and jolt alike against their inputs. What differs is the keytimes' rounding to
/// whole frames (a third of a 30 fps frame here), not smoothing, easing or holding counted
/// in frames.
#[test]
fn a_style_behaves_alike_at_30_and_120_frames_per_second() {
    use styledb::apply::Transfer;
    use styledb::evaluate::clean::p99_acceleration;
    use styledb::synth::{self, GaitStyle};
    let s = synth::humanoid();
    let analysed =
        |clip: &styledb::Clip| AnalysedMotion::automatic("synthetic", s.clone(), clip).unwrap();
    for (reference, input) in [
        (GaitStyle::happy_walk(), GaitStyle::neutral_walk()),
        (GaitStyle::tired_walk(), GaitStyle::neutral_run()),
    ] {
        for transfer in [Transfer::Paper, Transfer::Shift] {
            let options = ApplyOptions {
                transfer,
                ..ApplyOptions::default()
            };
            let at = |fps: f64| {
                let gait = |style: &GaitStyle| analysed(&synth::gait(&s, style, 3.0, fps));
                let input = gait(&input);
                let f = features(&gait(&GaitStyle::neutral_walk()), &gait(&reference));
                let out = styled(&f, &input, options);
                let leg = styledb::contacts::mean_leg_length(&s, &input.roles);
                let time = 1.0 / fps;
                let poses = forward_clip(&s, &out.clip);
                let jolt = p99_acceleration(&poses, time, leg)
                    / p99_acceleration(&forward_clip(&s, &input.source_clip), time, leg);
                (poses, jolt, leg)
            };
            let ((slow, slow_jolt, leg), (fast, fast_jolt, _)) = (at(30.0), at(120.0));
            let (mut apart, mut count) = (0.0, 0);
            for f in 0..slow.frame_count().min(fast.frame_count() / 4) {
                for (a, b) in slow
                    .global_positions(f)
                    .iter()
                    .zip(fast.global_positions(4 * f))
                {
                    apart += (*a - *b).length() / leg;
                    count += 1;
                }
            }
            let apart = apart / count as f64;
            assert!(
                apart < 0.025,
                "{transfer:?}: {apart:.4} leg lengths apart on average"
            );
            assert!(
                (fast_jolt / slow_jolt - 1.0).abs() < 0.2,
                "{transfer:?}: p99 acceleration ratio {slow_jolt:.2} at 30 fps, {fast_jolt:.2} at 120"
            );
        }
    }
}

/// A rig whose root is a fixed reference joint without channels, the hips below it
/// carrying the translation, travels as the same rig without it: a changed stride (and a
/// loop's travel) goes to the joint whose translation the file keeps. (The stride went into
/// the root, which such a file cannot hold: the written walk kept the input's travel, 281
/// instead of 327, while its footprints had moved on.)
#[test]
fn a_rig_with_a_channel_less_root_travels_by_its_hips() {
    let dir = tempfile::tempdir().unwrap();
    let plain = sample("walk_neutral.bvh");
    let text = std::fs::read_to_string(&plain).unwrap();
    let (hierarchy, motion) = text.split_once("MOTION").unwrap();
    let wrapped = hierarchy.replacen(
        "HIERARCHY\nROOT ",
        "HIERARCHY\nROOT Reference\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\n\tJOINT ",
        1,
    );
    let reference_rooted = dir.path().join("walk_reference_root.bvh");
    std::fs::write(
        &reference_rooted,
        format!("{}\n}}\nMOTION{motion}", wrapped.trim_end()),
    )
    .unwrap();
    let features = dir.path().join("happy.sfeat");
    common::ok(common::styledb(dir.path()).args([
        "extract".as_ref(),
        "--base".as_ref(),
        plain.as_os_str(),
        "--reference".as_ref(),
        sample("walk_happy.bvh").as_os_str(),
        "-o".as_ref(),
        features.as_os_str(),
    ]));
    let hips = |input: &std::path::Path, name: &str| {
        let out = dir.path().join(name);
        common::ok(common::styledb(dir.path()).args([
            "apply".as_ref(),
            "--feature".as_ref(),
            features.as_os_str(),
            input.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
        ]));
        let m = styledb::read_motion(&out).unwrap();
        let hips = m.skeleton.names().iter().position(|n| n == "Hips").unwrap();
        let poses = forward_clip(&m.skeleton, &m.clip);
        (0..poses.frame_count())
            .map(|f| poses.global_positions(f)[hips])
            .collect::<Vec<_>>()
    };
    let (a, b) = (
        hips(&plain, "plain.bvh"),
        hips(&reference_rooted, "rooted.bvh"),
    );
    assert_eq!(a.len(), b.len());
    // The happy walk's stride is longer, so there is a changed stride to carry.
    let input = styledb::read_motion(&plain).unwrap();
    let poses = forward_clip(&input.skeleton, &input.clip);
    let root = |f: usize| poses.global_positions(f)[0];
    let input_travel = (root(poses.frame_count() - 1) - root(0)).length();
    let travel = (a[a.len() - 1] - a[0]).length();
    assert!(
        travel > 1.1 * input_travel,
        "the styled walk travels {travel:.1}, the input {input_travel:.1}"
    );
    for (f, (x, y)) in a.iter().zip(&b).enumerate() {
        common::assert_vec_close(*x, *y, 1e-3, &format!("hips at output frame {f}"));
    }
}

// Regression: a changed stride was made up along a smoothstep in time over each swing, while
// the foot itself moves mostly in the middle of it: a shorter stride took the shift back
// just as the foot moved on, and a sad run's swing foot stalled in mid-air for a fifth of a
// second. The shift now goes with the foot's own progress along its way.
#[test]
fn a_swing_foot_carries_a_changed_stride_at_its_own_pace() {
    use styledb::posture::Field;
    let walk = prepare(&sample("walk_neutral.bvh"));
    for stride in [0.6, 1.5] {
        let mut f = features(&walk, &walk);
        let (_, reference) = f.statistics.as_mut().expect("statistics");
        for k in Field::PelvisAbsoluteVelocity.range() {
            reference.mean[k] *= stride;
        }
        let out = styled(&f, &walk, ApplyOptions::default());
        let poses = forward_clip(&walk.skeleton, &out.clip);
        let contacts = &walk.analysis.contacts;
        let last = contacts.frame_count() - 1;
        let dt = out.clip.frame_time();
        let leg = styledb::contacts::mean_leg_length(&walk.skeleton, &walk.roles);
        // Over the frames where the input's foot is up and moving on fast (faster than a leg
        // length per second), the output's foot moves on at no less than nine tenths of the
        // input's pace, or of that times a shorter stride: it never stalls or goes back (the
        // smoothstep let a 0.6 stride's foot slow to 0.79 of it).
        let mut worst = f64::INFINITY;
        for side in 0..2 {
            let foot = walk.roles.legs[side].foot;
            for g in 1..out.clip.frame_count() {
                let (t0, t1) = (out.source_times[g - 1], out.source_times[g]);
                let up = |t: f64| !contacts.feet[side][(t.round().max(0.0) as usize).min(last)];
                if !(up(t0) && up(t1)) || t1 <= t0 {
                    continue;
                }
                let at = |t: f64| {
                    let i = (t.floor() as usize).min(last - 1);
                    let a = t - i as f64;
                    let p = walk.analysis.poses.global_positions(i)[foot]
                        .lerp(walk.analysis.poses.global_positions(i + 1)[foot], a);
                    DVec3::new(p.x, 0.0, p.z)
                };
                let had = (at(t1) - at(t0)) / dt;
                if had.length() < leg {
                    continue;
                }
                let (a, b) = (
                    poses.global_positions(g - 1)[foot],
                    poses.global_positions(g)[foot],
                );
                let got = DVec3::new(b.x - a.x, 0.0, b.z - a.z) / dt;
                worst = worst.min(got.dot(had.normalize()) / (had.length() * stride.min(1.0)));
            }
        }
        assert!(worst.is_finite(), "no fast swing frames");
        assert!(
            worst > 0.9,
            "stride {stride}: the swing foot slows to {worst:.2} of its pace"
        );
    }
}

/// The sample humanoid with its neck in two joints (as the CMU rig's Neck and Neck1): the
/// second takes half the neck's length and no turn of its own, so a clip keeps its poses.
fn with_two_neck_joints(skeleton: &styledb::Skeleton, clip: &styledb::Clip) -> AnalysedMotion {
    let neck = skeleton.find("Neck").unwrap();
    let head = skeleton.find("Head").unwrap();
    assert_eq!(head, neck + 1, "the head follows the neck in file order");
    let half = skeleton.offsets()[head] * 0.5;
    let mut specs = skeleton.to_joint_specs();
    for spec in &mut specs {
        spec.parent = spec.parent.map(|p| if p > neck { p + 1 } else { p });
    }
    specs[head].parent = Some(neck + 1);
    specs[head].offset = half;
    let upper = styledb::skeleton::JointSpec {
        name: "Neck1".into(),
        parent: Some(neck),
        offset: half,
        channels: specs[neck].channels.clone(),
        end_site: None,
    };
    specs.insert(neck + 1, upper);
    let split = styledb::Skeleton::new(specs).unwrap();
    let joints = split.joint_count();
    let (mut t, mut r) = (Vec::new(), Vec::new());
    for f in 0..clip.frame_count() {
        let (ft, fr) = (clip.local_translations(f), clip.local_rotations(f));
        for j in 0..joints {
            let (from, own) = match j.cmp(&(neck + 1)) {
                std::cmp::Ordering::Less => (j, None),
                std::cmp::Ordering::Equal => (j, Some(half)),
                std::cmp::Ordering::Greater => (j - 1, None),
            };
            t.push(match own {
                Some(offset) => offset,
                None if from == head => half,
                None => ft[from],
            });
            r.push(if own.is_some() {
                glam::DQuat::IDENTITY
            } else {
                fr[from]
            });
        }
    }
    let clip = styledb::Clip::new(clip.frame_time(), joints, t, r).unwrap();
    AnalysedMotion::automatic("two-joint neck", split, &clip).unwrap()
}

// Regression: one turn towards the head's place spread over two neck joints turned the head
// about the neck's base by less than the whole (the Xia identities' head pitch stayed where
// the neutral walk holds it); the neck is now turned until the head points at its place.
#[test]
fn a_neck_of_two_joints_carries_the_head_where_the_style_does() {
    use styledb::evaluate::body_stats::{NAMES, body_stats};
    use styledb::synth::{GaitStyle, gait, humanoid};
    let skeleton = humanoid();
    let walk =
        |style: &GaitStyle| with_two_neck_joints(&skeleton, &gait(&skeleton, style, 2.0, 30.0));
    let (base, reference) = (
        walk(&GaitStyle::neutral_walk()),
        walk(&GaitStyle::sad_walk()),
    );
    let head_pitch = NAMES.iter().position(|n| *n == "head_pitch").unwrap();
    let pitch = |a: &styledb::features::Analysis| {
        let keys = &a.keys;
        let range = keys[0]..=*keys.last().unwrap();
        body_stats(
            &base.skeleton,
            &base.roles,
            &a.poses,
            a.clip.frame_time(),
            range,
            keys.len() - 1,
        )
        .values[head_pitch]
    };
    let out = styled(&features(&base, &reference), &base, ApplyOptions::default());
    let got = pitch(&output_analysis(&base, &out));
    let (before, wanted) = (pitch(&base.analysis), pitch(&reference.analysis));
    assert!(
        wanted - before > 8.0,
        "the sad walk holds its head {before:.1}° → {wanted:.1}°"
    );
    assert!(
        (got - wanted).abs() < 1.0,
        "head pitch {got:.1}° against the style's {wanted:.1}° (neutral {before:.1}°)"
    );
}

/// Mean height of the upper-arm joints over their clavicles' bases (centimetres) in `clip`,
/// a clip of `motion`'s rig.
fn shoulder_rise(motion: &AnalysedMotion, clip: &styledb::Clip) -> f64 {
    let roles = &motion.roles;
    let poses = forward_clip(&motion.skeleton, clip);
    let n = poses.frame_count();
    let sum: f64 = (0..n)
        .map(|f| {
            let gp = poses.global_positions(f);
            roles
                .arms
                .iter()
                .map(|a| gp[a.upper_arm].y - gp[a.clavicle.unwrap()].y)
                .sum::<f64>()
                / 2.0
        })
        .sum();
    sum / n as f64
}

/// A gait of the sample humanoid, analysed.
fn synthetic_walk(style: &styledb::synth::GaitStyle) -> AnalysedMotion {
    let skeleton = styledb::synth::humanoid();
    let clip = styledb::synth::gait(&skeleton, style, 2.0, 30.0);
    AnalysedMotion::automatic("synthetic walk", skeleton, &clip).unwrap()
}

// Regression: the posture had no place for the shoulders over the clavicles, so a style that
// drops or raises them (tired, proud; the Xia strut raises them by 0.07 arm lengths) left
// them where the input held them, and the hands hung from the input's shoulders.
#[test]
fn dropped_shoulders_are_carried_over_by_turning_the_clavicles() {
    use styledb::synth::GaitStyle;
    let base = synthetic_walk(&GaitStyle::neutral_walk());
    let reference = synthetic_walk(&GaitStyle {
        shoulder_drop: 10.0,
        ..GaitStyle::neutral_walk()
    });
    let (before, wanted) = (
        shoulder_rise(&base, &base.analysis.clip),
        shoulder_rise(&reference, &reference.analysis.clip),
    );
    assert!(
        wanted - before < -2.0,
        "the style drops the shoulders: {before:.2} → {wanted:.2} cm"
    );
    let out = styled(&features(&base, &reference), &base, ApplyOptions::default());
    let got = shoulder_rise(&base, &out.clip);
    assert!(
        (got - wanted).abs() < 0.1 * (wanted - before).abs(),
        "shoulders {got:.2} cm over the clavicles against the style's {wanted:.2} (input {before:.2})"
    );
}

/// `motion` with its clavicles taken out: each upper arm hangs from the chest where the
/// clavicle put it. Only for clips whose clavicles do not turn (a gait without shoulder
/// drop), which keep their poses.
fn without_clavicles(motion: &AnalysedMotion) -> AnalysedMotion {
    let (skeleton, clip) = (&motion.skeleton, &motion.analysis.clip);
    let gone: Vec<usize> = motion
        .roles
        .arms
        .iter()
        .map(|a| a.clavicle.unwrap())
        .collect();
    let kept: Vec<usize> = (0..skeleton.joint_count())
        .filter(|j| !gone.contains(j))
        .collect();
    let specs = skeleton.to_joint_specs();
    let new_index = |j: usize| kept.iter().position(|&k| k == j).unwrap();
    let mut out = Vec::new();
    for &j in &kept {
        let mut spec = specs[j].clone();
        if let Some(p) = spec.parent {
            if gone.contains(&p) {
                spec.offset += specs[p].offset;
                spec.parent = specs[p].parent.map(new_index);
            } else {
                spec.parent = Some(new_index(p));
            }
        }
        out.push(spec);
    }
    let stripped = styledb::Skeleton::new(out).unwrap();
    let (mut t, mut r) = (Vec::new(), Vec::new());
    for f in 0..clip.frame_count() {
        let (ft, fr) = (clip.local_translations(f), clip.local_rotations(f));
        for &j in &kept {
            let parent_gone = specs[j].parent.is_some_and(|p| gone.contains(&p));
            t.push(if parent_gone {
                ft[j] + ft[specs[j].parent.unwrap()]
            } else {
                ft[j]
            });
            r.push(fr[j]);
        }
    }
    let clip = styledb::Clip::new(clip.frame_time(), kept.len(), t, r).unwrap();
    AnalysedMotion::automatic("without clavicles", stripped, &clip).unwrap()
}

// A pair of which one rig has clavicles and the other none differs by the clavicles
// themselves, not by a style: extraction leaves those shoulders as the input has them.
#[test]
fn a_pair_of_rigs_with_and_without_clavicles_carries_no_shoulder_change() {
    use styledb::posture::Field;
    use styledb::synth::GaitStyle;
    let base = synthetic_walk(&GaitStyle::neutral_walk());
    let styled_walk = synthetic_walk(&GaitStyle {
        arm_swing: 30.0,
        ..GaitStyle::neutral_walk()
    });
    let reference = without_clavicles(&styled_walk);
    assert!(reference.roles.arms.iter().all(|a| a.clavicle.is_none()));
    // The stripped rig keeps its poses: the hands are where they were.
    let hand = |a: &AnalysedMotion| {
        let poses = &a.analysis.poses;
        poses.global_positions(3)[a.roles.arms[0].hand]
    };
    assert!((hand(&reference) - hand(&styled_walk)).length() < 1e-9);
    let f = features(&base, &reference);
    for field in [Field::LeftShoulderPosition, Field::RightShoulderPosition] {
        assert!(
            f.key_deltas.iter().all(|d| d[field.range()] == [0.0; 3]),
            "{}",
            field.name()
        );
        assert!(
            f.trajectory_deltas.iter().all(|q| q
                .slice(ndarray::s![.., field.range()])
                .iter()
                .all(|v| *v == 0.0)),
            "{}",
            field.name()
        );
        let (b, r) = f.statistics.as_ref().unwrap();
        assert_eq!(b.mean[field.range()], r.mean[field.range()]);
        assert_eq!(b.spread[field.range()], r.spread[field.range()]);
    }
    // The arms' own change is still there.
    let hand_changes = f.key_deltas.iter().any(|d| {
        d[Field::LeftHandPosition.range()]
            .iter()
            .any(|v| v.abs() > 1e-3)
    });
    assert!(hand_changes, "the wider arm swing is kept");
    // And the set applies to the rig with clavicles, whose shoulders stay where the input
    // holds them over the clavicles, while the arms take the wider swing.
    let out = styled(&f, &base, ApplyOptions::default());
    assert!(
        (shoulder_rise(&base, &out.clip) - shoulder_rise(&base, &base.analysis.clip)).abs() < 0.05,
        "the shoulders are left alone"
    );
    let swing = |clip: &styledb::Clip| {
        let poses = forward_clip(&base.skeleton, clip);
        let z: Vec<f64> = (0..poses.frame_count())
            .map(|f| {
                let g = poses.global_positions(f);
                (g[base.roles.arms[0].hand] - g[base.roles.pelvis]).z
            })
            .collect();
        z.iter().copied().fold(f64::MIN, f64::max) - z.iter().copied().fold(f64::MAX, f64::min)
    };
    assert!(
        swing(&out.clip) > swing(&base.analysis.clip) * 1.1,
        "the arms swing wider"
    );
}

/// Between gaits the anchor carries the reference's arm places (a gait's arms are carried
/// where the style carries them); onto another action (the shift) only which way the arms
/// lie, each keeping its reach; in any other action the arms do the action, and the anchor
/// leaves where the hands and elbows are to the input and the style's change.
#[test]
fn the_anchor_moves_the_arms_places_between_gaits_only() {
    use styledb::apply::Transfer;
    use styledb::body::posture::{Field, Posture};
    let arms = [
        Field::LeftHandPosition,
        Field::RightHandPosition,
        Field::LeftElbowPosition,
        Field::RightElbowPosition,
    ];
    let mean_over_arms = |value: &dyn Fn(Field) -> f64| {
        arms.iter().map(|&f| value(f)).sum::<f64>() / arms.len() as f64
    };
    // Mean distance, over the arms' places, between two mean postures.
    let apart = |a: &Posture, b: &Posture| mean_over_arms(&|f| (a.get(f) - b.get(f)).length());
    // Mean angle, about the shoulder, between the hands' places of two mean postures (the
    // elbows follow from the hands' places and the bones' lengths).
    let turned = |a: &Posture, b: &Posture| {
        [Field::LeftHandPosition, Field::RightHandPosition]
            .iter()
            .map(|&f| a.get(f).angle_between(b.get(f)) / 2.0)
            .sum::<f64>()
    };
    // Mean difference of the arms' reach from the shoulder.
    let reach = |a: &Posture, b: &Posture| {
        mean_over_arms(&|f| (a.get(f).length() - b.get(f).length()).abs())
    };
    let options = |transfer, anchor| ApplyOptions {
        parts: Parts {
            temporal: false,
            ..Parts::ALL
        },
        transfer,
        anchor,
        ..ApplyOptions::default()
    };
    let output_mean = |f: &StyleFeatures, input: &AnalysedMotion, transfer, anchor| {
        let s = styled(f, input, options(transfer, anchor));
        styledb::features::keyed_mean(&output_analysis(input, &s))
    };

    let walk = prepare(&sample("walk_neutral.bvh"));
    let sad = prepare(&sample("walk_sad.bvh"));
    let run = prepare(&sample("run_neutral.bvh"));
    assert!(walk.analysis.cyclic && sad.analysis.cyclic && run.analysis.cyclic);
    let f = features(&walk, &sad);
    let reference = styledb::features::keyed_mean(&sad.analysis);
    // Anchored whole (the statistics' transfer, for a near input).
    let free = output_mean(&f, &run, Transfer::Statistics, 0.0);
    let anchored = output_mean(&f, &run, Transfer::Statistics, 1.0);
    let (before, after) = (apart(&free, &reference), apart(&anchored, &reference));
    assert!(
        before > 0.02,
        "the run's arms start {before:.3} from the sad walk's"
    );
    assert!(
        after < 0.5 * before,
        "anchored, the run's arms are {after:.3} arm lengths from the sad walk's, against {before:.3}"
    );
    // Anchored in direction alone (the shift, for another action).
    let free = output_mean(&f, &run, Transfer::Shift, 0.0);
    let anchored = output_mean(&f, &run, Transfer::Shift, 1.0);
    let (before, after) = (turned(&free, &reference), turned(&anchored, &reference));
    assert!(
        after < 0.5 * before,
        "shifted and anchored, the run's arms lie {after:.3} rad from the sad walk's, against {before:.3}"
    );
    let kept = reach(&free, &anchored);
    assert!(
        kept < 0.02,
        "the run's arms' reach changed by {kept:.3} arm lengths"
    );

    let straight = prepare(&sample("punch_straight.bvh"));
    let strong = prepare(&sample("punch_strong.bvh"));
    let uppercut = prepare(&sample("punch_uppercut.bvh"));
    assert!(!uppercut.analysis.cyclic);
    let f = features(&straight, &strong);
    for transfer in [Transfer::Statistics, Transfer::Shift] {
        let free = output_mean(&f, &uppercut, transfer, 0.0);
        let anchored = output_mean(&f, &uppercut, transfer, 1.0);
        let moved = apart(&free, &anchored);
        assert!(
            moved < 0.01,
            "the punch's arms moved {moved:.4} arm lengths with the anchor ({transfer:?})"
        );
        // The punch is anchored all the same, elsewhere: its back turns.
        assert!(f.rest.is_some());
        let back = styledb::body::posture::difference(&free, &anchored)
            .get(Field::BackRotation)
            .length();
        assert!(back > 0.01, "the anchor turned the back by {back:.4} rad");
    }
}

/// The anchor's scope: the arms' places only where the example's base and reference and
/// the input are all gaits; joint rotations where the rigs are laid out alike; nothing onto
/// another kind of action.
#[test]
fn the_anchor_scope_needs_gaits_on_both_sides_for_the_arms() {
    use styledb::apply::{Transfer, anchor_scope};
    let walk = prepare(&sample("walk_neutral.bvh"));
    let sad = prepare(&sample("walk_sad.bvh"));
    let run = prepare(&sample("run_neutral.bvh"));
    let straight = prepare(&sample("punch_straight.bvh"));
    let strong = prepare(&sample("punch_strong.bvh"));
    let uppercut = prepare(&sample("punch_uppercut.bvh"));
    let gait = features(&walk, &sad);
    let punch = features(&straight, &strong);
    let scope = |f: &StyleFeatures, input: &AnalysedMotion| {
        anchor_scope(f, &input.analysis, Transfer::Shift).expect("a rest layout")
    };
    // A gait's example on a gait.
    assert!(scope(&gait, &run).gaits);
    // An action's example on an action of its kind.
    assert!(!scope(&punch, &uppercut).gaits);
    // A gait's example on an action and an action's on a gait are not anchored: one kind
    // of action's posture is no place for another's.
    for (f, input) in [(&gait, &uppercut), (&punch, &run)] {
        assert!(anchor_scope(f, &input.analysis, Transfer::Shift).is_none());
    }
    // The samples share one rig.
    assert!(scope(&gait, &run).same_rest_layout);
    // A set that knows no rest layout is not anchored at all.
    let mut unknown = gait.clone();
    unknown.rest = None;
    assert!(anchor_scope(&unknown, &run.analysis, Transfer::Shift).is_none());
}
