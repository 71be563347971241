use std::path::PathBuf;

use anyhow::{Context, Result};
use styledb::edit::{self, FrameRange};
use styledb::euler::RotationOrder;

#[derive(clap::Args)]
pub struct Args {
    /// The BVH file to read.
    input: PathBuf,
    /// Where to write the result.
    #[arg(short, long)]
    output: PathBuf,
    /// Keep only these frames (0-based): 10..50 (end excluded), 10..=49, 10.. or ..50.
    #[arg(long, value_name = "A..B")]
    frames: Option<FrameRange>,
    /// Resample to this many frames per second (translations lerped, rotations slerped).
    #[arg(long, value_name = "N")]
    fps: Option<f64>,
    /// Re-express every joint's rotation channels in this order (e.g. ZXY); world positions
    /// do not change.
    #[arg(long, value_name = "XYZ")]
    rotation_order: Option<RotationOrder>,
}

pub fn run(args: Args) -> Result<()> {
    let motion = styledb::read_motion(&args.input)?;
    let mut skeleton = motion.skeleton;
    let mut clip = motion.clip;
    let mut source = Some(motion.source);
    if let Some(range) = args.frames {
        clip = edit::trim(&clip, range).context("--frames")?;
        source = source
            .map(|s| edit::trim_bvh(&s, range))
            .transpose()
            .context("--frames")?;
    }
    if let Some(fps) = args.fps {
        clip = edit::resample(&clip, fps).context("--fps")?;
        source = None;
    }
    if let Some(order) = args.rotation_order {
        skeleton = edit::with_rotation_order(&skeleton, order);
        source = None;
    }
    // Unresampled, unreordered frames keep the file's own angles (not just equal rotations).
    let bvh = clip.to_bvh(&skeleton, source.as_ref())?;
    styledb::bvh::write_file(&bvh, &args.output)?;
    eprintln!(
        "wrote {}: {} frames at {:.4} fps, {} joints",
        args.output.display(),
        bvh.frame_count,
        1.0 / bvh.frame_time,
        bvh.joints.len()
    );
    Ok(())
}
