use std::path::Path;

use anyhow::Result;
use styledb::store::Store;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    let store = Store::open(db)?;
    let styles = store.styles()?;
    if args.json {
        let map: serde_json::Map<String, serde_json::Value> = styles
            .iter()
            .map(|(s, n)| (s.clone(), (*n).into()))
            .collect();
        println!("{}", serde_json::to_string_pretty(&map)?);
    } else {
        for (s, n) in &styles {
            println!("{s:<20} {n}");
        }
    }
    Ok(())
}
