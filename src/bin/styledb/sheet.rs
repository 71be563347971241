use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use styledb::body::analysis::AnalysedMotion;
use styledb::kinematics::forward_clip;
use styledb::library::choice::{ChoiceRequest, applied_note, choose};
use styledb::library::validate::printable;
use styledb::preview::Track;
use styledb::sheet::{Card, html};
use styledb::store::Store;

use crate::common::record;
use crate::output::{check_file, shown, write_bytes};

#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  styledb sheet -o library.html
  styledb sheet --db styles.sqlite walk.bvh -o library.html")]
pub struct Args {
    /// The motion every style is applied to (default: the built-in sample run).
    input: Option<PathBuf>,
    /// The HTML file to write (`-` for standard output).
    #[arg(short, long)]
    output: PathBuf,
    /// How much of each style: 0 none, 1 as stored, 2 twice as much.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    scale: f64,
    /// Overwrite the input when -o names it.
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    pub talk: crate::common::Quiet,
    #[command(flatten)]
    pub library: crate::common::Library,
}

fn track(p: &AnalysedMotion, clip: &styledb::Clip) -> Track {
    let poses = forward_clip(&p.skeleton, clip);
    Track {
        frames: (0..poses.frame_count())
            .map(|f| poses.global_positions(f).to_vec())
            .collect(),
    }
}

fn yes_no(b: bool) -> String {
    if b { "yes" } else { "no" }.to_string()
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    crate::common::set_quiet(args.talk.quiet);
    if !args.scale.is_finite() {
        bail!("--scale must be a finite number");
    }
    if let Some(input) = &args.input {
        check_file(&args.output, &[input], args.force)?;
    } else {
        check_file(&args.output, &[], args.force)?;
    }
    if !db.exists() {
        bail!(
            "{}: no style library there (make one with `styledb add`)",
            db.display()
        );
    }
    let store = Store::open_to_read(db)?;
    let (name, analysed, descriptors) = match &args.input {
        Some(path) => {
            let r = record(path, None, None, None, false)?;
            let name = r.record.name.clone();
            (name, r.prepared, r.record.descriptors)
        }
        None => {
            let (_, analysed) = crate::demo::sample("run_neutral")?;
            let descriptors = styledb::descriptors::describe(&analysed.analysis, None);
            (
                "the sample run (data/run_neutral.bvh)".to_string(),
                analysed,
                descriptors,
            )
        }
    };
    let styles = store.styles()?;
    if styles.is_empty() {
        bail!("{}: the library has no styles yet", db.display());
    }
    let mut cards = Vec::new();
    let mut failed = 0;
    for (style, count) in &styles {
        let choice = match choose(
            &store,
            &ChoiceRequest {
                style,
                input: &descriptors,
                pinned: None,
                only: None,
                top: 1,
            },
        ) {
            Ok(c) => c,
            Err(e) => {
                failed += 1;
                eprintln!("skipped style '{}': {e}", printable(style));
                continue;
            }
        };
        let styled = match analysed.styled(&choice.features, choice.options(args.scale)) {
            Ok(s) => s,
            Err(e) => {
                failed += 1;
                eprintln!(
                    "skipped style '{}': feature set {}: {e}",
                    printable(style),
                    choice.id
                );
                continue;
            }
        };
        let row = store.row(choice.id)?;
        let effector = row
            .primary_effector
            .map_or("none", |e| styledb::keytimes::EFFECTOR_NAMES[e]);
        let mut facts = vec![
            (
                "feature set".to_string(),
                format!("{} (nearest of {count})", row.id),
            ),
            (
                "distance".to_string(),
                choice
                    .distance
                    .map_or_else(|| "-".to_string(), |d| format!("{d:.3}")),
            ),
            (
                "applied".to_string(),
                applied_note(choice.transfer, &choice.features, &analysed.analysis)
                    .unwrap_or("as extracted")
                    .to_string(),
            ),
            ("base".to_string(), row.base.clone()),
            ("reference".to_string(), row.reference.clone()),
            (
                "action".to_string(),
                row.action.clone().unwrap_or_else(|| "-".into()),
            ),
            ("cyclic".to_string(), yes_no(row.cyclic)),
            ("effector".to_string(), effector.to_string()),
            ("speed".to_string(), format!("{:.2} legs/s", row.speed)),
            (
                "direction".to_string(),
                format!("({:+.2}, {:+.2})", row.direction[0], row.direction[1]),
            ),
            ("added".to_string(), row.created_at.clone()),
        ];
        if let Some(notes) = &row.notes {
            facts.push(("notes".to_string(), notes.clone()));
        }
        cards.push(Card {
            style: style.clone(),
            facts,
            track: track(&analysed, &styled.clip),
            frame_time: styled.clip.frame_time(),
        });
    }
    let input_card = Card {
        style: "input (unstyled)".to_string(),
        facts: vec![
            ("file".to_string(), name.clone()),
            ("cyclic".to_string(), yes_no(descriptors.cyclic)),
            (
                "speed".to_string(),
                format!("{:.2} legs/s", descriptors.speed),
            ),
        ],
        track: track(&analysed, &analysed.analysis.clip),
        frame_time: analysed.analysis.clip.frame_time(),
    };
    let title = format!("styledb library sheet: {}", db.display());
    let page = html(&title, &name, &analysed.skeleton, &input_card, &cards);
    write_bytes(&args.output, page.as_bytes())?;
    eprintln!(
        "wrote {}: {} styles applied to {name}{} ({:.0} KB)",
        shown(&args.output),
        cards.len(),
        if failed > 0 {
            format!(", {failed} skipped (above)")
        } else {
            String::new()
        },
        page.len() as f64 / 1024.0
    );
    Ok(())
}
