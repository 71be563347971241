use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use styledb::apply::{ApplyOptions, Parts};
use styledb::features::StyleFeatures;

use crate::batch::{self, Job, Plan};
use crate::common::{KeyList, prepare_quietly};
use crate::output::{MotionFormat, shown, write_motion};

#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  styledb apply --feature tired.sfeat run.bvh -o tired_run.bvh
  styledb apply --feature tired.sfeat run.bvh -o tired_run.glb
  styledb apply --feature tired.sfeat clips/ more.bvh -o styled/ --format glb")]
pub struct Args {
    /// The style features (from `styledb extract`).
    #[arg(long)]
    feature: PathBuf,
    /// The motions to style: BVH files, or folders of them.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Where to write: a file for one input (BVH, or glTF when named .glb or .gltf; `-` for
    /// standard output), or a folder ending in '/' for one file per input, named
    /// INPUT_STYLE.bvh after the feature file.
    #[arg(short, long)]
    output: PathBuf,
    /// The format of the files written into an output folder.
    #[arg(long, value_enum)]
    format: Option<MotionFormat>,
    /// How much of the style: 0 none, 1 as extracted, 2 twice as much, negative the opposite.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true,
          value_parser = styledb::style::validate::parse_scale)]
    scale: f64,
    /// Keytimes of the input (else its sidecar, else automatic); one input only.
    #[arg(long, value_name = "LIST")]
    keys: Option<KeyList>,
    /// Apply only these parts: temporal, keyposes, trajectories (comma-separated).
    #[arg(long, value_name = "PARTS")]
    only: Option<Parts>,
    /// A rig file overriding joint roles of the inputs.
    #[arg(long, value_name = "FILE")]
    rig: Option<PathBuf>,
    /// Overwrite an input when -o names it.
    #[arg(long)]
    force: bool,
    /// Also write each output's keytimes beside it (OUTPUT.keys), where the input's keytimes
    /// fell in the styled motion, so that later commands find them.
    #[arg(long)]
    write_keys: bool,
    /// How the postural change is carried over: paper (key poses and trajectory deltas) or
    /// statistics (each posture number's mean shifted and spread scaled as the example's).
    #[arg(long, default_value = "paper", value_name = "HOW")]
    transfer: styledb::apply::Transfer,
    #[command(flatten)]
    talk: crate::common::Quiet,
}

/// Styles one file; the note says what was written.
fn style_file(args: &Args, features: &StyleFeatures, job: &Job, quiet: bool) -> Result<String> {
    let input = prepare_quietly(&job.input, args.keys.as_ref(), args.rig.as_ref(), quiet)?;
    let options = ApplyOptions {
        scale: args.scale,
        parts: args.only.unwrap_or_default(),
        transfer: args.transfer,
    };
    let styled = input.styled(features, options).with_context(|| {
        format!(
            "applying {} to {}",
            args.feature.display(),
            job.input.display()
        )
    })?;
    write_motion(&input.skeleton, &styled.clip, None, &job.output)?;
    if args.write_keys && job.output != Path::new("-") {
        let count = input.keys().len();
        let keys = &styled.keys[styled.own_keys..styled.own_keys + count];
        let comment = format!(
            "keytimes of {} styled by {} (the input's {:?})",
            job.output.display(),
            args.feature.display(),
            input.keys()
        );
        styledb::keytimes::write_sidecar(&job.output, keys, &comment)?;
    }
    Ok(format!(
        "wrote {}: {} frames ({} in), scale {}",
        shown(&job.output),
        styled.clip.frame_count(),
        input.source_clip.frame_count(),
        args.scale
    ))
}

pub fn run(args: Args) -> Result<()> {
    if !args.scale.is_finite() {
        bail!("--scale must be a finite number");
    }
    let label = args
        .feature
        .file_stem()
        .map_or_else(|| "styled".into(), |s| s.to_string_lossy().into_owned());
    let plan = batch::plan(&args.inputs, &args.output, &label, args.format, args.force)?;
    let features = styledb::codec::read_file(&args.feature)?;
    match plan {
        Plan::One(job) => {
            let note = style_file(&args, &features, &job, args.talk.quiet)?;
            eprintln!("{note}");
        }
        Plan::Many(jobs) => {
            if args.keys.is_some() {
                bail!("--keys is for one input; give each file a .keys sidecar instead");
            }
            batch::run(&jobs, "styled", |job| {
                style_file(&args, &features, job, true)
            })?;
        }
    }
    Ok(())
}
