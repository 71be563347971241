//! Batch styling speed, through the real binary: `styledb apply` of one style (the Bandai
//! tired walk) to the 110 Bandai-Namco clips into an output folder, as BVH and as `.glb`.
//!
//! Goal from the issue: the 110 clips in ≤ 1 s of wall time on two cores. (The walk style
//! applies to the 75 locomotion clips; the other 35 are reported as not matching its
//! keytimes, so the command exits 2: that is part of the work measured.)
//!
//! Needs `../shared/data`; without it the bench says so loudly and measures nothing.
//!
//! Run: `cargo bench --bench batch`.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/bandai-namco-1");
const BIN: &str = env!("CARGO_BIN_EXE_styledb");

fn batch(c: &mut Criterion) {
    let bandai = Path::new(SHARED);
    if !bandai.is_dir() {
        eprintln!("NOTE: batch bench: {SHARED} is missing; nothing measured");
        return;
    }
    let dir = tempfile::tempdir().expect("temporary folder");
    let feature = dir.path().join("tired.sfeat");
    let status = Command::new(BIN)
        .args(["extract", "-q", "--base"])
        .arg(bandai.join("dataset-1_walk_normal_001.bvh"))
        .arg("--reference")
        .arg(bandai.join("dataset-1_walk_tired_001.bvh"))
        .arg("-o")
        .arg(&feature)
        .status()
        .expect("styledb runs");
    assert!(status.success());
    let mut group = c.benchmark_group("batch");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    for format in ["bvh", "glb"] {
        let out = dir.path().join(format!("out-{format}/"));
        group.bench_function(format!("110 Bandai clips to {format}"), |b| {
            b.iter(|| {
                let output = Command::new(BIN)
                    .args(["apply", "-q", "--feature"])
                    .arg(&feature)
                    .arg(bandai)
                    .arg("-o")
                    .arg(&out)
                    .args(["--format", format])
                    .output()
                    .expect("styledb runs");
                let stderr = String::from_utf8_lossy(&output.stderr);
                assert!(stderr.contains("styled 75 of 110 files"), "{stderr}");
            });
        });
    }
    group.finish();
}

criterion_group!(benches, batch);
criterion_main!(benches);
