//! Every BVH file in `../shared/data` reads, writes back identically, and keeps its world
//! positions through the curator's edits.

mod common;

use common::{assert_rel, assert_vec_close, shared_bvh_files};
use styledb::edit::{self, FrameRange};
use styledb::euler::RotationOrder;
use styledb::kinematics::forward_clip;

#[test]
fn every_shared_file_reads_and_writes_back_identically() {
    let files = shared_bvh_files("every_shared_file_reads_and_writes_back_identically");
    for path in &files {
        let m = styledb::read_motion(path).unwrap_or_else(|e| panic!("{e}"));
        let written = m.clip.to_bvh(&m.skeleton, Some(&m.source)).unwrap();
        let text = styledb::bvh::to_string(&written).unwrap();
        let again = styledb::bvh::from_str(&text, "rewritten.bvh").unwrap();
        let name = path.display();
        assert_eq!(again.joints, m.source.joints, "{name}: hierarchy");
        assert_eq!(again.frame_count, m.source.frame_count, "{name}: frames");
        assert_eq!(again.frame_time, m.source.frame_time, "{name}: frame time");
        for (k, (a, b)) in m.source.values.iter().zip(&again.values).enumerate() {
            assert_rel(*a, *b, 1e-6, 1e-9, &format!("{name}: value {k}"));
        }
    }
    eprintln!("checked {} shared files", files.len());
}

#[test]
fn rotation_order_change_keeps_world_positions_on_shared_files() {
    let files = shared_bvh_files("rotation_order_change_keeps_world_positions_on_shared_files");
    for path in files.iter().step_by(9) {
        let m = styledb::read_motion(path).unwrap();
        let before = forward_clip(&m.skeleton, &m.clip);
        let skeleton = edit::with_rotation_order(&m.skeleton, RotationOrder::XZY);
        let text = styledb::bvh::to_string(&m.clip.to_bvh(&skeleton, None).unwrap()).unwrap();
        let reread =
            styledb::Motion::from_bvh(styledb::bvh::from_str(&text, "x.bvh").unwrap(), "x.bvh")
                .unwrap();
        let after = forward_clip(&reread.skeleton, &reread.clip);
        for f in 0..before.frame_count() {
            for (j, (a, b)) in before
                .global_positions(f)
                .iter()
                .zip(after.global_positions(f))
                .enumerate()
            {
                // Written with 10 significant digits: 1e-5 is a tenth of a micron in cm.
                assert_vec_close(
                    *a,
                    *b,
                    1e-5,
                    &format!("{}: frame {f} joint {j}", path.display()),
                );
            }
        }
    }
}

#[test]
fn trim_and_resample_keep_poses_on_a_real_walk() {
    let Some(dir) = common::shared_data("trim_and_resample_keep_poses_on_a_real_walk") else {
        return;
    };
    let m = styledb::read_motion(dir.join("bandai-namco-1/dataset-1_walk_normal_001.bvh")).unwrap();
    let poses = forward_clip(&m.skeleton, &m.clip);
    let trimmed = edit::trim(&m.clip, "10..=19".parse::<FrameRange>().unwrap()).unwrap();
    assert_eq!(trimmed.frame_count(), 10);
    let tp = forward_clip(&m.skeleton, &trimmed);
    assert_vec_close(
        tp.global_positions(0)[5],
        poses.global_positions(10)[5],
        1e-12,
        "trim",
    );
    // 30 → 60 fps: every other new frame is an old one; the ones between lie between.
    let fast = edit::resample(&m.clip, 60.0).unwrap();
    assert_eq!(fast.frame_count(), 2 * m.clip.frame_count() - 1);
    let fp = forward_clip(&m.skeleton, &fast);
    for f in 0..m.clip.frame_count() {
        for j in 0..m.skeleton.joint_count() {
            assert_vec_close(
                fp.global_positions(2 * f)[j],
                poses.global_positions(f)[j],
                1e-6,
                &format!("60 fps frame {} joint {j}", 2 * f),
            );
        }
    }
}

/// The identity on another skeleton at another rate: features from a Xia neutral walk and
/// a styled take of the same actor (CMU skeleton, 120 fps), applied to that neutral walk,
/// give back most of the styled take (`examples/xia-identity.tsv`, through the real binary).
/// Today each case scores 0.80–0.92 on the signature; a pipeline step that counted frames,
/// or a joint-axis convention leaking into the posture, would drop them far below.
#[test]
fn features_applied_to_their_own_xia_base_give_back_the_reference() {
    let Some(data) =
        common::shared_data("features_applied_to_their_own_xia_base_give_back_the_reference")
    else {
        return;
    };
    let cases =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/xia-identity.tsv");
    let results = eval_json(&cases, &data);
    let results = results.as_array().unwrap();
    assert_eq!(results.len(), 3, "{results:?}");
    // Regression: at 120 fps every corner of the per-frame solve read as a jolt, 2.59 times
    // the input's p99 acceleration on average (the truth's own: 0.91); smoothing the
    // style's edit in seconds brought it to 1.67.
    let mean = |key: &str| {
        results
            .iter()
            .map(|c| c[key].as_f64().unwrap())
            .sum::<f64>()
            / results.len() as f64
    };
    let accel = mean("acceleration_ratio");
    assert!(accel < 1.7, "mean acceleration ratio {accel:.2}");
    // The walks' feet then caught up with their styled places within the tenth of a second a
    // plant eases off in (1.16, 1.17, 1.74); over the half swings after lifting and before
    // landing, 1.11, 1.13, 1.62. Rolled about its toe rather than sliding (below), the
    // strut's foot, which its style lifts early, stands until the input's lifts and then
    // catches up: 1.76.
    for case in results {
        let name = case["case"].as_str().unwrap();
        let accel = case["acceleration_ratio"].as_f64().unwrap();
        assert!(accel < 1.8, "{name}: acceleration ratio {accel:.2}");
    }
    // Regression: a planted foot on its toe that the style flattened lifted its toe, and the
    // foot hovered in 10 % of the input's stance frames; the foot now comes down onto its
    // toe (4.9 %).
    let hover = mean("stance_hover");
    assert!(hover < 0.08, "mean stance hover {hover:.3}");
    // Regression: a planted foot that the style rolled onto its toe earlier than the input
    // turned about its ankle and dragged its toe along the ground: the output's feet slid in
    // 24 % of the input's stance frames where the input's stood still; rolled about the toe,
    // 0.6 %.
    let sliding = mean("new_sliding");
    assert!(sliding < 0.05, "mean new sliding {sliding:.3}");
    // Regression: the CMU walk straightens its legs to 0.999 of their length, and the styled
    // legs were held to 0.995: the knees bent 3.6° more than the actor's and the body
    // statistics scored −0.37; reaching as far as the input's own leg at each moment, +0.22.
    let body = mean("body_improvement");
    assert!(body > 0.1, "mean body statistics {body:.3}");
    // Regression: the CMU rig's two neck joints each took half of one turn towards the
    // head's place, which turned the head about the neck's base by less than the whole:
    // the strut's head pitch stayed 7.1° short of the actor's (the sexy walks' 3.0° and
    // 2.2°); turned until the head points at its place, 2.2°, 1.1° and 0.9°.
    let head_pitch = head_pitch_index();
    for case in results {
        let name = case["case"].as_str().unwrap();
        let pitch = |clip: &str| case["stats"][clip]["values"][head_pitch].as_f64().unwrap();
        let (output, truth) = (pitch("output"), pitch("truth"));
        assert!(
            (output - truth).abs() < 2.5,
            "{name}: head pitch {output:.1}° against the actor's {truth:.1}°"
        );
    }
    // Regression: the posture had no place for the shoulders over the clavicles, which the
    // CMU rig moves (the strut raises them by 0.07 arm lengths and draws them back by 0.05):
    // the styled hands hung from the neutral walk's shoulders, 0.017, 0.012 and 0.032 leg
    // lengths below the actor's; with the shoulders' places, 0.001, 0.002 and 0.005.
    let hand_height = stat_index("hand_height");
    for case in results {
        let name = case["case"].as_str().unwrap();
        let height = |clip: &str| case["stats"][clip]["values"][hand_height].as_f64().unwrap();
        let (output, truth) = (height("output"), height("truth"));
        assert!(
            (output - truth).abs() < 0.008,
            "{name}: hand height {output:.3} against the actor's {truth:.3}"
        );
    }
    for case in results {
        let name = case["case"].as_str().unwrap();
        let improvement = case["improvement"].as_f64().unwrap();
        assert!(
            improvement > 0.6,
            "{name}: identity improvement {improvement:.3}"
        );
        let duration = case["duration_ratio"].as_f64().unwrap();
        assert!(
            (0.5..=2.0).contains(&duration),
            "{name}: duration ratio {duration:.2}"
        );
        let below = case["below_ground"].as_f64().unwrap();
        assert!(
            below < 0.01,
            "{name}: a foot {below:.3} leg lengths below the ground"
        );
    }
}

/// Where the head pitch is among the body statistics' values.
fn head_pitch_index() -> usize {
    stat_index("head_pitch")
}

/// Where the statistic `name` is among the body statistics' values.
fn stat_index(name: &str) -> usize {
    styledb::evaluate::body_stats::NAMES
        .iter()
        .position(|n| *n == name)
        .unwrap_or_else(|| panic!("a body statistic named {name}"))
}

/// `styledb eval --json` of one case on the Bandai data (`data`'s `bandai-namco-1`, names
/// without the `dataset-1_` prefix and `.bvh`; `truth` may be `-`).
fn bandai_case(
    data: &std::path::Path,
    [base, reference, input, truth]: [&str; 4],
) -> serde_json::Value {
    let path = |name: &str| match name {
        "-" => "-".to_string(),
        name => format!("bandai-namco-1/dataset-1_{name}.bvh"),
    };
    let [base, reference, input, truth] = [base, reference, input, truth].map(path);
    shared_case(data, [&base, &reference, &input, &truth])
}

/// What `styledb eval CASES --data DATA --json` prints, run in a scratch folder.
fn eval_json(cases: &std::path::Path, data: &std::path::Path) -> serde_json::Value {
    eval_json_with(cases, data, &[])
}

/// [`eval_json`] with more arguments.
fn eval_json_with(
    cases: &std::path::Path,
    data: &std::path::Path,
    more: &[&str],
) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let (out, _) = common::ok(
        common::styledb(dir.path())
            .args([
                "eval",
                cases.to_str().unwrap(),
                "--data",
                data.to_str().unwrap(),
                "--json",
            ])
            .args(more),
    );
    serde_json::from_str(&out).unwrap()
}

/// Regression: the neutral backward walk holds its hands 100–125° from the neutral walk's,
/// while the styled backward walks hold them within a few tens of degrees of the same
/// style's walk. A walk's change of style added to the backward walk kept that turn, and
/// the styled backward walks came out further from the actor's than the input was (tired
/// −0.43, old −0.18, masculinity −0.28); anchored halfway to the reference's own mean
/// posture, +0.13, +0.35 and +0.21, and the body statistics agree (with the arms' places
/// anchored too between gaits, +0.17, +0.43 and +0.26).
#[test]
fn a_walk_style_on_the_backward_walk_holds_the_hands_as_the_actor_does() {
    let Some(data) =
        common::shared_data("a_walk_style_on_the_backward_walk_holds_the_hands_as_the_actor_does")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let cases = dir.path().join("cases.tsv");
    let mut table = String::from("case\tstyle\tbase\treference\tinput\ttruth\n");
    for style in ["tired", "old", "masculinity"] {
        table += &format!(
            "{style}\t{style}\tbandai-namco-1/dataset-1_walk_normal_001.bvh\t\
             bandai-namco-1/dataset-1_walk_{style}_001.bvh\t\
             bandai-namco-1/dataset-1_walk-back_normal_001.bvh\t\
             bandai-namco-1/dataset-1_walk-back_{style}_001.bvh\n"
        );
    }
    std::fs::write(&cases, table).unwrap();
    let anchored = eval_json(&cases, &data);
    let unanchored = eval_json_with(&cases, &data, &["--anchor", "0"]);
    for (a, u) in anchored
        .as_array()
        .unwrap()
        .iter()
        .zip(unanchored.as_array().unwrap())
    {
        let name = a["case"].as_str().unwrap();
        let number = |c: &serde_json::Value, k: &str| c[k].as_f64().unwrap();
        assert!(
            number(u, "improvement") < 0.0,
            "{name}: the change alone scores {:.3}",
            number(u, "improvement")
        );
        assert!(
            number(a, "improvement") > 0.1,
            "{name}: anchored, {:.3}",
            number(a, "improvement")
        );
        assert!(
            number(a, "body_improvement") > number(u, "body_improvement"),
            "{name}: body {:.3} against {:.3}",
            number(a, "body_improvement"),
            number(u, "body_improvement")
        );
        assert!(number(a, "acceleration_ratio") < 1.1, "{name}: accel");
    }
}

/// Regression: a far input kept its own timing and with it its own stride, so a slow style
/// (old, sad, not confident: strides 0.57, 0.73 and 0.48 of the neutral walk's) left the
/// backward walk at its own speed, where the actor's styled backward walks go at 0.41, 0.36
/// and 0.51 of it. The stride comes without the timing: the input's cadence, the example's
/// distance per cycle.
#[test]
fn a_far_input_takes_the_examples_stride_at_its_own_cadence() {
    let Some(data) =
        common::shared_data("a_far_input_takes_the_examples_stride_at_its_own_cadence")
    else {
        return;
    };
    let (speed, cadence) = (stat_index("speed"), stat_index("cadence"));
    for style in ["old", "sad", "not-confident"] {
        let case = bandai_case(
            &data,
            [
                "walk_normal_001",
                &format!("walk_{style}_001"),
                "walk-back_normal_001",
                &format!("walk-back_{style}_001"),
            ],
        );
        assert_eq!(case["transfer"], "shift", "{style}: far");
        let value = |clip: &str, k: usize| case["stats"][clip]["values"][k].as_f64().unwrap();
        let (input, output, truth) = (
            value("input", speed),
            value("output", speed),
            value("truth", speed),
        );
        assert!(
            output < 0.9 * input && (output - truth).abs() < (input - truth).abs(),
            "{style}: speed {output:.3} from {input:.3}, the actor's {truth:.3}"
        );
        assert!(
            (value("output", cadence) - value("input", cadence)).abs() < 1e-9,
            "{style}: the input's own cadence"
        );
    }
}

/// Regression: the old walk-back's long double support lifts and lands each foot at another
/// moment of the step than the neutral one. Its features applied to their own base left
/// each foot to catch up with its styled place within the tenth of a second a plant eases
/// off in, and the feet landed at 1.88 times the input's p99 acceleration where the actor's
/// own take moves at 0.63; the catch-up spread over the swing gives 0.70.
#[test]
fn the_old_walk_back_applied_to_its_own_base_lands_as_softly_as_the_actor() {
    let Some(data) = common::shared_data(
        "the_old_walk_back_applied_to_its_own_base_lands_as_softly_as_the_actor",
    ) else {
        return;
    };
    let (base, reference) = ("walk-back_normal_001", "walk-back_old_001");
    let case = bandai_case(&data, [base, reference, base, reference]);
    let accel = case["acceleration_ratio"].as_f64().unwrap();
    let truth = case["truth_acceleration_ratio"].as_f64().unwrap();
    assert!(
        accel < 1.0 && accel < 1.3 * truth,
        "accel {accel:.2}, truth {truth:.2}"
    );
    let hover = case["stance_hover"].as_f64().unwrap();
    assert!(hover < 0.08, "stance hover {hover:.3}");
}

/// Regression: the masculine run lifts each foot well before the neutral run's toe leaves
/// the ground. Held on its footprint for as long as the input's contact lasted, the styled
/// foot stood while the style had it a quarter of a leg up, then caught up within a tenth
/// of a second: applied to its own base, the run moved at 2.53 times the input's p99
/// acceleration where the actor's own take moves at 1.53. Released as the style lifts it,
/// 1.78.
#[test]
fn a_foot_the_style_lifts_early_leaves_the_ground_with_the_style() {
    let Some(data) =
        common::shared_data("a_foot_the_style_lifts_early_leaves_the_ground_with_the_style")
    else {
        return;
    };
    let (base, reference) = ("run_normal_001", "run_masculinity_001");
    let case = bandai_case(&data, [base, reference, base, reference]);
    let accel = case["acceleration_ratio"].as_f64().unwrap();
    let truth = case["truth_acceleration_ratio"].as_f64().unwrap();
    assert!(
        accel < 2.0 && accel < 1.3 * truth,
        "accel {accel:.2}, truth {truth:.2}"
    );
    // The foot is released only where the style lifts it clear of the ground: a planted
    // foot the style keeps down still stands on the ground.
    let below = case["below_ground"].as_f64().unwrap();
    assert!(below < 0.01, "below ground {below:.3}");
    let sliding = case["new_sliding"].as_f64().unwrap();
    assert!(sliding < 0.1, "new sliding {sliding:.3}");
}

/// Regression: a foot just lifted that the style held out behind past the leg's reach (the
/// masculine dash's trajectory deltas laid on the neutral dash's cycle ask for 1.07 of the
/// leg after toe-off) lowered the hips until it was reached, by up to 16 cm in the flight:
/// the dash applied to its own base stood 0.026 leg lengths lower than the actor's on
/// average and its knees 4.8° more bent (its body statistics +0.49 over the identity case
/// file). A foot leaving the ground no longer lowers the hips (one on its way to land still
/// does): 0.002 lower, 0.4° less bent (+0.69). The leg straightens towards such a foot instead, brought in smoothly so
/// that the knee does not snap: the masculine run on its own base stays at 1.84 times the
/// input's p99 acceleration (1.94 with the leg locked straight at once).
#[test]
fn a_foot_leaving_the_ground_does_not_lower_the_hips() {
    let Some(data) = common::shared_data("a_foot_leaving_the_ground_does_not_lower_the_hips")
    else {
        return;
    };
    let (base, reference) = ("dash_normal_001", "dash_masculinity_001");
    let case = bandai_case(&data, [base, reference, base, reference]);
    let stat = |which: &str, name: &str| {
        case["stats"][which]["values"][stat_index(name)]
            .as_f64()
            .unwrap()
    };
    let low = stat("truth", "pelvis_height") - stat("output", "pelvis_height");
    assert!(
        low < 0.01,
        "hips {low:.3} leg lengths lower than the actor's"
    );
    let bent = stat("truth", "knee") - stat("output", "knee");
    assert!(bent < 2.0, "knees {bent:.1}° more bent than the actor's");
    let case = bandai_case(
        &data,
        [
            "run_normal_001",
            "run_masculinity_001",
            "run_normal_001",
            "run_masculinity_001",
        ],
    );
    let accel = case["acceleration_ratio"].as_f64().unwrap();
    assert!(accel < 1.9, "masculine run: accel {accel:.2}");
}

/// Regression: a styled leg could reach no straighter than the input's own at that moment
/// (and 0.995 of its length), so a bow the actor makes on straight knees, laid on the
/// neutral bow's bent ones, stood on the neutral's bend: the active bow on its own base
/// 11.7° more bent at the knee than the actor's take, the masculine 8.6°. Outside a gait
/// the style's own reach counts too: 9.5° and 6.6°, at no more acceleration than before
/// (3.24 and 0.95 times the input's p99; the actor's takes 3.12 and 0.64).
#[test]
fn a_bow_on_straight_legs_keeps_them_straight() {
    let Some(data) = common::shared_data("a_bow_on_straight_legs_keeps_them_straight") else {
        return;
    };
    for (style, most, fastest) in [("active", 10.5, 3.3), ("masculinity", 7.5, 1.0)] {
        let (base, reference) = ("bow_normal_001", format!("bow_{style}_001"));
        let case = bandai_case(&data, [base, &reference, base, &reference]);
        let knee = |which: &str| {
            case["stats"][which]["values"][stat_index("knee")]
                .as_f64()
                .unwrap()
        };
        let bent = knee("truth") - knee("output");
        assert!(
            bent < most,
            "{style} bow: knees {bent:.1}° more bent than the actor's"
        );
        let accel = case["acceleration_ratio"].as_f64().unwrap();
        assert!(accel < fastest, "{style} bow: accel {accel:.2}");
    }
}

/// Regression: a planted foot stood on the input's ankle wherever the input's was higher
/// than the style's (the neutral walk's heel leaving the ground before the strut's), so
/// the strut applied to its own base bent its stance knee where the actor's is straight:
/// a mean knee 4.6° short of the actor's take (the body statistics' improvement −0.40,
/// worse than the input), landing at 1.69 times the input's p99 acceleration, the foot off
/// the ground in 6.1 % of the stance frames. Brought down to the style's ankle: 3.0°,
/// +0.07, 1.57 and 3.3 %.
#[test]
fn a_planted_foot_stands_no_higher_than_the_style_puts_it() {
    let Some(data) = common::shared_data("a_planted_foot_stands_no_higher_than_the_style_puts_it")
    else {
        return;
    };
    let (base, reference) = ("xia/neutral_01_000.bvh", "xia/strutting_01_000.bvh");
    let case = shared_case(&data, [base, reference, base, reference]);
    let knee = stat_index("knee");
    let stat = |which: &str| case["stats"][which]["values"][knee].as_f64().unwrap();
    let short = stat("truth") - stat("output");
    assert!(short < 3.5, "knee {short:.1}° short of the actor's");
    let accel = case["acceleration_ratio"].as_f64().unwrap();
    assert!(accel < 1.65, "accel {accel:.2}");
    let hover = case["stance_hover"].as_f64().unwrap();
    assert!(hover < 0.05, "stance hover {hover:.3}");
    let below = case["below_ground"].as_f64().unwrap();
    assert!(below < 0.01, "below ground {below:.3}");
}

/// Regression: the posture said where a hand goes but not where its elbow points, so the
/// arm kept the input's own elbow, played at the reference's pace, and on the identity of
/// the bows the elbows swept 60–90° about the shoulder–hand line within a few frames: the
/// masculinity bow moved at 1.77 times the input's p99 acceleration (the actor's own take:
/// 0.64), the not-confident bow peaked at 4.08. With the elbow in the posture, 1.10 and
/// 1.03.
#[test]
fn a_bow_applied_to_its_own_base_keeps_the_actors_elbows() {
    let Some(data) = common::shared_data("a_bow_applied_to_its_own_base_keeps_the_actors_elbows")
    else {
        return;
    };
    let base = "bow_normal_001";
    let case = bandai_case(
        &data,
        [base, "bow_masculinity_001", base, "bow_masculinity_001"],
    );
    let accel = case["acceleration_ratio"].as_f64().unwrap();
    assert!(accel < 1.3, "masculinity bow: accel {accel:.2}");
    // Its arm, asked past its reach, no longer locks straight either (see
    // `a_hand_asked_past_its_reach_does_not_lock_the_arm`): peak 2.03, now 0.89.
    let peak = case["peak_acceleration_ratio"].as_f64().unwrap();
    assert!(peak < 1.5, "masculinity bow: peak {peak:.2}");
    let case = bandai_case(
        &data,
        [base, "bow_not-confident_001", base, "bow_not-confident_001"],
    );
    let peak = case["peak_acceleration_ratio"].as_f64().unwrap();
    assert!(peak < 2.0, "not-confident bow: peak {peak:.2}");
}

/// Regression: a bow hangs its arms nearly straight, and a styled hand asked past its arm's
/// reach locked the arm straight at once: the hand's path kinked and the elbow, left with no
/// bend, swung over. The guide's sad style on the bow peaked at 2.60 times the input's
/// largest acceleration, the masculinity bow's identity at 2.03; brought in smoothly, 0.99
/// and 0.89.
#[test]
fn a_hand_asked_past_its_reach_does_not_lock_the_arm() {
    let Some(data) = common::shared_data("a_hand_asked_past_its_reach_does_not_lock_the_arm")
    else {
        return;
    };
    let case = bandai_case(
        &data,
        [
            "guide_normal_001",
            "guide_sad_001",
            "bow_normal_001",
            "bow_sad_001",
        ],
    );
    let peak = case["peak_acceleration_ratio"].as_f64().unwrap();
    assert!(peak < 1.5, "sad guide onto the bow: peak {peak:.2}");
    // The masculinity bow's identity is checked with its elbows, in
    // `a_bow_applied_to_its_own_base_keeps_the_actors_elbows`.
}

/// Regression: the posture said how the head is turned but not where it is over the
/// shoulders, and the styled head's place came from how the rig's neck joints shared the
/// turn: the head's pitch (the shoulders-to-head line's tilt, from positions) was most of
/// what the identity's body statistics missed. The chimpira walk pitches it 30.0° (the
/// neutral walk −7.7°; styled, 9.8°), the sad bow 11.0° (the neutral 8.7°; styled, 20.5°);
/// with the head's place in the posture, 29.4° and 10.5°.
#[test]
fn the_identity_carries_the_head_where_the_actor_does() {
    let Some(data) = common::shared_data("the_identity_carries_the_head_where_the_actor_does")
    else {
        return;
    };
    let head_pitch = head_pitch_index();
    for (base, reference) in [
        ("bow_normal_001", "bow_sad_001"),
        ("walk_normal_001", "walk_chimpira_001"),
    ] {
        let case = bandai_case(&data, [base, reference, base, reference]);
        let pitch = |clip: &str| case["stats"][clip]["values"][head_pitch].as_f64().unwrap();
        let (output, truth) = (pitch("output"), pitch("truth"));
        assert!(
            (output - truth).abs() < 2.0,
            "{reference}: head pitch {output:.1}° against the actor's {truth:.1}°"
        );
    }
}

/// The run's own contact detection counts a few frames of each landing and lift, foot still
/// up, as stance: 0.15 of its stance frames "hover" in the input itself, which is what the
/// styled runs show (0.14), and `eval` reports it beside theirs so that it is not read as
/// the style's.
#[test]
fn a_styled_run_hovers_no_more_than_the_run_itself() {
    let Some(data) = common::shared_data("a_styled_run_hovers_no_more_than_the_run_itself") else {
        return;
    };
    let case = bandai_case(
        &data,
        [
            "walk_normal_001",
            "walk_tired_001",
            "run_normal_001",
            "run_tired_001",
        ],
    );
    let own = case["input_stance_hover"].as_f64().unwrap();
    let hover = case["stance_hover"].as_f64().unwrap();
    assert!((0.1..0.2).contains(&own), "the run's own hover {own:.3}");
    assert!(
        hover <= own + 0.01,
        "styled {hover:.3} against the run's own {own:.3}"
    );
}

/// `styledb eval --json` of one case whose files are given relative to `data`.
fn shared_case(data: &std::path::Path, files: [&str; 4]) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let cases = dir.path().join("cases.tsv");
    std::fs::write(
        &cases,
        format!(
            "case\tstyle\tbase\treference\tinput\ttruth\none\tstyle\t{}\n",
            files.join("\t")
        ),
    )
    .unwrap();
    eval_json(&cases, data)[0].clone()
}

/// Regression: a dash's style on the neutral run (near: 0.47 apart) was applied the paper's
/// way, and the dash's own timing of every joint (its trajectory deltas and the warps'
/// pacing inside each segment) brought the styled feet down late and hard on the run's
/// footprints: 3.16 times the run's p99 acceleration for the not-confident dash, where the
/// actor's own not-confident run is at 1.14.
#[test]
fn a_dash_style_on_the_run_lands_as_softly_as_the_run() {
    let Some(data) = common::shared_data("a_dash_style_on_the_run_lands_as_softly_as_the_run")
    else {
        return;
    };
    let case = bandai_case(
        &data,
        [
            "dash_normal_001",
            "dash_not-confident_001",
            "run_normal_001",
            "run_not-confident_001",
        ],
    );
    assert_eq!(case["transfer"], "statistics");
    let acc = case["acceleration_ratio"].as_f64().unwrap();
    assert!(acc < 1.3, "p99 acceleration {acc:.2} times the run's");
    let gain = case["improvement"].as_f64().unwrap();
    assert!(gain > 0.1, "signature improvement {gain:+.3}");
}

/// Regression: the Bandai old walk's key poses and trajectories, timed by the Bandai actor's
/// roll of the foot, turned the CMU walk's planted feet toes-up where its own stand flat,
/// and dragged the heel along the floor at toe-off: new sliding in 11 % of the input's
/// stance frames, 1.56 times its p99 acceleration (the example's own: 0.64).
#[test]
fn a_walk_style_on_another_actors_walk_keeps_the_feet_still() {
    let Some(data) =
        common::shared_data("a_walk_style_on_another_actors_walk_keeps_the_feet_still")
    else {
        return;
    };
    let case = shared_case(
        &data,
        [
            "bandai-namco-1/dataset-1_walk_normal_001.bvh",
            "bandai-namco-1/dataset-1_walk_old_001.bvh",
            "xia/neutral_01_000.bvh",
            "-",
        ],
    );
    assert_eq!(case["transfer"], "statistics");
    let sliding = case["new_sliding"].as_f64().unwrap();
    assert!(sliding < 0.05, "new sliding {sliding:.3}");
    let acc = case["acceleration_ratio"].as_f64().unwrap();
    assert!(acc < 1.2, "p99 acceleration {acc:.2} times the input's");
}

/// Regression: a walk's style on a bow (and a bow's or a guide's on a walk or a run) failed on
/// the keytimes. Onto another kind of action only the trunk's and head's carriage is shifted
/// (`examples/bandai-cross-kind.tsv`): the whole shift had scored −0.44 on the signature and
/// −0.58 on the body statistics (a bow's change is how deep it bows; a walk's hands broke a
/// bow's wrists). The carriage alone is clean and leaves the motion no further from the
/// actor's than the input on average, and the old style, a carriage, comes closer in every
/// direction.
#[test]
fn onto_another_kind_of_action_the_carriage_carries_and_nothing_breaks() {
    let Some(data) =
        common::shared_data("onto_another_kind_of_action_the_carriage_carries_and_nothing_breaks")
    else {
        return;
    };
    let cases = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join("bandai-cross-kind.tsv");
    let report = eval_json(&cases, &data);
    let report = report.as_array().unwrap();
    assert_eq!(report.len(), 84);
    let number = |c: &serde_json::Value, k: &str| c[k].as_f64().unwrap();
    let mean = |k: &str| report.iter().map(|c| number(c, k)).sum::<f64>() / 84.0;
    for c in report {
        let name = c["case"].as_str().unwrap();
        assert_eq!(c["transfer"], "shift", "{name}");
        assert!(number(c, "acceleration_ratio") < 1.1, "{name}: accel");
        assert!(number(c, "new_sliding") < 0.01, "{name}: sliding");
        assert!(number(c, "below_ground") < 0.01, "{name}: below the ground");
        assert!(
            (number(c, "duration_ratio") - 1.0).abs() < 0.02,
            "{name}: timing"
        );
        if c["style"] == "old" {
            assert!(number(c, "body_improvement") > 0.1, "{name}: {c}");
        }
    }
    assert!(
        mean("improvement") > -0.02,
        "signature {:.3}",
        mean("improvement")
    );
    assert!(
        mean("body_improvement") > 0.0,
        "body {:.3}",
        mean("body_improvement")
    );
}

/// Regression: a guide's style on a bow bent the bow's wrists as neither take does: the
/// guide's hand turn laid on the bow's hanging forearm (active, proud and sad: 164° in the
/// neutral bow, 147°, 145° and 143° out, 173°, 171° and 168° in the actor's styled bows).
/// A styled wrist bends no further than the input's own most and what the example adds at
/// its most (155°, 161° and 158° now).
#[test]
fn a_guides_hand_turn_does_not_break_a_bows_wrist() {
    let Some(data) = common::shared_data("a_guides_hand_turn_does_not_break_a_bows_wrist") else {
        return;
    };
    let wrist = stat_index("wrist");
    for style in ["active", "proud", "sad"] {
        let case = bandai_case(
            &data,
            [
                "guide_normal_001",
                &format!("guide_{style}_001"),
                "bow_normal_001",
                &format!("bow_{style}_001"),
            ],
        );
        let value = |which: &str| case["stats"][which]["values"][wrist].as_f64().unwrap();
        let (input, output) = (value("input"), value("output"));
        assert!(
            output > input - 10.0,
            "{style}: the wrist at {output:.1}° against the input's {input:.1}°"
        );
    }
}

/// Regression: the wrist's limit took the input's own most over its keyed range only (one
/// cycle), so at scale 0 the old style on the neutral walk flattened the walk's own wrists
/// where they bend further elsewhere in the take (31.0° → 30.3° on the left, 35.5° → 33.2°
/// on the right): the input's own most is over its whole take.
#[test]
fn at_scale_zero_a_walks_own_wrists_are_kept_outside_its_cycle() {
    let Some(data) =
        common::shared_data("at_scale_zero_a_walks_own_wrists_are_kept_outside_its_cycle")
    else {
        return;
    };
    let prepare = |name: &str| {
        let path = data.join(format!("bandai-namco-1/dataset-1_{name}.bvh"));
        let m = styledb::read_motion(&path).unwrap();
        styledb::body::analysis::AnalysedMotion::automatic(name, m.skeleton, &m.clip).unwrap()
    };
    let walk = prepare("walk_normal_001");
    let f = walk.features_to(&prepare("walk_old_001")).unwrap();
    let out = walk
        .styled(
            &f,
            styledb::apply::ApplyOptions {
                scale: 0.0,
                ..Default::default()
            },
        )
        .unwrap();
    let a = styledb::kinematics::forward_clip(&walk.skeleton, &walk.analysis.clip);
    let b = styledb::kinematics::forward_clip(&walk.skeleton, &out.clip);
    assert_eq!(a.frame_count(), b.frame_count());
    for side in 0..2 {
        let hand = walk.roles.arms[side].hand;
        for k in 0..a.frame_count() {
            let turn = a.global_rotations(k)[hand].angle_between(b.global_rotations(k)[hand]);
            // 1e-4 rad the output differs anyway (frame 75); the limit took 0.01 to 0.04.
            assert!(turn < 1e-3, "hand {side}, frame {k}: turned {turn:e} rad");
        }
    }
}
