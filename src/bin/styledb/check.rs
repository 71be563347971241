use std::path::Path;

use anyhow::{Result, bail};
use styledb::store::Store;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    let store = Store::open(db)?;
    let report = store.check()?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{}: schema version {}", store.path(), report.schema_version);
        println!("  integrity     {}", report.integrity.join("; "));
        println!(
            "  foreign keys  {} violations",
            report.foreign_key_violations
        );
        println!(
            "  feature sets  {} ({} do not decode)",
            report.features,
            report.bad_blobs.len()
        );
        for (id, why) in &report.bad_blobs {
            println!("    feature set {id}: {why}");
        }
    }
    if !report.is_ok() {
        bail!("{} has problems (see above)", store.path());
    }
    Ok(())
}
