//! The README's main job: the whole pipeline on the sample motions embedded in the binary.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use styledb::apply::ApplyOptions;
use styledb::body::analysis::AnalysedMotion;
use styledb::contacts::{ContactParams, detect};
use styledb::library::choice::{ChoiceRequest, choose};
use styledb::picture::{StripRow, View, filmstrip};
use styledb::store::{MotionRecord, Store, content_hash, skeleton_signature};

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb demo -o out")]
pub struct Args {
    /// Folder for the results (created if missing; `--out` also works).
    #[arg(
        short = 'o',
        long = "output",
        visible_alias = "out",
        default_value = "out"
    )]
    out: PathBuf,
}

/// The sample motions of `data/`, embedded so that the demo runs from anywhere.
const SAMPLES: [(&str, &str); 8] = [
    (
        "walk_neutral",
        include_str!("../../../data/walk_neutral.bvh"),
    ),
    ("walk_tired", include_str!("../../../data/walk_tired.bvh")),
    ("walk_happy", include_str!("../../../data/walk_happy.bvh")),
    ("walk_proud", include_str!("../../../data/walk_proud.bvh")),
    ("walk_sad", include_str!("../../../data/walk_sad.bvh")),
    ("walk_lean15", include_str!("../../../data/walk_lean15.bvh")),
    ("run_neutral", include_str!("../../../data/run_neutral.bvh")),
    (
        "walkback_neutral",
        include_str!("../../../data/walkback_neutral.bvh"),
    ),
];

pub(crate) fn sample(name: &str) -> Result<(styledb::Motion, AnalysedMotion)> {
    let text = sample_text(name)?;
    let file = format!("data/{name}.bvh");
    let motion = styledb::Motion::from_bvh(styledb::bvh::from_str(text, &file)?, &file)?;
    let prepared = AnalysedMotion::automatic(&file, motion.skeleton.clone(), &motion.clip)?;
    Ok((motion, prepared))
}

fn sample_text(name: &str) -> Result<&'static str> {
    SAMPLES
        .iter()
        .find(|s| s.0 == name)
        .map(|s| s.1)
        .with_context(|| format!("no embedded sample {name}"))
}

/// The library's record of a sample motion.
fn record(name: &str, motion: &styledb::Motion, p: &AnalysedMotion) -> Result<MotionRecord> {
    Ok(MotionRecord {
        content_hash: content_hash(sample_text(name)?.as_bytes()),
        name: format!("{name}.bvh"),
        source_path: Some(format!("data/{name}.bvh")),
        skeleton_signature: skeleton_signature(&motion.skeleton),
        frames: motion.clip.frame_count(),
        frame_rate: 1.0 / motion.clip.frame_time(),
        keytimes: p.analysis.keys.clone(),
        descriptors: styledb::descriptors::describe(&p.analysis, Some("walk")),
    })
}

/// Mean forward lean of the trunk, degrees.
fn trunk_tilt(p: &AnalysedMotion, clip: &styledb::Clip) -> f64 {
    styledb::evaluate::mean_trunk_lean(&p.skeleton, &p.roles, clip)
}

pub fn run(args: Args) -> Result<()> {
    let started = std::time::Instant::now();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    // A fresh library each run, so that the demo's numbers are its own.
    let db = args.out.join("styledb.sqlite");
    for suffix in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{suffix}", db.display()));
    }
    let mut store = Store::open(&db)?;
    let (base_motion, base) = sample("walk_neutral")?;
    let base_record = record("walk_neutral", &base_motion, &base)?;
    let styles = ["tired", "happy", "proud", "sad", "lean15"];
    for style in styles {
        let name = format!("walk_{style}");
        let (motion, reference) = sample(&name)?;
        let features = base.features_to(&reference)?;
        let added = store.add(
            style,
            &base_record,
            &record(&name, &motion, &reference)?,
            &features,
            None,
        )?;
        outln!("library: added '{style}' as feature set {}", added.id)?;
    }
    let inputs = [sample("run_neutral")?, sample("walkback_neutral")?];
    let mut report = String::from(
        "styledb demo: styles extracted from the sample walks into a library, queried for a run and a backward walk\n\n",
    );
    let _ = writeln!(
        report,
        "{:<26} {:>8} {:>7} {:>7} {:>9} {:>9}",
        "output", "feature", "frames", "in", "tilt in", "tilt out"
    );
    let mut written = vec![db.clone()];
    let mut strip_inputs = Vec::new();
    for style in styles {
        for (motion, input) in &inputs {
            let descriptors = styledb::descriptors::describe(&input.analysis, None);
            let choice = choose(
                &store,
                &ChoiceRequest {
                    style,
                    input: &descriptors,
                    pinned: None,
                    only: None,
                    top: 1,
                },
            )?;
            let styled = input.styled(
                &choice.features,
                choice.options(ApplyOptions::default().scale),
            )?;
            let stem = input
                .name
                .trim_start_matches("data/")
                .trim_end_matches(".bvh");
            let action = stem.trim_end_matches("_neutral");
            let path = args.out.join(format!("{action}_{style}.bvh"));
            let bvh = styled.clip.to_bvh(&motion.skeleton, None)?;
            styledb::bvh::write_file(&bvh, &path)?;
            let _ = writeln!(
                report,
                "{:<26} {:>8} {:>7} {:>7} {:>8.1}° {:>8.1}°",
                path.file_name().unwrap_or_default().to_string_lossy(),
                choice.id,
                bvh.frame_count,
                input.analysis.clip.frame_count(),
                trunk_tilt(input, &input.analysis.clip),
                trunk_tilt(input, &styled.clip)
            );
            let what = if action == "run" { "run" } else { "walk back" };
            strip_inputs.push((format!("{style} {what}"), input, styled));
            written.push(path);
        }
    }
    let _ = writeln!(
        report,
        "\nThe lean15 style leans only the trunk (by {:.1}° on the walk): its outputs lean by about as much.",
        trunk_tilt(&sample("walk_lean15")?.1, &sample("walk_lean15")?.0.clip)
            - trunk_tilt(&base, &base.analysis.clip)
    );
    // A picture: each neutral input above every style made of it, planted feet marked.
    let poses = |p: &AnalysedMotion, clip: &styledb::Clip| {
        styledb::kinematics::forward_clip(&p.skeleton, clip)
    };
    let mut clips = Vec::new();
    for ((_, input), what) in inputs.iter().zip(["run", "walk back"]) {
        clips.push((
            format!("neutral {what}"),
            input,
            input.analysis.clip.frame_time(),
            poses(input, &input.analysis.clip),
        ));
        for (label, p, styled) in strip_inputs.iter().filter(|s| std::ptr::eq(s.1, input)) {
            clips.push((
                label.clone(),
                *p,
                styled.clip.frame_time(),
                poses(p, &styled.clip),
            ));
        }
    }
    let contacts: Vec<_> = clips
        .iter()
        .map(|(_, p, frame_time, poses)| {
            detect(
                &p.skeleton,
                &p.roles,
                poses,
                *frame_time,
                &ContactParams::default(),
            )
        })
        .collect();
    let rows: Vec<StripRow> = clips
        .iter()
        .zip(&contacts)
        .map(|((label, p, frame_time, poses), contacts)| StripRow {
            label: label.clone(),
            skeleton: &p.skeleton,
            poses,
            frames: StripRow::pick_frames(poses.frame_count(), Some(8), None),
            feet: StripRow::feet_of([p.roles.legs[0].foot, p.roles.legs[1].foot], contacts),
            frame_time: *frame_time,
        })
        .collect();
    let picture = args.out.join("runs.png");
    std::fs::write(&picture, filmstrip(&rows, View::Side, 140))
        .with_context(|| format!("writing {}", picture.display()))?;
    written.push(picture);
    let report_path = args.out.join("report.txt");
    std::fs::write(&report_path, &report)
        .with_context(|| format!("writing {}", report_path.display()))?;
    outln!("{}", report.trim_end_matches('\n'))?;
    outln!(
        "\nwrote {} files to {}/ in {:.2} s:",
        written.len() + 1,
        args.out.display(),
        started.elapsed().as_secs_f64()
    )?;
    for p in written.iter().chain([&report_path]) {
        outln!("  {}", p.display())?;
    }
    Ok(())
}
