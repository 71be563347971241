//! Retrieval: the choice of feature sets for an input (descriptor terms, blending the nearest,
//! style mixing) and what `query`, `list`, `apply` and `eval --library` report of it.

mod common;

use std::path::Path;

use common::{fails, ok, sample, shared_data, styledb, write_sample_case};
use styledb::body::analysis::AnalysedMotion;
use styledb::descriptors::{describe, distance, distance_terms};
use styledb::library::choice::{ChoiceError, ChoiceRequest, choose_blended, choose_mix};
use styledb::store::Store;
use styledb::style::blend::BlendError;

/// Adds the pair (`base`, `reference`) to the library `lib.sqlite` in `dir` as `style` with
/// `action`, through the CLI as a user would.
fn add_pair(dir: &Path, style: &str, action: &str, base: &Path, reference: &Path) {
    ok(styledb(dir)
        .args([
            "--db",
            "lib.sqlite",
            "add",
            "--style",
            style,
            "--action",
            action,
        ])
        .arg("--base")
        .arg(base)
        .arg("--reference")
        .arg(reference));
}

/// A library in `dir` with two sets of "tired" (two references of the walk, standing for two
/// examples of one style) and one of "happy".
fn library(dir: &Path) {
    for (style, reference, action) in [
        ("tired", "walk_tired.bvh", "walk"),
        ("tired", "walk_sad.bvh", "stroll"),
        ("happy", "walk_happy.bvh", "walk"),
    ] {
        add_pair(
            dir,
            style,
            action,
            &sample("walk_neutral.bvh"),
            &sample(reference),
        );
    }
}

fn descriptors_of(name: &str) -> styledb::descriptors::Descriptors {
    let m = styledb::read_motion(sample(name)).unwrap();
    let p = AnalysedMotion::automatic(name, m.skeleton, &m.clip).unwrap();
    describe(&p.analysis, None)
}

fn request<'a>(style: &'a str, input: &'a styledb::descriptors::Descriptors) -> ChoiceRequest<'a> {
    ChoiceRequest {
        style,
        input,
        pinned: None,
        only: None,
        top: 10,
    }
}

#[test]
fn the_nearest_alone_is_the_stored_set_and_a_blend_weighs_the_nearest_most() {
    let dir = tempfile::tempdir().unwrap();
    library(dir.path());
    let store = Store::open(dir.path().join("lib.sqlite")).unwrap();
    let input = descriptors_of("walk_neutral.bvh");
    let one = choose_blended(&store, &request("tired", &input), 1).unwrap();
    assert_eq!(one.used.len(), 1);
    assert_eq!(one.features, store.features(one.id).unwrap());
    let two = choose_blended(&store, &request("tired", &input), 2).unwrap();
    assert_eq!(two.used.len(), 2);
    assert_eq!(two.used[0].id, two.id, "the nearest comes first");
    let total: f64 = two.used.iter().map(|u| u.weight).sum();
    assert!((total - 1.0).abs() < 1e-12, "weights sum to one: {total}");
    assert!(two.used[0].weight >= two.used[1].weight);
    // Unlabelled, the input is as near both (same base): equal weights, and each posture
    // number is the mean of the two sets' times their agreement, at most the larger of them.
    assert!((two.used[0].weight - 0.5).abs() < 1e-12);
    let (a, b) = (
        store.features(two.used[0].id).unwrap(),
        store.features(two.used[1].id).unwrap(),
    );
    for (j, key) in two.features.key_deltas.iter().enumerate() {
        for (k, v) in key.iter().enumerate() {
            let mean = 0.5 * (a.key_deltas[j][k] + b.key_deltas[j][k]);
            assert!(
                v.abs() <= mean.abs() + 1e-12 && v * mean >= 0.0,
                "key {j}, number {k}: {v} against the mean {mean}"
            );
        }
    }
    assert!(matches!(
        choose_blended(&store, &request("tired", &input), 0),
        Err(ChoiceError::NoBlend)
    ));
}

/// A set much further from the input than the nearest joins no blend: a backward walk's pair
/// is two further from a run than the forward walk's, and adding it leaves the run's choice
/// as the walk's alone. (At the ninth of the weight its distance gave it, it still shrank
/// every posture number the two pairs change in opposite ways: on the Bandai runs a
/// library of the walk and the backward walk scored +0.082 against the walk's +0.144.)
#[test]
fn a_set_far_beyond_the_nearest_joins_no_blend() {
    use styledb::synth::{self, GaitStyle};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = synth::humanoid();
    for (name, style) in [
        ("back_neutral.bvh", GaitStyle::neutral_walk()),
        ("back_tired.bvh", GaitStyle::tired_walk()),
    ] {
        let clip = synth::reversed(&synth::gait(&s, &style, 3.0, 30.0));
        styledb::bvh::write_file(&clip.to_bvh(&s, None).unwrap(), d.join(name)).unwrap();
    }
    add_pair(
        d,
        "tired",
        "walk",
        &sample("walk_neutral.bvh"),
        &sample("walk_tired.bvh"),
    );
    let input = descriptors_of("run_neutral.bvh");
    let alone = choose_blended(
        &Store::open(d.join("lib.sqlite")).unwrap(),
        &request("tired", &input),
        3,
    )
    .unwrap();
    let (base, reference) = (d.join("back_neutral.bvh"), d.join("back_tired.bvh"));
    add_pair(d, "tired", "walk-back", &base, &reference);
    let store = Store::open(d.join("lib.sqlite")).unwrap();
    let both = choose_blended(&store, &request("tired", &input), 3).unwrap();
    assert_eq!(both.ranked.len(), 2, "both pairs are ranked");
    let beyond = both.ranked[1].distance - both.ranked[0].distance;
    assert!(beyond > 1.5, "the backward walk is {beyond:.2} further");
    assert_eq!(both.used.len(), 1, "{:?}", both.used);
    assert_eq!(both.skipped.len(), 1);
    assert_eq!(both.features, alone.features);
}

#[test]
fn a_mix_of_styles_is_the_weighted_sum_of_their_choices() {
    let dir = tempfile::tempdir().unwrap();
    library(dir.path());
    let store = Store::open(dir.path().join("lib.sqlite")).unwrap();
    let input = descriptors_of("run_neutral.bvh");
    let req = request("tired", &input);
    let tired = choose_blended(&store, &req, 1).unwrap();
    let happy = choose_blended(&store, &request("happy", &input), 1).unwrap();
    let mix = choose_mix(&store, &[("tired", 0.7), ("happy", 0.3)], &req, 1).unwrap();
    for (j, key) in mix.features.key_deltas.iter().enumerate() {
        for (k, v) in key.iter().enumerate() {
            let want =
                0.7 * tired.features.key_deltas[j][k] + 0.3 * happy.features.key_deltas[j][k];
            assert!((v - want).abs() < 1e-12, "key {j}, number {k}");
        }
    }
    assert_eq!(mix.id, tired.id, "the heaviest style names the choice");
    assert_eq!(mix.used.len(), 2);
    assert!(matches!(
        choose_mix(&store, &[("tired", f64::INFINITY)], &req, 1),
        Err(ChoiceError::Blend(BlendError::Weight(_)))
    ));
}

// Regression: a library of walk styles queried with a punch chose a walk pair and then
// failed on the keytimes ("the features have 3 keytimes and the input 5"); onto another kind
// of action the shift carries the trunk's carriage, and says so.
#[test]
fn a_gaits_style_onto_an_action_shifts_the_trunk_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    library(dir.path());
    let input = sample("punch_straight.bvh");
    let (out, err) = ok(styledb(dir.path())
        .args(["--db", "lib.sqlite", "query", "--style", "tired", "--json"])
        .arg(&input)
        .args(["-o", "out.bvh"]));
    let report: serde_json::Value =
        serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}{err}"));
    let applied = &report["applied"];
    assert_eq!(applied["transfer"], "shift", "{applied}");
    assert_eq!(applied["other_kind"], true, "{applied}");
    assert_eq!(applied["temporal"], false, "{applied}");
    assert_eq!(applied["stride"], false, "{applied}");
    let frames = styledb::read_motion(&input).unwrap().clip.frame_count();
    assert_eq!(report["output"]["frames"].as_u64(), Some(frames as u64));
    let (said, _) = ok(styledb(dir.path())
        .args(["--db", "lib.sqlite", "query", "--style", "tired"])
        .arg(&input)
        .args(["-o", "out.bvh"]));
    assert!(said.contains("another kind of action"), "{said}");
    // A file's features likewise; asked the paper's way, the keytimes refuse, and the hint
    // says what would apply.
    common::extract_samples(
        dir.path(),
        "walk_neutral.bvh",
        "walk_tired.bvh",
        "tired.sfeat",
    );
    let (_, err) = ok(styledb(dir.path())
        .args(["apply", "--feature", "tired.sfeat"])
        .arg(&input)
        .args(["-o", "a.bvh"]));
    assert!(err.contains("another kind of action"), "{err}");
    let refused = styledb(dir.path())
        .args(["apply", "--feature", "tired.sfeat", "--transfer", "paper"])
        .arg(&input)
        .args(["-o", "b.bvh"])
        .assert()
        .code(2);
    let err = String::from_utf8_lossy(&refused.get_output().stderr).into_owned();
    assert!(
        err.contains("keytimes") && err.contains("--transfer shift"),
        "{err}"
    );
}

#[test]
fn query_json_and_explain_show_each_term_and_list_the_action_and_effector() {
    let dir = tempfile::tempdir().unwrap();
    library(dir.path());
    let (out, _) = ok(styledb(dir.path())
        .args(["--db", "lib.sqlite", "query", "--style", "tired", "--json"])
        .arg(sample("walkback_neutral.bvh"))
        .args(["-o", "out.bvh"]));
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    for r in report["ranked"].as_array().unwrap() {
        let t = &r["terms"];
        let sum: f64 = ["cyclic", "effector", "direction", "speed", "action"]
            .iter()
            .map(|k| t[k].as_f64().unwrap())
            .sum();
        assert!((sum - r["distance"].as_f64().unwrap()).abs() < 1e-9, "{r}");
        assert!(r["descriptors"]["primary_effector"].is_string(), "{r}");
    }
    assert_eq!(report["choice"]["used"].as_array().unwrap().len(), 2);
    assert!(report["applied"]["transfer"].is_string());
    // Whatever the choice keeps of the timing, a gait takes the example's stride.
    assert_eq!(report["applied"]["stride"], true, "{}", report["applied"]);
    assert_eq!(
        report["applied"]["anchor"].as_f64(),
        Some(styledb::style::statistics::ANCHOR_WEIGHT)
    );
    assert_eq!(report["output"]["path"], "out.bvh");
    assert!(
        report["input"]["primary_effector"]
            .as_str()
            .unwrap()
            .ends_with("foot")
    );

    let (out, _) = ok(styledb(dir.path())
        .args([
            "--db",
            "lib.sqlite",
            "query",
            "--style",
            "tired:0.5,happy:0.5",
        ])
        .arg(sample("run_neutral.bvh"))
        .args(["-o", "-", "--explain"]));
    assert!(out.starts_with("HIERARCHY"), "the motion alone on stdout");
    let (_, err) = ok(styledb(dir.path())
        .args([
            "--db",
            "lib.sqlite",
            "query",
            "--style",
            "tired",
            "--explain",
        ])
        .arg(sample("run_neutral.bvh"))
        .args(["-o", "-"]));
    assert!(
        err.contains("distance =") && err.contains("weight") && err.contains("speed"),
        "{err}"
    );

    for bad in ["tired:x", "tired:0.5,happy", "tired:nan", "tired:1,tired:1"] {
        fails(
            styledb(dir.path())
                .args(["--db", "lib.sqlite", "query", "--style", bad])
                .arg(sample("run_neutral.bvh"))
                .args(["-o", "x.bvh"]),
        );
    }
    fails(
        styledb(dir.path())
            .args([
                "--db",
                "lib.sqlite",
                "query",
                "--style",
                "tired",
                "--blend",
                "0",
            ])
            .arg(sample("run_neutral.bvh"))
            .args(["-o", "x.bvh"]),
    );

    let (out, _) = ok(styledb(dir.path()).args(["--db", "lib.sqlite", "list"]));
    assert!(out.contains("action") && out.contains("stroll"), "{out}");
    let (out, _) = ok(styledb(dir.path()).args(["--db", "lib.sqlite", "list", "--json"]));
    let rows: serde_json::Value = serde_json::from_str(&out).unwrap();
    for r in rows.as_array().unwrap() {
        assert!(r["primary_effector"].is_string(), "{r}");
        assert!(r["primary_effector_index"].is_u64(), "{r}");
    }
}

#[test]
fn apply_blends_weighted_feature_files_of_the_same_segments_only() {
    let dir = tempfile::tempdir().unwrap();
    for (name, base, reference) in [
        ("tired.sfeat", "walk_neutral.bvh", "walk_tired.bvh"),
        ("happy.sfeat", "walk_neutral.bvh", "walk_happy.bvh"),
        ("strong.sfeat", "punch_straight.bvh", "punch_strong.bvh"),
    ] {
        common::extract_samples(dir.path(), base, reference, name);
    }
    let (_, err) = ok(styledb(dir.path())
        .args([
            "apply",
            "--feature",
            "tired.sfeat:0.7",
            "--feature",
            "happy.sfeat:0.3",
        ])
        .arg(sample("run_neutral.bvh"))
        .args(["-o", "mixed.bvh"]));
    assert!(err.contains("wrote mixed.bvh"), "{err}");
    let (_, err) = fails(
        styledb(dir.path())
            .args([
                "apply",
                "--feature",
                "tired.sfeat:0.5",
                "--feature",
                "strong.sfeat:0.5",
            ])
            .arg(sample("run_neutral.bvh"))
            .args(["-o", "x.bvh"]),
    );
    assert!(err.contains("segments"), "{err}");
    fails(
        styledb(dir.path())
            .args(["apply", "--feature", "tired.sfeat:inf"])
            .arg(sample("run_neutral.bvh"))
            .args(["-o", "x.bvh"]),
    );
}

#[test]
fn locomotion_reads_the_legs_on_the_shared_walks_and_run() {
    let Some(data) = shared_data("locomotion_reads_the_legs_on_the_shared_walks_and_run") else {
        return;
    };
    let folder = data.join("bandai-namco-1");
    let describe_file = |name: &str| {
        let m = styledb::read_motion(folder.join(name)).unwrap();
        let p = AnalysedMotion::automatic(name, m.skeleton, &m.clip).unwrap();
        describe(&p.analysis, None)
    };
    let walks = [
        describe_file("dataset-1_walk_normal_001.bvh"),
        describe_file("dataset-1_walk_normal_002.bvh"),
        describe_file("dataset-1_run_normal_001.bvh"),
    ];
    for d in &walks {
        let e = styledb::descriptors::effector_name(d.primary_effector).unwrap();
        assert!(e.ends_with("foot"), "{e}");
    }
    let t = distance_terms(&walks[0], &walks[1]);
    assert_eq!(t.effector, 0.0);
    assert!(distance(&walks[0], &walks[1]) < 0.5, "{t:?}");
}

#[test]
fn eval_library_reports_the_choice_against_each_set_and_the_sizes() {
    let Some(data) = shared_data("eval_library_reports_the_choice_against_each_set_and_the_sizes")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let manifest = "style\tbase\treference\taction\n\
        tired\tdataset-1_walk_normal_001.bvh\tdataset-1_walk_tired_001.bvh\twalk\n\
        tired\tdataset-1_dash_normal_001.bvh\tdataset-1_dash_tired_001.bvh\tdash\n";
    std::fs::write(dir.path().join("library.tsv"), manifest).unwrap();
    let cases = "case\tstyle\tbase\treference\tinput\ttruth\n\
        tired-run\ttired\tdataset-1_walk_normal_001.bvh\tdataset-1_walk_tired_001.bvh\t\
        dataset-1_run_normal_001.bvh\tdataset-1_run_tired_001.bvh\n";
    std::fs::write(dir.path().join("cases.tsv"), cases).unwrap();
    let (out, _) = ok(styledb(dir.path())
        .args([
            "eval",
            "cases.tsv",
            "--library",
            "library.tsv",
            "--json",
            "--data",
        ])
        .arg(data.join("bandai-namco-1"))
        .args(["--plot", "sizes.png"]));
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let choice = &report["choices"][0];
    assert_eq!(choice["candidates"].as_array().unwrap().len(), 2);
    assert!(choice["best_signature"].is_i64() && choice["best_body"].is_i64());
    let sizes: Vec<u64> = report["sizes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["actions"].as_u64().unwrap())
        .collect();
    assert_eq!(sizes, [1, 2]);
    let rate = report["first_is_best_body"].as_f64().unwrap();
    assert!(rate == 0.0 || rate == 1.0, "one case: {rate}");
    assert!(dir.path().join("sizes.png").is_file());
    // A library of the walk alone is the case's own pair, chosen and applied as eval does it.
    let (plain, _) = ok(styledb(dir.path())
        .args(["eval", "cases.tsv", "--json", "--data"])
        .arg(data.join("bandai-namco-1")));
    let plain: serde_json::Value = serde_json::from_str(&plain).unwrap();
    let one = report["sizes"][0]["improvement"].as_f64().unwrap();
    assert!((one - plain[0]["improvement"].as_f64().unwrap()).abs() < 1e-9);
}

#[test]
fn eval_library_and_query_json_refuse_what_they_cannot_do() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_sample_case(d);
    let (_, err) = fails(styledb(d).args(["eval", "cases.tsv", "--library", "missing.tsv"]));
    assert!(err.contains("missing.tsv"), "{err}");
    std::fs::write(
        d.join("bad.tsv"),
        "style\tbase\treference\taction\nsad\tnowhere.bvh\tnowhere.bvh\twalk\n",
    )
    .unwrap();
    let (_, err) = fails(styledb(d).args(["eval", "cases.tsv", "--library", "bad.tsv"]));
    assert!(err.contains("bad.tsv:2"), "names the row: {err}");
    fails(styledb(d).args([
        "eval",
        "cases.tsv",
        "--library",
        "bad.tsv",
        "--transfer",
        "paper",
    ]));
    fails(styledb(d).args(["eval", "cases.tsv", "--blend", "2"]));
    let manifest = format!(
        "style\tbase\treference\taction\nsad\t{}\t{}\twalk\n",
        sample("walk_neutral.bvh").display(),
        sample("walk_sad.bvh").display()
    );
    std::fs::write(d.join("library.tsv"), manifest).unwrap();
    let (out, _) = ok(styledb(d).args(["eval", "cases.tsv", "--library", "library.tsv"]));
    assert!(out.contains("by library size"), "{out}");

    library(d);
    fails(
        styledb(d)
            .args(["--db", "lib.sqlite", "query", "--style", "tired", "--json"])
            .arg(sample("run_neutral.bvh"))
            .args(["-o", "-"]),
    );
}

/// A library holding only a right-hand punch style serves a left-hand punch (mirrored) and a
/// kick (remapped onto the foot): the choice offers the remapped set, says so, and applies
/// exactly what `styledb remap` would write.
#[test]
fn a_right_hand_example_serves_a_left_hand_punch_and_a_kick() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(styledb(d)
        .args(["--db", "lib.sqlite", "add", "--style", "strong", "--base"])
        .arg(sample("punch_straight.bvh"))
        .arg("--reference")
        .arg(sample("punch_strong.bvh")));
    ok(styledb(d)
        .args(["extract", "-o", "punch.sfeat", "--base"])
        .arg(sample("punch_straight.bvh"))
        .arg("--reference")
        .arg(sample("punch_strong.bvh")));
    for (input, how, onto) in [
        ("punch_left_straight.bvh", "mirrored", "--mirror"),
        ("kick_front.bvh", "remapped", "--onto=right-foot"),
    ] {
        let (out, _) = ok(styledb(d)
            .args([
                "--db",
                "lib.sqlite",
                "query",
                "--style",
                "strong",
                "--explain",
            ])
            .arg(sample(input))
            .args(["-o", "queried.bvh"]));
        assert!(out.contains(&format!("{how} from right hand")), "{out}");
        let (json, _) = ok(styledb(d)
            .args(["--db", "lib.sqlite", "query", "--style", "strong", "--json"])
            .arg(sample(input))
            .args(["-o", "queried.bvh", "--force"]));
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        let remap = &v["choice"]["used"][0]["remap"];
        assert_eq!(remap["from"], "right hand", "{json}");
        assert_eq!(v["choice"]["used"][0]["terms"]["effector"], 0.0, "{json}");
        // The same set remapped by hand and applied gives the same motion.
        ok(styledb(d).args([
            "remap",
            "punch.sfeat",
            onto,
            "-o",
            "remapped.sfeat",
            "--force",
        ]));
        ok(styledb(d)
            .args(["apply", "--feature", "remapped.sfeat"])
            .arg(sample(input))
            .args(["-o", "applied.bvh", "--force"]));
        let queried = std::fs::read_to_string(d.join("queried.bvh")).unwrap();
        let applied = std::fs::read_to_string(d.join("applied.bvh")).unwrap();
        assert_eq!(queried, applied, "{input}: query and remap + apply differ");
    }
}
