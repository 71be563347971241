//! Time against joint count, for files of 10,000 to 100,000 sibling joints and a deep chain:
//! reading and building the skeleton, `summary::summarize` (what `styledb info` prints) and
//! role finding (the first step of `apply`, which fails on such a rig after the search).
//! These were quadratic (a scan over all joints per child lookup): 10k/20k/40k/100k
//! siblings took 0.21/0.76/2.81/28 s in `info`. Linear time shows as time per joint that
//! stays flat across the sizes.
//!
//! Run: `cargo bench --bench joints`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

fn siblings(n: usize) -> String {
    use std::fmt::Write;
    let mut t = String::from(
        "HIERARCHY\nROOT hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition \
         Zrotation Xrotation Yrotation\n",
    );
    for i in 0..n {
        let _ = write!(t, " JOINT j{i}\n {{\n  OFFSET 0 1 0\n  CHANNELS 0\n }}\n");
    }
    t.push_str("}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n0 90 0 0 0 0\n1 90 0 0 0 0\n");
    t
}

fn chain(n: usize) -> String {
    use std::fmt::Write;
    let mut t = String::from(
        "HIERARCHY\nROOT hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n",
    );
    for i in 0..n {
        let _ = write!(t, "JOINT j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 0\n");
    }
    t.push_str(&"}\n".repeat(n + 1));
    t.push_str("MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n");
    t
}

fn joints(c: &mut Criterion) {
    let mut group = c.benchmark_group("joints");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_secs(1));
    let cases: Vec<(String, usize, String)> = [10_000, 40_000, 100_000]
        .into_iter()
        .map(|n| ("siblings".to_string(), n, siblings(n)))
        .chain(std::iter::once((
            "chain".to_string(),
            10_000,
            chain(10_000),
        )))
        .collect();
    for (kind, n, text) in &cases {
        group.throughput(Throughput::Elements(*n as u64));
        group.bench_with_input(BenchmarkId::new(format!("{kind}/read"), n), text, |b, t| {
            b.iter(|| {
                styledb::Motion::from_bvh(
                    styledb::bvh::from_str(black_box(t), "b.bvh").unwrap(),
                    "b.bvh",
                )
                .unwrap()
            })
        });
        let motion =
            styledb::Motion::from_bvh(styledb::bvh::from_str(text, "b.bvh").unwrap(), "b.bvh")
                .unwrap();
        group.bench_with_input(
            BenchmarkId::new(format!("{kind}/summarize"), n),
            &motion,
            |b, m| b.iter(|| styledb::summary::summarize(black_box(&m.skeleton), &m.clip)),
        );
        group.bench_with_input(
            BenchmarkId::new(format!("{kind}/roles"), n),
            &motion,
            |b, m| b.iter(|| styledb::roles::Roles::find(black_box(&m.skeleton), None).is_err()),
        );
    }
    group.finish();
}

criterion_group!(benches, joints);
criterion_main!(benches);
