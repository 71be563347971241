use std::path::PathBuf;

use anyhow::{Context, Result};
use styledb::features::extract;
use styledb::style::validate::check_same_skeleton;

use crate::common::{KeyList, prepare};

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb extract --base walk.bvh --reference tired_walk.bvh -o tired.sfeat")]
pub struct Args {
    /// The neutral example motion.
    #[arg(long)]
    base: PathBuf,
    /// The styled example motion of the same action.
    #[arg(long)]
    reference: PathBuf,
    /// Where to write the style features.
    #[arg(short, long)]
    output: PathBuf,
    /// Keytimes of the base motion (else its sidecar, else automatic).
    #[arg(long, value_name = "LIST")]
    base_keys: Option<KeyList>,
    /// Keytimes of the reference motion (else its sidecar, else automatic).
    #[arg(long, value_name = "LIST")]
    reference_keys: Option<KeyList>,
    /// A rig file overriding joint roles (used for both motions).
    #[arg(long, value_name = "FILE")]
    rig: Option<PathBuf>,
    /// Extract even when base and reference have different skeletons (joint names,
    /// hierarchy or proportions).
    #[arg(long)]
    allow_different_skeletons: bool,
    #[command(flatten)]
    pub talk: crate::common::Quiet,
}

pub fn run(args: Args) -> Result<()> {
    crate::common::set_quiet(args.talk.quiet);
    let base = prepare(&args.base, args.base_keys.as_ref(), args.rig.as_ref())?;
    let reference = prepare(
        &args.reference,
        args.reference_keys.as_ref(),
        args.rig.as_ref(),
    )?;
    if !args.allow_different_skeletons {
        check_same_skeleton(&base.skeleton, &reference.skeleton).with_context(|| {
            format!(
                "{} and {} do not share a skeleton (--allow-different-skeletons extracts anyway)",
                args.base.display(),
                args.reference.display()
            )
        })?;
    }
    let features = extract(
        &base.analysis,
        &args.base.display().to_string(),
        &reference.analysis,
        &args.reference.display().to_string(),
    )?;
    styledb::codec::write_file(&features, &args.output).with_context(|| {
        format!(
            "writing the features of {} → {}",
            args.base.display(),
            args.reference.display()
        )
    })?;
    let ratios: Vec<String> = features
        .duration_ratios
        .iter()
        .map(|r| format!("{r:.2}"))
        .collect();
    eprintln!(
        "wrote {}: {} segments, duration ratios {}",
        args.output.display(),
        features.segment_count(),
        ratios.join(" ")
    );
    Ok(())
}
