//! Query latency of a large style library: `Store::rank(style, &descriptors, 5)` and then
//! `Store::features(winner)` (the decode of only the winner's blob), on a temporary library of
//! 100,000 synthetic feature sets over 20 styles (5,000 each) with random descriptors, every
//! row holding the same real encoded blob (walk_neutral → walk_tired, ~21 KB). Goal: ≤ 20 ms
//! a query.
//!
//! `choose_blend_3_and_decode` is what `query` runs: [`choose_blended`] with `k = 3`
//! (candidates, remapped ones included, the three nearest decoded and blended).
//!
//! Also measured on their own, to say where the time goes: `rank` alone, `features` alone, and
//! the bare descriptor scan that `rank` runs (with the query plan SQLite picks for it printed
//! once at setup). And `rank` for the three nearest with all three decoded, which is what a
//! choice that blends the k = 3 nearest examples reads before it blends.
//!
//! Run: `cargo bench --bench store`.

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use rusqlite::params;
use styledb::body::analysis::AnalysedMotion;
use styledb::descriptors::Descriptors;
use styledb::library::choice::{ChoiceRequest, choose_blended};
use styledb::store::Store;

const ROWS: usize = 100_000;
const STYLES: usize = 20;
/// Motions the synthetic rows refer to (base × reference pairs keep (style, base, reference)
/// unique).
const MOTIONS: usize = 200;
const ACTIONS: [Option<&str>; 4] = [Some("walk"), Some("run"), Some("punch"), None];

/// xorshift64*: deterministic descriptors without a dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn descriptors(&mut self) -> Descriptors {
        let direction = if self.unit() < 0.1 {
            [0.0, 0.0]
        } else {
            let a = self.unit() * std::f64::consts::TAU;
            [a.sin(), a.cos()]
        };
        Descriptors {
            cyclic: self.unit() < 0.6,
            primary_effector: [None, Some(0), Some(1), Some(2), Some(3), Some(4)][self.below(6)],
            activity: [0.0; 5],
            direction,
            speed: self.unit() * 5.0,
            action: ACTIONS[self.below(ACTIONS.len())].map(str::to_string),
        }
    }
}

fn style_name(k: usize) -> String {
    format!("style_{k:02}")
}

/// One real feature set's bytes.
fn real_blob() -> Vec<u8> {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let prepare = |name: &str| {
        let m = styledb::read_motion(data.join(name)).expect("sample motion reads");
        AnalysedMotion::automatic(name, m.skeleton, &m.clip).expect("sample motion maps")
    };
    let (base, reference) = (prepare("walk_neutral.bvh"), prepare("walk_tired.bvh"));
    let features = styledb::features::extract(
        &base.analysis,
        &base.name,
        &reference.analysis,
        &reference.name,
    )
    .expect("the samples extract");
    styledb::codec::encode(&features)
}

/// Fills `path` with the synthetic library, in one transaction of prepared statements.
fn build(path: &Path) {
    let store = Store::open(path).expect("library opens");
    let conn = store.connection();
    // Bulk load without a journal; the store is reopened (in WAL) for the measurements.
    conn.pragma_update(None, "journal_mode", "OFF").unwrap();
    conn.pragma_update(None, "synchronous", "OFF").unwrap();
    let blob = real_blob();
    let mut rng = Rng(0x5eed_1234_abcd_0001);
    let tx = conn.unchecked_transaction().unwrap();
    {
        let mut motion = tx
            .prepare(
                "INSERT INTO motions (id, content_hash, name, source_path, skeleton_signature,
                     frames, frame_rate, keytimes, cyclic, action, speed, direction_x,
                     direction_z, primary_effector, activity)
                 VALUES (?1, ?2, ?3, NULL, 'synthetic', 100, 30.0, '[33,50,66]', ?4, ?5, ?6, ?7,
                     ?8, ?9, '[0,0,0,0,0]')",
            )
            .unwrap();
        for m in 0..MOTIONS {
            let d = rng.descriptors();
            motion
                .execute(params![
                    (m + 1) as i64,
                    format!("{m:064x}"),
                    format!("synthetic_{m:03}.bvh"),
                    d.cyclic,
                    d.action,
                    d.speed,
                    d.direction[0],
                    d.direction[1],
                    d.primary_effector.map(|e| e as i64),
                ])
                .unwrap();
        }
        let mut feature = tx
            .prepare(
                "INSERT INTO features (style, base_id, reference_id, codec_version, blob, cyclic,
                     action, speed, direction_x, direction_z, primary_effector)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)",
            )
            .unwrap();
        let styles: Vec<String> = (0..STYLES).map(style_name).collect();
        for k in 0..ROWS {
            let pair = k / STYLES;
            let d = rng.descriptors();
            feature
                .execute(params![
                    styles[k % STYLES],
                    (pair % MOTIONS + 1) as i64,
                    (pair / MOTIONS + 1) as i64,
                    i64::from(styledb::codec::FORMAT_VERSION),
                    blob,
                    d.cyclic,
                    d.action,
                    d.speed,
                    d.direction[0],
                    d.direction[1],
                    d.primary_effector.map(|e| e as i64),
                ])
                .unwrap();
        }
    }
    tx.commit().unwrap();
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("library.sqlite");
    let started = Instant::now();
    build(&path);
    let size = std::fs::metadata(&path).map_or(0, |m| m.len());
    eprintln!(
        "built {ROWS} feature sets ({STYLES} styles, {:.2} GB) in {:.1?}",
        size as f64 / 1e9,
        started.elapsed()
    );
    let store = Store::open(&path).expect("library reopens");
    let scan = "SELECT id, cyclic, primary_effector, speed, direction_x, direction_z, action
                FROM features WHERE style = ?1";
    let plan: Vec<String> = store
        .connection()
        .prepare(&format!("EXPLAIN QUERY PLAN {scan}"))
        .unwrap()
        .query_map(["style_00"], |r| r.get::<_, String>(3))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    eprintln!("query plan of the rank scan: {}", plan.join("; "));

    let mut rng = Rng(0xfeed_beef_0000_0042);
    let inputs: Vec<(String, Descriptors)> = (0..64)
        .map(|_| (style_name(rng.below(STYLES)), rng.descriptors()))
        .collect();
    let winner = store.rank(&inputs[0].0, &inputs[0].1, 5).unwrap()[0].id;

    let mut group = c.benchmark_group("store_100k");
    group
        .sample_size(50)
        .warm_up_time(Duration::from_secs(2))
        .measurement_time(Duration::from_secs(8));
    let mut k = 0;
    group.bench_function("rank_top5_then_decode_winner", |b| {
        b.iter(|| {
            let (style, d) = &inputs[k % inputs.len()];
            k += 1;
            let ranked = store.rank(style, d, 5).unwrap();
            black_box(store.features(ranked[0].id).unwrap())
        })
    });
    let mut k = 0;
    group.bench_function("rank_top3_then_decode_all_three", |b| {
        b.iter(|| {
            let (style, d) = &inputs[k % inputs.len()];
            k += 1;
            let ranked = store.rank(style, d, 3).unwrap();
            let decoded: Vec<_> = ranked
                .iter()
                .map(|r| store.features(r.id).unwrap())
                .collect();
            black_box(decoded)
        })
    });
    // What `query` does: the choice function's candidates (with the remapped ones a
    // non-cyclic hand or foot input also ranks), the three nearest decoded and blended.
    let mut k = 0;
    group.bench_function("choose_blend_3_and_decode", |b| {
        b.iter(|| {
            let (style, d) = &inputs[k % inputs.len()];
            k += 1;
            let request = ChoiceRequest {
                style,
                input: d,
                pinned: None,
                only: None,
                top: 3,
            };
            black_box(choose_blended(&store, &request, 3).unwrap())
        })
    });
    let mut k = 0;
    group.bench_function("rank_top5", |b| {
        b.iter(|| {
            let (style, d) = &inputs[k % inputs.len()];
            k += 1;
            black_box(store.rank(style, d, 5).unwrap())
        })
    });
    group.bench_function("decode_winner", |b| {
        b.iter(|| black_box(store.features(winner).unwrap()))
    });
    let mut k = 0;
    group.bench_function("descriptor_scan_only", |b| {
        let mut stmt = store.connection().prepare(scan).unwrap();
        b.iter(|| {
            let style = &inputs[k % inputs.len()].0;
            k += 1;
            let mut rows = stmt.query([style]).unwrap();
            let mut n = 0usize;
            while let Some(r) = rows.next().unwrap() {
                n += black_box(r.get::<_, i64>(0).unwrap()) as usize & 1;
            }
            n
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
