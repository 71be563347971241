use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use styledb::contacts::{ContactParams, detect};
use styledb::picture::{StripRow, View, filmstrip};

use crate::common::load;

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb render run.bvh tired_run.bvh --labels neutral,tired -o runs.png")]
pub struct Args {
    /// BVH files, one row each (input / output / truth, …).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// The PNG to write.
    #[arg(short, long)]
    output: PathBuf,
    /// Frames per row, spread evenly over each clip.
    #[arg(long, default_value_t = 8)]
    frames: usize,
    /// Every K-th frame instead.
    #[arg(long, value_name = "K", conflicts_with = "frames")]
    every: Option<usize>,
    /// side, front, top or auto (side-on to the first clip's travel).
    #[arg(long, default_value = "auto")]
    view: View,
    /// Row labels, in file order (default: the file names).
    #[arg(long, value_delimiter = ',')]
    labels: Vec<String>,
    /// Size of one frame's cell in pixels.
    #[arg(long, default_value_t = 160)]
    cell: u32,
}

pub fn run(args: Args) -> Result<()> {
    if !(32..=1024).contains(&args.cell) {
        bail!("--cell must be between 32 and 1024 pixels");
    }
    let mut loaded = Vec::new();
    for path in &args.files {
        let (motion, roles, poses) = load(path, None)?;
        let contacts = detect(
            &motion.skeleton,
            &roles,
            &poses,
            motion.clip.frame_time(),
            &ContactParams::default(),
        );
        loaded.push((path, motion, roles, poses, contacts));
    }
    let rows: Vec<StripRow> = loaded
        .iter()
        .enumerate()
        .map(|(i, (path, motion, roles, poses, contacts))| StripRow {
            label: args.labels.get(i).cloned().unwrap_or_else(|| {
                path.file_stem()
                    .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
            }),
            skeleton: &motion.skeleton,
            poses,
            frames: StripRow::pick_frames(poses.frame_count(), Some(args.frames), args.every),
            feet: StripRow::feet_of([roles.legs[0].foot, roles.legs[1].foot], contacts),
            frame_time: motion.clip.frame_time(),
        })
        .collect();
    let png = filmstrip(&rows, args.view, args.cell);
    std::fs::write(&args.output, png)
        .with_context(|| format!("writing {}", args.output.display()))?;
    eprintln!("wrote {}", args.output.display());
    Ok(())
}
