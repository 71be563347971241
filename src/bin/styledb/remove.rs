use std::path::Path;

use anyhow::Result;
use styledb::store::Store;

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb remove 3")]
pub struct Args {
    /// The feature set's id.
    id: i64,
    #[command(flatten)]
    pub library: crate::common::Library,
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    let mut store = Store::open(db)?;
    store.remove(args.id)?;
    outln!("removed feature set {}", args.id)?;
    Ok(())
}
