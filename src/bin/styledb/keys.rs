use std::path::PathBuf;

use anyhow::{Result, bail};
use serde::Serialize;
use styledb::contacts::{ContactParams, detect as detect_contacts};
use styledb::keytimes::{self, Detection};
use styledb::library::validate::printable;

use crate::common::load;

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb keys walk.bvh --write")]
pub struct Args {
    /// BVH files.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Write each file's keytimes to its sidecar (FILE.keys).
    #[arg(long)]
    write: bool,
    /// Print JSON: one object per file.
    #[arg(long)]
    json: bool,
    /// A rig file overriding joint roles.
    #[arg(long, value_name = "FILE")]
    rig: Option<PathBuf>,
}

#[derive(Serialize)]
struct Report {
    file: String,
    #[serde(flatten)]
    detection: Detection,
    frames: usize,
    left_strikes: Vec<usize>,
    right_strikes: Vec<usize>,
    sidecar: Option<String>,
}

pub fn run(args: Args) -> Result<()> {
    let mut reports = Vec::new();
    let mut failed = 0;
    for path in &args.files {
        let (motion, roles, poses) = match load(path, args.rig.as_ref()) {
            Ok(x) => x,
            Err(e) => {
                eprintln!("error: {e:#}");
                failed += 1;
                continue;
            }
        };
        let detection = keytimes::detect_with_poses(&motion.skeleton, &roles, &motion.clip, &poses);
        let contacts = detect_contacts(
            &motion.skeleton,
            &roles,
            &poses,
            motion.clip.frame_time(),
            &ContactParams::default(),
        );
        let sidecar = if args.write {
            let comment = format!(
                "keytimes of {} ({}), written by styledb keys",
                path.display(),
                detection.method
            );
            Some(
                keytimes::write_sidecar(path, &detection.keys, &comment)?
                    .display()
                    .to_string(),
            )
        } else {
            None
        };
        let report = Report {
            file: path.display().to_string(),
            frames: motion.clip.frame_count(),
            left_strikes: contacts.strikes(0),
            right_strikes: contacts.strikes(1),
            detection,
            sidecar,
        };
        if !args.json {
            outln!("{}", printable(&report.file))?;
            let keys: Vec<String> = report
                .detection
                .keys
                .iter()
                .map(|k| k.to_string())
                .collect();
            outln!("  keytimes  {}", keys.join(" "))?;
            outln!(
                "  kind      {}{}",
                if report.detection.cyclic {
                    "cyclic"
                } else {
                    "non-cyclic"
                },
                if report.detection.loop_period.is_some() {
                    ", one-cycle loop"
                } else {
                    ""
                }
            )?;
            outln!("  method    {}", report.detection.method)?;
            outln!("  frames    {}", report.frames)?;
            outln!(
                "  strikes   left {:?}, right {:?}",
                report.left_strikes,
                report.right_strikes
            )?;
            if let Some(s) = &report.sidecar {
                outln!("  wrote     {}", printable(s))?;
            }
        }
        reports.push(report);
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&reports)?)?;
    }
    if failed > 0 {
        bail!("{failed} of {} files could not be read", args.files.len());
    }
    Ok(())
}
