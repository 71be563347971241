//! The real `styledb` binary, run in a temporary directory.

mod common;

use assert_cmd::Command;
use common::{assert_rel, fixture};

fn styledb(dir: &std::path::Path) -> Command {
    let mut cmd = Command::cargo_bin("styledb").expect("binary builds");
    cmd.current_dir(dir);
    cmd
}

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
