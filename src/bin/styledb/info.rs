use std::path::PathBuf;

use anyhow::{Result, bail};
use serde::Serialize;
use styledb::summary::{Summary, summarize};

#[derive(clap::Args)]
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

fn print_text(file: &str, s: &Summary) {
    println!("{file}");
    println!(
        "  frames      {} at {:.4} fps (frame time {} s), duration {:.3} s",
        s.frames,
        s.fps,
        styledb::bvh::format_number(s.frame_time),
        s.duration
    );
    println!(
        "  joints      {}, {} channels per frame",
        s.joints.len(),
        s.channels
    );
    match &s.up_axis {
        Some(up) => println!(
            "  up axis     {} ({}{})",
            up.axis,
            up.method,
            if up.confident { "" } else { ", uncertain" }
        ),
        None => println!("  up axis     unknown (no frames)"),
    }
    if let Some(h) = s.height {
        println!("  height      {h:.3}");
    }
    println!("  units       {}", s.units_guess);
    if let Some(b) = &s.bounding_box {
        println!("  bounds      min {} max {}", vec3(b.min), vec3(b.max));
    }
    println!("  joints (bone length = rest offset from parent):");
    let mut depth = vec![0usize; s.joints.len()];
    for (j, joint) in s.joints.iter().enumerate() {
        if let Some(parent) = &joint.parent {
            let p = s.joints[..j]
                .iter()
                .rposition(|o| &o.name == parent)
                .unwrap_or(0);
            depth[j] = depth[p] + 1;
        }
        let name = format!("{}{}", "  ".repeat(depth[j]), joint.name);
        let channels = if joint.channels.is_empty() {
            "-".to_string()
        } else {
            joint.channels.join(" ")
        };
        let end = joint
            .end_site
            .map(|e| format!("  end site {}", vec3(e)))
            .unwrap_or_default();
        println!("    {name:<28} {:>9.4}  {channels}{end}", joint.bone_length);
    }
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
                    print_text(&file, &summary);
                }
                summaries.push(FileSummary { file, summary });
            }
            Err(e) => {
                eprintln!("error: {e}");
                failed += 1;
            }
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summaries)?);
    }
    if failed > 0 {
        bail!("{failed} of {} files could not be read", args.files.len());
    }
    Ok(())
}
