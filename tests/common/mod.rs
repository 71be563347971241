//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use glam::{DQuat, DVec3};

/// `../shared/data` beside the project, or `None` with a loud note on stderr so that a run
/// without it says what it did not test.
pub fn shared_data(test: &str) -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "NOTE: {test}: ../shared/data is missing; this test checked nothing on real motion capture"
        );
        None
    }
}

/// Every `*.bvh` under `../shared/data`, sorted; empty (with the note) when it is missing.
pub fn shared_bvh_files(test: &str) -> Vec<PathBuf> {
    let Some(dir) = shared_data(test) else {
        return Vec::new();
    };
    let mut files = Vec::new();
    let mut stack = vec![dir];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).expect("shared data folder is readable") {
            let path = entry.expect("directory entry").path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "bvh") {
                files.push(path);
            }
        }
    }
    files.sort();
    assert!(
        !files.is_empty(),
        "{test}: ../shared/data holds no .bvh files"
    );
    files
}

/// A hand-written fixture under `tests/fixtures`.
pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// Asserts `|a - b| <= tol`, printing both and the difference.
#[track_caller]
pub fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    let d = (a - b).abs();
    assert!(
        d <= tol,
        "{what}: {a} vs {b} differ by {d:e} (tolerance {tol:e})"
    );
}

/// Asserts two values agree to `rel` relative (with `abs` as a floor for values near zero).
#[track_caller]
pub fn assert_rel(a: f64, b: f64, rel: f64, abs: f64, what: &str) {
    let d = (a - b).abs();
    let tol = rel * a.abs().max(b.abs()) + abs;
    assert!(
        d <= tol,
        "{what}: {a} vs {b} differ by {d:e} (tolerance {tol:e})"
    );
}

/// Asserts two points are within `tol` of each other, printing the difference vector.
#[track_caller]
pub fn assert_vec_close(a: DVec3, b: DVec3, tol: f64, what: &str) {
    let d = a - b;
    assert!(
        d.length() <= tol,
        "{what}: {a} vs {b} differ by {d} (|d| = {:e}, tolerance {tol:e})",
        d.length()
    );
}

/// Asserts two rotations are within `tol` radians of each other (either quaternion sign).
#[track_caller]
pub fn assert_quat_close(a: DQuat, b: DQuat, tol: f64, what: &str) {
    // atan2 of the quotient's parts, not acos: acos cannot resolve angles below ~3e-8 rad.
    let d = a * b.inverse();
    let angle = 2.0 * d.xyz().length().atan2(d.w.abs());
    assert!(
        angle <= tol,
        "{what}: {a} vs {b} differ by {angle:e} rad (tolerance {tol:e})"
    );
}

/// A sample motion (or sidecar) under `data/`.
pub fn sample(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(name)
}

/// Writes `cases.tsv` into `dir`: one eval case on the sample motions without a truth, the
/// sad walk's style onto the neutral run.
pub fn write_sample_case(dir: &std::path::Path) {
    let cases = format!(
        "case\tstyle\tbase\treference\tinput\ttruth\nsad-run\tsad\t{}\t{}\t{}\t-\n",
        sample("walk_neutral.bvh").display(),
        sample("walk_sad.bvh").display(),
        sample("run_neutral.bvh").display()
    );
    std::fs::write(dir.join("cases.tsv"), cases).unwrap();
}

/// The `styledb` binary, run in `dir`, with no `STYLEDB_DB` from the environment and a
/// timeout, so that a regression that reads forever fails instead of hanging CI.
pub fn styledb(dir: &std::path::Path) -> assert_cmd::Command {
    let mut cmd = assert_cmd::Command::cargo_bin("styledb").expect("binary builds");
    cmd.current_dir(dir)
        .env_remove("STYLEDB_DB")
        .timeout(std::time::Duration::from_secs(120));
    cmd
}

/// Output bytes as text (lossily: a test about escaping may see anything).
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Runs to success; returns stdout and stderr.
/// `styledb extract` of two sample motions (`data/` names) into `out` in `dir`, quietly.
pub fn extract_samples(dir: &std::path::Path, base: &str, reference: &str, out: &str) {
    ok(styledb(dir)
        .arg("extract")
        .arg("--base")
        .arg(sample(base))
        .arg("--reference")
        .arg(sample(reference))
        .args(["-o", out, "-q"]));
}

pub fn ok(cmd: &mut assert_cmd::Command) -> (String, String) {
    let out = cmd.assert().success().get_output().clone();
    (text(&out.stdout), text(&out.stderr))
}

/// Runs expecting exit status 2 without a panic; returns stdout and stderr.
pub fn fails(cmd: &mut assert_cmd::Command) -> (String, String) {
    let out = cmd.assert().code(2).get_output().clone();
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert!(!stderr.contains("panicked"), "{stderr}");
    (stdout, stderr)
}

/// The analysis of a styled output over the input's own keytimes (a loop as the loop it is).
pub fn output_analysis(
    input: &styledb::body::analysis::AnalysedMotion,
    s: &styledb::apply::Styled,
) -> styledb::features::Analysis {
    let count = input.analysis.keys.len();
    let keys = s.keys[s.own_keys..s.own_keys + count].to_vec();
    styledb::features::analyse(
        &input.skeleton,
        &input.roles,
        &s.clip,
        &keys,
        s.is_loop.then(|| s.clip.frame_count()),
        input.analysis.cyclic,
    )
}
