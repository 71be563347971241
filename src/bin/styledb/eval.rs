use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use styledb::apply::ApplyOptions;
use styledb::body::analysis::AnalysedMotion;
use styledb::evaluate::{CaseResult, run_case};

#[derive(clap::Args)]
pub struct Args {
    /// Tab-separated cases: a header row, then case, style, base, reference, input, truth.
    cases: PathBuf,
    /// Resolve relative paths in the cases against this folder (default: the cases file's).
    #[arg(long, value_name = "DIR")]
    data: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Style scale for every case.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    scale: f64,
    /// Apply only these parts: temporal, keyposes, trajectories (comma-separated).
    #[arg(long, value_name = "PARTS")]
    only: Option<styledb::apply::Parts>,
    /// Also draw a bar chart of the improvement per case, ours against the naive baseline.
    #[arg(long, value_name = "PNG")]
    plot: Option<PathBuf>,
}

struct Case {
    case: String,
    style: String,
    files: [PathBuf; 4],
}

fn read_cases(path: &Path, data: Option<&Path>) -> Result<Vec<Case>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let folder = data
        .map(Path::to_path_buf)
        .unwrap_or_else(|| path.parent().map(Path::to_path_buf).unwrap_or_default());
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let (_, header) = lines
        .next()
        .with_context(|| format!("{}: empty cases file", path.display()))?;
    let columns: Vec<&str> = header.split('\t').map(str::trim).collect();
    let want = ["case", "style", "base", "reference", "input", "truth"];
    let index: Vec<usize> = want
        .iter()
        .map(|w| {
            columns.iter().position(|c| c == w).with_context(|| {
                format!(
                    "{}:1: expected a column named '{w}' in the header",
                    path.display()
                )
            })
        })
        .collect::<Result<_>>()?;
    let mut cases = Vec::new();
    for (n, line) in lines {
        let cells: Vec<&str> = line.split('\t').map(str::trim).collect();
        if cells.len() < columns.len() {
            bail!(
                "{}:{}: expected {} tab-separated columns, found {}",
                path.display(),
                n + 1,
                columns.len(),
                cells.len()
            );
        }
        let file = |k: usize| {
            let p = PathBuf::from(cells[index[k]]);
            if p.is_absolute() { p } else { folder.join(p) }
        };
        cases.push(Case {
            case: cells[index[0]].to_string(),
            style: cells[index[1]].to_string(),
            files: [file(2), file(3), file(4), file(5)],
        });
    }
    Ok(cases)
}

fn prepared(cache: &mut Vec<(PathBuf, AnalysedMotion)>, path: &Path) -> Result<usize> {
    if let Some(i) = cache.iter().position(|(p, _)| p == path) {
        return Ok(i);
    }
    let motion = styledb::read_motion(path)?;
    let p = AnalysedMotion::automatic(&path.display().to_string(), motion.skeleton, &motion.clip)?;
    cache.push((path.to_path_buf(), p));
    Ok(cache.len() - 1)
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = values.collect();
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// The table: distances to the truth (input, ours, naive), improvements, timing errors
/// (|ln cycle-duration ratio|), output foot sliding, bone-length change, extract+apply time.
pub fn print_table(results: &[CaseResult]) {
    println!(
        "{:<28} {:>7} {:>7} {:>7} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7} {:>7}",
        "case",
        "d(in)",
        "d(out)",
        "d(naive)",
        "ours",
        "naive",
        "t(in)",
        "t(out)",
        "slide",
        "bones",
        "ms"
    );
    for r in results {
        println!(
            "{:<28} {:>7.4} {:>7.4} {:>7.4} {:>+8.3} {:>+8.3} {:>7.3} {:>7.3} {:>7.3} {:>7.1e} {:>7.2}",
            r.case,
            r.input_distance,
            r.output_distance,
            r.naive_distance,
            r.improvement,
            r.naive_improvement,
            r.input_timing_error,
            r.output_timing_error,
            r.output_sliding,
            r.bone_length_change,
            1000.0 * (r.extract_seconds + r.apply_seconds)
        );
    }
    println!(
        "{:<28} {:>7.4} {:>7.4} {:>7.4} {:>+8.3} {:>+8.3} {:>7.3} {:>7.3} {:>7.3}",
        "mean",
        mean(results.iter().map(|r| r.input_distance)),
        mean(results.iter().map(|r| r.output_distance)),
        mean(results.iter().map(|r| r.naive_distance)),
        mean(results.iter().map(|r| r.improvement)),
        mean(results.iter().map(|r| r.naive_improvement)),
        mean(results.iter().map(|r| r.input_timing_error)),
        mean(results.iter().map(|r| r.output_timing_error)),
        mean(results.iter().map(|r| r.output_sliding)),
    );
}

pub fn run(args: Args) -> Result<()> {
    let cases = read_cases(&args.cases, args.data.as_deref())?;
    let options = ApplyOptions {
        scale: args.scale,
        parts: args.only.unwrap_or_default(),
    };
    let mut cache: Vec<(PathBuf, AnalysedMotion)> = Vec::new();
    let mut results = Vec::new();
    let mut failed = 0;
    for case in &cases {
        let outcome = (|| -> Result<CaseResult> {
            let ids: Vec<usize> = case
                .files
                .iter()
                .map(|f| prepared(&mut cache, f))
                .collect::<Result<_>>()?;
            let get = |k: usize| &cache[ids[k]].1;
            let (result, _, _) = run_case(
                &case.case,
                &case.style,
                get(0),
                get(1),
                get(2),
                get(3),
                options,
            )?;
            Ok(result)
        })();
        match outcome {
            Ok(r) => results.push(r),
            Err(e) => {
                eprintln!("error: case {}: {e:#}", case.case);
                failed += 1;
            }
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&results)?);
    } else {
        print_table(&results);
    }
    if let Some(path) = &args.plot {
        let groups: Vec<styledb::picture::BarGroup> = results
            .iter()
            .map(|r| styledb::picture::BarGroup {
                label: r.case.clone(),
                values: vec![r.improvement, r.naive_improvement],
            })
            .collect();
        let png = styledb::picture::bar_chart(
            "improvement over the unchanged input (1 - d(out, truth) / d(in, truth))",
            &["ours", "naive: mean joint rotation offsets"],
            &groups,
        );
        std::fs::write(path, png).with_context(|| format!("writing {}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    if failed > 0 {
        bail!("{failed} of {} cases failed", cases.len());
    }
    Ok(())
}
