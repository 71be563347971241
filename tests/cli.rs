//! The real `styledb` binary, run in a temporary directory.

mod common;

use assert_cmd::Command;
use common::{assert_rel, fixture, ok, sample, styledb, write_sample_case};

fn stdout_of(cmd: &mut Command) -> String {
    let out = cmd.assert().success().get_output().stdout.clone();
    String::from_utf8(out).expect("utf-8 output")
}

#[test]
fn info_prints_frames_rate_joints_and_axis() {
    let dir = tempfile::tempdir().unwrap();
    let text = stdout_of(
        styledb(dir.path())
            .arg("info")
            .arg(fixture("two_joints.bvh")),
    );
    assert!(text.contains("frames      3 at 25.0000 fps"), "{text}");
    assert!(
        text.contains("joints      2, 9 channels per frame"),
        "{text}"
    );
    assert!(text.contains("Zrotation Xrotation Yrotation"), "{text}");
    assert!(text.contains("arm"), "{text}");
}

#[test]
fn info_json_is_an_array_of_summaries() {
    let dir = tempfile::tempdir().unwrap();
    let text = stdout_of(
        styledb(dir.path())
            .args(["info", "--json"])
            .arg(fixture("two_joints.bvh"))
            .arg(fixture("position_channels.bvh")),
    );
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let arr = v.as_array().unwrap();
    assert_eq!(arr.len(), 2);
    assert_eq!(arr[0]["frames"], 3);
    assert_eq!(arr[0]["joints"][1]["name"], "arm");
    assert_eq!(arr[0]["joints"][1]["bone_length"], 10.0);
    assert_eq!(arr[1]["joints"][2]["channels"][0], "Xposition");
    assert!(arr[0]["bounding_box"]["max"].is_array());
}

#[test]
fn info_on_a_broken_file_exits_2_with_a_located_error() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.bvh");
    std::fs::write(
        &bad,
        "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 2\n\
         Frame Time: 0.1\n1\n2 3\n",
    )
    .unwrap();
    let assert = styledb(dir.path()).arg("info").arg(&bad).assert().code(2);
    let err = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("bad.bvh:11:3: expected 1 values in frame 2, found more, starting with '3'"),
        "{err}"
    );
}

#[test]
fn info_on_a_missing_file_exits_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let assert = styledb(dir.path())
        .args(["info", "no such file.bvh"])
        .assert()
        .code(2);
    let err = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(err.contains("no such file.bvh"), "{err}");
}

#[test]
fn convert_without_options_rewrites_identical_values() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out put é.bvh");
    styledb(dir.path())
        .arg("convert")
        .arg(fixture("position_channels.bvh"))
        .arg("-o")
        .arg(&out)
        .assert()
        .success();
    let a = styledb::bvh::read_file(fixture("position_channels.bvh")).unwrap();
    let b = styledb::bvh::read_file(&out).unwrap();
    assert_eq!(a.joints, b.joints);
    assert_eq!(a.frame_time, b.frame_time);
    for (x, y) in a.values.iter().zip(&b.values) {
        assert_rel(*x, *y, 1e-6, 1e-9, "value");
    }
}

#[test]
fn convert_trims_resamples_and_reorders() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.bvh");
    styledb(dir.path())
        .arg("convert")
        .arg(fixture("two_joints.bvh"))
        .args([
            "-o",
            "out.bvh",
            "--frames",
            "1..",
            "--fps",
            "50",
            "--rotation-order",
            "XYZ",
        ])
        .assert()
        .success();
    let b = styledb::bvh::read_file(&out).unwrap();
    // Frames 1..3 at 25 fps last 0.04 s: at 50 fps that is 3 frames.
    assert_eq!(b.frame_count, 3);
    assert_rel(b.frame_time, 0.02, 1e-12, 0.0, "frame time");
    assert_eq!(
        b.joints[0]
            .channels
            .iter()
            .map(|c| c.as_str())
            .collect::<Vec<_>>(),
        [
            "Xposition",
            "Yposition",
            "Zposition",
            "Xrotation",
            "Yrotation",
            "Zrotation"
        ]
    );
}

#[test]
fn convert_rejects_an_empty_frame_range() {
    let dir = tempfile::tempdir().unwrap();
    let assert = styledb(dir.path())
        .arg("convert")
        .arg(fixture("two_joints.bvh"))
        .args(["-o", "out.bvh", "--frames", "2..2"])
        .assert()
        .code(2);
    let err = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(err.contains("frame range 2..2 selects no frames"), "{err}");
    assert!(!dir.path().join("out.bvh").exists());
}

#[test]
fn positions_json_lists_the_chosen_frames() {
    let dir = tempfile::tempdir().unwrap();
    let text = stdout_of(
        styledb(dir.path())
            .args(["positions", "--json", "--every", "2"])
            .arg(fixture("two_joints.bvh")),
    );
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["frame_indices"], serde_json::json!([0, 2]));
    assert_eq!(v["joints"], serde_json::json!(["root", "arm"]));
    let arm = &v["positions"][1][1];
    assert_rel(
        arm[1].as_f64().unwrap(),
        10.0,
        1e-12,
        1e-12,
        "arm y at frame 2",
    );
}

#[test]
fn rig_prints_roles_and_writes_a_template_that_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let text = stdout_of(
        styledb(dir.path())
            .arg("rig")
            .arg(sample("walk_neutral.bvh"))
            .args(["--write", "rig.toml"]),
    );
    assert!(text.contains("left hand        LeftHand"), "{text}");
    assert!(text.contains("back             Spine, Spine1"), "{text}");
    let template = std::fs::read_to_string(dir.path().join("rig.toml")).unwrap();
    assert!(template.contains("hand = \"LeftHand\""), "{template}");
    // Edit one role and pass the file back.
    std::fs::write(
        dir.path().join("rig.toml"),
        template.replace("hand = \"LeftHand\"", "hand = \"LeftHandEnd\""),
    )
    .unwrap();
    let json = stdout_of(
        styledb(dir.path())
            .arg("rig")
            .arg(sample("walk_neutral.bvh"))
            .args(["--rig", "rig.toml", "--json"]),
    );
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["left hand"], "LeftHandEnd");
    assert_eq!(v["right hand"], "RightHand");
}

#[test]
fn rig_with_a_bad_rig_file_exits_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("r.toml"), "[left]\nhand = \"Nope\"\n").unwrap();
    let assert = styledb(dir.path())
        .arg("rig")
        .arg(sample("walk_neutral.bvh"))
        .args(["--rig", "r.toml"])
        .assert()
        .code(2);
    let err = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(err.contains("no left hand found"), "{err}");
    assert!(err.contains("'Nope'"), "{err}");
}

#[test]
fn keys_suggests_writes_and_posture_uses_the_sidecar() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = dir.path().join("walk.bvh");
    std::fs::copy(sample("walk_neutral.bvh"), &bvh).unwrap();
    let json = stdout_of(styledb(dir.path()).args(["keys", "walk.bvh", "--json", "--write"]));
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v[0]["cyclic"], true);
    assert_eq!(v[0]["keys"].as_array().unwrap().len(), 3);
    let sidecar = std::fs::read_to_string(dir.path().join("walk.keys")).unwrap();
    assert!(sidecar.starts_with("# keytimes of walk.bvh"), "{sidecar}");
    let out = styledb(dir.path())
        .args(["posture", "walk.bvh", "--csv"])
        .assert()
        .success()
        .get_output()
        .clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("walk.keys"),
        "says which keytimes it used: {err}"
    );
    let csv = String::from_utf8(out.stdout).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 54 + 3);
    assert_eq!(header[1], "left_hand_position.x");
    assert_eq!(header[57], "keytime");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 100);
    assert_eq!(
        rows.iter().filter(|r| r[57] == "1").count(),
        3,
        "three keytime rows"
    );
    // A flag wins over the sidecar.
    let out = styledb(dir.path())
        .args(["posture", "walk.bvh", "--keys", "0,10,20"])
        .assert()
        .success()
        .get_output()
        .clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("[0, 10, 20] (from --keys)"), "{err}");
}

// Regression: `apply` applied every feature file the paper's way, `query` and `eval` by
// how near the input is to the example, so the same walk style on a run came out of
// `apply` with the walk's trajectories and timing (on the 28 Bandai cases: p99
// acceleration 1.51 times the input's against 1.00, new sliding 0.040 against 0.007).
#[test]
fn apply_carries_features_over_as_a_query_would_and_old_files_the_papers_way() {
    let dir = tempfile::tempdir().unwrap();
    let extract = |base: &str, reference: &str, out: &str| {
        common::extract_samples(dir.path(), base, reference, out)
    };
    extract("walk_neutral.bvh", "walk_tired.bvh", "tired.sfeat");
    let apply = |input: &str, out: &str, more: &[&str]| {
        let (_, err) = ok(styledb(dir.path())
            .args(["apply", "--feature", "tired.sfeat"])
            .arg(sample(input))
            .args(["-o", out])
            .args(more));
        (std::fs::read(dir.path().join(out)).unwrap(), err)
    };
    // Onto its own base: the paper's way, and nothing to say about it.
    let (own, err) = apply("walk_neutral.bvh", "own.bvh", &[]);
    assert_eq!(
        own,
        apply(
            "walk_neutral.bvh",
            "own_paper.bvh",
            &["--transfer", "paper"]
        )
        .0
    );
    assert!(!err.contains("transferred"), "{err}");
    // Onto a run, far from the walk: the shift of the mean posture, the run's own timing.
    let (run, err) = apply("run_neutral.bvh", "run.bvh", &[]);
    assert!(err.contains("far from the examples"), "{err}");
    assert!(err.contains("(distance "), "{err}");
    let (paper, _) = apply("run_neutral.bvh", "run_paper.bvh", &["--transfer", "paper"]);
    assert_ne!(run, paper);
    let frames = |bytes: &[u8]| {
        styledb::bvh::from_bytes(bytes, "x.bvh")
            .unwrap()
            .frame_count
    };
    let input = std::fs::read(sample("run_neutral.bvh")).unwrap();
    assert_eq!(frames(&run), frames(&input), "the run keeps its own timing");
    // A file from before the base's descriptors (format 6): the paper's way, and said so.
    let features = styledb::codec::read_file(dir.path().join("tired.sfeat")).unwrap();
    std::fs::write(
        dir.path().join("old.sfeat"),
        styledb::codec::encode_as(&features, 6).unwrap(),
    )
    .unwrap();
    let (_, err) = ok(styledb(dir.path())
        .args(["apply", "--feature", "old.sfeat"])
        .arg(sample("run_neutral.bvh"))
        .args(["-o", "run_old.bvh"]));
    assert!(err.contains("applied the paper's way"), "{err}");
    // (The old format has no shoulder places, so it is compared with itself applied so.)
    ok(styledb(dir.path())
        .args(["apply", "--feature", "old.sfeat", "--transfer", "paper"])
        .arg(sample("run_neutral.bvh"))
        .args(["-o", "run_old_paper.bvh"]));
    assert_eq!(
        std::fs::read(dir.path().join("run_old.bvh")).unwrap(),
        std::fs::read(dir.path().join("run_old_paper.bvh")).unwrap()
    );
    // Quiet is quiet.
    let (_, err) = apply("run_neutral.bvh", "run_quiet.bvh", &["-q"]);
    assert!(!err.contains("far from"), "{err}");
    // With an old file among new ones, the note names the old one.
    let (_, err) = ok(styledb(dir.path())
        .args([
            "apply",
            "--feature",
            "tired.sfeat:0.5",
            "--feature",
            "old.sfeat:0.5",
        ])
        .arg(sample("run_neutral.bvh"))
        .args(["-o", "mixed.bvh"]));
    assert!(err.contains("old.sfeat is from an older styledb"), "{err}");
    assert!(!err.contains("tired.sfeat is"), "{err}");
    // A file of weight 0 has no say: the tired walk alone decides, on its own base.
    extract("walk_tired.bvh", "walk_neutral.bvh", "untired.sfeat");
    let (weighed, err) = (
        std::fs::read(dir.path().join("own.bvh")).unwrap(),
        ok(styledb(dir.path())
            .args([
                "apply",
                "--feature",
                "tired.sfeat",
                "--feature",
                "untired.sfeat:0",
            ])
            .arg(sample("walk_neutral.bvh"))
            .args(["-o", "own_with_nothing.bvh"]))
        .1,
    );
    assert!(!err.contains("transferred"), "{err}");
    assert_eq!(
        std::fs::read(dir.path().join("own_with_nothing.bvh")).unwrap(),
        weighed
    );
    // A batch says how its inputs were carried over, once, after the progress bar.
    let inputs = dir.path().join("inputs");
    std::fs::create_dir(&inputs).unwrap();
    for name in ["walk_neutral.bvh", "run_neutral.bvh"] {
        std::fs::copy(sample(name), inputs.join(name)).unwrap();
    }
    let batch = |feature: &str, out: &str, more: &[&str]| {
        ok(styledb(dir.path())
            .args(["apply", "--feature", feature, "inputs", "-o", out])
            .args(more))
        .1
    };
    let err = batch("tired.sfeat", "styled/", &[]);
    assert!(
        err.contains("carried over: 1 the paper's way, 1 as the shift of the mean posture"),
        "{err}"
    );
    let err = batch("old.sfeat", "styled_old/", &[]);
    assert!(err.contains("carried over: 2 the paper's way"), "{err}");
    assert!(err.contains("old.sfeat is from an older styledb"), "{err}");
    let err = batch("tired.sfeat", "styled_quiet/", &["-q"]);
    assert!(!err.contains("carried over"), "{err}");
}

#[test]
fn extract_then_apply_writes_a_styled_bvh_with_the_input_layout() {
    let dir = tempfile::tempdir().unwrap();
    styledb(dir.path())
        .arg("extract")
        .arg("--base")
        .arg(sample("walk_neutral.bvh"))
        .arg("--reference")
        .arg(sample("walk_tired.bvh"))
        .args(["-o", "tired style.sfeat"])
        .assert()
        .success();
    let out = styledb(dir.path())
        .args(["apply", "--feature", "tired style.sfeat"])
        .arg(sample("run_neutral.bvh"))
        .args(["-o", "tired_run.bvh", "--scale", "-0.5"])
        .assert()
        .success()
        .get_output()
        .clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("keytimes"),
        "says which keytimes it used: {err}"
    );
    let input = styledb::bvh::read_file(sample("run_neutral.bvh")).unwrap();
    let styled = styledb::bvh::read_file(dir.path().join("tired_run.bvh")).unwrap();
    assert_eq!(styled.joints, input.joints);
    // A feature file that is not one is refused with the reason, not a panic.
    std::fs::write(dir.path().join("bad.sfeat"), b"SFEAT\x01garbage").unwrap();
    let assert = styledb(dir.path())
        .args(["apply", "--feature", "bad.sfeat"])
        .arg(sample("run_neutral.bvh"))
        .args(["-o", "x.bvh"])
        .assert()
        .code(2);
    let err = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(err.contains("corrupt"), "{err}");
}

#[test]
fn demo_writes_styled_outputs_and_a_report() {
    let dir = tempfile::tempdir().unwrap();
    let text = stdout_of(styledb(dir.path()).args(["demo", "--out", "results"]));
    assert!(text.contains("run_tired.bvh"), "{text}");
    let report = std::fs::read_to_string(dir.path().join("results/report.txt")).unwrap();
    assert!(report.contains("walkback_lean15.bvh"), "{report}");
    for name in [
        "run_tired.bvh",
        "walkback_sad.bvh",
        "styledb.sqlite",
        "runs.png",
    ] {
        assert!(dir.path().join("results").join(name).is_file(), "{name}");
    }
}

#[test]
fn render_draws_a_filmstrip_png_and_eval_plots_a_chart() {
    let dir = tempfile::tempdir().unwrap();
    styledb(dir.path())
        .arg("render")
        .arg(sample("walk_neutral.bvh"))
        .arg(sample("walk_tired.bvh"))
        .args([
            "-o",
            "strip.png",
            "--frames",
            "5",
            "--labels",
            "neutral,tired",
        ])
        .assert()
        .success();
    let png = std::fs::read(dir.path().join("strip.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let image = tiny_skia::Pixmap::decode_png(&png).unwrap();
    // Five cells of 160 px plus margins; two rows.
    assert_eq!(image.width(), 5 * 160 + 20);
    let background = image.pixel(0, 0).unwrap();
    let inked = image.pixels().iter().filter(|p| **p != background).count();
    assert!(inked > 2000, "the figures are drawn ({inked} pixels)");
    let assert = styledb(dir.path())
        .arg("render")
        .arg(sample("walk_neutral.bvh"))
        .args(["-o", "x.png", "--view", "sideways"])
        .assert()
        .code(2);
    let err = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(err.contains("side, front, top and auto"), "{err}");
}

#[test]
fn eval_reports_the_worst_frame_beside_the_99th_percentile() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_sample_case(d);
    let (table, _) = ok(styledb(d).args(["eval", "cases.tsv"]));
    let header = table.lines().next().unwrap();
    assert!(
        header.contains(" peak ") && header.contains(" p.true "),
        "{header}"
    );
    assert!(table.contains("worst peak"), "{table}");
    let (json, _) = ok(styledb(d).args(["eval", "cases.tsv", "--json"]));
    let report: serde_json::Value = serde_json::from_str(&json).unwrap();
    let peak = report[0]["peak_acceleration_ratio"].as_f64().unwrap();
    let p99 = report[0]["acceleration_ratio"].as_f64().unwrap();
    assert!(peak.is_finite() && peak > 0.0 && p99 > 0.0, "{peak} {p99}");
    assert!(report[0]["truth_peak_acceleration_ratio"].is_null());
}

#[test]
fn eval_says_per_body_statistic_how_far_from_the_truth_input_and_output_are() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // The identity: the happy walk's features applied to their own base, the happy walk
    // the truth.
    let cases = format!(
        "case\tstyle\tbase\treference\tinput\ttruth\nhappy\thappy\t{0}\t{1}\t{0}\t{1}\n",
        sample("walk_neutral.bvh").display(),
        sample("walk_happy.bvh").display(),
    );
    std::fs::write(d.join("identity.tsv"), cases).unwrap();
    let (table, _) = ok(styledb(d).args(["eval", "identity.tsv"]));
    let (_, rows) = table
        .split_once("cases closer (1 with a truth):")
        .unwrap_or_else(|| panic!("no per-statistic table: {table}"));
    let rows: Vec<Vec<&str>> = rows
        .lines()
        .skip(2)
        .map(|l| l.split_whitespace().collect())
        .collect();
    let names: Vec<&str> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(names, styledb::evaluate::body_stats::NAMES, "{table}");
    for r in &rows {
        let (input, output): (f64, f64) = (r[1].parse().unwrap(), r[2].parse().unwrap());
        let closer: usize = r[3].parse().unwrap();
        assert!(input >= 0.0 && output >= 0.0 && closer <= 1, "{r:?}");
        // Printed to two decimals: closer may round to a tie, never to the other side.
        if closer == 1 {
            assert!(output <= input, "{r:?}");
        } else {
            assert!(output >= input, "{r:?}");
        }
    }
    // The identity gives back the happy walk: its changes of lean and arm swing are made.
    for name in ["lean", "arm_swing"] {
        let r = rows.iter().find(|r| r[0] == name).unwrap();
        assert_eq!(r[3], "1", "{name}: {r:?}");
    }
    // Without a truth there is nothing to be closer to, and no table.
    write_sample_case(d);
    let (table, _) = ok(styledb(d).args(["eval", "cases.tsv"]));
    assert!(!table.contains("cases closer"), "{table}");
}

#[test]
fn plot_draws_curves_of_a_chosen_channel() {
    let dir = tempfile::tempdir().unwrap();
    styledb(dir.path())
        .arg("plot")
        .arg(sample("walk_neutral.bvh"))
        .arg(sample("walk_happy.bvh"))
        .args(["--channel", "pelvis-height", "-o", "p.png"])
        .assert()
        .success();
    let image =
        tiny_skia::Pixmap::decode_png(&std::fs::read(dir.path().join("p.png")).unwrap()).unwrap();
    // Both curves' colours appear.
    let has = |r: u8, g: u8, b: u8| {
        image
            .pixels()
            .iter()
            .any(|p| p.red() == r && p.green() == g && p.blue() == b)
    };
    assert!(has(60, 120, 200) && has(220, 140, 40));
}

#[test]
fn preview_is_one_self_contained_html_file() {
    let dir = tempfile::tempdir().unwrap();
    styledb(dir.path())
        .arg("extract")
        .arg("--base")
        .arg(sample("walk_neutral.bvh"))
        .arg("--reference")
        .arg(sample("walk_happy.bvh"))
        .args(["-o", "happy.sfeat"])
        .assert()
        .success();
    styledb(dir.path())
        .args(["preview", "--feature", "happy.sfeat"])
        .arg(sample("walkback_neutral.bvh"))
        .args(["-o", "p.html"])
        .assert()
        .success();
    let page = std::fs::read_to_string(dir.path().join("p.html")).unwrap();
    assert!(page.starts_with("<!doctype html>"));
    for external in ["http://", "https://", "<script src", "<link "] {
        assert!(
            !page.contains(external),
            "the page loads nothing from outside: {external}"
        );
    }
    assert!(
        page.contains("\"scales\":[-1.0,-0.75"),
        "13 slider steps from -1"
    );
    assert!(page.len() < 2_000_000, "{} bytes", page.len());
}

/// render, plot and preview on a spread of the real files, the one-frame rest pose included.
#[test]
fn pictures_and_previews_work_on_the_shared_files() {
    let files = common::shared_bvh_files("pictures_and_previews_work_on_the_shared_files");
    if files.is_empty() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for (name, base, reference) in [
        ("cyclic.sfeat", "walk_neutral.bvh", "walk_tired.bvh"),
        ("action.sfeat", "punch_straight.bvh", "punch_strong.bvh"),
    ] {
        styledb(dir.path())
            .arg("extract")
            .arg("--base")
            .arg(sample(base))
            .arg("--reference")
            .arg(sample(reference))
            .args(["-o", name])
            .assert()
            .success();
    }
    let picked = files
        .iter()
        .enumerate()
        .filter(|(i, p)| {
            i % 6 == 0 || p.ends_with("rest.bvh") || p.to_string_lossy().contains("bow_musical")
        })
        .map(|(_, p)| p);
    for path in picked {
        styledb(dir.path())
            .arg("render")
            .arg(path)
            .args(["-o", "r.png", "--frames", "4"])
            .assert()
            .success();
        styledb(dir.path())
            .arg("plot")
            .arg(path)
            .args(["-o", "p.png"])
            .assert()
            .success();
        let keys = stdout_of(styledb(dir.path()).arg("keys").arg(path).arg("--json"));
        let cyclic = serde_json::from_str::<serde_json::Value>(&keys).unwrap()[0]["cyclic"] == true;
        let feature = if cyclic {
            "cyclic.sfeat"
        } else {
            "action.sfeat"
        };
        styledb(dir.path())
            .args(["preview", "--feature", feature])
            .arg(path)
            .args(["-o", "v.html"])
            .assert()
            .success();
    }
}

#[test]
fn apply_writes_the_outputs_keytimes_beside_it_and_later_commands_use_them() {
    let dir = tempfile::tempdir().unwrap();
    styledb(dir.path())
        .arg("extract")
        .arg("--base")
        .arg(sample("walk_neutral.bvh"))
        .arg("--reference")
        .arg(sample("walk_tired.bvh"))
        .args(["-o", "tired.sfeat"])
        .assert()
        .success();
    styledb(dir.path())
        .args([
            "apply",
            "--feature",
            "tired.sfeat",
            "--write-keys",
            "-o",
            "out.bvh",
        ])
        .arg(sample("run_neutral.bvh"))
        .assert()
        .success();
    let text = std::fs::read_to_string(dir.path().join("out.keys")).unwrap();
    let keys = styledb::keytimes::parse_list(&text).unwrap();
    assert_eq!(keys.len(), 3, "{text}");
    let out = styledb(dir.path())
        .args(["posture", "out.bvh"])
        .assert()
        .success()
        .get_output()
        .clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("(from out.keys)"), "{err}");
    // The output's own keytimes are where its automatic ones would be, give or take a frame.
    let auto = styledb(dir.path())
        .args(["keys", "--json", "out.bvh"])
        .assert()
        .success()
        .get_output()
        .clone();
    let json: serde_json::Value = serde_json::from_slice(&auto.stdout).unwrap();
    let found: Vec<i64> = json[0]["keys"]
        .as_array()
        .map(|a| a.iter().filter_map(|v| v.as_i64()).collect())
        .unwrap_or_default();
    assert_eq!(found.len(), 3, "{json}");
    for (a, b) in found.iter().zip(&keys) {
        assert!(
            (a - *b as i64).abs() <= 2,
            "automatic {found:?} against written {keys:?}"
        );
    }
}
