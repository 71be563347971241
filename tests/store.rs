//! The style library: the `Store` API and the real `styledb` binary on libraries in temporary
//! directories — schema versions, the add/list/show/remove round trip, batches with bad rows,
//! a batch killed with SIGKILL, two writers at once, corrupt blobs, queries, export/import
//! and the real motion capture library.

mod common;

use common::{fails, ok, sample, styledb, text};
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use assert_cmd::Command;
use rusqlite::{Connection, OpenFlags};
use styledb::body::analysis::AnalysedMotion;
use styledb::features::{StyleFeatures, extract};
use styledb::store::{self, MotionRecord, Store, StoreError, known_schema_version};

/// A motion as `styledb add` records it (automatic keytimes), with its analysis.
fn record(path: &Path, action: Option<&str>) -> (MotionRecord, AnalysedMotion) {
    let bytes = std::fs::read(path).unwrap();
    let m = styledb::read_motion(path).unwrap_or_else(|e| panic!("{e}"));
    let (frames, frame_rate) = (m.clip.frame_count(), 1.0 / m.clip.frame_time());
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let p = AnalysedMotion::automatic(&name, m.skeleton, &m.clip).unwrap();
    let record = MotionRecord {
        content_hash: store::content_hash(&bytes),
        name,
        source_path: Some(path.display().to_string()),
        skeleton_signature: store::skeleton_signature(&p.skeleton),
        frames,
        frame_rate,
        keytimes: p.analysis.keys.clone(),
        descriptors: styledb::descriptors::describe(&p.analysis, action),
    };
    (record, p)
}

fn pair(base: &str, reference: &str) -> (MotionRecord, MotionRecord, StyleFeatures) {
    let (b, bp) = record(&sample(base), Some("walk"));
    let (r, rp) = record(&sample(reference), Some("walk"));
    let f = extract(&bp.analysis, &b.name, &rp.analysis, &r.name).unwrap();
    (b, r, f)
}

fn count(conn: &Connection, table: &str) -> i64 {
    conn.query_row(&format!("SELECT count(*) FROM {table}"), [], |r| r.get(0))
        .unwrap()
}

/// Writes a tab-separated manifest with a header.
fn manifest(path: &Path, rows: &[[String; 4]]) {
    let mut text = String::from("style\tbase\treference\taction\n");
    for row in rows {
        text.push_str(&row.join("\t"));
        text.push('\n');
    }
    std::fs::write(path, text).unwrap();
}

/// `n` rows of distinct styles `{prefix}_00…` over the walk samples (absolute paths).
fn walk_rows(prefix: &str, n: usize, references: &[&str]) -> Vec<[String; 4]> {
    (0..n)
        .map(|i| {
            [
                format!("{prefix}_{i:02}"),
                sample("walk_neutral.bvh").display().to_string(),
                sample(references[i % references.len()])
                    .display()
                    .to_string(),
                "walk".into(),
            ]
        })
        .collect()
}

/// The id in "applied feature set N …".
fn applied_id(stdout: &str) -> i64 {
    let rest = stdout
        .lines()
        .find_map(|l| l.strip_prefix("applied feature set "))
        .unwrap_or_else(|| panic!("no 'applied feature set' line in {stdout}"));
    rest.split_whitespace().next().unwrap().parse().unwrap()
}

/// The id in "added feature set N …".
fn added_id(stdout: &str) -> i64 {
    let rest = stdout
        .lines()
        .find_map(|l| l.strip_prefix("added feature set "))
        .unwrap_or_else(|| panic!("no 'added feature set' line in {stdout}"));
    rest.split_whitespace().next().unwrap().parse().unwrap()
}

fn list_json(dir: &Path, db: &str) -> Vec<serde_json::Value> {
    let (out, _) = ok(styledb(dir).args(["--db", db, "list", "--json"]));
    serde_json::from_str::<serde_json::Value>(&out)
        .unwrap()
        .as_array()
        .unwrap()
        .clone()
}

// --- schema versions ---------------------------------------------------------------------

#[test]
fn a_new_library_has_the_known_schema_version() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path().join("lib.sqlite")).unwrap();
    assert!(known_schema_version() >= 1);
    assert_eq!(store.schema_version().unwrap(), known_schema_version());
    assert!(store.styles().unwrap().is_empty());
    let (out, _) = ok(styledb(dir.path()).args(["--db", "cli.sqlite", "init"]));
    let k = known_schema_version();
    assert!(
        out.contains(&format!("schema version {k} (this styledb knows {k})")),
        "{out}"
    );
}

#[test]
fn a_library_from_a_newer_styledb_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("future.sqlite");
    let newer = known_schema_version() + 1;
    {
        let conn = Connection::open(&path).unwrap();
        conn.pragma_update(None, "user_version", newer).unwrap();
    }
    let Err(e) = Store::open(&path) else {
        panic!("a schema-{newer} library opened")
    };
    assert!(
        matches!(e, StoreError::TooNew { found, known, .. } if found == newer && known == newer - 1),
        "{e:?}"
    );
    assert!(e.to_string().contains("newer"), "{e}");
    let (_, err) = fails(styledb(dir.path()).args(["--db", "future.sqlite", "list"]));
    assert!(err.contains("newer"), "{err}");
    // Left as it was.
    let conn = Connection::open(&path).unwrap();
    let v: i64 = conn
        .pragma_query_value(None, "user_version", |r| r.get(0))
        .unwrap();
    assert_eq!(v, newer);
}

#[test]
fn schema_0_libraries_upgrade_in_place() {
    let dir = tempfile::tempdir().unwrap();
    // An empty file is a schema-0 database.
    let empty = dir.path().join("empty.sqlite");
    std::fs::File::create(&empty).unwrap();
    let store = Store::open(&empty).unwrap();
    assert_eq!(store.schema_version().unwrap(), known_schema_version());
    assert!(store.list(None).unwrap().is_empty());
    drop(store);

    // A database with user_version 0 and a table of someone else's: upgraded, table kept.
    let old = dir.path().join("old.sqlite");
    {
        let conn = Connection::open(&old).unwrap();
        conn.execute_batch(
            "PRAGMA user_version = 0; CREATE TABLE scratch (x); INSERT INTO scratch VALUES (7);",
        )
        .unwrap();
    }
    let mut store = Store::open(&old).unwrap();
    assert_eq!(store.schema_version().unwrap(), known_schema_version());
    assert_eq!(count(store.connection(), "scratch"), 1);
    let (b, r, f) = pair("walk_neutral.bvh", "walk_tired.bvh");
    let added = store.add("tired", &b, &r, &f, None).unwrap();
    assert!(!added.existed);
    drop(store);
    // Opening again changes nothing.
    let store = Store::open(&old).unwrap();
    assert_eq!(store.schema_version().unwrap(), known_schema_version());
    assert_eq!(store.list(None).unwrap().len(), 1);
}

// --- round trip ----------------------------------------------------------------------------

#[test]
fn add_list_show_styles_remove_round_trip_through_the_api() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("lib.sqlite");
    let mut store = Store::open(&path).unwrap();
    let (b, r, f) = pair("walk_neutral.bvh", "walk_tired.bvh");
    let tired = store.add("tired", &b, &r, &f, Some("a note")).unwrap();
    assert!(!tired.existed);

    // The same pair again: reported, and nothing written (no row changed, no commit seen by
    // another connection).
    let watcher = Connection::open(&path).unwrap();
    let data_version = |c: &Connection| -> i64 {
        c.pragma_query_value(None, "data_version", |r| r.get(0))
            .unwrap()
    };
    let before = (data_version(&watcher), store.connection().total_changes());
    let again = store
        .add("tired", &b, &r, &f, Some("another note"))
        .unwrap();
    assert_eq!(
        again,
        store::Added {
            id: tired.id,
            existed: true
        }
    );
    assert_eq!(
        (data_version(&watcher), store.connection().total_changes()),
        before
    );
    assert_eq!(count(store.connection(), "features"), 1);
    assert_eq!(count(store.connection(), "motions"), 2);

    let row = store.row(tired.id).unwrap();
    assert_eq!(row.style, "tired");
    assert_eq!(row.base, "walk_neutral.bvh");
    assert_eq!(row.reference, "walk_tired.bvh");
    assert_eq!(row.notes.as_deref(), Some("a note"));
    assert_eq!(row.action.as_deref(), Some("walk"));
    assert!(row.cyclic);
    assert_eq!(row.speed, b.descriptors.speed);
    assert_eq!(row.bytes as usize, styledb::codec::encode(&f).len());
    assert_eq!(store.features(tired.id).unwrap(), f);

    let (b2, r2, f2) = pair("walk_neutral.bvh", "walk_happy.bvh");
    let happy = store.add("happy", &b2, &r2, &f2, None).unwrap();
    let (b3, r3, f3) = pair("punch_straight.bvh", "punch_strong.bvh");
    let strong = store.add("strong", &b3, &r3, &f3, None).unwrap();
    assert_eq!(count(store.connection(), "motions"), 5);
    assert_eq!(
        store.styles().unwrap(),
        vec![
            ("happy".to_string(), 1),
            ("strong".to_string(), 1),
            ("tired".to_string(), 1)
        ]
    );
    assert_eq!(store.list(None).unwrap().len(), 3);
    let only: Vec<i64> = store
        .list(Some("happy"))
        .unwrap()
        .iter()
        .map(|r| r.id)
        .collect();
    assert_eq!(only, [happy.id]);
    assert!(!store.row(strong.id).unwrap().cyclic);

    // Unknown ids.
    assert!(matches!(
        store.remove(9999),
        Err(StoreError::NotFound(9999))
    ));
    assert!(matches!(store.row(9999), Err(StoreError::NotFound(9999))));
    assert!(matches!(
        store.features(9999),
        Err(StoreError::NotFound(9999))
    ));
    assert_eq!(store.list(None).unwrap().len(), 3);

    // Motions go with the last feature set using them.
    let has_motion = |s: &Store, hash: &str| -> bool {
        s.connection()
            .query_row(
                "SELECT count(*) FROM motions WHERE content_hash = ?1",
                [hash],
                |r| r.get::<_, i64>(0),
            )
            .unwrap()
            == 1
    };
    store.remove(strong.id).unwrap();
    assert!(!has_motion(&store, &b3.content_hash));
    assert!(!has_motion(&store, &r3.content_hash));
    store.remove(tired.id).unwrap();
    assert!(!has_motion(&store, &r.content_hash));
    assert!(
        has_motion(&store, &b.content_hash),
        "walk_neutral is still the base of 'happy'"
    );
    store.remove(happy.id).unwrap();
    assert_eq!(count(store.connection(), "motions"), 0);
    assert!(store.styles().unwrap().is_empty());
    assert!(matches!(
        store.remove(happy.id),
        Err(StoreError::NotFound(_))
    ));
    assert!(store.check().unwrap().is_ok());
}

#[test]
fn add_list_show_styles_remove_round_trip_through_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let add = |style: &str, reference: &str| -> Command {
        let mut cmd = styledb(d);
        cmd.args(["--db", "lib.sqlite", "add", "--style", style, "--base"])
            .arg(sample("walk_neutral.bvh"))
            .arg("--reference")
            .arg(sample(reference))
            .args(["--action", "walk", "--notes", "from the samples"]);
        cmd
    };
    let (out, _) = ok(&mut add("tired", "walk_tired.bvh"));
    let tired = added_id(&out);
    assert!(
        out.contains("cyclic") && out.contains("action walk"),
        "{out}"
    );
    let (out, _) = ok(add("tired", "walk_tired.bvh").arg("--json"));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["existed"], true);
    assert_eq!(v["id"], tired);
    let (out, _) = ok(&mut add("tired", "walk_tired.bvh"));
    assert!(
        out.contains("already holds") && out.contains("nothing added"),
        "{out}"
    );
    let (out, _) = ok(&mut add("sad", "walk_sad.bvh"));
    let sad = added_id(&out);

    let rows = list_json(d, "lib.sqlite");
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["style"], "sad");
    assert_eq!(rows[1]["style"], "tired");
    assert_eq!(rows[1]["reference"], "walk_tired.bvh");
    let (out, _) = ok(styledb(d).args(["--db", "lib.sqlite", "styles", "--json"]));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v, serde_json::json!({"sad": 1, "tired": 1}));
    let (out, _) = ok(styledb(d).args(["--db", "lib.sqlite", "show", &tired.to_string()]));
    assert!(
        out.contains(&format!("feature set {tired} — style 'tired'")),
        "{out}"
    );
    assert!(out.contains("walk_tired.bvh") && out.contains("notes       from the samples"));
    let (out, _) = ok(styledb(d).args(["--db", "lib.sqlite", "show", "--json", &sad.to_string()]));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["row"]["style"], "sad");
    assert_eq!(v["segments"], 2);

    let (_, err) = fails(styledb(d).args(["--db", "lib.sqlite", "remove", "999"]));
    assert!(err.contains("no feature set with id 999"), "{err}");
    let (_, err) = fails(styledb(d).args(["--db", "lib.sqlite", "show", "999"]));
    assert!(err.contains("no feature set with id 999"), "{err}");
    let (out, _) = ok(styledb(d).args(["--db", "lib.sqlite", "remove", &tired.to_string()]));
    assert!(
        out.contains(&format!("removed feature set {tired}")),
        "{out}"
    );
    let rows = list_json(d, "lib.sqlite");
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["id"], sad);
    let store = Store::open(d.join("lib.sqlite")).unwrap();
    assert_eq!(count(store.connection(), "motions"), 2, "walk_tired went");
}

// --- batches -------------------------------------------------------------------------------

#[test]
fn a_batch_stores_the_good_rows_reports_the_bad_and_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let data = d.join("dir/données 1");
    std::fs::create_dir_all(&data).unwrap();
    for (from, to) in [
        ("walk_neutral.bvh", "walk neutral.bvh"),
        ("walk_tired.bvh", "marche fatiguée.bvh"),
        ("walk_happy.bvh", "joyeux 😀.bvh"),
        ("walk_proud.bvh", "fier.bvh"),
    ] {
        std::fs::copy(sample(from), data.join(to)).unwrap();
    }
    let row = |s: &str, b: &str, r: &str| -> [String; 4] {
        [
            s.into(),
            format!("données 1/{b}"),
            format!("données 1/{r}"),
            "walk".into(),
        ]
    };
    manifest(
        &d.join("dir/manifest.tsv"),
        &[
            row("tired", "walk neutral.bvh", "marche fatiguée.bvh"),
            row("happy", "walk neutral.bvh", "joyeux 😀.bvh"),
            row("ghost", "walk neutral.bvh", "absente.bvh"),
            row("proud", "walk neutral.bvh", "fier.bvh"),
            row("très fatigué", "walk neutral.bvh", "marche fatiguée.bvh"),
        ],
    );
    let (_, err) =
        fails(styledb(d).args(["--db", "lib.sqlite", "add", "--batch", "dir/manifest.tsv"]));
    assert!(
        err.contains("absente.bvh") && err.contains("(row skipped)"),
        "{err}"
    );
    assert_eq!(err.matches("(row skipped)").count(), 1, "{err}");
    assert!(
        err.contains("4 added, 0 already there, 1 failed, of 5 rows"),
        "{err}"
    );
    let rows = list_json(d, "lib.sqlite");
    let mut styles: Vec<&str> = rows.iter().map(|r| r["style"].as_str().unwrap()).collect();
    styles.sort();
    assert_eq!(styles, ["happy", "proud", "tired", "très fatigué"]);
    let happy = rows.iter().find(|r| r["style"] == "happy").unwrap();
    assert_eq!(happy["base"], "walk neutral.bvh");
    assert_eq!(happy["reference"], "joyeux 😀.bvh");
    let store = Store::open(d.join("lib.sqlite")).unwrap();
    let source: String = store
        .connection()
        .query_row(
            "SELECT source_path FROM motions WHERE name = 'marche fatiguée.bvh'",
            [],
            |r| r.get(0),
        )
        .unwrap();
    assert!(
        source.ends_with("dir/données 1/marche fatiguée.bvh"),
        "{source}"
    );

    // Fix the bad row, run again: only it is added.
    std::fs::copy(sample("walk_sad.bvh"), data.join("absente.bvh")).unwrap();
    let (_, err) =
        ok(styledb(d).args(["--db", "lib.sqlite", "add", "--batch", "dir/manifest.tsv"]));
    assert!(
        err.contains("1 added, 4 already there, 0 failed, of 5 rows"),
        "{err}"
    );
    assert_eq!(list_json(d, "lib.sqlite").len(), 5);
}

/// How many rows the kill test's batch has. At ~3 ms a row on two cores the whole batch takes
/// ~0.15 s, while the first commit is seen within a few milliseconds of the first extraction:
/// the kill lands with a handful of rows stored.
const KILL_ROWS: usize = 40;

#[test]
fn a_batch_killed_midway_keeps_what_it_committed_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let db = d.join("lib.sqlite");
    manifest(
        &d.join("kill.tsv"),
        &walk_rows(
            "style",
            KILL_ROWS,
            &[
                "walk_tired.bvh",
                "walk_happy.bvh",
                "walk_sad.bvh",
                "walk_proud.bvh",
                "walk_lean15.bvh",
            ],
        ),
    );
    // Created first: the kill is what is under test, not a reader racing the first open.
    drop(Store::open(&db).unwrap());
    let reader = Connection::open_with_flags(&db, OpenFlags::SQLITE_OPEN_READ_ONLY).unwrap();
    reader.busy_timeout(Duration::from_secs(10)).unwrap();

    let started = Instant::now();
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("styledb"))
        .current_dir(d)
        .env_remove("STYLEDB_DB")
        .args(["--db", "lib.sqlite", "add", "--batch", "kill.tsv"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut last_error = None;
    let seen = loop {
        match reader.query_row("SELECT count(*) FROM features", [], |r| r.get::<_, i64>(0)) {
            Ok(n) if n >= 1 => break n,
            Ok(_) => {}
            Err(e) => last_error = Some(e),
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!(
                "the batch ended ({status}) before a commit was seen (last read error: \
                 {last_error:?}): lengthen the manifest"
            );
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no commit in 60 s"
        );
        std::thread::sleep(Duration::from_micros(200));
    };
    let first_commit = started.elapsed();
    child.kill().unwrap();
    let status = child.wait().unwrap();
    drop(reader);

    let store = Store::open(&db).unwrap();
    let report = store.check().unwrap();
    assert!(report.is_ok(), "{report:?}");
    let stored = store.list(None).unwrap().len();
    eprintln!(
        "kill test: first commit seen after {first_commit:?} ({seen} stored), killed ({status}); \
         {stored} of {KILL_ROWS} stored"
    );
    assert_eq!(
        status.signal(),
        Some(9),
        "the batch finished before the kill ({stored} stored): lengthen the manifest"
    );
    assert!(stored >= 1);
    assert!(
        stored < KILL_ROWS,
        "every row was stored before the kill: lengthen the manifest"
    );
    assert_eq!(report.features, stored);
    drop(store);

    let (_, err) = ok(styledb(d).args(["--db", "lib.sqlite", "add", "--batch", "kill.tsv"]));
    assert!(
        err.contains(&format!(
            "{} added, {stored} already there, 0 failed, of {KILL_ROWS} rows",
            KILL_ROWS - stored
        )),
        "{err}"
    );
    let store = Store::open(&db).unwrap();
    assert_eq!(store.list(None).unwrap().len(), KILL_ROWS);
    assert_eq!(store.styles().unwrap().len(), KILL_ROWS);
    assert!(store.check().unwrap().is_ok());
}

#[test]
fn two_processes_adding_at_once_both_succeed() {
    const ROWS: usize = 60;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    manifest(
        &d.join("a.tsv"),
        &walk_rows("a", ROWS, &["walk_tired.bvh", "walk_sad.bvh"]),
    );
    manifest(
        &d.join("b.tsv"),
        &walk_rows("b", ROWS, &["walk_happy.bvh", "walk_proud.bvh"]),
    );
    // Created first: two processes creating the same new library at once is a known race
    // (see the report), not what this test is about.
    drop(Store::open(d.join("lib.sqlite")).unwrap());
    let spawn = |m: &str| {
        std::process::Command::new(assert_cmd::cargo::cargo_bin("styledb"))
            .current_dir(d)
            .env_remove("STYLEDB_DB")
            .args(["--db", "lib.sqlite", "add", "--batch", m])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn("a.tsv"), spawn("b.tsv"));
    for (name, child) in [("a.tsv", a), ("b.tsv", b)] {
        let out = child.wait_with_output().unwrap();
        let err = text(&out.stderr);
        assert!(out.status.success(), "{name}: {}\n{err}", out.status);
        assert!(
            err.contains(&format!(
                "{ROWS} added, 0 already there, 0 failed, of {ROWS} rows"
            )),
            "{name}: {err}"
        );
    }
    let store = Store::open(d.join("lib.sqlite")).unwrap();
    let rows = store.list(None).unwrap();
    assert_eq!(rows.len(), 2 * ROWS);
    for prefix in ["a", "b"] {
        for i in 0..ROWS {
            let style = format!("{prefix}_{i:02}");
            assert!(rows.iter().any(|r| r.style == style), "{style} missing");
        }
    }
    assert_eq!(count(store.connection(), "motions"), 5);
    assert!(store.check().unwrap().is_ok());
    // Whether the two really wrote at the same time: how often the writer changes in id order.
    let mut by_id: Vec<_> = rows.iter().map(|r| (r.id, r.style.as_bytes()[0])).collect();
    by_id.sort();
    let switches = by_id.windows(2).filter(|w| w[0].1 != w[1].1).count();
    eprintln!(
        "two writers: the writer changed {switches} times over {} ids",
        by_id.len()
    );
}

// --- corruption ----------------------------------------------------------------------------

#[test]
fn a_corrupt_blob_is_reported_by_check_query_and_show() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let add = |style: &str, reference: &str| -> i64 {
        let (out, _) = ok(styledb(d)
            .args(["--db", "lib.sqlite", "add", "--style", style, "--base"])
            .arg(sample("walk_neutral.bvh"))
            .arg("--reference")
            .arg(sample(reference)));
        added_id(&out)
    };
    let tired = add("tired", "walk_tired.bvh");
    let happy = add("happy", "walk_happy.bvh");
    let sad = add("sad", "walk_sad.bvh");
    {
        let conn = Connection::open(d.join("lib.sqlite")).unwrap();
        // The right magic and version, then garbage.
        let n = conn
            .execute(
                "UPDATE features SET blob = x'534645415401deadbeef0123456789abcdef' WHERE id = ?1",
                [tired],
            )
            .unwrap();
        assert_eq!(n, 1);
        // Garbage throughout.
        conn.execute(
            "UPDATE features SET blob = x'deadbeefdeadbeef' WHERE id = ?1",
            [sad],
        )
        .unwrap();
    }
    let store = Store::open(d.join("lib.sqlite")).unwrap();
    let report = store.check().unwrap();
    assert!(!report.is_ok());
    assert_eq!(report.integrity, ["ok"]);
    let bad: Vec<i64> = report.bad_blobs.iter().map(|(id, _)| *id).collect();
    assert_eq!(bad, [tired, sad]);
    assert!(matches!(
        store.features(tired),
        Err(StoreError::Codec { id, .. }) if id == tired
    ));
    assert!(store.features(happy).is_ok());
    drop(store);

    let (out, err) = fails(styledb(d).args(["--db", "lib.sqlite", "check"]));
    assert!(out.contains(&format!("feature set {tired}: ")), "{out}");
    assert!(out.contains(&format!("feature set {sad}: ")), "{out}");
    assert!(!out.contains(&format!("feature set {happy}: ")), "{out}");
    assert!(out.contains("(2 do not decode)"), "{out}");
    assert!(err.contains("has problems"), "{err}");

    // The nearest is the corrupt one.
    let (_, err) = fails(
        styledb(d)
            .args([
                "--db",
                "lib.sqlite",
                "query",
                "--style",
                "tired",
                "-o",
                "out.bvh",
            ])
            .arg(sample("walk_neutral.bvh")),
    );
    assert!(
        err.contains("corrupt") && err.contains(&format!("feature {tired}")),
        "{err}"
    );
    assert!(!d.join("out.bvh").exists());
    // Asked for by id.
    let (_, err) = fails(
        styledb(d)
            .args([
                "--db",
                "lib.sqlite",
                "query",
                "--style",
                "tired",
                "-o",
                "out.bvh",
            ])
            .args(["--feature", &tired.to_string()])
            .arg(sample("walk_neutral.bvh")),
    );
    assert!(
        err.contains("corrupt") && err.contains(&format!("feature {tired}")),
        "{err}"
    );
    let (_, err) = fails(styledb(d).args(["--db", "lib.sqlite", "show", &tired.to_string()]));
    assert!(
        err.contains("corrupt") && err.contains(&format!("feature {tired}")),
        "{err}"
    );
    // Garbage without the magic: an error naming the id, no panic. (Its message says "not a
    // styledb feature file" rather than "corrupt": see the report.)
    let (_, err) = fails(styledb(d).args(["--db", "lib.sqlite", "show", &sad.to_string()]));
    assert!(err.contains(&format!("feature {sad}")), "{err}");
    let (_, err) = fails(
        styledb(d)
            .args([
                "--db",
                "lib.sqlite",
                "query",
                "--style",
                "sad",
                "-o",
                "out.bvh",
            ])
            .arg(sample("walk_neutral.bvh")),
    );
    assert!(err.contains(&format!("feature {sad}")), "{err}");
    // The sound one still works.
    ok(styledb(d).args(["--db", "lib.sqlite", "show", &happy.to_string()]));
    ok(styledb(d)
        .args([
            "--db",
            "lib.sqlite",
            "query",
            "--style",
            "happy",
            "-o",
            "out.bvh",
        ])
        .arg(sample("walk_neutral.bvh")));
    assert!(d.join("out.bvh").exists());
}

// --- queries -------------------------------------------------------------------------------

#[test]
fn query_picks_the_walk_features_for_a_walk_and_the_run_features_for_a_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // There is no styled run sample: make one by applying the lean onto the neutral run.
    ok(styledb(d)
        .arg("extract")
        .arg("--base")
        .arg(sample("walk_neutral.bvh"))
        .arg("--reference")
        .arg(sample("walk_lean15.bvh"))
        .args(["-o", "lean.sfeat"]));
    ok(styledb(d)
        .args(["apply", "--feature", "lean.sfeat"])
        .arg(sample("run_neutral.bvh"))
        .args(["-o", "run lean.bvh"]));
    let (out, _) = ok(styledb(d)
        .args([
            "--db",
            "lib.sqlite",
            "add",
            "--style",
            "tired",
            "--action",
            "walk",
            "--base",
        ])
        .arg(sample("walk_neutral.bvh"))
        .arg("--reference")
        .arg(sample("walk_tired.bvh")));
    let walk = added_id(&out);
    let (out, _) = ok(styledb(d)
        .args([
            "--db",
            "lib.sqlite",
            "add",
            "--style",
            "tired",
            "--action",
            "run",
            "--base",
        ])
        .arg(sample("run_neutral.bvh"))
        .args(["--reference", "run lean.bvh"]));
    let run = added_id(&out);
    assert_ne!(walk, run);

    let query = |input: &Path, output: &str| -> String {
        let (out, _) = ok(styledb(d)
            .args([
                "--db",
                "lib.sqlite",
                "query",
                "--style",
                "tired",
                "--explain",
            ])
            .arg(input)
            .args(["-o", output]));
        out
    };
    for (input, want, other) in [
        (sample("walk_sad.bvh"), walk, run),
        (sample("run_neutral.bvh"), run, walk),
    ] {
        let out = query(&input, "styled.bvh");
        assert_eq!(applied_id(&out), want, "{}: {out}", input.display());
        // --explain: the formula, then both candidates, the chosen one first.
        assert!(out.contains("distance = 100·cyclic differs"), "{out}");
        let ranking: Vec<i64> = out
            .lines()
            .filter(|l| l.contains("  d "))
            .map(|l| l.split_whitespace().next().unwrap().parse().unwrap())
            .collect();
        assert_eq!(ranking, [want, other], "{out}");
        let styled = styledb::read_motion(d.join("styled.bvh")).unwrap();
        assert!(styled.clip.frame_count() > 10);
    }

    let (_, err) = fails(
        styledb(d)
            .args([
                "--db",
                "lib.sqlite",
                "query",
                "--style",
                "happy",
                "-o",
                "x.bvh",
            ])
            .arg(sample("walk_sad.bvh")),
    );
    assert!(
        err.contains("no feature sets of style 'happy'") && err.contains("tired (2)"),
        "{err}"
    );
    let (_, err) = fails(
        styledb(d)
            .args([
                "--db",
                "empty.sqlite",
                "query",
                "--style",
                "happy",
                "-o",
                "x.bvh",
            ])
            .arg(sample("walk_sad.bvh")),
    );
    assert!(err.contains("no styles yet"), "{err}");
    assert!(!d.join("x.bvh").exists());
}

// --- export and import ---------------------------------------------------------------------

#[test]
fn export_then_import_into_a_fresh_library_and_again_adds_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let rows = [
        ["tired", "walk_neutral.bvh", "walk_tired.bvh"],
        ["tired", "walkback_neutral.bvh", "walk_tired.bvh"],
        ["happy", "walk_neutral.bvh", "walk_happy.bvh"],
        ["strong", "punch_straight.bvh", "punch_strong.bvh"],
    ];
    manifest(
        &d.join("m.tsv"),
        &rows.map(|[s, b, r]| {
            [
                s.into(),
                sample(b).display().to_string(),
                sample(r).display().to_string(),
                String::new(),
            ]
        }),
    );
    ok(styledb(d).args(["--db", "lib.sqlite", "add", "--batch", "m.tsv"]));
    let (out, _) = ok(styledb(d).args(["--db", "lib.sqlite", "export", "bundle.sqlite"]));
    assert!(
        out.contains("exported 4 feature sets to bundle.sqlite"),
        "{out}"
    );
    let (_, err) = fails(styledb(d).args(["--db", "lib.sqlite", "export", "bundle.sqlite"]));
    assert!(err.contains("exists"), "{err}");

    let (out, _) = ok(styledb(d).args(["--db", "fresh.sqlite", "import", "bundle.sqlite"]));
    assert!(
        out.contains("imported 4 feature sets") && out.contains("(0 already there)"),
        "{out}"
    );
    let styles = |db: &str| -> serde_json::Value {
        let (out, _) = ok(styledb(d).args(["--db", db, "styles", "--json"]));
        serde_json::from_str(&out).unwrap()
    };
    assert_eq!(styles("fresh.sqlite"), styles("lib.sqlite"));
    assert_eq!(
        styles("fresh.sqlite"),
        serde_json::json!({"happy": 1, "strong": 1, "tired": 2})
    );
    let (out, _) = ok(styledb(d).args(["--db", "fresh.sqlite", "import", "bundle.sqlite"]));
    assert!(
        out.contains("imported 0 feature sets") && out.contains("(4 already there)"),
        "{out}"
    );

    // Same feature sets, descriptors and blobs.
    let (a, b) = (
        Store::open(d.join("lib.sqlite")).unwrap(),
        Store::open(d.join("fresh.sqlite")).unwrap(),
    );
    let key = |s: &Store| {
        let mut v: Vec<_> = s
            .list(None)
            .unwrap()
            .into_iter()
            .map(|r| {
                let blob: Vec<u8> = s
                    .connection()
                    .query_row("SELECT blob FROM features WHERE id = ?1", [r.id], |x| {
                        x.get(0)
                    })
                    .unwrap();
                (
                    r.style,
                    r.base,
                    r.reference,
                    r.created_at,
                    r.speed,
                    r.direction,
                    r.action,
                    blob,
                )
            })
            .collect();
        v.sort_by(|x, y| (&x.0, &x.1, &x.2).cmp(&(&y.0, &y.1, &y.2)));
        v
    };
    assert_eq!(key(&a), key(&b));
    assert_eq!(count(b.connection(), "motions"), 6);
    assert!(b.check().unwrap().is_ok());
}

// --- the real motion capture ---------------------------------------------------------------

#[test]
fn the_bandai_library_stores_31_and_queries_pick_walk_and_run_bases() {
    let Some(shared) =
        common::shared_data("the_bandai_library_stores_31_and_queries_pick_walk_and_run_bases")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/bandai-library.tsv");
    let (_, err) = ok(styledb(d)
        .args(["--db", "lib.sqlite", "add", "--batch"])
        .arg(&manifest));
    assert!(
        err.contains("31 added, 0 already there, 0 failed, of 31 rows"),
        "{err}"
    );
    let rows = list_json(d, "lib.sqlite");
    assert_eq!(rows.len(), 31);
    let bandai = shared.join("bandai-namco-1");
    for (input, want) in [
        (
            "dataset-1_walk_normal_002.bvh",
            "dataset-1_walk_normal_001.bvh",
        ),
        (
            "dataset-1_run_normal_001.bvh",
            "dataset-1_run_normal_001.bvh",
        ),
    ] {
        let (out, _) = ok(styledb(d)
            .args([
                "--db",
                "lib.sqlite",
                "query",
                "--style",
                "tired",
                "-o",
                "out.bvh",
            ])
            .arg(bandai.join(input)));
        let id = applied_id(&out);
        let row = rows
            .iter()
            .find(|r| r["id"] == id)
            .unwrap_or_else(|| panic!("{id} is not in the list"));
        assert_eq!(row["style"], "tired");
        assert_eq!(row["base"], want, "{input}: {out}");
    }
}

/// Regression: two processes creating the same new library raced for its first migration
/// and for the switch to WAL, and one of them failed.
#[test]
fn two_processes_creating_one_library_both_succeed() {
    for round in 0..8 {
        let dir = tempfile::tempdir().unwrap();
        let spawn = || {
            std::process::Command::new(assert_cmd::cargo::cargo_bin("styledb"))
                .current_dir(dir.path())
                .args(["--db", "new.sqlite", "init"])
                .output()
                .unwrap()
        };
        let (a, b) = std::thread::scope(|s| {
            let a = s.spawn(spawn);
            let b = s.spawn(spawn);
            (a.join().unwrap(), b.join().unwrap())
        });
        for out in [a, b] {
            assert!(
                out.status.success(),
                "round {round}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
}

/// Regression: errors printed their cause twice ("x: why: why").
#[test]
fn errors_name_their_cause_once() {
    let dir = tempfile::tempdir().unwrap();
    let out = assert_cmd::Command::cargo_bin("styledb")
        .unwrap()
        .current_dir(dir.path())
        .args(["info", "missing.bvh"])
        .assert()
        .code(2)
        .get_output()
        .clone();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
}
