use std::path::Path;

use anyhow::Result;
use styledb::library::validate::printable;
use styledb::store::Store;

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb list --style tired")]
pub struct Args {
    /// Only this style.
    #[arg(long)]
    style: Option<String>,
    /// Print the feature sets as JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    pub library: crate::common::Library,
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    let store = Store::open_to_read(db)?;
    let rows = store.list(args.style.as_deref())?;
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&rows)?)?;
        return Ok(());
    }
    outln!(
        "{:>5}  {:<14} {:<8} {:<40} {:<40}",
        "id",
        "style",
        "kind",
        "base",
        "reference"
    )?;
    for r in &rows {
        outln!(
            "{:>5}  {:<14} {:<8} {:<40} {:<40}",
            r.id,
            printable(&r.style),
            if r.cyclic { "cyclic" } else { "action" },
            printable(&r.base),
            printable(&r.reference)
        )?;
    }
    eprintln!("{} feature sets in {}", rows.len(), printable(store.path()));
    Ok(())
}
