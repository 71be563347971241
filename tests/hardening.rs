//! Regression tests for issue #13 (hostile and broken input): bundles that run SQL, poisoned
//! libraries, missing checksums, closed or full standard output, quadratic joint handling,
//! unbounded input, terminal injection, mismatched pairs, read-only libraries and smaller
//! ones. Each test names the item it covers; the real binary runs in a temporary folder.

mod common;

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::sync::OnceLock;

use common::{fails, ok, sample, styledb, text};
use proptest::prelude::*;
use rusqlite::Connection;
use styledb::codec::{self, CodecError};
use styledb::features::StyleFeatures;
use styledb::posture::Field;
use styledb::store::Store;

fn bin() -> PathBuf {
    assert_cmd::cargo::cargo_bin("styledb")
}

/// Adds `reference` over the neutral walk as `style` to `lib.sqlite` in `dir`.
fn add(dir: &Path, style: &str, reference: &Path) -> (String, String) {
    ok(styledb(dir)
        .args(["--db", "lib.sqlite", "add", "--style", style, "--base"])
        .arg(sample("walk_neutral.bvh"))
        .arg("--reference")
        .arg(reference))
}

/// Features of the neutral and tired sample walks, extracted once by the binary.
fn tired_features() -> &'static (StyleFeatures, Vec<u8>) {
    static FEATURES: OnceLock<(StyleFeatures, Vec<u8>)> = OnceLock::new();
    FEATURES.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        ok(styledb(dir.path())
            .args(["extract", "-o", "t.sfeat", "--base"])
            .arg(sample("walk_neutral.bvh"))
            .arg("--reference")
            .arg(sample("walk_tired.bvh")));
        let bytes = std::fs::read(dir.path().join("t.sfeat")).unwrap();
        (codec::decode(&bytes).unwrap(), bytes)
    })
}

/// A copy of the tired sample walk with `edit` applied to its lines.
fn edited_walk(dir: &Path, name: &str, edit: impl FnOnce(&mut Vec<String>)) -> PathBuf {
    let mut lines: Vec<String> = std::fs::read_to_string(sample("walk_tired.bvh"))
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect();
    edit(&mut lines);
    let path = dir.join(name);
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    // The same keytimes as the original, from its sidecar.
    std::fs::copy(sample("walk_tired.keys"), path.with_extension("keys")).unwrap();
    path
}

/// Line index of the first frame of motion in `lines`.
fn first_frame(lines: &[String]) -> usize {
    lines
        .iter()
        .position(|l| l.starts_with("Frame Time"))
        .unwrap()
        + 1
}

fn count(db: &Path, table: &str) -> i64 {
    Connection::open(db)
        .unwrap()
        .query_row(&format!("SELECT count(*) FROM {table}"), [], |r| r.get(0))
        .unwrap()
}

/// A library of the tired and happy walks exported as `bundle.sqlite` in `dir`.
fn bundle(dir: &Path) -> PathBuf {
    add(dir, "tired", &sample("walk_tired.bvh"));
    add(dir, "happy", &sample("walk_happy.bvh"));
    ok(styledb(dir).args(["--db", "lib.sqlite", "export", "bundle.sqlite"]));
    dir.join("bundle.sqlite")
}

// --- 2: import runs the bundle's SQL ----------------------------------------------------------

#[test]
fn import_refuses_a_bundle_whose_features_are_a_view() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bundle = bundle(d);
    {
        let conn = Connection::open(&bundle).unwrap();
        conn.execute_batch(
            "ALTER TABLE features RENAME TO real_features;
             CREATE VIEW features AS SELECT id, 'pwned' AS style, base_id, reference_id,
                 codec_version, blob, created_at, notes, tags, cyclic, action, speed,
                 direction_x, direction_z, primary_effector, checksum FROM real_features;",
        )
        .unwrap();
    }
    let (_, err) = fails(styledb(d).args(["--db", "fresh.sqlite", "import", "bundle.sqlite"]));
    assert!(err.contains("not a plain styledb library"), "{err}");
    assert!(err.contains("view"), "{err}");
    assert_eq!(count(&d.join("fresh.sqlite"), "features"), 0);
}

#[test]
fn import_refuses_triggers_and_oversized_blobs_without_reading_them() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bundle = bundle(d);
    let trigger = d.join("trigger.sqlite");
    std::fs::copy(&bundle, &trigger).unwrap();
    Connection::open(&trigger)
        .unwrap()
        .execute_batch("CREATE TRIGGER t AFTER INSERT ON motions BEGIN DELETE FROM features; END;")
        .unwrap();
    let (_, err) = fails(styledb(d).args(["--db", "fresh.sqlite", "import", "trigger.sqlite"]));
    assert!(err.contains("trigger"), "{err}");

    // A blob just over the cap (the 40 rows of zeroblob(1e8) imported with exit 0).
    let big = d.join("big.sqlite");
    std::fs::copy(&bundle, &big).unwrap();
    Connection::open(&big)
        .unwrap()
        .execute(
            "UPDATE features SET blob = zeroblob(?1) WHERE id = 1",
            [styledb::store::MAX_BLOB_BYTES + 1],
        )
        .unwrap();
    let (_, err) = fails(styledb(d).args(["--db", "fresh.sqlite", "import", "big.sqlite"]));
    assert!(err.contains("more than the"), "{err}");
    assert_eq!(count(&d.join("fresh.sqlite"), "features"), 0);
}

#[test]
fn import_decodes_every_blob_and_imports_nothing_from_a_bad_bundle() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bundle = bundle(d);
    // Random bytes with the right magic in the second row: the first is sound, yet nothing
    // may be imported.
    Connection::open(&bundle)
        .unwrap()
        .execute(
            "UPDATE features SET blob = x'5346454154020123456789abcdef' WHERE id = 2",
            [],
        )
        .unwrap();
    let (_, err) = fails(styledb(d).args(["--db", "fresh.sqlite", "import", "bundle.sqlite"]));
    assert!(err.contains("feature set 2"), "{err}");
    assert_eq!(count(&d.join("fresh.sqlite"), "features"), 0);
    assert_eq!(count(&d.join("fresh.sqlite"), "motions"), 0);
}

#[test]
fn import_refuses_dangling_references_and_unprintable_styles() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bundle = bundle(d);
    let dangling = d.join("dangling.sqlite");
    std::fs::copy(&bundle, &dangling).unwrap();
    Connection::open(&dangling)
        .unwrap()
        .execute_batch("PRAGMA foreign_keys = OFF; UPDATE features SET base_id = 99;")
        .unwrap();
    let (out, err) = fails(styledb(d).args(["--db", "fresh.sqlite", "import", "dangling.sqlite"]));
    assert!(err.contains("motion 99 which the bundle lacks"), "{err}");
    assert!(!out.contains("imported 0"), "{out}");

    // A style name that would fake a row of `list`, checksum and all made to match: refused
    // by its name.
    let mut store = Store::open(d.join("evil.sqlite")).unwrap();
    store.import(&bundle).unwrap();
    drop(store);
    Connection::open(d.join("evil.sqlite"))
        .unwrap()
        .execute("UPDATE features SET style = 'a\n   99  fake'", [])
        .unwrap();
    // Checksums recomputed as a forger would: back to schema 1, upgraded again.
    Connection::open(d.join("evil.sqlite"))
        .unwrap()
        .execute_batch(
            "ALTER TABLE features DROP COLUMN checksum; ALTER TABLE motions DROP COLUMN checksum;
             PRAGMA user_version = 1;",
        )
        .unwrap();
    drop(Store::open(d.join("evil.sqlite")).unwrap());
    ok(styledb(d).args(["--db", "evil.sqlite", "export", "evil-bundle.sqlite"]));
    let (_, err) = fails(styledb(d).args(["--db", "fresh.sqlite", "import", "evil-bundle.sqlite"]));
    assert!(err.contains("control character"), "{err}");
    assert!(
        !err.contains('\n') || err.trim_end().lines().count() == 1,
        "{err}"
    );
}

// --- 3: poisoned library -------------------------------------------------------------------------

#[test]
fn add_refuses_a_motion_whose_numbers_overflow_and_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A root position of 1e308 in the keyed range: NaN descriptors, which SQLite would store
    // as NULL (the "Query returned no rows").
    let poisoned = edited_walk(d, "poisoned.bvh", |lines| {
        let f = first_frame(lines) + 60;
        let mut values: Vec<String> = lines[f].split(' ').map(str::to_string).collect();
        values[0] = "1e308".into();
        lines[f] = values.join(" ");
    });
    let (_, err) = fails(
        styledb(d)
            .args(["--db", "lib.sqlite", "add", "--style", "x", "--base"])
            .arg(&poisoned)
            .arg("--reference")
            .arg(sample("walk_tired.bvh")),
    );
    assert!(err.contains("poisoned.bvh: "), "{err}");
    assert!(err.contains("NaN") || err.contains("inf"), "{err}");
    assert!(!err.contains("Query returned no rows"), "{err}");
    assert_eq!(count(&d.join("lib.sqlite"), "features"), 0);
}

#[test]
fn features_with_unusable_numbers_are_neither_stored_nor_written() {
    let dir = tempfile::tempdir().unwrap();
    let (f, _) = tired_features();
    let mut bad = f.clone();
    bad.key_deltas[1][12] = f64::INFINITY;
    let err = codec::validate(&bad).unwrap_err();
    assert!(err.contains("key delta 1, posture value 12"), "{err}");
    let path = dir.path().join("bad.sfeat");
    assert!(codec::write_file(&bad, &path).is_err());
    assert!(!path.exists());
    let mut huge = f.clone();
    huge.trajectory_deltas[0][[3, 4]] = 1e300;
    assert!(
        codec::validate(&huge)
            .unwrap_err()
            .contains("segment 0, sample 3, posture value 4")
    );
}

#[test]
fn extract_writes_no_feature_file_that_apply_would_refuse() {
    // A frame time of 5e-324: finite and positive, so the reader takes it, but every rate
    // and velocity computed from it overflows.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let tiny = edited_walk(d, "tiny_frame_time.bvh", |lines| {
        let at = first_frame(lines) - 1;
        lines[at] = "Frame Time: 5e-324".into();
    });
    let (_, err) = fails(
        styledb(d)
            .args(["extract", "-o", "x.sfeat", "--base"])
            .arg(sample("walk_neutral.bvh"))
            .arg("--reference")
            .arg(&tiny),
    );
    assert!(err.contains("tiny_frame_time.bvh"), "{err}");
    assert!(err.contains("is NaN") || err.contains("is inf"), "{err}");
    assert!(!d.join("x.sfeat").exists());
    let (_, err) = fails(
        styledb(d)
            .args(["--db", "lib.sqlite", "add", "--style", "x", "--base"])
            .arg(sample("walk_neutral.bvh"))
            .arg("--reference")
            .arg(&tiny),
    );
    assert!(
        err.contains("tiny_frame_time.bvh: the frame rate is inf"),
        "{err}"
    );
}

// --- 4: checksums ------------------------------------------------------------------------------

#[test]
fn feature_files_carry_a_checksum_and_version_1_files_still_read() {
    let (f, bytes) = tired_features();
    assert_eq!(bytes[5], 9);
    assert_eq!(codec::FORMAT_VERSION, 9);
    assert!(f.statistics.is_some());
    assert!(f.wrists.is_some());
    // Wrist bends that are not angles within half a turn are refused.
    for bad in [f64::NAN, -0.1, 3.2] {
        let mut g = f.clone();
        if let Some(w) = &mut g.wrists {
            w.reference[1] = bad;
        }
        assert!(codec::validate(&g).is_err(), "{bad}");
    }
    assert!(f.rest.is_some());
    assert!(f.base_descriptors.as_ref().is_some_and(|d| d.cyclic));
    // The samples' rig has clavicles, and the tired walk moves its shoulders.
    let shoulders = [Field::LeftShoulderPosition, Field::RightShoulderPosition];
    assert!(
        f.key_deltas.iter().any(|d| shoulders
            .iter()
            .any(|e| d[e.range()].iter().any(|v| *v != 0.0))),
        "no shoulder delta"
    );
    // Descriptors that are not numbers, or name an effector that does not exist, are
    // refused, as is a label.
    let broken = |edit: fn(&mut styledb::descriptors::Descriptors)| {
        let mut g = f.clone();
        edit(g.base_descriptors.as_mut().unwrap());
        codec::validate(&g).is_err()
    };
    assert!(broken(|d| d.speed = f64::NAN));
    assert!(broken(|d| d.speed = -1.0));
    assert!(broken(|d| d.direction = [2.0, 0.0]));
    assert!(broken(|d| d.direction = [1.0, 1.0]));
    assert!(!broken(|d| d.direction = [0.6, -0.8]));
    assert!(!broken(|d| d.direction = [0.0, 0.0]));
    assert!(broken(|d| d.activity[3] = f64::INFINITY));
    assert!(broken(|d| d.primary_effector = Some(5)));
    // Extraction writes no label: any label, printable or not, is not from this format.
    assert!(broken(|d| d.action = Some("walk".into())));
    assert!(broken(|d| d.action = Some("walk\u{202e}".into())));
    // `f` with the fields `gone` as an older format reads them: zero deltas, zero (alike)
    // statistics.
    let without = |f: &StyleFeatures, gone: &[Field]| {
        let mut f = f.clone();
        for d in &mut f.key_deltas {
            gone.iter().for_each(|e| d[e.range()].fill(0.0));
        }
        for q in &mut f.trajectory_deltas {
            for e in gone {
                q.slice_mut(ndarray::s![.., e.range()]).fill(0.0);
            }
        }
        if let Some((base, reference)) = &mut f.statistics {
            for st in [base, reference] {
                for e in gone {
                    st.mean[e.range()].fill(0.0);
                    st.spread[e.range()].fill(0.0);
                }
            }
        }
        f
    };
    // A version 7 file whose postures already have today's 54 numbers is not one: refused,
    // not read unwidened.
    let mut relabelled = codec::encode_as(f, 8).unwrap();
    relabelled[5] = 7;
    let body = relabelled.len() - codec::CHECKSUM_LEN;
    let digest = <sha2::Sha256 as sha2::Digest>::digest(&relabelled[..body]);
    relabelled[body..].copy_from_slice(&digest);
    let err = codec::decode(&relabelled).unwrap_err().to_string();
    assert!(
        err.contains("54 numbers in a format whose postures have 48"),
        "{err}"
    );
    // Version 8 has no wrists' bends: it reads without, and its wrists apply unbounded.
    let without_wrists = StyleFeatures {
        wrists: None,
        ..f.clone()
    };
    let old = codec::encode_as(f, 8).unwrap();
    assert_eq!(old[5], 8);
    assert_eq!(codec::decode(&old).unwrap(), without_wrists, "version 8");
    // Version 7 has no shoulder places either: it reads with shoulders the style does not
    // move; version 6 also without the descriptors of the base.
    let without_shoulders = without(&without_wrists, &shoulders);
    let old = codec::encode_as(f, 7).unwrap();
    assert_eq!(old[5], 7);
    assert_eq!(codec::decode(&old).unwrap(), without_shoulders, "version 7");
    let without_descriptors = StyleFeatures {
        base_descriptors: None,
        ..without_shoulders
    };
    let old = codec::encode_as(f, 6).unwrap();
    assert_eq!(old[5], 6);
    assert_eq!(
        codec::decode(&old).unwrap(),
        without_descriptors,
        "version 6"
    );
    // Versions 4 and 5 have no head place: they read with a head the style does not move,
    // and without the rest layout (which version 4 never had), so that the head's missing
    // statistics anchor nothing.
    let without_head = StyleFeatures {
        rest: None,
        ..without(&without_descriptors, &[Field::HeadPosition])
    };
    for version in [4, 5] {
        let old = codec::encode_as(f, version).unwrap();
        assert_eq!(old[5], version);
        assert_eq!(
            codec::decode(&old).unwrap(),
            without_head,
            "version {version}"
        );
    }
    // A rest layout that is not made of unit vectors is refused.
    let mut bent = f.clone();
    if let Some(r) = &mut bent.rest {
        r.trunk *= 2.0;
    }
    assert!(codec::validate(&bent).is_err());
    // Versions 1 to 3 have no elbows either: they read with elbows that the style does not
    // change.
    let no_elbows = without(
        &without_head,
        &[Field::LeftElbowPosition, Field::RightElbowPosition],
    );
    let old = codec::encode_as(f, 3).unwrap();
    assert_eq!(old[5], 3);
    assert_eq!(codec::decode(&old).unwrap(), no_elbows, "version 3");
    // Versions 1 (no checksum) and 2 (checksum) have no statistics either: they read without.
    let without = StyleFeatures {
        statistics: None,
        ..no_elbows
    };
    for version in [1, 2] {
        let old = codec::encode_as(f, version).unwrap();
        assert_eq!(old[5], version);
        assert_eq!(codec::decode(&old).unwrap(), without, "version {version}");
    }
    let v1 = codec::encode_as(f, 1).unwrap();
    let v2 = codec::encode_as(f, 2).unwrap();
    assert_eq!(
        v1[6..],
        v2[6..v2.len() - codec::CHECKSUM_LEN],
        "2 is 1 closed by a checksum"
    );
    assert!(codec::encode_as(f, 10).is_none());
    let mut flipped = bytes.clone();
    let middle = flipped.len() / 2;
    flipped[middle] ^= 0x01;
    assert!(matches!(codec::decode(&flipped), Err(CodecError::Checksum)));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// The experiment: of 300 one-bit flips, 161 silently changed the output.
    #[test]
    fn any_single_flipped_bit_in_a_feature_blob_is_detected(bit in 0usize..1 << 40) {
        let (_, bytes) = tired_features();
        let bit = bit % (bytes.len() * 8);
        let mut b = bytes.clone();
        b[bit / 8] ^= 1 << (bit % 8);
        prop_assert!(codec::decode(&b).is_err(), "bit {bit} flipped went unnoticed");
    }
}

#[test]
fn a_changed_value_or_byte_in_the_library_fails_check() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    add(d, "tired", &sample("walk_tired.bvh"));
    add(d, "happy", &sample("walk_happy.bvh"));
    ok(styledb(d).args(["--db", "lib.sqlite", "check"]));
    // A changed descriptor (not in any blob): only the row checksum sees it.
    Connection::open(d.join("lib.sqlite"))
        .unwrap()
        .execute("UPDATE features SET speed = speed * 1.5 WHERE id = 1", [])
        .unwrap();
    let (out, _) = fails(styledb(d).args(["--db", "lib.sqlite", "check"]));
    assert!(out.contains("features row 1"), "{out}");
    let (_, err) = fails(
        styledb(d)
            .args([
                "--db",
                "lib.sqlite",
                "query",
                "--style",
                "tired",
                "-o",
                "o.bvh",
            ])
            .arg(sample("walk_neutral.bvh")),
    );
    assert!(err.contains("feature 1 is corrupt"), "{err}");

    // A byte flipped in the file itself, inside the second blob.
    let db = d.join("lib.sqlite");
    let stored: Vec<u8> = Connection::open(&db)
        .unwrap()
        .query_row("SELECT blob FROM features WHERE id = 2", [], |r| r.get(0))
        .unwrap();
    let mut file = std::fs::read(&db).unwrap();
    let needle = &stored[..64];
    let at = file
        .windows(needle.len())
        .position(|w| w == needle)
        .expect("the blob's first bytes are in the file");
    file[at + 40] ^= 0x10;
    std::fs::write(&db, file).unwrap();
    let (out, _) = fails(styledb(d).args(["--db", "lib.sqlite", "check"]));
    assert!(
        out.contains("feature set 2: ") || out.contains("features row 2"),
        "{out}"
    );
}

#[test]
fn a_schema_1_library_is_upgraded_with_checksums() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    add(d, "tired", &sample("walk_tired.bvh"));
    // Back to what schema 1 had: no checksum columns.
    Connection::open(d.join("lib.sqlite"))
        .unwrap()
        .execute_batch(
            "ALTER TABLE features DROP COLUMN checksum; ALTER TABLE motions DROP COLUMN checksum;
             PRAGMA user_version = 1;",
        )
        .unwrap();
    let (out, _) = ok(styledb(d).args(["--db", "lib.sqlite", "check"]));
    assert!(out.contains("schema version 2"), "{out}");
    assert!(out.contains("0 rows changed"), "{out}");
}

// --- 5: closed or full standard output ----------------------------------------------------------

/// A file of `n` sibling joints under one root (a long `info`).
fn siblings(dir: &Path, n: usize) -> PathBuf {
    let mut t = String::from(
        "HIERARCHY\nROOT hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition \
         Zrotation Xrotation Yrotation\n",
    );
    for i in 0..n {
        t.push_str(&format!(
            " JOINT j{i}\n {{\n  OFFSET 0 1 0\n  CHANNELS 0\n }}\n"
        ));
    }
    t.push_str("}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n0 90 0 0 0 0\n1 90 0 0 0 0\n");
    let path = dir.join(format!("siblings_{n}.bvh"));
    std::fs::write(&path, t).unwrap();
    path
}

#[test]
fn a_closed_pipe_ends_quietly_and_a_full_disk_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    add(d, "tired", &sample("walk_tired.bvh"));
    // More output than a pipe holds, so that the write after the reader left must fail.
    let long = siblings(d, 3000);
    let cases = d.join("cases.tsv");
    std::fs::write(
        &cases,
        format!(
            "case\tstyle\tbase\treference\tinput\ttruth\ntired-run\ttired\t{}\t{}\t{}\t-\n",
            sample("walk_neutral.bvh").display(),
            sample("walk_tired.bvh").display(),
            sample("run_neutral.bvh").display()
        ),
    )
    .unwrap();
    for args in [
        vec!["info".to_string(), long.display().to_string()],
        vec!["--db".into(), "lib.sqlite".into(), "list".into()],
        vec!["eval".into(), cases.display().to_string()],
        vec!["demo".into(), "--out".into(), "demo".into()],
    ] {
        let mut child = std::process::Command::new(bin())
            .args(&args)
            .current_dir(d)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
        assert!(
            !err.contains("panicked") && !err.contains("Broken pipe"),
            "{err}"
        );

        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = std::process::Command::new(bin())
            .args(&args)
            .current_dir(d)
            .stdout(full)
            .output()
            .unwrap();
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("writing to standard output"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

// --- 6: joint counts and depth -------------------------------------------------------------------

#[test]
fn info_on_a_10000_deep_hierarchy_prints_a_bounded_tree() {
    let dir = tempfile::tempdir().unwrap();
    let mut t = String::from(
        "HIERARCHY\nROOT hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n",
    );
    let n = 10_000;
    for i in 0..n {
        t.push_str(&format!("JOINT j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 0\n"));
    }
    t.push_str(&"}\n".repeat(n + 1));
    t.push_str("MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n");
    std::fs::write(dir.path().join("deep.bvh"), t).unwrap();
    let (out, _) = ok(styledb(dir.path()).args(["info", "deep.bvh"]));
    // 100 MB before: two spaces of indentation per level.
    assert!(out.len() < 2_000_000, "{} bytes", out.len());
    assert!(
        out.contains("[depth 9999] j9998"),
        "deepest joints say their depth"
    );
}

#[test]
fn skeleton_children_and_names_agree_with_a_scan_of_the_parents() {
    // `children` and `find` are now indexed (they were scans, which made roles, `info` and
    // `apply` quadratic in the joint count); they must still give what a scan gives.
    let dir = tempfile::tempdir().unwrap();
    let m = styledb::read_motion(siblings(dir.path(), 500)).unwrap();
    let s = &m.skeleton;
    let mut visits = 0;
    for j in 0..s.joint_count() {
        let scanned: Vec<usize> = (0..s.joint_count())
            .filter(|&c| s.parents()[c] == Some(j))
            .collect();
        let children: Vec<usize> = s.children(j).collect();
        visits += children.len();
        assert_eq!(children, scanned);
        assert_eq!(s.find(&s.names()[j]), Some(j));
    }
    // Every joint but the root is visited once as a child: linear work over the tree.
    assert_eq!(visits, s.joint_count() - 1);
    assert_eq!(s.find("nope"), None);
}

// --- 7: input size ---------------------------------------------------------------------------------

#[test]
fn devices_and_files_over_the_limit_are_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (_, err) = fails(styledb(d).args(["info", "/dev/zero"]));
    assert!(err.contains("/dev/zero: not a regular file"), "{err}");
    let (_, err) = fails(
        styledb(d)
            .args(["apply", "--feature", "/dev/zero", "-o", "o.bvh"])
            .arg(sample("walk_neutral.bvh")),
    );
    assert!(err.contains("not a regular file"), "{err}");
    let (_, err) = fails(
        styledb(d)
            .args([
                "--db",
                "lib.sqlite",
                "add",
                "--style",
                "x",
                "--base",
                "/dev/zero",
                "--reference",
            ])
            .arg(sample("walk_tired.bvh")),
    );
    assert!(err.contains("not a regular file"), "{err}");
    let (_, err) = fails(styledb(d).args(["--db", "lib.sqlite", "add", "--batch", "/dev/zero"]));
    assert!(err.contains("/dev/zero: not a regular file"), "{err}");
    // A sparse file one byte over the limit: refused by its size, without reading it.
    let big = d.join("big.bvh");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(styledb::bvh::MAX_FILE_BYTES + 1)
        .unwrap();
    let (_, err) = fails(styledb(d).args(["info", "big.bvh"]));
    assert!(err.contains("more than the 536870912 bytes"), "{err}");
}

// --- 8: terminal injection --------------------------------------------------------------------------

#[test]
fn style_names_with_control_characters_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for style in ["a\n   99  fake", "x\u{1b}[2J", "   "] {
        let (_, err) = fails(
            styledb(d)
                .args(["--db", "lib.sqlite", "add", "--style", style, "--base"])
                .arg(sample("walk_neutral.bvh"))
                .arg("--reference")
                .arg(sample("walk_tired.bvh")),
        );
        assert!(!err.contains('\u{1b}'), "{err:?}");
        assert_eq!(
            err.trim_end()
                .lines()
                .last()
                .map(|l| l.starts_with("error: ")),
            Some(true),
            "{err:?}"
        );
    }
    assert!(!d.join("lib.sqlite").exists() || count(&d.join("lib.sqlite"), "features") == 0);
}

#[test]
fn joint_and_file_names_are_escaped_on_output_and_nul_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let evil = edited_walk(d, "evil\u{1b}[31m\nname.bvh", |_| {});
    let (out, _) = ok(styledb(d).arg("info").arg(&evil));
    assert!(!out.contains('\u{1b}'), "{out:?}");
    assert!(out.contains("evil\\u{1b}[31m\\nname.bvh\n"), "{out}");
    // A joint name with an escape sequence: refused where it is, and the error (which
    // quotes it) is escaped too.
    let osc = edited_walk(d, "osc.bvh", |lines| {
        lines[1] = "ROOT Hips\u{1b}]0;owned\u{7}".into();
    });
    let (out, err) = fails(styledb(d).arg("info").arg(&osc));
    assert!(
        !out.contains('\u{1b}') && !err.contains('\u{1b}'),
        "{err:?}"
    );
    assert!(
        err.contains("osc.bvh:2:1: expected a joint name without control characters"),
        "{err}"
    );
    let nul = edited_walk(d, "nul.bvh", |lines| lines[1] = "ROOT Hi\0ps".into());
    let (_, err) = fails(styledb(d).arg("info").arg(&nul));
    assert!(
        err.contains("nul.bvh:2:1: expected a joint name without NUL"),
        "{err}"
    );
    assert!(!err.contains('\0'), "{err:?}");
}

// --- 9: mismatched pairs -----------------------------------------------------------------------------

#[test]
fn a_pair_on_different_skeletons_is_refused_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let renamed = edited_walk(d, "renamed.bvh", |lines| {
        let at = lines
            .iter()
            .position(|l| l.trim() == "JOINT Spine")
            .unwrap();
        lines[at] = lines[at].replace("Spine", "LowerBack");
    });
    let (_, err) = fails(
        styledb(d)
            .args(["--db", "lib.sqlite", "add", "--style", "x", "--base"])
            .arg(sample("walk_neutral.bvh"))
            .arg("--reference")
            .arg(&renamed),
    );
    assert!(
        err.contains("joint 1 is 'Spine' in the base and 'LowerBack' in the reference"),
        "{err}"
    );
    assert!(err.contains("--allow-different-skeletons"), "{err}");
    // Proportions: a shin twice as long.
    let long_shin = edited_walk(d, "long_shin.bvh", |lines| {
        let at = lines
            .iter()
            .position(|l| l.trim().starts_with("JOINT LeftLeg"))
            .unwrap();
        let offset = lines[at + 2].clone();
        let scaled: Vec<String> = offset
            .split_whitespace()
            .map(|v| {
                v.parse::<f64>()
                    .map_or(v.to_string(), |x| (2.0 * x).to_string())
            })
            .collect();
        lines[at + 2] = scaled.join(" ");
    });
    let (_, err) = fails(
        styledb(d)
            .args(["extract", "-o", "x.sfeat", "--base"])
            .arg(sample("walk_neutral.bvh"))
            .arg("--reference")
            .arg(&long_shin),
    );
    assert!(err.contains("bone 'LeftLeg'"), "{err}");
    assert!(!d.join("x.sfeat").exists());
    ok(styledb(d)
        .args([
            "extract",
            "--allow-different-skeletons",
            "-o",
            "x.sfeat",
            "--base",
        ])
        .arg(sample("walk_neutral.bvh"))
        .arg("--reference")
        .arg(&long_shin));
}

#[test]
fn the_bandai_and_xia_skeletons_do_not_pair() {
    let Some(shared) = common_shared("the_bandai_and_xia_skeletons_do_not_pair") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let (_, err) = fails(
        styledb(dir.path())
            .args(["--db", "lib.sqlite", "add", "--style", "m", "--base"])
            .arg(shared.join("bandai-namco-1/dataset-1_walk_normal_001.bvh"))
            .arg("--reference")
            .arg(shared.join("xia/sexy_01_000.bvh")),
    );
    assert!(
        err.contains("the base has 22 joints and the reference 31"),
        "{err}"
    );
}

fn common_shared(test: &str) -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("NOTE: {test}: ../shared/data is missing; this test checked nothing");
        None
    }
}

// --- 10: read-only libraries --------------------------------------------------------------------------

#[test]
fn reading_commands_work_in_a_folder_nobody_can_write() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ro = d.join("ro");
    std::fs::create_dir(&ro).unwrap();
    add(&ro, "tired", &sample("walk_tired.bvh"));
    std::fs::set_permissions(d, std::fs::Permissions::from_mode(0o755)).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    // Root writes anywhere: run as nobody then.
    let root = unsafe_is_root();
    let run = |args: &[&str]| {
        let mut cmd = if root {
            let mut c = std::process::Command::new("setpriv");
            c.args(["--reuid=65534", "--regid=65534", "--clear-groups"])
                .arg(bin());
            c
        } else {
            std::process::Command::new(bin())
        };
        cmd.args(args).current_dir(&ro).env_remove("STYLEDB_DB");
        cmd.output().unwrap()
    };
    let probe = run(&["--version"]);
    if !probe.status.success() {
        eprintln!(
            "NOTE: reading_commands_work_in_a_folder_nobody_can_write: cannot run as another user ({}); checked nothing",
            text(&probe.stderr)
        );
        return;
    }
    let out_dir = d.join("out");
    std::fs::create_dir(&out_dir).unwrap();
    std::fs::set_permissions(&out_dir, std::fs::Permissions::from_mode(0o777)).unwrap();
    let output = out_dir.join("q.bvh");
    for args in [
        vec!["--db", "lib.sqlite", "list"],
        vec!["--db", "lib.sqlite", "styles"],
        vec!["--db", "lib.sqlite", "show", "1"],
    ] {
        let out = run(&args);
        assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
    }
    let walk = sample("walk_neutral.bvh");
    let out = run(&[
        "--db",
        "lib.sqlite",
        "query",
        "--style",
        "tired",
        "-o",
        output.to_str().unwrap(),
        walk.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "query: {}", text(&out.stderr));
    assert!(output.exists());
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
}

fn unsafe_is_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("Uid:"))
                .map(|l| l.split_whitespace().nth(1) == Some("0"))
        })
        .unwrap_or(false)
}

// --- 11: smaller ones ------------------------------------------------------------------------------------

#[test]
fn another_programs_motions_table_is_refused_at_once_and_briefly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    Connection::open(d.join("other.sqlite"))
        .unwrap()
        .execute_batch("CREATE TABLE motions (x); INSERT INTO motions VALUES (1);")
        .unwrap();
    let (_, err) = fails(styledb(d).args(["--db", "other.sqlite", "init"]));
    assert!(err.contains("not a styledb library"), "{err}");
    assert!(err.len() < 400, "{} bytes: {err}", err.len());
}

#[test]
fn a_failed_export_leaves_no_bundle_and_a_retry_works() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    add(d, "tired", &sample("walk_tired.bvh"));
    add(d, "happy", &sample("walk_happy.bvh"));
    // Files may grow to 16 KiB only: the export dies or fails part-way.
    let status = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -f 32; exec '{}' --db lib.sqlite export bundle.sqlite",
            bin().display()
        ))
        .current_dir(d)
        .status()
        .unwrap();
    assert!(!status.success());
    assert!(!d.join("bundle.sqlite").exists());
    ok(styledb(d).args(["--db", "lib.sqlite", "export", "bundle.sqlite"]));
    assert!(d.join("bundle.sqlite").exists());
}

#[test]
fn a_byte_order_mark_is_skipped_and_utf16_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let text = std::fs::read_to_string(sample("walk_neutral.bvh")).unwrap();
    let mut bom = b"\xEF\xBB\xBF".to_vec();
    bom.extend_from_slice(text.as_bytes());
    std::fs::write(d.join("bom.bvh"), bom).unwrap();
    let (out, _) = ok(styledb(d).args(["info", "bom.bvh"]));
    assert!(out.contains("frames      100"), "{out}");
    let mut utf16 = vec![0xFF, 0xFE];
    for u in text.encode_utf16() {
        utf16.extend_from_slice(&u.to_le_bytes());
    }
    std::fs::write(d.join("utf16.bvh"), utf16).unwrap();
    let (_, err) = fails(styledb(d).args(["info", "utf16.bvh"]));
    assert!(err.contains("UTF-16"), "{err}");
    assert!(!err.contains('\0'), "{err:?}");
}

/// A file streamed through `BvhReader` reads as the same file held in memory, byte-order
/// mark and UTF-16 included. (The streaming reader took the mark for part of the first word:
/// "expected HIERARCHY, found '\u{feff}HIERARCHY'", where `from_bytes` read the file; the
/// property test of the two readers found it.)
#[test]
fn a_streamed_file_with_a_byte_order_mark_or_in_utf16_reads_as_in_memory() {
    use std::io::BufReader;
    use styledb::bvh::{self, BvhReader};
    let text = std::fs::read_to_string(sample("walk_neutral.bvh")).unwrap();
    let mut bom = b"\xEF\xBB\xBF".to_vec();
    bom.extend_from_slice(text.as_bytes());
    let mut utf16 = vec![0xFF, 0xFE];
    for u in text.encode_utf16() {
        utf16.extend_from_slice(&u.to_le_bytes());
    }
    let plain = bvh::from_bytes(text.as_bytes(), "walk.bvh").unwrap();
    for capacity in [2, 8, 4096] {
        let streamed = |bytes: &[u8]| {
            BvhReader::new(BufReader::with_capacity(capacity, bytes), "walk.bvh").read_all()
        };
        assert_eq!(streamed(&bom).unwrap(), plain, "capacity {capacity}");
        assert_eq!(bvh::from_bytes(&bom, "walk.bvh").unwrap(), plain);
        let (a, b) = (
            streamed(&utf16).unwrap_err().to_string(),
            bvh::from_bytes(&utf16, "walk.bvh").unwrap_err().to_string(),
        );
        assert_eq!(a, b, "capacity {capacity}");
        assert!(a.contains("UTF-16"), "{a}");
    }
}

#[test]
fn an_unknown_style_in_a_large_library_gives_a_short_error_with_a_suggestion() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    add(d, "tired", &sample("walk_tired.bvh"));
    Connection::open(d.join("lib.sqlite"))
        .unwrap()
        .execute_batch(
            "WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < 2000)
             INSERT INTO features (style, base_id, reference_id, codec_version, blob, cyclic,
                 speed, direction_x, direction_z)
             SELECT 'style_' || i, base_id, reference_id, codec_version, blob, cyclic, speed,
                 direction_x, direction_z FROM features, n WHERE features.id = 1;",
        )
        .unwrap();
    let (_, err) = fails(
        styledb(d)
            .args([
                "--db",
                "lib.sqlite",
                "query",
                "--style",
                "tird",
                "-o",
                "o.bvh",
            ])
            .arg(sample("walk_neutral.bvh")),
    );
    assert!(err.contains("did you mean 'tired'?"), "{err}");
    assert!(err.contains("1981 more"), "{err}");
    assert!(err.len() < 2000, "{} bytes", err.len());
}

#[test]
fn an_anchor_weight_outside_zero_to_one_is_refused_and_zero_is_the_change_alone() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("t.sfeat"), &tired_features().1).unwrap();
    let apply = |anchor: &str, out: &str| {
        let mut c = styledb(d);
        c.args(["apply", "--feature", "t.sfeat", "-o", out])
            .arg(format!("--anchor={anchor}"))
            .arg(sample("run_neutral.bvh"));
        c
    };
    for anchor in ["1.5", "-0.1", "nan", "half"] {
        let (_, err) = fails(&mut apply(anchor, "o.bvh"));
        assert!(
            err.contains("0 (the style's change alone) to 1") || err.contains("not a number"),
            "{err}"
        );
    }
    assert!(!d.join("o.bvh").exists());
    ok(&mut apply("0", "none.bvh"));
    ok(&mut apply("1", "all.bvh"));
    ok(styledb(d)
        .args(["apply", "--feature", "t.sfeat", "-o", "default.bvh"])
        .arg(sample("run_neutral.bvh")));
    // The tired walk onto the run: anchoring moves the run's mean posture, so the outputs
    // differ, and the default is neither end.
    let read = |name: &str| std::fs::read_to_string(d.join(name)).unwrap();
    let (none, all, default) = (read("none.bvh"), read("all.bvh"), read("default.bvh"));
    assert_ne!(none, default);
    assert_ne!(all, default);
}

#[test]
fn a_scale_outside_the_documented_range_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("t.sfeat"), &tired_features().1).unwrap();
    for scale in ["1e308", "3.5", "-2.5", "nan"] {
        let (_, err) = fails(
            styledb(d)
                .args([
                    "apply",
                    "--feature",
                    "t.sfeat",
                    "-o",
                    "o.bvh",
                    "--scale",
                    scale,
                ])
                .arg(sample("walk_neutral.bvh")),
        );
        assert!(
            err.contains("-2 to 3") || err.contains("not a number"),
            "{err}"
        );
    }
    assert!(!d.join("o.bvh").exists());
    ok(styledb(d)
        .args([
            "apply",
            "--feature",
            "t.sfeat",
            "-o",
            "o.bvh",
            "--scale",
            "-2",
        ])
        .arg(sample("walk_neutral.bvh")));
}

#[test]
fn a_rerun_batch_skips_stored_pairs_before_extracting() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let manifest = d.join("m.tsv");
    let mut t = String::from("style\tbase\treference\n");
    for (style, reference) in [("tired", "walk_tired.bvh"), ("happy", "walk_happy.bvh")] {
        t.push_str(&format!(
            "{style}\t{}\t{}\n",
            sample("walk_neutral.bvh").display(),
            sample(reference).display()
        ));
    }
    std::fs::write(&manifest, t).unwrap();
    ok(styledb(d).args(["--db", "lib.sqlite", "add", "--json", "--batch", "m.tsv"]));
    let (out, err) =
        ok(styledb(d).args(["--db", "lib.sqlite", "add", "--json", "--batch", "m.tsv"]));
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    for row in report.as_array().unwrap() {
        assert_eq!(row["existed"], true, "{row}");
        assert_eq!(row["extracted"], false, "{row}");
    }
    assert!(
        err.contains("0 added, 2 already there, 0 failed, of 2 rows"),
        "{err}"
    );
}

/// Item 7 for the small files: a sidecar or rig file that is huge or not a regular file is
/// refused with a message, not read into memory.
#[test]
fn oversized_sidecars_and_rig_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let walk = dir.path().join("walk.bvh");
    std::fs::copy(sample("walk_neutral.bvh"), &walk).unwrap();
    let big = "0 ".repeat((styledb::body::sidecar::MAX_SMALL_FILE_BYTES as usize) / 2 + 10);
    std::fs::write(dir.path().join("walk.keys"), &big).unwrap();
    let err = styledb::keytimes::read_sidecar(&walk)
        .unwrap_err()
        .to_string();
    assert!(err.contains("larger than"), "{err}");
    std::fs::write(dir.path().join("rig.toml"), &big).unwrap();
    let err = styledb::roles::RigFile::read(dir.path().join("rig.toml"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("larger than"), "{err}");
    let err = styledb::roles::RigFile::read("/dev/zero")
        .unwrap_err()
        .to_string();
    assert!(err.contains("not a regular file"), "{err}");
}
