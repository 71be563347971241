use std::path::Path;

use anyhow::Result;
use styledb::store::Store;

#[derive(clap::Args)]
pub struct Args {
    /// The feature set's id.
    id: i64,
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    let mut store = Store::open(db)?;
    store.remove(args.id)?;
    outln!("removed feature set {}", args.id)?;
    Ok(())
}
