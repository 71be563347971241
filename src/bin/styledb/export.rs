use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use styledb::library::validate::printable;
use styledb::store::Store;

#[derive(clap::Args)]
pub struct Args {
    /// The bundle to write (a styledb database file; must not exist).
    bundle: PathBuf,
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
