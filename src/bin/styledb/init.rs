use std::path::Path;

use anyhow::Result;
use styledb::store::{Store, known_schema_version};

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb init --db styles.sqlite")]
pub struct Args {
    #[command(flatten)]
    pub library: crate::common::Library,
}

pub fn run(_args: Args, db: &Path) -> Result<()> {
    let store = Store::open(db)?;
    outln!(
        "{}: schema version {} (this styledb knows {})",
        store.path(),
        store.schema_version()?,
        known_schema_version()
    )?;
    Ok(())
}
