use std::collections::HashMap;
use std::path::PathBuf;

use anyhow::{Result, bail};
use serde::Serialize;
use styledb::library::validate::printable;
use styledb::summary::{Summary, summarize};

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb info walk.bvh run.bvh --json")]
pub struct Args {
    /// BVH files to describe.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Print a JSON array, one object per readable file.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct FileSummary {
    file: String,
    #[serde(flatten)]
    summary: Summary,
}

fn vec3(v: [f64; 3]) -> String {
    format!("({:.3}, {:.3}, {:.3})", v[0], v[1], v[2])
}

/// Deeper joints are printed with their depth instead of more indentation: a 10,000-deep
/// chain would otherwise print 100 MB of spaces.
const MAX_INDENT: usize = 16;

fn print_text(file: &str, s: &Summary) -> Result<()> {
    outln!("{}", printable(file))?;
    outln!(
        "  frames      {} at {:.4} fps (frame time {} s), duration {:.3} s",
        s.frames,
        s.fps,
        styledb::bvh::format_number(s.frame_time),
        s.duration
    )?;
    outln!(
        "  joints      {}, {} channels per frame",
        s.joints.len(),
        s.channels
    )?;
    match &s.up_axis {
        Some(up) => outln!(
            "  up axis     {} ({}{})",
            up.axis,
            up.method,
            if up.confident { "" } else { ", uncertain" }
        )?,
        None => outln!("  up axis     unknown (no frames)")?,
    }
    if let Some(h) = s.height {
        outln!("  height      {h:.3}")?;
    }
    outln!("  units       {}", s.units_guess)?;
    if let Some(b) = &s.bounding_box {
        outln!("  bounds      min {} max {}", vec3(b.min), vec3(b.max))?;
    }
    outln!("  joints (bone length = rest offset from parent):")?;
    // Joint names are unique (the skeleton checks), so a map finds each parent in O(1):
    // a search back through the earlier joints made this quadratic in the joint count.
    let mut depth_of: HashMap<&str, usize> = HashMap::with_capacity(s.joints.len());
    for joint in &s.joints {
        let depth = joint
            .parent
            .as_deref()
            .and_then(|p| depth_of.get(p))
            .map_or(0, |d| d + 1);
        depth_of.insert(&joint.name, depth);
        let joint_name = printable(&joint.name);
        let name = if depth > MAX_INDENT {
            format!("{}[depth {depth}] {joint_name}", "  ".repeat(MAX_INDENT))
        } else {
            format!("{}{joint_name}", "  ".repeat(depth))
        };
        let channels = if joint.channels.is_empty() {
            "-".to_string()
        } else {
            joint.channels.join(" ")
        };
        let end = joint
            .end_site
            .map(|e| format!("  end site {}", vec3(e)))
            .unwrap_or_default();
        outln!("    {name:<28} {:>9.4}  {channels}{end}", joint.bone_length)?;
    }
    Ok(())
}

pub fn run(args: Args) -> Result<()> {
    let mut summaries = Vec::new();
    let mut failed = 0;
    for path in &args.files {
        match styledb::read_motion(path) {
            Ok(motion) => {
                let file = path.display().to_string();
                let summary = summarize(&motion.skeleton, &motion.clip);
                if !args.json {
                    print_text(&file, &summary)?;
                }
                summaries.push(FileSummary { file, summary });
            }
            Err(e) => {
                eprintln!("error: {}", printable(&e.to_string()));
                failed += 1;
            }
        }
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&summaries)?)?;
    }
    if failed > 0 {
        bail!("{failed} of {} files could not be read", args.files.len());
    }
    Ok(())
}
