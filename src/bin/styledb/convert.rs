use std::path::PathBuf;

use anyhow::{Context, Result};
use styledb::edit::{self, FrameRange};
use styledb::euler::RotationOrder;

use crate::output::{check_file, shown, write_motion};

#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  styledb convert take.bvh -o take.glb
  styledb convert take.bvh --frames 10..110 --fps 60 --rotation-order ZXY -o short.bvh")]
pub struct Args {
    /// The BVH file to read.
    input: PathBuf,
    /// Where to write the result: BVH, or glTF when named .glb or .gltf; `-` for standard
    /// output (BVH).
    #[arg(short, long)]
    output: PathBuf,
    /// Overwrite the input itself when -o names it.
    #[arg(long)]
    force: bool,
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
    check_file(&args.output, &[&args.input], args.force)?;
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
    let format = write_motion(&skeleton, &clip, source.as_ref(), &args.output)?;
    eprintln!(
        "wrote {} ({}): {} frames at {:.4} fps, {} joints",
        shown(&args.output),
        format.extension(),
        clip.frame_count(),
        1.0 / clip.frame_time(),
        skeleton.joint_count()
    );
    Ok(())
}
