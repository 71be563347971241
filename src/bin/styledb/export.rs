use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use styledb::library::validate::printable;
use styledb::store::Store;

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb export library-backup.sqlite")]
pub struct Args {
    /// The bundle to write (a styledb database file; must not exist).
    bundle: PathBuf,
    #[command(flatten)]
    pub library: crate::common::Library,
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    if args.bundle.exists() {
        bail!(
            "{} exists; choose a new file name",
            printable(&args.bundle.display().to_string())
        );
    }
    let store = Store::open_to_read(db)?;
    store.export(&args.bundle)?;
    outln!(
        "exported {} feature sets to {}",
        store.list(None)?.len(),
        printable(&args.bundle.display().to_string())
    )?;
    Ok(())
}
