use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use styledb::store::Store;

#[derive(clap::Args)]
pub struct Args {
    /// The bundle to write (a styledb database file; must not exist).
    bundle: PathBuf,
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    if args.bundle.exists() {
        bail!("{} exists; choose a new file name", args.bundle.display());
    }
    let store = Store::open(db)?;
    store.export(&args.bundle)?;
    println!(
        "exported {} feature sets to {}",
        store.list(None)?.len(),
        args.bundle.display()
    );
    Ok(())
}
