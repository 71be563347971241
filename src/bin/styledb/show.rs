use std::path::Path;

use anyhow::Result;
use styledb::library::validate::printable;
use styledb::store::Store;

#[derive(clap::Args)]
#[command(after_help = "\
Example:
  styledb show 3 --json")]
pub struct Args {
    /// The feature set's id (see `styledb list`).
    id: i64,
    /// Print the feature set as JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    pub library: crate::common::Library,
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    let store = Store::open_to_read(db)?;
    let row = store.row(args.id)?;
    let features = store.features(args.id)?;
    if args.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "row": row,
                "segments": features.segment_count(),
                "duration_ratios": features.duration_ratios,
                "base": features.base,
                "reference": features.reference,
            }))?
        )?;
        return Ok(());
    }
    outln!("feature set {} — style '{}'", row.id, printable(&row.style))?;
    outln!(
        "  base        {} (keytimes {:?})",
        printable(&row.base),
        features.base.keytimes
    )?;
    outln!(
        "  reference   {} (keytimes {:?})",
        printable(&row.reference),
        features.reference.keytimes
    )?;
    outln!("  created     {}", row.created_at)?;
    outln!(
        "  codec       version {}, {} bytes",
        row.codec_version,
        row.bytes
    )?;
    outln!(
        "  segments    {}, duration ratios {:?}",
        features.segment_count(),
        features.duration_ratios
    )?;
    outln!(
        "  descriptors {}, primary effector {}, direction ({:+.2}, {:+.2}), speed {:.2}{}",
        if row.cyclic { "cyclic" } else { "non-cyclic" },
        row.primary_effector
            .map_or("none", |e| styledb::keytimes::EFFECTOR_NAMES[e]),
        row.direction[0],
        row.direction[1],
        row.speed,
        row.action
            .as_ref()
            .map(|a| format!(", action {}", printable(a)))
            .unwrap_or_default()
    )?;
    if let Some(n) = &row.notes {
        outln!("  notes       {}", printable(n))?;
    }
    Ok(())
}
