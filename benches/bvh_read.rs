//! BVH reading throughput: `styledb::bvh::from_bytes` against `bvh_anim::from_bytes` on the
//! shared motion capture (every file loaded into memory once), plus reading and building the
//! working types (`Motion::from_bvh`: skeleton + clip, Euler → quaternion).
//!
//! Without `../shared/data` the bench says so loudly and measures a synthetic file instead,
//! so that it still builds and runs (`STYLEDB_BENCH_SYNTHETIC=1` forces that fallback).
//!
//! Run: `cargo bench --bench bvh_read`.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

const SHARED_DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data");

/// One BVH file held in memory.
struct Input {
    name: String,
    bytes: Vec<u8>,
}

fn bvh_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("bvh"))
            {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// A Bandai-like file: 22 joints of 6 channels, `frames` frames of varied values.
fn synthetic_bvh(frames: usize) -> String {
    use std::fmt::Write;
    const JOINTS: usize = 22;
    let mut s = String::from("HIERARCHY\n");
    let mut depth = 0;
    for j in 0..JOINTS {
        let pad = "\t".repeat(depth);
        let kind = if j == 0 { "ROOT" } else { "JOINT" };
        writeln!(s, "{pad}{kind} joint_{j}\n{pad}{{").unwrap();
        writeln!(s, "{pad}\tOFFSET 0.000000 {:.6} 1.500000", 5.0 + j as f64).unwrap();
        writeln!(
            s,
            "{pad}\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
        )
        .unwrap();
        depth += 1;
    }
    for _ in 0..JOINTS {
        depth -= 1;
        let pad = "\t".repeat(depth);
        if depth == JOINTS - 1 {
            writeln!(
                s,
                "{pad}\tEnd Site\n{pad}\t{{\n{pad}\t\tOFFSET 0 1 0\n{pad}\t}}"
            )
            .unwrap();
        }
        writeln!(s, "{pad}}}").unwrap();
    }
    writeln!(s, "MOTION\nFrames: {frames}\nFrame Time: 0.033333").unwrap();
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    for _ in 0..frames {
        for c in 0..JOINTS * 6 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = (x % 3_600_000) as f64 / 10_000.0 - 180.0;
            let sep = if c == 0 { "" } else { " " };
            write!(s, "{sep}{v:.6}").unwrap();
        }
        s.push('\n');
    }
    s
}

fn load_inputs() -> Vec<Input> {
    // STYLEDB_BENCH_SYNTHETIC=1 forces the fallback, to check that it works.
    let force_synthetic = std::env::var_os("STYLEDB_BENCH_SYNTHETIC").is_some();
    let files = if force_synthetic {
        Vec::new()
    } else {
        bvh_files(Path::new(SHARED_DATA))
    };
    if files.is_empty() {
        eprintln!();
        eprintln!("=====================================================================");
        eprintln!(
            "NOTE: bvh_read: {SHARED_DATA} is missing or holds no .bvh files (or STYLEDB_BENCH_SYNTHETIC is set);"
        );
        eprintln!("NOTE: benchmarking ONE SYNTHETIC 22-joint file, NOT real motion capture.");
        eprintln!("=====================================================================");
        eprintln!();
        return vec![Input {
            name: "synthetic.bvh".into(),
            bytes: synthetic_bvh(4000).into_bytes(),
        }];
    }
    files
        .iter()
        .map(|p| Input {
            name: p.display().to_string(),
            bytes: std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())),
        })
        .collect()
}

fn total_bytes(inputs: &[&Input]) -> u64 {
    inputs.iter().map(|i| i.bytes.len() as u64).sum()
}

fn bench_read(c: &mut Criterion) {
    let inputs = load_inputs();
    let all: Vec<&Input> = inputs.iter().collect();
    for input in &all {
        if let Err(e) = styledb::bvh::from_bytes(&input.bytes, &input.name) {
            panic!("styledb cannot read {}: {e}", input.name);
        }
    }
    // bvh_anim is measured only on what it accepts, and ours on the same subset.
    let (accepted, rejected): (Vec<&Input>, Vec<&Input>) = all
        .iter()
        .partition(|i| bvh_anim::from_bytes(&i.bytes[..]).is_ok());
    let mib = |b: u64| b as f64 / 1e6;
    eprintln!(
        "bvh_read: {} files, {:.2} MB; bvh_anim accepts {} ({:.2} MB), rejects {}",
        all.len(),
        mib(total_bytes(&all)),
        accepted.len(),
        mib(total_bytes(&accepted)),
        rejected.len(),
    );
    for r in &rejected {
        let err = bvh_anim::from_bytes(&r.bytes[..]).err().unwrap();
        eprintln!("bvh_read: bvh_anim rejects {}: {err}", r.name);
    }

    let mut group = c.benchmark_group("bvh_read");
    group.sample_size(20);
    group.measurement_time(Duration::from_secs(8));

    group.throughput(Throughput::Bytes(total_bytes(&accepted)));
    group.bench_function("styledb_from_bytes/bvh_anim_subset", |b| {
        b.iter(|| {
            for i in &accepted {
                black_box(styledb::bvh::from_bytes(black_box(&i.bytes), &i.name).unwrap());
            }
        })
    });
    group.bench_function("bvh_anim_from_bytes/bvh_anim_subset", |b| {
        b.iter(|| {
            for i in &accepted {
                black_box(bvh_anim::from_bytes(black_box(&i.bytes[..])).unwrap());
            }
        })
    });

    group.throughput(Throughput::Bytes(total_bytes(&all)));
    group.bench_function("styledb_from_bytes/all", |b| {
        b.iter(|| {
            for i in &all {
                black_box(styledb::bvh::from_bytes(black_box(&i.bytes), &i.name).unwrap());
            }
        })
    });
    group.bench_function("styledb_from_bytes+Motion::from_bvh/all", |b| {
        b.iter(|| {
            for i in &all {
                let bvh = styledb::bvh::from_bytes(black_box(&i.bytes), &i.name).unwrap();
                black_box(styledb::Motion::from_bvh(bvh, &i.name).unwrap());
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench_read);
criterion_main!(benches);
