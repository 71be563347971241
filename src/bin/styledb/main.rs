//! The `styledb` command: thin wrappers turning arguments into library calls, one file per
//! subcommand. Errors print as `error: …` with their causes and exit with status 2.

mod common;
mod convert;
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
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
