use std::path::Path;

use anyhow::{Result, bail};
use styledb::library::validate::printable;
use styledb::store::Store;

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb check --db styles.sqlite")]
pub struct Args {
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    pub library: crate::common::Library,
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    let store = Store::open(db)?;
    let report = store.check()?;
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?)?;
    } else {
        outln!(
            "{}: schema version {}",
            printable(store.path()),
            report.schema_version
        )?;
        outln!("  integrity     {}", report.integrity.join("; "))?;
        outln!(
            "  foreign keys  {} violations",
            report.foreign_key_violations
        )?;
        outln!(
            "  feature sets  {} ({} do not decode)",
            report.features,
            report.bad_blobs.len()
        )?;
        for (id, why) in &report.bad_blobs {
            outln!("    feature set {id}: {}", printable(why))?;
        }
        outln!(
            "  checksums     {} rows changed since written",
            report.bad_checksums.len()
        )?;
        for (table, id) in &report.bad_checksums {
            outln!("    {table} row {id}: checksum missing or wrong")?;
        }
    }
    if !report.is_ok() {
        bail!("{} has problems (see above)", printable(store.path()));
    }
    Ok(())
}
