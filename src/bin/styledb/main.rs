//! The `styledb` command: thin wrappers turning arguments into library calls, one file per
//! subcommand. Errors print as `error: …` with their causes and exit with status 2.

mod apply;
mod common;
mod convert;
mod demo;
mod eval;
mod extract;
mod info;
mod keys;
mod positions;
mod posture;
mod rig;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "styledb",
    version,
    about = "Motion style features: extract, store, apply"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Describe BVH files: joints and channels, frames, frame rate, bounding box, bone lengths,
    /// up axis and a guess at the units.
    Info(info::Args),
    /// Read a BVH file and write it back, optionally trimmed, resampled or with another
    /// rotation order.
    Convert(convert::Args),
    /// Print global joint positions (forward kinematics) per frame.
    Positions(positions::Args),
    /// Show which joints are the pelvis, back, neck, head, arms and legs; write a rig file.
    Rig(rig::Args),
    /// Suggest keytimes (segment boundaries) and say whether a motion is cyclic; write
    /// sidecars.
    Keys(keys::Args),
    /// Print the 39-number abstract posture of every frame, with contacts and keytimes.
    Posture(posture::Args),
    /// Extract style features from a neutral and a styled example of the same action.
    Extract(extract::Args),
    /// Apply style features to a motion.
    Apply(apply::Args),
    /// Score style transfers against ground truth: extract, apply, measure.
    Eval(eval::Args),
    /// Run the whole pipeline on the built-in sample motions and write the results.
    Demo(demo::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info(args) => info::run(args),
        Command::Convert(args) => convert::run(args),
        Command::Positions(args) => positions::run(args),
        Command::Rig(args) => rig::run(args),
        Command::Keys(args) => keys::run(args),
        Command::Posture(args) => posture::run(args),
        Command::Extract(args) => extract::run(args),
        Command::Apply(args) => apply::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Demo(args) => demo::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
