use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use styledb::apply::{ApplyOptions, Parts, Transfer};
use styledb::features::StyleFeatures;

use crate::batch::{self, Job, Plan};
use crate::common::{CarryOver, KeyList, TransferArg, carry_over, prepare_quietly};
use crate::output::{MotionFormat, shown, write_motion};

#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  styledb apply --feature tired.sfeat run.bvh -o tired_run.bvh
  styledb apply --feature tired.sfeat:0.7 --feature happy.sfeat:0.3 run.bvh -o mixed.bvh
  styledb apply --feature tired.sfeat run.bvh -o tired_run.glb
  styledb apply --feature tired.sfeat clips/ more.bvh -o styled/ --format glb")]
pub struct Args {
    /// The style features (from `styledb extract`), optionally with a weight (`FILE:W`).
    /// Several are blended: their changes summed with the weights as given, so weights that
    /// sum to 2 apply twice the mean change, as --scale 2 would; --scale still multiplies on
    /// top. A file without a weight weighs 1. Only sets of the same segments blend.
    #[arg(long, required = true, value_name = "FILE[:W]")]
    feature: Vec<WeightedFeature>,
    /// The motions to style: BVH files, or folders of them.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Where to write: a file for one input (BVH, or glTF when named .glb or .gltf; `-` for
    /// standard output), or a folder ending in '/' for one file per input, named
    /// INPUT_STYLE.bvh after the feature file.
    #[arg(short, long)]
    output: PathBuf,
    /// The format of the files written into an output folder.
    #[arg(long, value_enum)]
    format: Option<MotionFormat>,
    /// How much of the style: 0 none, 1 as extracted, 2 twice as much, negative the opposite.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true,
          value_parser = styledb::style::validate::parse_scale)]
    scale: f64,
    /// Keytimes of the input (else its sidecar, else automatic); one input only.
    #[arg(long, value_name = "LIST")]
    keys: Option<KeyList>,
    /// Apply only these parts: temporal (the timing, with its stride), keyposes,
    /// trajectories, stride (a gait's distance per cycle alone) (comma-separated).
    #[arg(long, value_name = "PARTS")]
    only: Option<Parts>,
    /// A rig file overriding joint roles of the inputs.
    #[arg(long, value_name = "FILE")]
    rig: Option<PathBuf>,
    /// Overwrite an input when -o names it.
    #[arg(long)]
    force: bool,
    /// Also write each output's keytimes beside it (OUTPUT.keys), where the input's keytimes
    /// fell in the styled motion, so that later commands find them.
    #[arg(long)]
    write_keys: bool,
    /// How the postural change is carried over: auto (as `query` chooses, by how near the
    /// input is to the motion the features were extracted from: the paper's for that
    /// motion itself, the statistics for one near it, the shift for one far from it, such
    /// as a run styled by a walk; files from before format 7 know no base and apply the
    /// paper's way), paper (key poses and trajectory deltas), statistics (each posture
    /// number's mean shifted and spread scaled as the example's, segments stretched evenly)
    /// or shift (the mean shifted alone, segments stretched evenly; auto's shift for a far
    /// input also keeps the input's timing, with the example's stride, as --transfer shift --only
    /// keyposes,trajectories,stride does). Files of weight 0 have no say in auto's choice.
    #[arg(long, default_value = "auto", value_name = "HOW")]
    transfer: TransferArg,
    /// How far each mean posture goes from the input's plus the style's change towards the
    /// reference's own: 0 the change alone (the paper's method), 1 the reference's mean
    /// posture. Joint rotations are anchored only between rigs laid out alike at rest, the
    /// hands' and elbows' places only from a gait onto a gait (onto another action, the
    /// shift, only which way they lie from the shoulder).
    #[arg(long, default_value_t = styledb::style::statistics::ANCHOR_WEIGHT,
          value_parser = styledb::style::validate::parse_anchor, value_name = "W")]
    anchor: f64,
    #[command(flatten)]
    talk: crate::common::Quiet,
}

/// A `--feature FILE[:W]` value.
#[derive(Clone, Debug)]
pub struct WeightedFeature {
    pub path: PathBuf,
    pub weight: f64,
}

impl std::str::FromStr for WeightedFeature {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        // The weight is what follows the last ':' when it reads as a number; anything else
        // is part of the file's name.
        if let Some((path, weight)) = text.rsplit_once(':')
            && !path.is_empty()
            && weight.trim().parse::<f64>().is_ok()
        {
            let weight = styledb::style::validate::parse_scale(weight).map_err(|e| {
                format!(
                    "the weight of {}: {e}",
                    styledb::library::validate::printable(path)
                )
            })?;
            return Ok(WeightedFeature {
                path: PathBuf::from(path),
                weight,
            });
        }
        Ok(WeightedFeature {
            path: PathBuf::from(text),
            weight: 1.0,
        })
    }
}

/// The feature files as read (with their weights), and what is applied: one file as it
/// is, or several blended with their weights.
struct Features {
    files: Vec<(StyleFeatures, f64)>,
    applied: StyleFeatures,
}

fn features_of(args: &Args) -> Result<Features> {
    let files: Vec<(StyleFeatures, f64)> = args
        .feature
        .iter()
        .map(|f| Ok((styledb::codec::read_file(&f.path)?, f.weight)))
        .collect::<Result<_>>()?;
    let applied = match files.as_slice() {
        [(one, w)] if *w == 1.0 => one.clone(),
        _ => {
            let weighted: Vec<(&StyleFeatures, f64)> = files.iter().map(|(f, w)| (f, *w)).collect();
            styledb::style::blend::blend(&weighted, &[1.0; styledb::posture::POSTURE_LEN])
                .context("blending the feature files")?
        }
    };
    Ok(Features { files, applied })
}

/// A label naming the features: the file stems joined by '+'.
fn label(args: &Args) -> String {
    args.feature
        .iter()
        .map(|f| {
            f.path
                .file_stem()
                .map_or_else(|| "styled".into(), |s| s.to_string_lossy().into_owned())
        })
        .collect::<Vec<_>>()
        .join("+")
}

/// Styles one file; says what was written, and how the features were carried over.
fn style_file(
    args: &Args,
    features: &Features,
    job: &Job,
    quiet: bool,
) -> Result<(String, CarryOver)> {
    let input = prepare_quietly(&job.input, args.keys.as_ref(), args.rig.as_ref(), quiet)?;
    let files: Vec<(&Path, &StyleFeatures, f64)> = args
        .feature
        .iter()
        .zip(&features.files)
        .map(|(arg, (f, w))| (arg.path.as_path(), f, *w))
        .collect();
    let plan = carry_over(&files, &input, args.transfer, args.only);
    let options = ApplyOptions {
        scale: args.scale,
        parts: plan.parts,
        transfer: plan.transfer,
        anchor: args.anchor,
    };
    let styled = input
        .styled(&features.applied, options)
        .with_context(|| format!("applying {} to {}", label(args), job.input.display()))?;
    write_motion(&input.skeleton, &styled.clip, None, &job.output)?;
    if args.write_keys && job.output != Path::new("-") {
        let count = input.keys().len();
        let keys = &styled.keys[styled.own_keys..styled.own_keys + count];
        let comment = format!(
            "keytimes of {} styled by {} (the input's {:?})",
            job.output.display(),
            label(args),
            input.keys()
        );
        styledb::keytimes::write_sidecar(&job.output, keys, &comment)?;
    }
    let written = format!(
        "wrote {}: {} frames ({} in), scale {}",
        shown(&job.output),
        styled.clip.frame_count(),
        input.source_clip.frame_count(),
        args.scale
    );
    Ok((written, plan))
}

/// What a batch says about how its inputs were carried over: how many went which way, and
/// the note about older feature files once.
fn batch_summary(plans: &[CarryOver]) -> Vec<String> {
    let ways = [
        (Transfer::Paper, "the paper's way"),
        (
            Transfer::Statistics,
            "as the change of the posture statistics",
        ),
        (Transfer::Shift, "as the shift of the mean posture"),
    ];
    let counts: Vec<String> = ways
        .iter()
        .filter_map(|(transfer, how)| {
            let n = plans.iter().filter(|p| p.transfer == *transfer).count();
            (n > 0).then(|| format!("{n} {how}"))
        })
        .collect();
    let mut lines = Vec::new();
    if !counts.is_empty() {
        lines.push(format!("carried over: {}", counts.join(", ")));
    }
    // The note about older files is the same for every input.
    if let Some(older) = plans
        .iter()
        .filter(|p| p.from_older_files)
        .find_map(|p| p.note.clone())
    {
        lines.push(older);
    }
    lines
}

pub fn run(args: Args) -> Result<()> {
    if !args.scale.is_finite() {
        bail!("--scale must be a finite number");
    }
    let plan = batch::plan(
        &args.inputs,
        &args.output,
        &label(&args),
        args.format,
        args.force,
    )?;
    let features = features_of(&args)?;
    let quiet = args.talk.quiet || crate::common::quiet();
    match plan {
        Plan::One(job) => {
            let (written, plan) = style_file(&args, &features, &job, quiet)?;
            // Said once it has worked: a choice for an input that then fails is no news.
            if let Some(note) = plan.note.filter(|_| !quiet) {
                let input = job.input.display().to_string();
                eprintln!("{}: {note}", styledb::library::validate::printable(&input));
            }
            eprintln!("{written}");
        }
        Plan::Many(jobs) => {
            if args.keys.is_some() {
                bail!("--keys is for one input; give each file a .keys sidecar instead");
            }
            let plans = std::sync::Mutex::new(Vec::new());
            let outcome = batch::run(&jobs, "styled", |job| {
                let (written, plan) = style_file(&args, &features, job, true)?;
                plans
                    .lock()
                    .map_err(|_| anyhow::anyhow!("a styling thread failed"))?
                    .push(plan);
                Ok(written)
            });
            if !quiet {
                let plans = plans.into_inner().unwrap_or_default();
                for line in batch_summary(&plans) {
                    eprintln!("{line}");
                }
            }
            outcome?;
        }
    }
    Ok(())
}
