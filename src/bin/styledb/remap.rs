use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use styledb::body::posture::Mover;
use styledb::library::validate::printable;
use styledb::style::remap::{mirrored_mover, remapped, strongest_effector};

use crate::output::{check_file, shown};

/// A hand or a foot, as the command line names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Effector {
    LeftHand,
    RightHand,
    LeftFoot,
    RightFoot,
}

impl Effector {
    fn mover(self) -> Mover {
        match self {
            Effector::LeftHand => Mover::LeftHand,
            Effector::RightHand => Mover::RightHand,
            Effector::LeftFoot => Mover::LeftFoot,
            Effector::RightFoot => Mover::RightFoot,
        }
    }
}

#[derive(clap::Args)]
#[command(after_help = "\
A feature set's hand and foot deltas drive another effector: --mirror swaps left and right
(lateral components negated), --onto moves them to another hand or foot (hands onto feet
exchange the arms and the legs; position deltas are in limb lengths, so they carry over as a
share of the other limb; orientation deltas have no counterpart and are dropped).

Examples:
  styledb remap strong_punch.sfeat --mirror -o strong_left_punch.sfeat
  styledb remap strong_punch.sfeat --onto right-foot -o strong_kick.sfeat
  styledb remap strong_punch.sfeat --from right-hand --onto left-foot -o left_kick.sfeat --json")]
pub struct Args {
    /// The style features to remap (from `styledb extract`).
    feature: PathBuf,
    /// Mirror left ↔ right.
    #[arg(long, conflicts_with = "onto")]
    mirror: bool,
    /// The hand or foot the features should drive.
    #[arg(long, value_enum, value_name = "EFFECTOR")]
    onto: Option<Effector>,
    /// The hand or foot the features were extracted for [default: the one their deltas move
    /// most].
    #[arg(long, value_enum, value_name = "EFFECTOR")]
    from: Option<Effector>,
    /// Where to write the remapped features.
    #[arg(short, long)]
    output: PathBuf,
    /// Overwrite the input when -o names it.
    #[arg(long)]
    force: bool,
    /// Print what was done as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Result<()> {
    if !args.mirror && args.onto.is_none() {
        bail!(
            "say what to remap onto: --mirror, or --onto left-hand|right-hand|left-foot|right-foot"
        );
    }
    check_file(&args.output, &[args.feature.as_path()], args.force)?;
    let features = styledb::codec::read_file(&args.feature)
        .with_context(|| format!("reading {}", shown(&args.feature)))?;
    let from = match args.from.map(Effector::mover) {
        Some(m) => m,
        None => strongest_effector(&features).with_context(|| {
            format!(
                "{} moves no hand or foot: there is nothing to remap",
                shown(&args.feature)
            )
        })?,
    };
    let to = match args.onto {
        Some(e) => e.mover(),
        None => mirrored_mover(from),
    };
    let out = remapped(&features, from, to)?;
    styledb::codec::write_file(&out, &args.output)
        .with_context(|| format!("writing {}", shown(&args.output)))?;
    let guessed = args.from.is_none();
    if args.json {
        let report = serde_json::json!({
            "feature": args.feature.display().to_string(),
            "from": from.name(),
            "from_guessed": guessed,
            "to": to.name(),
            "output": args.output.display().to_string(),
        });
        outln!("{}", serde_json::to_string_pretty(&report)?)?;
    } else {
        outln!(
            "wrote {}: the {} deltas{} of {} onto the {}",
            printable(&args.output.display().to_string()),
            from.name(),
            if guessed { " (the most moved)" } else { "" },
            printable(&args.feature.display().to_string()),
            to.name()
        )?;
    }
    Ok(())
}
