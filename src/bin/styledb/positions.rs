use std::io::Write;
use std::path::PathBuf;

use anyhow::{Result, bail};
use serde::Serialize;
use styledb::edit::FrameRange;
use styledb::kinematics::forward_clip;
use styledb::library::validate::printable;

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb positions walk.bvh --every 10 --json")]
pub struct Args {
    /// The BVH file.
    file: PathBuf,
    /// Every K-th frame only.
    #[arg(long, default_value_t = 1, value_name = "K")]
    every: usize,
    /// Only these frames (0-based): 10..50, 10..=49, 10.. or ..50.
    #[arg(long, value_name = "A..B")]
    frames: Option<FrameRange>,
    /// JSON: {"joints": [...], "frame_indices": [...], "positions": [[[x, y, z], ...], ...]}.
    /// Without it, CSV: frame,joint,x,y,z.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Positions<'a> {
    joints: &'a [String],
    frame_indices: Vec<usize>,
    positions: Vec<Vec<[f64; 3]>>,
}

pub fn run(args: Args) -> Result<()> {
    if args.every == 0 {
        bail!("--every must be at least 1");
    }
    let motion = styledb::read_motion(&args.file)?;
    let frames = motion.clip.frame_count();
    let range = match args.frames {
        Some(r) => r.resolve(frames)?,
        None => 0..frames,
    };
    let poses = forward_clip(&motion.skeleton, &motion.clip);
    let indices: Vec<usize> = range.step_by(args.every).collect();
    let names = motion.skeleton.names();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if args.json {
        let positions = indices
            .iter()
            .map(|&f| {
                poses
                    .global_positions(f)
                    .iter()
                    .map(|p| p.to_array())
                    .collect()
            })
            .collect();
        let doc = Positions {
            joints: names,
            frame_indices: indices,
            positions,
        };
        serde_json::to_writer(&mut out, &doc)?;
        writeln!(out)?;
    } else {
        writeln!(out, "frame,joint,x,y,z")?;
        for &f in &indices {
            for (name, p) in names.iter().zip(poses.global_positions(f)) {
                writeln!(out, "{f},{},{},{},{}", printable(name), p.x, p.y, p.z)?;
            }
        }
    }
    out.flush()?;
    Ok(())
}
