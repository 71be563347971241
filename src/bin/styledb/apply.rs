use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use styledb::apply::{ApplyOptions, Parts, Transfer};
use styledb::features::StyleFeatures;
use styledb::library::choice::{furthest_distance, plan_for, transfer_note};

use crate::batch::{self, Job, Plan};
use crate::common::{KeyList, TransferArg, prepare_quietly};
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
    /// Apply only these parts: temporal, keyposes, trajectories (comma-separated).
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
    /// or shift (the mean shifted alone).
    #[arg(long, default_value = "auto", value_name = "HOW")]
    transfer: TransferArg,
    /// How far each mean posture goes from the input's plus the style's change towards the
    /// reference's own: 0 the change alone (the paper's method), 1 the reference's mean
    /// posture. Joint rotations are anchored only between rigs laid out alike at rest.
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

/// The feature files as read, and what is applied: one file as it is, or several blended
/// with their weights.
struct Features {
    files: Vec<StyleFeatures>,
    applied: StyleFeatures,
}

fn features_of(args: &Args) -> Result<Features> {
    let sets: Vec<(StyleFeatures, f64)> = args
        .feature
        .iter()
        .map(|f| Ok((styledb::codec::read_file(&f.path)?, f.weight)))
        .collect::<Result<_>>()?;
    let applied = if let [(one, 1.0)] = sets.as_slice() {
        one.clone()
    } else {
        let weighted: Vec<(&StyleFeatures, f64)> = sets.iter().map(|(f, w)| (f, *w)).collect();
        styledb::style::blend::blend(&weighted, &[1.0; styledb::posture::POSTURE_LEN])
            .context("blending the feature files")?
    };
    Ok(Features {
        files: sets.into_iter().map(|(f, _)| f).collect(),
        applied,
    })
}

/// The parts and transfer for one input, and what to tell the user about the choice: with
/// `auto`, as a query would choose for an input that far from the features' bases.
fn plan(
    args: &Args,
    features: &Features,
    input: &styledb::body::analysis::AnalysedMotion,
) -> (Parts, Transfer, Option<String>) {
    match args.transfer {
        TransferArg::Fixed(transfer) => (args.only.unwrap_or_default(), transfer, None),
        TransferArg::Auto => {
            let sets: Vec<&StyleFeatures> = features.files.iter().collect();
            let described = styledb::descriptors::describe(&input.analysis, None);
            let distance = furthest_distance(&sets, &described);
            let (parts, transfer, _) = plan_for(distance, args.only);
            let note = match distance {
                None if args.only.is_none() => Some(
                    "the feature file is from an older styledb and does not say what motion \
                     it was extracted from: applied the paper's way (extract it again to let \
                     apply choose, or pass --transfer)"
                        .to_string(),
                ),
                None => None,
                Some(d) => transfer_note(transfer).map(|n| format!("{n} (distance {d:.2})")),
            };
            (parts, transfer, note)
        }
    }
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

/// Styles one file; the note says what was written.
fn style_file(args: &Args, features: &Features, job: &Job, quiet: bool) -> Result<String> {
    let input = prepare_quietly(&job.input, args.keys.as_ref(), args.rig.as_ref(), quiet)?;
    let (parts, transfer, note) = plan(args, features, &input);
    if let Some(note) = note
        && !quiet
        && !crate::common::quiet()
    {
        eprintln!("{}: {note}", job.input.display());
    }
    let options = ApplyOptions {
        scale: args.scale,
        parts,
        transfer,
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
    Ok(format!(
        "wrote {}: {} frames ({} in), scale {}",
        shown(&job.output),
        styled.clip.frame_count(),
        input.source_clip.frame_count(),
        args.scale
    ))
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
    match plan {
        Plan::One(job) => {
            let note = style_file(&args, &features, &job, args.talk.quiet)?;
            eprintln!("{note}");
        }
        Plan::Many(jobs) => {
            if args.keys.is_some() {
                bail!("--keys is for one input; give each file a .keys sidecar instead");
            }
            batch::run(&jobs, "styled", |job| {
                style_file(&args, &features, job, true)
            })?;
        }
    }
    Ok(())
}
