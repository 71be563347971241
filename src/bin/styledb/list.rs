use std::path::Path;

use anyhow::Result;
use styledb::store::Store;

#[derive(clap::Args)]
pub struct Args {
    /// Only this style.
    #[arg(long)]
    style: Option<String>,
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    let store = Store::open(db)?;
    let rows = store.list(args.style.as_deref())?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    println!(
        "{:>5}  {:<14} {:<8} {:<40} {:<40}",
        "id", "style", "kind", "base", "reference"
    );
    for r in &rows {
        println!(
            "{:>5}  {:<14} {:<8} {:<40} {:<40}",
            r.id,
            r.style,
            if r.cyclic { "cyclic" } else { "action" },
            r.base,
            r.reference
        );
    }
    eprintln!("{} feature sets in {}", rows.len(), store.path());
    Ok(())
}
