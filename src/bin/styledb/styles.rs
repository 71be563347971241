use std::path::Path;

use anyhow::Result;
use styledb::library::validate::printable;
use styledb::store::Store;

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb styles")]
pub struct Args {
    /// Print the styles and their counts as JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    pub library: crate::common::Library,
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    let store = Store::open_to_read(db)?;
    let styles = store.styles()?;
    if args.json {
        let map: serde_json::Map<String, serde_json::Value> = styles
            .iter()
            .map(|(s, n)| (s.clone(), (*n).into()))
            .collect();
        outln!("{}", serde_json::to_string_pretty(&map)?)?;
    } else {
        for (s, n) in &styles {
            outln!("{:<20} {n}", printable(s))?;
        }
    }
    Ok(())
}
