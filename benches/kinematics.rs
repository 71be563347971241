//! Forward kinematics throughput in frames per second on a 22-joint Bandai walk:
//! `forward_clip` (allocates the output) and a loop of `forward_frame` into reused buffers.
//!
//! Without `../shared/data` the bench says so loudly and uses a synthetic 22-joint clip.
//!
//! Run: `cargo bench --bench kinematics`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::{DQuat, DVec3};
use styledb::kinematics::{forward_clip, forward_frame};

const CLIP: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../shared/data/bandai-namco-1/dataset-1_walk_normal_001.bvh"
);

/// A Bandai-like file: a 22-joint tree (root, spine chain, two arms, two legs) of 6 channels
/// per joint, `frames` frames of smoothly varying angles.
fn synthetic_bvh(frames: usize) -> String {
    use std::fmt::Write;
    // Parent of each joint in depth-first order, like the Bandai skeleton.
    const PARENTS: [Option<usize>; 22] = [
        None,
        Some(0),
        Some(1),
        Some(2),
        Some(3),
        Some(4),
        Some(3),
        Some(6),
        Some(7),
        Some(8),
        Some(3),
        Some(10),
        Some(11),
        Some(12),
        Some(1),
        Some(14),
        Some(15),
        Some(16),
        Some(1),
        Some(18),
        Some(19),
        Some(20),
    ];
    let depth = |mut j: usize| {
        let mut d = 0;
        while let Some(p) = PARENTS[j] {
            d += 1;
            j = p;
        }
        d
    };
    let mut s = String::from("HIERARCHY\n");
    for j in 0..PARENTS.len() {
        let d = depth(j);
        let pad = "\t".repeat(d);
        let kind = if j == 0 { "ROOT" } else { "JOINT" };
        writeln!(s, "{pad}{kind} joint_{j}\n{pad}{{").unwrap();
        writeln!(s, "{pad}\tOFFSET 1.0 {:.1} 0.5", 5.0 + j as f64).unwrap();
        writeln!(
            s,
            "{pad}\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
        )
        .unwrap();
        // Close this block and any ancestors the next joint does not descend from.
        let next_depth = if j + 1 < PARENTS.len() {
            depth(j + 1)
        } else {
            0
        };
        if next_depth <= d {
            writeln!(
                s,
                "{pad}\tEnd Site\n{pad}\t{{\n{pad}\t\tOFFSET 0 1 0\n{pad}\t}}"
            )
            .unwrap();
            for k in (next_depth..=d).rev() {
                writeln!(s, "{}}}", "\t".repeat(k)).unwrap();
            }
        }
    }
    writeln!(s, "MOTION\nFrames: {frames}\nFrame Time: 0.033333").unwrap();
    for f in 0..frames {
        for j in 0..PARENTS.len() {
            let t = f as f64 * 0.1 + j as f64;
            write!(
                s,
                "{} 1.0 {:.1} 0.5 {:.4} {:.4} {:.4}",
                if j == 0 { "" } else { " " },
                5.0 + j as f64,
                30.0 * t.sin(),
                20.0 * (1.3 * t).cos(),
                10.0 * (0.7 * t).sin()
            )
            .unwrap();
        }
        s.push('\n');
    }
    s
}

fn load_motion() -> styledb::Motion {
    if std::env::var_os("STYLEDB_BENCH_SYNTHETIC").is_none() && std::path::Path::new(CLIP).is_file()
    {
        return styledb::read_motion(CLIP).unwrap_or_else(|e| panic!("{e}"));
    }
    eprintln!();
    eprintln!("=====================================================================");
    eprintln!("NOTE: kinematics: {CLIP} is missing (or STYLEDB_BENCH_SYNTHETIC is set);");
    eprintln!("NOTE: benchmarking a SYNTHETIC 22-joint clip, NOT real motion capture.");
    eprintln!("=====================================================================");
    eprintln!();
    let bvh = styledb::bvh::from_str(&synthetic_bvh(200), "synthetic.bvh").unwrap();
    styledb::Motion::from_bvh(bvh, "synthetic.bvh").unwrap()
}

fn bench_fk(c: &mut Criterion) {
    let motion = load_motion();
    let (skeleton, clip) = (&motion.skeleton, &motion.clip);
    let frames = clip.frame_count();
    let n = skeleton.joint_count();
    eprintln!("kinematics: {n} joints, {frames} frames");

    let mut group = c.benchmark_group("kinematics");
    group.throughput(Throughput::Elements(frames as u64));
    group.measurement_time(Duration::from_secs(5));
    group.bench_function("forward_clip", |b| {
        b.iter(|| black_box(forward_clip(black_box(skeleton), black_box(clip))))
    });
    let mut gp = vec![DVec3::ZERO; n];
    let mut gr = vec![DQuat::IDENTITY; n];
    group.bench_function("forward_frame_reused_buffers", |b| {
        b.iter(|| {
            for f in 0..frames {
                forward_frame(
                    black_box(skeleton),
                    clip.local_translations(f),
                    clip.local_rotations(f),
                    &mut gp,
                    &mut gr,
                );
                black_box((&gp, &gr));
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench_fk);
criterion_main!(benches);
