use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use styledb::features::{StyleFeatures, extract};
use styledb::library::validate::printable;
use styledb::store::{MotionRecord, Store};
use styledb::style::validate::check_same_skeleton;

use crate::common::{KeyList, record};

#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  styledb add --style tired --base walk.bvh --reference tired_walk.bvh --action walk
  styledb add --batch examples/bandai-library.tsv")]
pub struct Args {
    /// The style's name (tired, happy, …).
    #[arg(long, required_unless_present = "batch")]
    style: Option<String>,
    /// The neutral example.
    #[arg(long, required_unless_present = "batch")]
    base: Option<PathBuf>,
    /// The styled example.
    #[arg(long, required_unless_present = "batch")]
    reference: Option<PathBuf>,
    /// The action (walk, run, …), stored as a descriptor.
    #[arg(long)]
    action: Option<String>,
    /// Keytimes of the base motion (else its sidecar, else automatic).
    #[arg(long, value_name = "LIST")]
    base_keys: Option<KeyList>,
    /// Keytimes of the reference motion (else its sidecar, else automatic).
    #[arg(long, value_name = "LIST")]
    reference_keys: Option<KeyList>,
    /// Notes kept with the feature set.
    #[arg(long)]
    notes: Option<String>,
    /// A tab-separated manifest: header row, columns style, base, reference and optionally
    /// action, base_keys, reference_keys (paths relative to the manifest's folder).
    #[arg(long, value_name = "MANIFEST", conflicts_with_all = ["style", "base", "reference"])]
    batch: Option<PathBuf>,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
    /// Add even when base and reference have different skeletons (joint names, hierarchy or
    /// proportions).
    #[arg(long)]
    allow_different_skeletons: bool,
    #[command(flatten)]
    pub talk: crate::common::Quiet,
    #[command(flatten)]
    pub library: crate::common::Library,
}

struct Row {
    line: usize,
    style: String,
    base: PathBuf,
    reference: PathBuf,
    action: Option<String>,
    base_keys: Option<KeyList>,
    reference_keys: Option<KeyList>,
}

type Extracted = (MotionRecord, MotionRecord, StyleFeatures);

fn extract_row(row: &Row, quiet: bool, allow_different_skeletons: bool) -> Result<Extracted> {
    // Checked before `record` reads them whole: a device or a huge file is refused at once.
    for path in [&row.base, &row.reference] {
        styledb::bvh::open_checked(path)?;
    }
    let base = record(
        &row.base,
        row.base_keys.as_ref(),
        row.action.as_deref(),
        None,
        quiet,
    )?;
    let reference = record(
        &row.reference,
        row.reference_keys.as_ref(),
        row.action.as_deref(),
        None,
        quiet,
    )?;
    if !allow_different_skeletons {
        check_same_skeleton(&base.prepared.skeleton, &reference.prepared.skeleton).with_context(
            || {
                format!(
                    "{} and {} do not share a skeleton (--allow-different-skeletons adds anyway)",
                    printable(&row.base.display().to_string()),
                    printable(&row.reference.display().to_string())
                )
            },
        )?;
    }
    let features = extract(
        &base.prepared.analysis,
        &base.record.name,
        &reference.prepared.analysis,
        &reference.record.name,
    )?;
    Ok((base.record, reference.record, features))
}

fn read_manifest(path: &Path) -> Result<Vec<Result<Row>>> {
    // The same checks and limit as for motion files: a manifest of /dev/zero would fill memory.
    let mut text = String::new();
    std::io::Read::read_to_string(&mut styledb::bvh::open_checked(path)?, &mut text)
        .with_context(|| format!("reading {}", path.display()))?;
    let folder = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines
        .next()
        .with_context(|| format!("{}: empty manifest", path.display()))?;
    let columns: Vec<String> = header.split('\t').map(|c| c.trim().to_string()).collect();
    let col = |name: &str| columns.iter().position(|c| c == name);
    let (Some(cs), Some(cb), Some(cr)) = (col("style"), col("base"), col("reference")) else {
        bail!(
            "{}:1: the header must name the columns style, base and reference (tab-separated)",
            path.display()
        );
    };
    let (ca, cbk, crk) = (col("action"), col("base_keys"), col("reference_keys"));
    Ok(lines
        .map(|(n, line)| {
            let cells: Vec<&str> = line.split('\t').map(str::trim).collect();
            let get = |c: Option<usize>| c.and_then(|c| cells.get(c)).filter(|s| !s.is_empty());
            let need = |c: usize, name: &str| {
                get(Some(c)).with_context(|| format!("{}:{}: no {name}", path.display(), n + 1))
            };
            let file = |p: &str| {
                let p = PathBuf::from(p);
                if p.is_absolute() { p } else { folder.join(p) }
            };
            let keys = |c: Option<usize>| -> Result<Option<KeyList>> {
                get(c)
                    .map(|s| {
                        s.parse::<KeyList>()
                            .map_err(|e| anyhow::anyhow!("{}:{}: {e}", path.display(), n + 1))
                    })
                    .transpose()
            };
            Ok(Row {
                line: n + 1,
                style: need(cs, "style")?.to_string(),
                base: file(need(cb, "base")?),
                reference: file(need(cr, "reference")?),
                action: get(ca).map(|s| s.to_string()),
                base_keys: keys(cbk)?,
                reference_keys: keys(crk)?,
            })
        })
        .collect())
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    crate::common::set_quiet(args.talk.quiet);
    let mut store = Store::open(db)?;
    if let Some(manifest) = &args.batch {
        return run_batch(
            &mut store,
            manifest,
            args.json,
            args.allow_different_skeletons,
        );
    }
    let row = Row {
        line: 0,
        style: args.style.expect("clap requires it"),
        base: args.base.expect("clap requires it"),
        reference: args.reference.expect("clap requires it"),
        action: args.action,
        base_keys: args.base_keys,
        reference_keys: args.reference_keys,
    };
    styledb::library::validate::check_name("style", &row.style).map_err(anyhow::Error::msg)?;
    let (base, reference, features) = extract_row(&row, false, args.allow_different_skeletons)?;
    let added = store.add(
        &row.style,
        &base,
        &reference,
        &features,
        args.notes.as_deref(),
    )?;
    if args.json {
        outln!(
            "{}",
            serde_json::json!({"id": added.id, "existed": added.existed, "descriptors": base.descriptors})
        )?;
    } else if added.existed {
        outln!(
            "feature set {} already holds style '{}' from {} → {}; nothing added",
            added.id,
            printable(&row.style),
            printable(&base.name),
            printable(&reference.name)
        )?;
    } else {
        let d = &base.descriptors;
        outln!(
            "added feature set {} (style '{}')",
            added.id,
            printable(&row.style)
        )?;
        outln!(
            "  descriptors: {}, primary effector {}, direction ({:+.2}, {:+.2}), speed {:.2} leg lengths/s{}",
            if d.cyclic { "cyclic" } else { "non-cyclic" },
            d.primary_effector
                .map_or("none", |e| styledb::keytimes::EFFECTOR_NAMES[e]),
            d.direction[0],
            d.direction[1],
            d.speed,
            d.action
                .as_ref()
                .map(|a| format!(", action {}", printable(a)))
                .unwrap_or_default()
        )?;
    }
    Ok(())
}

/// The content hash of a motion file, read with the reader's checks and limits.
fn file_hash(path: &Path) -> Result<String> {
    use std::io::Read;
    let mut bytes = Vec::new();
    styledb::bvh::open_checked(path)?
        .read_to_end(&mut bytes)
        .with_context(|| format!("reading {}", path.display()))?;
    Ok(styledb::store::content_hash(&bytes))
}

fn run_batch(
    store: &mut Store,
    manifest: &Path,
    json: bool,
    allow_different_skeletons: bool,
) -> Result<()> {
    let rows = read_manifest(manifest)?;
    let (mut added, mut existed, mut failed) = (0usize, 0usize, 0usize);
    let mut report = Vec::new();
    // Pairs stored before are found by the hashes of their files and not extracted again:
    // re-running a 10,000-row batch re-extracted every row.
    let mut todo = Vec::new();
    for row in rows {
        let known = match &row {
            Ok(r) => match (file_hash(&r.base), file_hash(&r.reference)) {
                (Ok(b), Ok(f)) => store.find_pair(&r.style, &b, &f)?,
                _ => None,
            },
            Err(_) => None,
        };
        match (known, &row) {
            (Some(id), Ok(r)) => {
                existed += 1;
                report.push(serde_json::json!({"line": r.line, "style": r.style, "id": id, "existed": true, "extracted": false}));
            }
            _ => todo.push(row),
        }
    }
    let total = todo.len() + existed;
    let rows = todo;
    let bar = ProgressBar::new(rows.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} {msg}").expect("a valid template"),
    );
    // Extraction in parallel; each result stored in its own transaction as it comes, so an
    // interrupted import keeps everything stored before it.
    let (sender, receiver) = std::sync::mpsc::channel();
    std::thread::scope(|scope| -> Result<()> {
        scope.spawn(|| {
            rows.par_iter().for_each_with(sender, |s, row| {
                let result = row
                    .as_ref()
                    .map_err(|e| anyhow::anyhow!("{e:#}"))
                    .and_then(|r| extract_row(r, true, allow_different_skeletons).map(|x| (r, x)));
                let _ = s.send(result);
            });
        });
        for result in receiver {
            bar.inc(1);
            match result.and_then(|(row, (b, r, f))| {
                store
                    .add(&row.style, &b, &r, &f, None)
                    .map(|a| (row, a))
                    .map_err(Into::into)
            }) {
                Ok((row, a)) => {
                    if a.existed {
                        existed += 1;
                    } else {
                        added += 1;
                    }
                    report.push(serde_json::json!({"line": row.line, "style": row.style, "id": a.id, "existed": a.existed, "extracted": true}));
                }
                Err(e) => {
                    failed += 1;
                    bar.suspend(|| {
                        eprintln!("error: {} (row skipped)", printable(&format!("{e:#}")))
                    });
                    report.push(serde_json::json!({"error": format!("{e:#}")}));
                }
            }
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    if json {
        outln!("{}", serde_json::to_string_pretty(&report)?)?;
    }
    eprintln!(
        "{}: {added} added, {existed} already there, {failed} failed, of {total} rows",
        printable(&manifest.display().to_string()),
    );
    if failed > 0 {
        bail!(
            "{failed} rows of {} failed (the others were stored)",
            manifest.display()
        );
    }
    Ok(())
}
