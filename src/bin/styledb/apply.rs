use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use styledb::apply::{ApplyOptions, Parts};

use crate::common::{KeyList, prepare};

#[derive(clap::Args)]
pub struct Args {
    /// The style features (from `styledb extract`).
    #[arg(long)]
    feature: PathBuf,
    /// The motion to style.
    input: PathBuf,
    /// Where to write the styled motion.
    #[arg(short, long)]
    output: PathBuf,
    /// How much of the style: 0 none, 1 as extracted, 2 twice as much, negative the opposite.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true,
          value_parser = styledb::style::validate::parse_scale)]
    scale: f64,
    /// Keytimes of the input (else its sidecar, else automatic).
    #[arg(long, value_name = "LIST")]
    keys: Option<KeyList>,
    /// Apply only these parts: temporal, keyposes, trajectories (comma-separated).
    #[arg(long, value_name = "PARTS")]
    only: Option<Parts>,
    /// A rig file overriding joint roles of the input.
    #[arg(long, value_name = "FILE")]
    rig: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<()> {
    if !args.scale.is_finite() {
        bail!("--scale must be a finite number");
    }
    let features = styledb::codec::read_file(&args.feature)?;
    let input = prepare(&args.input, args.keys.as_ref(), args.rig.as_ref())?;
    let options = ApplyOptions {
        scale: args.scale,
        parts: args.only.unwrap_or_default(),
        ..ApplyOptions::default()
    };
    let styled = input.styled(&features, options).with_context(|| {
        format!(
            "applying {} to {}",
            args.feature.display(),
            args.input.display()
        )
    })?;
    let bvh = styled.clip.to_bvh(&input.skeleton, None)?;
    styledb::bvh::write_file(&bvh, &args.output)?;
    eprintln!(
        "wrote {}: {} frames ({} in), scale {}",
        args.output.display(),
        bvh.frame_count,
        input.source_clip.frame_count(),
        args.scale
    );
    Ok(())
}
