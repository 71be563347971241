//! The `styledb` command: thin wrappers turning arguments into library calls, one file per
//! subcommand. Errors print as `error: …` with their causes and exit with status 2.

// First: the other modules use its macros.
#[macro_use]
mod out;

mod add;
mod apply;
mod batch;
mod check;
mod common;
mod convert;
mod demo;
mod eval;
mod eval_library;
mod export;
mod extract;
mod hints;
mod import;
mod info;
mod init;
mod keys;
mod list;
mod output;
mod plot;
mod positions;
mod posture;
mod preview;
mod query;
mod remap;
mod remove;
mod render;
mod rig;
mod sheet;
mod show;
mod styles;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "styledb",
    version,
    about = "Motion style features: extract, store, apply"
)]
struct Cli {
    /// The style library, for the library commands (also accepted after them).
    #[arg(long, hide = true, value_name = "FILE")]
    db: Option<std::path::PathBuf>,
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
    /// Print the 54-number abstract posture of every frame, with contacts and keytimes.
    Posture(posture::Args),
    /// Extract style features from a neutral and a styled example of the same action.
    Extract(extract::Args),
    /// Apply style features to a motion.
    Apply(apply::Args),
    /// Make a feature set drive another effector: mirrored left ↔ right, or hands onto feet.
    Remap(remap::Args),
    /// Score style transfers against ground truth: extract, apply, measure.
    Eval(eval::Args),
    /// Run the whole pipeline on the built-in sample motions and write the results.
    Demo(demo::Args),
    /// Create the style library (the first `add` also does).
    Init(init::Args),
    /// Extract a style from a base/reference pair (or a manifest of them) into the library.
    Add(add::Args),
    /// List the stored feature sets.
    List(list::Args),
    /// Show one feature set.
    Show(show::Args),
    /// Remove a feature set.
    Remove(remove::Args),
    /// List the styles in the library.
    Styles(styles::Args),
    /// Write the library to a portable bundle.
    Export(export::Args),
    /// Add a bundle's feature sets to the library.
    Import(import::Args),
    /// Check the library's integrity and that every feature set decodes.
    Check(check::Args),
    /// Apply the stored style nearest to an input motion.
    Query(query::Args),
    /// Draw clips as filmstrips of stick figures (PNG).
    Render(render::Args),
    /// Plot a posture quantity over normalised time for one or more clips (PNG).
    Plot(plot::Args),
    /// Write a self-contained HTML page playing a motion beside its styled version, with a
    /// style-scale slider.
    Preview(preview::Args),
    /// Write a self-contained HTML sheet of every style in the library applied to one input,
    /// a moving figure per style with its descriptors and provenance.
    Sheet(sheet::Args),
}

impl Command {
    fn uses_library(&self) -> bool {
        matches!(
            self,
            Command::Init(_)
                | Command::Add(_)
                | Command::List(_)
                | Command::Show(_)
                | Command::Remove(_)
                | Command::Styles(_)
                | Command::Export(_)
                | Command::Import(_)
                | Command::Check(_)
                | Command::Query(_)
                | Command::Preview(_)
                | Command::Sheet(_)
        )
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let before = cli.db;
    if before.is_some() && !cli.command.uses_library() {
        eprintln!(
            "error: --db is for the library commands (init, add, list, show, remove, styles, export, import, check, query, preview, sheet)"
        );
        return ExitCode::from(2);
    }
    let result = match cli.command {
        Command::Info(args) => info::run(args),
        Command::Convert(args) => convert::run(args),
        Command::Positions(args) => positions::run(args),
        Command::Rig(args) => rig::run(args),
        Command::Keys(args) => keys::run(args),
        Command::Posture(args) => posture::run(args),
        Command::Extract(args) => extract::run(args),
        Command::Apply(args) => apply::run(args),
        Command::Remap(args) => remap::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Demo(args) => demo::run(args),
        Command::Init(args) => {
            let db = args.library.path(before.as_ref());
            init::run(args, &db)
        }
        Command::Add(args) => {
            let db = args.library.path(before.as_ref());
            add::run(args, &db)
        }
        Command::List(args) => {
            let db = args.library.path(before.as_ref());
            list::run(args, &db)
        }
        Command::Show(args) => {
            let db = args.library.path(before.as_ref());
            show::run(args, &db)
        }
        Command::Remove(args) => {
            let db = args.library.path(before.as_ref());
            remove::run(args, &db)
        }
        Command::Styles(args) => {
            let db = args.library.path(before.as_ref());
            styles::run(args, &db)
        }
        Command::Export(args) => {
            let db = args.library.path(before.as_ref());
            export::run(args, &db)
        }
        Command::Import(args) => {
            let db = args.library.path(before.as_ref());
            import::run(args, &db)
        }
        Command::Check(args) => {
            let db = args.library.path(before.as_ref());
            check::run(args, &db)
        }
        Command::Query(args) => {
            let db = args.library.path(before.as_ref());
            query::run(args, &db)
        }
        Command::Render(args) => render::run(args),
        Command::Plot(args) => plot::run(args),
        Command::Sheet(args) => {
            let db = args.library.path(before.as_ref());
            sheet::run(args, &db)
        }
        Command::Preview(args) => {
            let db = args.library.path(before.as_ref());
            preview::run(args, &db)
        }
    };
    let result = result.and_then(|()| Ok(out::flush()?));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if out::is_closed_pipe(&e) => {
            // The reader has all it wanted (`| head`): nothing to report.
            ExitCode::SUCCESS
        }
        Err(e) => {
            // Errors quote file names, joint names and tokens from files: escaped, so that
            // they cannot move the cursor or fake lines.
            let text = format!("{e:#}");
            eprintln!("error: {}", styledb::library::validate::printable(&text));
            if let Some(hint) = hints::hint(&e) {
                eprintln!("hint: {hint}");
            }
            ExitCode::from(2)
        }
    }
}
