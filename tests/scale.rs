//! A large library stays one file that `check`, `export` and `import` handle: built through
//! the real `Store::add` (validation, encoding, checksums), checked, exported and imported
//! through the real binary, every count asserted.
//!
//! Each row holds the smallest feature set the codec accepts (one segment at resolution 2,
//! ~2 KB a row with its indexes; a real extracted gait is ~21 KB, which `benches/store.rs`
//! uses for the query latency of 100,000 rows), and the bulk load runs without fsync (each
//! `add` is still its own transaction). Even so the store spends about 0.2 ms a row adding,
//! 0.08 ms checking and 0.2 ms importing (every row's checksum and blob verified), so 100,000
//! rows take about a minute on two cores: that test is `#[ignore]`d, run it with
//! `cargo test --release --test scale -- --ignored`; 10,000 rows (a few seconds) run always.

mod common;

use std::time::Instant;

use common::{ok, styledb};
use ndarray::Array2;
use styledb::descriptors::Descriptors;
use styledb::features::{MotionInfo, StyleFeatures};
use styledb::posture::POSTURE_LEN;
use styledb::store::{MotionRecord, Store, content_hash};

/// Motions the rows pair up (base × reference): 320² pairs of each style, enough for
/// 100,000 rows over ten styles.
const MOTIONS: usize = 320;
const STYLES: usize = 10;

fn info(name: &str) -> MotionInfo {
    MotionInfo {
        name: name.into(),
        keytimes: vec![0, 30],
        frame_time: 1.0 / 30.0,
        frames: 31,
        cyclic: false,
        leg_length: 90.0,
        arm_length: 55.0,
        segment_seconds: vec![1.0],
    }
}

/// The smallest feature set the codec accepts, its numbers varied by `k`.
fn small_features(k: usize) -> StyleFeatures {
    let x = (k % 97) as f64 * 1e-3;
    StyleFeatures {
        resolution: 2,
        key_deltas: vec![vec![x; POSTURE_LEN], vec![-x; POSTURE_LEN]],
        time_warps: vec![vec![0.0, 1.0]],
        duration_ratios: vec![1.0 + x],
        trajectory_deltas: vec![Array2::from_elem((2, POSTURE_LEN), x)],
        base: info("base"),
        reference: info("reference"),
        statistics: None,
        rest: None,
        base_descriptors: None,
        wrists: None,
    }
}

fn motion(m: usize) -> MotionRecord {
    MotionRecord {
        content_hash: content_hash(format!("motion {m}").as_bytes()),
        name: format!("synthetic_{m:03}.bvh"),
        source_path: None,
        skeleton_signature: content_hash(b"synthetic skeleton"),
        frames: 31,
        frame_rate: 30.0,
        keytimes: vec![0, 30],
        descriptors: Descriptors {
            cyclic: m % 2 == 0,
            primary_effector: Some(m % 5),
            activity: [0.1, 0.2, 0.3, 0.4, 0.5],
            direction: [0.0, 1.0],
            speed: (m % 7) as f64 * 0.3,
            action: Some(["walk", "punch"][m % 2].into()),
        },
    }
}

fn build(path: &std::path::Path, rows: usize) {
    let mut store = Store::open(path).unwrap();
    // A bulk load: no fsync per transaction (a crash would lose the test's file, nothing else).
    store
        .connection()
        .pragma_update(None, "synchronous", "OFF")
        .unwrap();
    let motions: Vec<MotionRecord> = (0..MOTIONS).map(motion).collect();
    for k in 0..rows {
        let pair = k / STYLES;
        let (b, r) = (&motions[pair % MOTIONS], &motions[pair / MOTIONS]);
        let added = store
            .add(
                &format!("style_{}", k % STYLES),
                b,
                r,
                &small_features(k),
                None,
            )
            .unwrap();
        assert!(!added.existed, "row {k}");
    }
}

/// Builds a library of `rows`, then checks, exports and imports it.
fn round_trip(rows: usize) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let started = Instant::now();
    build(&d.join("big.sqlite"), rows);
    let size = std::fs::metadata(d.join("big.sqlite")).unwrap().len();
    println!(
        "built {rows} rows ({:.0} MB) in {:.1?}",
        size as f64 / 1e6,
        started.elapsed()
    );

    let t = Instant::now();
    let (json, _) = ok(styledb(d).args(["check", "--db", "big.sqlite", "--json"]));
    let report: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(report["features"], rows);
    assert_eq!(report["bad_blobs"].as_array().unwrap().len(), 0);
    assert_eq!(report["bad_checksums"].as_array().unwrap().len(), 0);
    assert_eq!(report["integrity"][0], "ok");
    println!("styledb check: {:.1?}", t.elapsed());

    let t = Instant::now();
    let (out, _) = ok(styledb(d).args(["export", "--db", "big.sqlite", "bundle.sqlite"]));
    assert!(
        out.contains(&format!("exported {rows} feature sets")),
        "{out}"
    );
    // One file: no journal or side files left beside the bundle.
    let names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("bundle") || n.starts_with(".bundle"))
        .collect();
    assert_eq!(names, ["bundle.sqlite"]);
    println!("styledb export: {:.1?}", t.elapsed());

    let t = Instant::now();
    let (out, _) = ok(styledb(d).args(["import", "--db", "copy.sqlite", "bundle.sqlite"]));
    assert!(
        out.contains(&format!("imported {rows} feature sets")) && out.contains("(0 already there)"),
        "{out}"
    );
    println!("styledb import: {:.1?}", t.elapsed());

    // The copy holds every row, and importing again adds none.
    let t = Instant::now();
    let mut copy = Store::open(d.join("copy.sqlite")).unwrap();
    assert_eq!(copy.list(None).unwrap().len(), rows);
    let styles = copy.styles().unwrap();
    assert_eq!(styles.len(), STYLES);
    assert!(
        styles.iter().all(|(_, n)| *n == rows / STYLES),
        "{styles:?}"
    );
    assert_eq!(copy.import(d.join("bundle.sqlite")).unwrap(), (0, rows));
    let last = copy.list(None).unwrap().last().unwrap().id;
    assert_eq!(copy.features(last).unwrap(), small_features(rows - 1));
    println!("list, styles, re-import, decode: {:.1?}", t.elapsed());
}

#[test]
fn a_library_of_10000_rows_checks_exports_and_imports_as_one_file() {
    round_trip(10_000);
}

#[test]
#[ignore = "about a minute on two cores: cargo test --release --test scale -- --ignored"]
fn a_library_of_100000_rows_checks_exports_and_imports_as_one_file() {
    round_trip(100_000);
}
