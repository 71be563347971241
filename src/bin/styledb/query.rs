use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result, bail};
use styledb::apply::Parts;
use styledb::library::choice::{
    Choice, ChoiceError, ChoiceRequest, DEFAULT_BLEND, FAR, applied_note, choose_blended,
    choose_mix,
};
use styledb::library::validate::printable;
use styledb::store::Store;

use crate::batch::{self, Job, Plan};
use crate::common::{KeyList, record};
use crate::output::{MotionFormat, is_stdout, shown, write_motion};

#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  styledb query --style tired run.bvh -o tired_run.bvh --explain
  styledb query --style happy clips/ -o happy/ --format glb
  styledb query --style tired:0.7,happy:0.3 run.bvh -o mixed.bvh --json
  styledb query --style tired --blend 1 run.bvh -o nearest_only.bvh")]
pub struct Args {
    /// The style to apply, or a mix of styles with weights (`tired:0.7,happy:0.3`). Weights
    /// are used as given: a mix whose weights sum to 2 applies twice the mean change, as
    /// --scale 2 would, and --scale still multiplies on top.
    #[arg(long, value_name = "STYLE[:W],…")]
    style: StyleMix,
    /// Blend this many of the style's nearest feature sets (1: the nearest alone).
    #[arg(long, default_value_t = DEFAULT_BLEND, value_name = "K",
          value_parser = crate::common::parse_blend)]
    blend: usize,
    /// Print what was chosen and done as JSON (one input, written to a file).
    #[arg(long)]
    json: bool,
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
    /// How far each mean posture goes from the input's plus the style's change towards the
    /// reference's own: 0 the change alone (the paper's method), 1 the reference's mean
    /// posture. Joint rotations are anchored only between rigs laid out alike at rest, the
    /// hands' and elbows' places only from a gait onto a gait (onto another action, the
    /// shift, only which way they lie from the shoulder).
    #[arg(long, default_value_t = styledb::style::statistics::ANCHOR_WEIGHT,
          value_parser = styledb::style::validate::parse_anchor, value_name = "W")]
    anchor: f64,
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
    /// Apply only these parts: temporal (the timing, with its stride), keyposes,
    /// trajectories, stride (comma-separated; default: all, but without the timing, its
    /// stride kept, when even the nearest feature set is far from the input).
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

/// A `--style` value: one style, or styles with weights.
#[derive(Clone, Debug)]
pub struct StyleMix(pub Vec<(String, f64)>);

impl std::str::FromStr for StyleMix {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        if !text.contains(':') && !text.contains(',') {
            return Ok(StyleMix(vec![(text.to_string(), 1.0)]));
        }
        let mut mix = Vec::new();
        for item in text.split(',') {
            let (name, weight) = item.split_once(':').ok_or_else(|| {
                format!(
                    "'{}': give each style of a mix a weight, e.g. tired:0.7,happy:0.3",
                    printable(item)
                )
            })?;
            let name = name.trim();
            styledb::library::validate::check_name("style", name)?;
            let weight = styledb::style::validate::parse_scale(weight)
                .map_err(|e| format!("the weight of '{}': {e}", printable(name)))?;
            if mix.iter().any(|(n, _)| n == name) {
                return Err(format!("style '{}' is twice in the mix", printable(name)));
            }
            mix.push((name.to_string(), weight));
        }
        Ok(StyleMix(mix))
    }
}

impl StyleMix {
    /// The mix as a file label: the style names joined by '+'.
    fn label(&self) -> String {
        self.0
            .iter()
            .map(|(n, _)| n.as_str())
            .collect::<Vec<_>>()
            .join("+")
    }

    /// The mix as the user would write it.
    fn shown(&self) -> String {
        match self.0.as_slice() {
            [(name, w)] if *w == 1.0 => name.clone(),
            _ => self
                .0
                .iter()
                .map(|(n, w)| format!("{n}:{w}"))
                .collect::<Vec<_>>()
                .join(","),
        }
    }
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
    choice: &Choice,
    to_stderr: bool,
) -> Result<()> {
    let d = input.view();
    say(
        to_stderr,
        &format!(
            "input: {}, primary effector {}, direction ({:+.2}, {:+.2}), speed {:.2}",
            if d.cyclic { "cyclic" } else { "non-cyclic" },
            d.primary_effector.unwrap_or("none"),
            d.direction[0],
            d.direction[1],
            d.speed
        ),
    )?;
    say(
        to_stderr,
        "distance = 100·cyclic differs + 3·effector differs (never between two cyclic motions) + (1 − cos direction) + |ln speed ratio| + 0.5·action differs",
    )?;
    say(
        to_stderr,
        &format!(
            "  {:>5}  {:>9} = {:>6} {:>6} {:>6} {:>6} {:>6}  {:<10} {:<10} {:<16} {:>5}  {:>6}  from",
            "id",
            "distance",
            "cyclic",
            "effect",
            "direct",
            "speed",
            "action",
            "kind",
            "effector",
            "direction",
            "speed",
            "weight"
        ),
    )?;
    for r in &choice.ranked {
        let c = r.descriptors.view();
        let t = &r.terms;
        let weight = choice
            .used
            .iter()
            .find(|u| u.id == r.id)
            .map_or_else(|| "-".to_string(), |u| format!("{:.3}", u.weight));
        say(
            to_stderr,
            &(format!(
                "  {:>5}  d {:>7.3} = {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>6.3}  {:<10} {:<10} ({:+.2}, {:+.2})   {:>5.2}  {:>6}  {}",
                r.id,
                r.distance,
                t.cyclic,
                t.effector,
                t.direction,
                t.speed,
                t.action,
                if c.cyclic { "cyclic" } else { "non-cyclic" },
                c.primary_effector.unwrap_or("none"),
                c.direction[0],
                c.direction[1],
                c.speed,
                weight,
                printable(&r.base),
            ) + &r
                .remap
                .map(|m| format!(" ({})", m.to_phrase()))
                .unwrap_or_default()),
        )?;
    }
    if !choice.skipped.is_empty() {
        say(
            to_stderr,
            &format!(
                "  not blended (other segments than the nearest's, or more than {FAR} further): {:?}",
                choice.skipped
            ),
        )?;
    }
    Ok(())
}

/// The JSON report of one query.
fn report(
    input: &styledb::descriptors::Descriptors,
    choice: &Choice,
    other_kind: bool,
    args: &Args,
    output: &Path,
    frames: usize,
) -> serde_json::Value {
    let ranked: Vec<serde_json::Value> = choice
        .ranked
        .iter()
        .map(|r| {
            serde_json::json!({
                "id": r.id,
                "distance": r.distance,
                "terms": r.terms,
                "descriptors": r.descriptors.view(),
                "base": r.base,
                "remap": r.remap,
            })
        })
        .collect();
    serde_json::json!({
        "style": args.style.0.iter().map(|(s, w)| serde_json::json!({"style": s, "weight": w})).collect::<Vec<_>>(),
        "input": input.view(),
        "choice": {
            "nearest": choice.id,
            "distance": choice.distance,
            "far": choice.far,
            "used": choice.used,
            "skipped": choice.skipped,
            "blend": args.blend,
        },
        "applied": {
            "scale": args.scale,
            "temporal": choice.parts.temporal && !other_kind,
            "keyposes": choice.parts.keyposes,
            "trajectories": choice.parts.trajectories,
            "stride": choice.parts.stride && !other_kind,
            "transfer": format!("{:?}", choice.transfer).to_lowercase(),
            "other_kind": other_kind,
            "anchor": args.anchor,
        },
        "ranked": ranked,
        "output": {"path": output.display().to_string(), "frames": frames},
    })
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
    let request = ChoiceRequest {
        style: &args.style.0[0].0,
        input: &input.record.descriptors,
        pinned: args.feature,
        only: args.only,
        top: args.top.unwrap_or(5),
    };
    let chosen = match args.style.0.as_slice() {
        [(_, w)] if *w == 1.0 => choose_blended(&shared.lock_store(), &request, args.blend),
        mix => {
            let mix: Vec<(&str, f64)> = mix.iter().map(|(s, w)| (s.as_str(), *w)).collect();
            choose_mix(&shared.lock_store(), &mix, &request, args.blend)
        }
    };
    let choice = chosen.map_err(|e| match e {
        ChoiceError::WrongStyle { ref found, .. } => {
            anyhow::anyhow!("{e}: drop --feature or ask for --style {found}")
        }
        e => e.into(),
    })?;
    let (id, distance) = (choice.id, choice.distance);
    if show_ranking && args.explain {
        explain(&input.record.descriptors, &choice, is_stdout(&job.output))?;
    }
    let styled = input
        .prepared
        .styled(
            &choice.features,
            styledb::apply::ApplyOptions {
                anchor: args.anchor,
                ..choice.options(args.scale)
            },
        )
        .with_context(|| format!("applying feature set {id}"))?;
    write_motion(&input.prepared.skeleton, &styled.clip, None, &job.output)?;
    if args.json {
        return Ok(serde_json::to_string_pretty(&report(
            &input.record.descriptors,
            &choice,
            styledb::apply::is_other_kind(&choice.features, &input.prepared.analysis),
            args,
            &job.output,
            styled.clip.frame_count(),
        ))?);
    }
    let blended = match choice.used.as_slice() {
        [_] => String::new(),
        used => format!(
            " blended with {}",
            used.iter()
                .skip(1)
                .map(|u| format!("{} ({:.2})", u.id, u.weight))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let remapped: Vec<String> = choice
        .used
        .iter()
        .filter_map(|u| u.remap.map(|m| format!("{} {}", u.id, m.to_phrase())))
        .collect();
    let remapped = if remapped.is_empty() {
        String::new()
    } else {
        format!("; {}", remapped.join(", "))
    };
    Ok(format!(
        "applied feature set {id}{blended} (style '{}'{}{}{remapped}) to {}: wrote {} ({} frames)",
        printable(&args.style.shown()),
        distance
            .map(|d| format!(", distance {d:.3}"))
            .unwrap_or_default(),
        applied_note(choice.transfer, &choice.features, &input.prepared.analysis)
            .map(|n| format!(", {n}"))
            .unwrap_or_default(),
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
        &args.style.label(),
        args.format,
        args.force,
    )?;
    if args.json && (matches!(plan, Plan::Many(_)) || args.output == Path::new("-")) {
        bail!("--json is for one input written to a file (the report goes to standard output)");
    }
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
