//! The README's main job: the whole pipeline on the sample motions embedded in the binary.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use styledb::apply::{ApplyOptions, apply_clip};
use styledb::evaluate::Prepared;
use styledb::features::extract;

#[derive(clap::Args)]
pub struct Args {
    /// Folder for the results (created if missing).
    #[arg(long, default_value = "out")]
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

fn sample(name: &str) -> Result<(styledb::Motion, Prepared)> {
    let text = SAMPLES
        .iter()
        .find(|s| s.0 == name)
        .map(|s| s.1)
        .with_context(|| format!("no embedded sample {name}"))?;
    let file = format!("data/{name}.bvh");
    let motion = styledb::Motion::from_bvh(styledb::bvh::from_str(text, &file)?, &file)?;
    let prepared = Prepared::new(&file, motion.skeleton.clone(), &motion.clip)?;
    Ok((motion, prepared))
}

/// Mean forward tilt of the hips-to-shoulders line, degrees.
fn trunk_tilt(p: &Prepared, clip: &styledb::Clip) -> f64 {
    let poses = styledb::kinematics::forward_clip(&p.skeleton, clip);
    let r = &p.roles;
    let n = poses.frame_count();
    (0..n)
        .map(|f| {
            let gp = poses.global_positions(f);
            let hips = 0.5 * (gp[r.legs[0].thigh] + gp[r.legs[1].thigh]);
            let top = 0.5 * (gp[r.arms[0].upper_arm] + gp[r.arms[1].upper_arm]);
            (top - hips).z.atan2((top - hips).y).to_degrees()
        })
        .sum::<f64>()
        / n as f64
}

pub fn run(args: Args) -> Result<()> {
    let started = std::time::Instant::now();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let (_, base) = sample("walk_neutral")?;
    let inputs = [sample("run_neutral")?, sample("walkback_neutral")?];
    let mut report = String::from(
        "styledb demo: styles extracted from the sample walks, applied to a run and a backward walk\n\n",
    );
    let _ = writeln!(
        report,
        "{:<26} {:>7} {:>7} {:>9} {:>9}",
        "output", "frames", "in", "tilt in", "tilt out"
    );
    let mut written = Vec::new();
    for style in ["tired", "happy", "proud", "sad", "lean15"] {
        let (_, reference) = sample(&format!("walk_{style}"))?;
        let features = extract(
            &base.analysis,
            &base.name,
            &reference.analysis,
            &reference.name,
        )?;
        let feature_path = args.out.join(format!("{style}.sfeat"));
        styledb::codec::write_file(&features, &feature_path)?;
        written.push(feature_path);
        for (motion, input) in &inputs {
            let styled = apply_clip(
                &features,
                &input.skeleton,
                &input.roles,
                &input.analysis,
                input.period,
                ApplyOptions::default(),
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
                "{:<26} {:>7} {:>7} {:>8.1}° {:>8.1}°",
                path.file_name().unwrap_or_default().to_string_lossy(),
                bvh.frame_count,
                input.analysis.clip.frame_count(),
                trunk_tilt(input, &input.analysis.clip),
                trunk_tilt(input, &styled.clip)
            );
            written.push(path);
        }
    }
    let _ = writeln!(
        report,
        "\nThe lean15 style leans only the trunk (by {:.1}° on the walk): its outputs lean by about as much.",
        trunk_tilt(&sample("walk_lean15")?.1, &sample("walk_lean15")?.0.clip)
            - trunk_tilt(&base, &base.analysis.clip)
    );
    let report_path = args.out.join("report.txt");
    std::fs::write(&report_path, &report)
        .with_context(|| format!("writing {}", report_path.display()))?;
    print!("{report}");
    println!(
        "\nwrote {} files to {}/ in {:.2} s:",
        written.len() + 1,
        args.out.display(),
        started.elapsed().as_secs_f64()
    );
    for p in written.iter().chain([&report_path]) {
        println!("  {}", p.display());
    }
    Ok(())
}
