use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result, bail};
use styledb::apply::Parts;
use styledb::library::choice::{ChoiceError, ChoiceRequest, choose};
use styledb::library::validate::printable;
use styledb::store::{Ranked, Store};

use crate::batch::{self, Job, Plan};
use crate::common::{KeyList, record};
use crate::output::{MotionFormat, is_stdout, shown, write_motion};

#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  styledb query --style tired run.bvh -o tired_run.bvh --explain
  styledb query --style happy clips/ -o happy/ --format glb")]
pub struct Args {
    /// The style to apply.
    #[arg(long)]
    style: String,
    /// The motions to style: BVH files, or folders of them.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Where to write: a file for one input (BVH, or glTF when named .glb or .gltf; `-` for
    /// standard output), or a folder ending in '/' for one file per input, named
    /// INPUT_STYLE.bvh.
    #[arg(short, long)]
    output: PathBuf,
    /// The format of the files written into an output folder.
    #[arg(long, value_enum)]
    format: Option<MotionFormat>,
    /// How much of the style: 0 none, 1 as stored, 2 twice as much, negative the opposite.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true,
          value_parser = styledb::style::validate::parse_scale)]
    scale: f64,
    /// Show the ranking of the stored feature sets and why.
    #[arg(long)]
    explain: bool,
    /// How many candidates --explain shows [default: 5].
    #[arg(long, requires = "explain", value_name = "N")]
    top: Option<usize>,
    /// Use this feature set instead of the nearest.
    #[arg(long, value_name = "ID")]
    feature: Option<i64>,
    /// The input's action label, compared with the stored ones.
    #[arg(long)]
    action: Option<String>,
    /// Keytimes of the input (else its sidecar, else automatic); one input only.
    #[arg(long, value_name = "LIST")]
    keys: Option<KeyList>,
    /// Apply only these parts (default: all, but without trajectories when even the nearest
    /// feature set is far from the input).
    #[arg(long, value_name = "PARTS")]
    only: Option<Parts>,
    /// Overwrite an input when -o names it.
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    pub talk: crate::common::Quiet,
    #[command(flatten)]
    pub library: crate::common::Library,
}

/// The library, shared by the parallel jobs (each chooses under the lock).
struct Shared {
    store: Mutex<Store>,
}

impl Shared {
    fn lock_store(&self) -> std::sync::MutexGuard<'_, Store> {
        self.store
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

/// Prints a line to standard output, or to stderr when the motion goes to standard output.
fn say(to_stderr: bool, line: &str) -> Result<()> {
    if to_stderr {
        eprintln!("{line}");
    } else {
        outln!("{line}")?;
    }
    Ok(())
}

fn explain(
    input: &styledb::descriptors::Descriptors,
    ranked: &[Ranked],
    to_stderr: bool,
) -> Result<()> {
    let d = input;
    say(
        to_stderr,
        &format!(
            "input: {}, primary effector {}, direction ({:+.2}, {:+.2}), speed {:.2}",
            if d.cyclic { "cyclic" } else { "non-cyclic" },
            d.primary_effector
                .map_or("none", |e| styledb::keytimes::EFFECTOR_NAMES[e]),
            d.direction[0],
            d.direction[1],
            d.speed
        ),
    )?;
    say(
        to_stderr,
        "distance = 100·cyclic differs + 3·effector differs + (1 − cos direction) + |ln speed ratio| + 0.5·action differs",
    )?;
    for r in ranked {
        let c = &r.descriptors;
        say(
            to_stderr,
            &format!(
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
            ),
        )?;
    }
    Ok(())
}

/// Queries, applies and writes one input; the note says what was done.
fn style_file(args: &Args, shared: &Shared, job: &Job, show_ranking: bool) -> Result<String> {
    let input = record(
        &job.input,
        args.keys.as_ref(),
        args.action.as_deref(),
        None,
        !show_ranking,
    )?;
    let choice = choose(
        &shared.lock_store(),
        &ChoiceRequest {
            style: &args.style,
            input: &input.record.descriptors,
            pinned: args.feature,
            only: args.only,
            top: args.top.unwrap_or(5),
        },
    )
    .map_err(|e| match e {
        ChoiceError::WrongStyle { ref found, .. } => {
            anyhow::anyhow!("{e}: drop --feature or ask for --style {found}")
        }
        e => e.into(),
    })?;
    let (id, distance) = (choice.id, choice.distance);
    if show_ranking && args.explain {
        explain(
            &input.record.descriptors,
            &choice.ranked,
            is_stdout(&job.output),
        )?;
    }
    let styled = input
        .prepared
        .styled(&choice.features, choice.options(args.scale))
        .with_context(|| format!("applying feature set {id}"))?;
    write_motion(&input.prepared.skeleton, &styled.clip, None, &job.output)?;
    Ok(format!(
        "applied feature set {id} (style '{}'{}{}) to {}: wrote {} ({} frames)",
        args.style,
        distance
            .map(|d| format!(", distance {d:.3}"))
            .unwrap_or_default(),
        if choice.far {
            ", far from the examples: their posture statistics transferred"
        } else {
            ""
        },
        printable(&job.input.display().to_string()),
        printable(&shown(&job.output)),
        styled.clip.frame_count()
    ))
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    crate::common::set_quiet(args.talk.quiet);
    if !args.scale.is_finite() {
        bail!("--scale must be a finite number");
    }
    let plan = batch::plan(
        &args.inputs,
        &args.output,
        &args.style,
        args.format,
        args.force,
    )?;
    if args.keys.is_some() && matches!(plan, Plan::Many(_)) {
        bail!("--keys is for one input; give each file a .keys sidecar instead");
    }
    let store = Store::open_to_read(db)?;
    let shared = Shared {
        store: Mutex::new(store),
    };
    match plan {
        Plan::One(job) => {
            let note = style_file(&args, &shared, &job, true)?;
            say(is_stdout(&job.output), &note)?;
        }
        Plan::Many(jobs) => {
            if args.explain {
                bail!("--explain is for one input");
            }
            batch::run(&jobs, "styled", |job| {
                style_file(&args, &shared, job, false)
            })?;
        }
    }
    Ok(())
}
