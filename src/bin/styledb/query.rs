use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use styledb::apply::{ApplyOptions, Parts};
use styledb::library::choice::{ChoiceError, ChoiceRequest, choose};
use styledb::library::validate::printable;
use styledb::store::Store;

use crate::common::{KeyList, record};

#[derive(clap::Args)]
pub struct Args {
    /// The style to apply.
    #[arg(long)]
    style: String,
    /// The motion to style.
    input: PathBuf,
    /// Where to write the styled motion.
    #[arg(short, long)]
    output: PathBuf,
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true,
          value_parser = styledb::style::validate::parse_scale)]
    scale: f64,
    /// Show the ranking and why.
    #[arg(long)]
    explain: bool,
    /// How many candidates to show with --explain.
    #[arg(long, default_value_t = 5)]
    top: usize,
    /// Use this feature set instead of the nearest.
    #[arg(long, value_name = "ID")]
    feature: Option<i64>,
    /// The input's action label, compared with the stored ones.
    #[arg(long)]
    action: Option<String>,
    #[arg(long, value_name = "LIST")]
    keys: Option<KeyList>,
    /// Apply only these parts (default: all, but without trajectories when even the nearest
    /// feature set is far from the input).
    #[arg(long, value_name = "PARTS")]
    only: Option<Parts>,
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    let store = Store::open_to_read(db)?;
    let input = record(
        &args.input,
        args.keys.as_ref(),
        args.action.as_deref(),
        None,
        false,
    )?;
    let choice = choose(
        &store,
        &ChoiceRequest {
            style: &args.style,
            input: &input.record.descriptors,
            pinned: args.feature,
            only: args.only,
            top: args.top,
        },
    )
    .map_err(|e| match e {
        ChoiceError::WrongStyle { ref found, .. } => {
            anyhow::anyhow!("{e}: drop --feature or ask for --style {found}")
        }
        e => e.into(),
    })?;
    let (id, distance, parts) = (choice.id, choice.distance, choice.parts);
    let ranked = &choice.ranked;
    if args.explain {
        let d = &input.record.descriptors;
        outln!(
            "input: {}, primary effector {}, direction ({:+.2}, {:+.2}), speed {:.2}",
            if d.cyclic { "cyclic" } else { "non-cyclic" },
            d.primary_effector
                .map_or("none", |e| styledb::keytimes::EFFECTOR_NAMES[e]),
            d.direction[0],
            d.direction[1],
            d.speed
        )?;
        outln!(
            "distance = 100·cyclic differs + 3·effector differs + (1 − cos direction) + |ln speed ratio| + 0.5·action differs"
        )?;
        for r in ranked {
            let c = &r.descriptors;
            outln!(
                "  {:>5}  d {:>7.3}  {:<10} effector {:<10} direction ({:+.2}, {:+.2}) speed {:.2}  from {}",
                r.id,
                r.distance,
                if c.cyclic { "cyclic" } else { "non-cyclic" },
                c.primary_effector
                    .map_or("none", |e| styledb::keytimes::EFFECTOR_NAMES[e]),
                c.direction[0],
                c.direction[1],
                c.speed,
                printable(&r.base)
            )?;
        }
    }
    let styled = input
        .prepared
        .styled(
            &choice.features,
            ApplyOptions {
                scale: args.scale,
                parts,
                transfer: choice.transfer,
            },
        )
        .with_context(|| format!("applying feature set {id}"))?;
    let bvh = styled.clip.to_bvh(&input.prepared.skeleton, None)?;
    styledb::bvh::write_file(&bvh, &args.output)?;
    outln!(
        "applied feature set {id} (style '{}'{}{}) to {}: wrote {} ({} frames)",
        printable(&args.style),
        distance
            .map(|d| format!(", distance {d:.3}"))
            .unwrap_or_default(),
        if choice.far {
            ", far from the examples: their posture statistics transferred"
        } else {
            ""
        },
        printable(&args.input.display().to_string()),
        printable(&args.output.display().to_string()),
        bvh.frame_count
    )?;
    Ok(())
}
