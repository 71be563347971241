use std::path::PathBuf;

use anyhow::{Context, Result};
use styledb::picture::{Curve, Marker, line_chart};

use crate::common::{KeyList, prepare};

/// What `plot` can draw.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Channel {
    /// Forward tilt of the hips-to-shoulders line, degrees.
    Lean,
    /// Height of the middle of the hips above the planted ankles, leg lengths.
    PelvisHeight,
    /// Hand heights relative to the shoulders, arm lengths.
    LeftHand,
    RightHand,
    /// Ankle heights above their planted height, leg lengths (contacts read as zero).
    LeftFoot,
    RightFoot,
}

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb plot walk.bvh tired_walk.bvh --channel lean -o lean.png")]
pub struct Args {
    /// BVH files to compare on the same axes.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    #[arg(long, value_enum, default_value = "lean")]
    channel: Channel,
    /// The PNG to write.
    #[arg(short, long)]
    output: PathBuf,
    /// Keytimes for all files (else each file's sidecar, else automatic).
    #[arg(long, value_name = "LIST")]
    keys: Option<KeyList>,
    #[command(flatten)]
    pub talk: crate::common::Quiet,
}

fn label_of(path: &std::path::Path) -> String {
    path.file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
}

pub fn run(args: Args) -> Result<()> {
    crate::common::set_quiet(args.talk.quiet);
    let mut curves = Vec::new();
    let mut markers = Vec::new();
    for path in &args.files {
        let motion = styledb::read_motion(path)?;
        if motion.clip.frame_count() < 2 {
            // One pose has no time to plot over; show where it stands.
            let (_, roles, gp) = crate::common::load(path, None)?;
            let value = match args.channel {
                Channel::Lean => styledb::evaluate::trunk_lean(&roles, gp.global_positions(0)),
                _ => f64::NAN,
            };
            eprintln!("{}: one frame, plotted as a single point", path.display());
            curves.push(Curve {
                label: label_of(path),
                points: vec![(0.0, value), (1.0, value)],
            });
            continue;
        }
        let p = prepare(path, args.keys.as_ref(), None)?;
        let a = &p.analysis;
        let roles = &p.roles;
        let keys = &a.keys;
        let (start, end) = (keys[0], *keys.last().expect("keys"));
        let span = (end - start).max(1) as f64;
        if markers.is_empty() {
            let names: &[&str] = if a.cyclic && keys.len() == 3 {
                &["left strike", "right strike", "left strike"]
            } else if keys.len() == 5 {
                &["rest", "onset", "peak", "release", "rest"]
            } else {
                &[]
            };
            markers = keys
                .iter()
                .enumerate()
                .map(|(i, &k)| Marker {
                    at: (k - start) as f64 / span,
                    name: names
                        .get(i)
                        .map_or_else(|| format!("key {i}"), |n| n.to_string()),
                })
                .collect();
        }
        let body = &a.track.body;
        let points = (start..=end.min(a.poses.frame_count() - 1))
            .map(|f| {
                let gp = a.poses.global_positions(f);
                let hips = 0.5 * (gp[roles.legs[0].thigh] + gp[roles.legs[1].thigh]);
                let y = match args.channel {
                    Channel::Lean => styledb::evaluate::trunk_lean(roles, gp),
                    Channel::PelvisHeight => (hips.y - body.ankle_floor) / body.leg_length,
                    Channel::LeftHand => {
                        (gp[roles.arms[0].hand].y - gp[roles.arms[0].upper_arm].y) / body.arm_length
                    }
                    Channel::RightHand => {
                        (gp[roles.arms[1].hand].y - gp[roles.arms[1].upper_arm].y) / body.arm_length
                    }
                    Channel::LeftFoot => {
                        (gp[roles.legs[0].foot].y - body.ankle_floor) / body.leg_length
                    }
                    Channel::RightFoot => {
                        (gp[roles.legs[1].foot].y - body.ankle_floor) / body.leg_length
                    }
                };
                ((f - start) as f64 / span, y)
            })
            .collect();
        curves.push(Curve {
            label: path
                .file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().into_owned()),
            points,
        });
    }
    let (title, unit) = match args.channel {
        Channel::Lean => ("trunk lean", "degrees forward"),
        Channel::PelvisHeight => ("pelvis height", "leg lengths"),
        Channel::LeftHand => ("left hand height", "arm lengths above the shoulder"),
        Channel::RightHand => ("right hand height", "arm lengths above the shoulder"),
        Channel::LeftFoot => ("left foot height", "leg lengths"),
        Channel::RightFoot => ("right foot height", "leg lengths"),
    };
    let png = line_chart(title, unit, &curves, &markers);
    std::fs::write(&args.output, png)
        .with_context(|| format!("writing {}", args.output.display()))?;
    eprintln!("wrote {}", args.output.display());
    Ok(())
}
