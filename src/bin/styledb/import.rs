use std::path::{Path, PathBuf};

use anyhow::Result;
use styledb::library::validate::printable;
use styledb::store::Store;

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb import library-backup.sqlite")]
pub struct Args {
    /// A bundle written by `styledb export`.
    bundle: PathBuf,
    #[command(flatten)]
    pub library: crate::common::Library,
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    let mut store = Store::open(db)?;
    let (new, old) = store.import(&args.bundle)?;
    outln!(
        "imported {new} feature sets from {} ({old} already there)",
        printable(&args.bundle.display().to_string())
    )?;
    Ok(())
}
