//! Style transfer speed on a walk pair: feature extraction (with and without the analysis of
//! both motions) and application (whole clips in frames per second, and one frame).
//!
//! Goals from the issue: extraction of a walk pair ≤ 5 ms; application ≥ 100,000 frames/s on
//! one core, IK included.
//!
//! Uses the Bandai-Namco walks in `../shared/data`; without them the bench says so loudly and
//! uses the sample motions committed in `data/`.
//!
//! Run: `cargo bench --bench transfer`.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use styledb::apply::{ApplyOptions, FrameApplier, InputFrame, SegmentTime, apply_clip};
use styledb::body::analysis::AnalysedMotion;
use styledb::features::extract;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data");
const LOCAL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data");

/// The motions benchmarked: base, reference, and the inputs the features are applied to.
struct Files {
    base: PathBuf,
    reference: PathBuf,
    /// (label, path) of each input.
    inputs: Vec<(&'static str, PathBuf)>,
}

fn files() -> Files {
    let bandai = Path::new(SHARED).join("bandai-namco-1");
    let b = |f: &str| bandai.join(format!("dataset-1_{f}_001.bvh"));
    let shared = Files {
        base: b("walk_normal"),
        reference: b("walk_tired"),
        inputs: vec![
            ("run_normal", b("run_normal")),
            ("walk_normal", b("walk_normal")),
        ],
    };
    if shared.base.is_file()
        && shared.reference.is_file()
        && shared.inputs.iter().all(|(_, p)| p.is_file())
    {
        return shared;
    }
    eprintln!();
    eprintln!("=====================================================================");
    eprintln!("NOTE: transfer: the Bandai walks in {SHARED} are missing;");
    eprintln!("NOTE: benchmarking the SAMPLE motions in data/ instead.");
    eprintln!("=====================================================================");
    eprintln!();
    let l = |f: &str| Path::new(LOCAL).join(f);
    Files {
        base: l("walk_neutral.bvh"),
        reference: l("walk_tired.bvh"),
        inputs: vec![
            ("run_neutral", l("run_neutral.bvh")),
            ("walk_neutral", l("walk_neutral.bvh")),
        ],
    }
}

fn read(path: &Path) -> styledb::Motion {
    styledb::read_motion(path).unwrap_or_else(|e| panic!("{e}"))
}

fn prepare(path: &Path, motion: &styledb::Motion) -> AnalysedMotion {
    AnalysedMotion::automatic(
        &path.display().to_string(),
        motion.skeleton.clone(),
        &motion.clip,
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn bench_transfer(c: &mut Criterion) {
    let files = files();
    let (base_motion, reference_motion) = (read(&files.base), read(&files.reference));
    let base = prepare(&files.base, &base_motion);
    let reference = prepare(&files.reference, &reference_motion);
    let features = extract(
        &base.analysis,
        &base.name,
        &reference.analysis,
        &reference.name,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "transfer: base {} ({} frames, keys {:?}), reference {} ({} frames, keys {:?})",
        files.base.display(),
        base_motion.clip.frame_count(),
        base.analysis.keys,
        files.reference.display(),
        reference_motion.clip.frame_count(),
        reference.analysis.keys,
    );

    let mut group = c.benchmark_group("extract");
    group.sample_size(20);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(3));
    group.bench_function("walk_pair", |b| {
        b.iter(|| {
            black_box(extract(
                black_box(&base.analysis),
                &base.name,
                black_box(&reference.analysis),
                &reference.name,
            ))
        })
    });
    group.bench_function("walk_pair_with_analysis", |b| {
        b.iter(|| {
            let base = prepare(&files.base, black_box(&base_motion));
            let reference = prepare(&files.reference, black_box(&reference_motion));
            black_box(extract(
                &base.analysis,
                &base.name,
                &reference.analysis,
                &reference.name,
            ))
        })
    });
    group.finish();

    let options = ApplyOptions::default();
    let mut group = c.benchmark_group("apply");
    group.sample_size(20);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(3));
    for (label, path) in &files.inputs {
        let motion = read(path);
        let input = prepare(path, &motion);
        let run = || {
            apply_clip(
                &features,
                &input.skeleton,
                &input.roles,
                &input.analysis,
                input.looping(),
                options,
            )
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        };
        let out_frames = run().clip.frame_count();
        eprintln!(
            "transfer: input {} ({} frames in, analysed {} frames, keys {:?}) -> {out_frames} \
             frames out",
            path.display(),
            motion.clip.frame_count(),
            input.analysis.clip.frame_count(),
            input.analysis.keys,
        );
        group.throughput(Throughput::Elements(out_frames as u64));
        group.bench_function(format!("frames/{label}"), |b| b.iter(|| black_box(run())));
    }

    // One frame, built the way apply_clip builds it: the middle of the input's first segment.
    let (_, path) = &files.inputs[0];
    let motion = read(path);
    let input = prepare(path, &motion);
    let a = &input.analysis;
    let applier = FrameApplier::new(
        &features,
        &input.skeleton,
        &input.roles,
        a,
        &a.keys,
        options,
    );
    let frame = (a.keys[0] + a.keys[1]) / 2;
    let t = (frame - a.keys[0]) as f64 / (a.keys[1] - a.keys[0]) as f64;
    let n_in = a.clip.frame_count();
    let (va, vb) = (frame.saturating_sub(1), (frame + 1).min(n_in - 1));
    let velocity = (a.track.pelvis_absolute[vb] - a.track.pelvis_absolute[va])
        / ((vb - va) as f64 * a.clip.frame_time());
    let feet = [input.roles.legs[0].foot, input.roles.legs[1].foot];
    let input_frame = InputFrame {
        local_translations: a.clip.local_translations(frame),
        local_rotations: a.clip.local_rotations(frame),
        heading: a.track.headings[frame],
        pelvis_absolute: a.track.pelvis_absolute[frame],
        pelvis_absolute_velocity: velocity,
        planted: std::array::from_fn(|s| f64::from(u8::from(a.contacts.feet[s][frame]))),
        footprints: std::array::from_fn(|s| {
            (
                a.poses.global_positions(frame)[feet[s]],
                a.poses.global_rotations(frame)[feet[s]],
            )
        }),
        footprint_shift: [glam::DVec3::ZERO; 2],
        swing_shift: [glam::DVec3::ZERO; 2],
        on_toe: [0.0; 2],
        landing: [1.0; 2],
    };
    let at = SegmentTime::In {
        input: 0,
        feature: 0,
        t,
    };
    group.throughput(Throughput::Elements(1));
    group.bench_function("frame_applier_one_frame", |b| {
        b.iter(|| black_box(applier.apply(black_box(&input_frame), black_box(at))))
    });
    group.finish();
}

criterion_group!(benches, bench_transfer);
criterion_main!(benches);
