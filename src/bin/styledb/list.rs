use std::path::Path;

use anyhow::Result;
use styledb::descriptors::effector_name;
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
        // The effector by name; its stored index stays beside it for scripts that read it.
        let view: Vec<serde_json::Value> = rows
            .iter()
            .map(|r| {
                let mut v = serde_json::to_value(r)?;
                v["primary_effector_index"] = serde_json::json!(r.primary_effector);
                v["primary_effector"] = serde_json::json!(effector_name(r.primary_effector));
                Ok(v)
            })
            .collect::<Result<_, serde_json::Error>>()?;
        outln!("{}", serde_json::to_string_pretty(&view)?)?;
        return Ok(());
    }
    outln!(
        "{:>5}  {:<14} {:<8} {:<12} {:<11} {:<40} {:<40}",
        "id",
        "style",
        "kind",
        "action",
        "effector",
        "base",
        "reference"
    )?;
    for r in &rows {
        outln!(
            "{:>5}  {:<14} {:<8} {:<12} {:<11} {:<40} {:<40}",
            r.id,
            printable(&r.style),
            if r.cyclic { "cyclic" } else { "action" },
            printable(r.action.as_deref().unwrap_or("-")),
            effector_name(r.primary_effector).unwrap_or("-"),
            printable(&r.base),
            printable(&r.reference)
        )?;
    }
    eprintln!("{} feature sets in {}", rows.len(), printable(store.path()));
    Ok(())
}
