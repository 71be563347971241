use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use styledb::apply::ApplyOptions;
use styledb::body::analysis::AnalysedMotion;
use styledb::evaluate::{CaseResult, run_case};
use styledb::library::choice::plan_for;

use crate::common::TransferArg;

#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  styledb eval examples/bandai-cases.tsv --data ../shared/data/bandai-namco-1 --plot eval.png
  styledb eval --library examples/bandai-library-without-run.tsv examples/bandai-cases-run.tsv \\
      --data ../shared/data/bandai-namco-1 --plot sizes.png")]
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
    /// Apply only these parts: temporal (the timing, with its stride), keyposes,
    /// trajectories, stride (a gait's distance per cycle alone) (comma-separated).
    #[arg(long, value_name = "PARTS")]
    only: Option<styledb::apply::Parts>,
    /// How the postural change is carried over: auto (as `query` chooses: the paper's for
    /// the base's own motion, the statistics for an input near it, the shift for one far
    /// from it), paper (key poses, trajectory deltas and time warps), statistics (the shift
    /// of each posture number's mean and the ratio of its spread; segments stretched
    /// evenly) or shift (the shift of the mean alone).
    #[arg(long, default_value = "auto", value_name = "HOW")]
    transfer: TransferArg,
    /// How far each mean posture goes from the input's plus the style's change towards the
    /// reference's own: 0 the change alone (the paper's method), 1 the reference's mean
    /// posture. Joint rotations are anchored only between rigs laid out alike at rest, the
    /// hands' and elbows' places only from a gait onto a gait (onto another action, the
    /// shift, only which way they lie from the shoulder).
    #[arg(long, default_value_t = styledb::style::statistics::ANCHOR_WEIGHT,
          value_parser = styledb::style::validate::parse_anchor, value_name = "W")]
    anchor: f64,
    /// Also draw a bar chart of the improvement per case, ours against the naive baseline
    /// (with --library: the mean improvements against the library's size).
    #[arg(long, value_name = "PNG")]
    plot: Option<PathBuf>,
    /// Query each case's input against a library built from this manifest (tab-separated:
    /// style, base, reference, action; paths as for the cases) instead of applying the
    /// case's own pair, which then feeds only the naive baseline. Also reports which stored
    /// set, applied alone, would have scored best, and the means for libraries of the first
    /// 1, 2, 3 and 5 rows of each style.
    #[arg(long, value_name = "MANIFEST")]
    library: Option<PathBuf>,
    /// With --library: how many of the nearest sets are blended [default: 3, as query].
    #[arg(long, value_name = "K", requires = "library", value_parser = crate::common::parse_blend)]
    blend: Option<usize>,
}

pub(crate) struct Case {
    pub case: String,
    pub style: String,
    /// Base, reference, input and truth; the truth is `None` for a `-` cell.
    pub files: [Option<PathBuf>; 4],
}

/// The rows of a tab-separated file with a header naming at least the columns `want`: each
/// row's cells in `want`'s order, with its line number, and the folder relative paths in it
/// are resolved against.
pub(crate) type Table = (Vec<(usize, Vec<String>)>, PathBuf);

pub(crate) fn read_table(path: &Path, data: Option<&Path>, want: &[&str]) -> Result<Table> {
    let mut text = String::new();
    std::io::Read::read_to_string(&mut styledb::bvh::open_checked(path)?, &mut text)
        .with_context(|| format!("reading {}", path.display()))?;
    let folder = data
        .map(Path::to_path_buf)
        .unwrap_or_else(|| path.parent().map(Path::to_path_buf).unwrap_or_default());
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let (_, header) = lines
        .next()
        .with_context(|| format!("{}: empty file", path.display()))?;
    let columns: Vec<&str> = header.split('\t').map(str::trim).collect();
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
    let mut rows = Vec::new();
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
        rows.push((n + 1, index.iter().map(|&i| cells[i].to_string()).collect()));
    }
    Ok((rows, folder))
}

/// A path of a table, relative to its folder unless absolute.
pub(crate) fn resolve(folder: &Path, cell: &str) -> PathBuf {
    let p = PathBuf::from(cell);
    if p.is_absolute() { p } else { folder.join(p) }
}

fn read_cases(path: &Path, data: Option<&Path>) -> Result<Vec<Case>> {
    let want = ["case", "style", "base", "reference", "input", "truth"];
    let (rows, folder) = read_table(path, data, &want)?;
    Ok(rows
        .into_iter()
        .map(|(_, cells)| {
            let file = |k: usize| (cells[k] != "-").then(|| resolve(&folder, &cells[k]));
            Case {
                case: cells[0].clone(),
                style: cells[1].clone(),
                files: [file(2), file(3), file(4), file(5)],
            }
        })
        .collect())
}

pub(crate) fn prepared(cache: &mut Vec<(PathBuf, AnalysedMotion)>, path: &Path) -> Result<usize> {
    if let Some(i) = cache.iter().position(|(p, _)| p == path) {
        return Ok(i);
    }
    let motion = styledb::read_motion(path)?;
    let p = AnalysedMotion::automatic(&path.display().to_string(), motion.skeleton, &motion.clip)?;
    cache.push((path.to_path_buf(), p));
    Ok(cache.len() - 1)
}

pub(crate) fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = values.collect();
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

pub(crate) fn opt(v: Option<f64>, width: usize, precision: usize, signed: bool) -> String {
    match v {
        Some(x) if signed => format!("{x:>+width$.precision$}"),
        Some(x) => format!("{x:>width$.precision$}"),
        None => format!("{:>width$}", "-"),
    }
}

/// A measure of one case.
type Measure = fn(&CaseResult) -> Option<f64>;

/// The table's columns after the case name: measure, width, decimals, signed.
const COLUMNS: [(Measure, usize, usize, bool); 20] = [
    (|c| c.input_distance, 7, 4, false),
    (|c| c.improvement, 7, 3, true),
    (|c| c.ceiling_improvement, 7, 3, true),
    (|c| c.naive_improvement, 7, 3, true),
    (|c| c.body_improvement, 7, 3, true),
    (|c| c.naive_body_improvement, 7, 3, true),
    (|c| c.agreement, 6, 2, false),
    (|c| c.input_timing_error, 6, 3, false),
    (|c| c.output_timing_error, 6, 3, false),
    (|c| Some(c.acceleration_ratio), 6, 2, false),
    (|c| c.truth_acceleration_ratio, 6, 2, false),
    (|c| Some(c.example_acceleration_ratio), 6, 2, false),
    (|c| Some(c.peak_acceleration_ratio), 6, 2, false),
    (|c| c.truth_peak_acceleration_ratio, 6, 2, false),
    (|c| Some(c.below_ground), 6, 3, false),
    (|c| Some(c.stance_hover), 6, 3, false),
    (|c| Some(c.input_stance_hover), 6, 3, false),
    (|c| Some(c.output_sliding - c.input_sliding), 6, 3, true),
    (|c| Some(c.new_sliding), 6, 3, false),
    (|c| Some(c.duration_ratio), 6, 2, false),
];

/// One table row: `label`, then every column reduced by `value`.
fn row(label: &str, value: impl Fn(Measure) -> Option<f64>) -> String {
    let mut line = format!("{label:<30}");
    for (measure, width, precision, signed) in COLUMNS {
        line.push(' ');
        line.push_str(&opt(value(measure), width, precision, signed));
    }
    line
}

fn mean_of(results: &[CaseResult], f: impl Fn(&CaseResult) -> Option<f64>) -> Option<f64> {
    let v: Vec<f64> = results.iter().filter_map(f).collect();
    (!v.is_empty()).then(|| mean(v.into_iter()))
}

/// The table: improvements over the unchanged input on the posture signature and on the body
/// statistics (ours and naive), timing error (|ln cycle-duration ratio| to the truth), the
/// clean-motion measures, and extract+apply time; then the means and the share of cases
/// where ours beats the naive baseline; then each posture field's share of the distance.
pub(crate) fn print_table(results: &[CaseResult]) -> Result<()> {
    outln!(
        "{:<30} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>7}",
        "case",
        "d(in)",
        "ours",
        "ceiling",
        "naive",
        "body",
        "b.naive",
        "agree",
        "t(in)",
        "t(out)",
        "accel",
        "a.true",
        "a.ex",
        "peak",
        "p.true",
        "below",
        "hover",
        "hov.in",
        "slide+",
        "slide.n",
        "dur",
        "ms"
    )?;
    for c in results {
        outln!(
            "{} {:>7.2}",
            row(&c.case, |f| f(c)),
            1000.0 * (c.extract_seconds + c.apply_seconds)
        )?;
    }
    outln!("{}", row("mean", |f| mean_of(results, f)))?;
    outln!(
        "{}",
        row("min", |f| results.iter().filter_map(f).reduce(f64::min))
    )?;
    let beats = |ours: fn(&CaseResult) -> Option<f64>, naive: fn(&CaseResult) -> Option<f64>| {
        let pairs: Vec<(f64, f64)> = results
            .iter()
            .filter_map(|c| Some((ours(c)?, naive(c)?)))
            .collect();
        (!pairs.is_empty())
            .then(|| pairs.iter().filter(|(a, b)| a > b).count() as f64 / pairs.len() as f64)
    };
    let worst_accel = results
        .iter()
        .map(|c| c.acceleration_ratio)
        .fold(0.0, f64::max);
    let worst_peak = results
        .iter()
        .map(|c| c.peak_acceleration_ratio)
        .fold(0.0, f64::max);
    let worst_below = results.iter().map(|c| c.below_ground).fold(0.0, f64::max);
    outln!(
        "beats naive: {} of cases on the signature, {} on the body statistics; worst accel {:.2}, worst peak {:.2}, deepest below ground {:.3}",
        opt(
            beats(|c| c.improvement, |c| c.naive_improvement),
            4,
            2,
            false
        ),
        opt(
            beats(|c| c.body_improvement, |c| c.naive_body_improvement),
            4,
            2,
            false
        ),
        worst_accel,
        worst_peak,
        worst_below
    )?;
    let with_shares: Vec<&CaseResult> = results
        .iter()
        .filter(|c| !c.field_shares.is_empty())
        .collect();
    if let Some(first) = with_shares.first() {
        outln!("\nshare of the squared signature distance by posture field (mean over cases):")?;
        outln!("{:<30} {:>7} {:>7}", "field", "input", "output")?;
        for (k, f) in first.field_shares.iter().enumerate() {
            let m = |g: fn(&styledb::evaluate::FieldShare) -> f64| {
                mean(with_shares.iter().map(|c| g(&c.field_shares[k])))
            };
            outln!(
                "{:<30} {:>7.3} {:>7.3}",
                f.field,
                m(|s| s.input),
                m(|s| s.output)
            )?;
        }
    }
    let errors = styledb::evaluate::body_statistic_errors(results);
    if let Some(first) = errors.first() {
        outln!(
            "\nbody statistics: mean distance from the truth in spreads, and cases closer ({} with a truth):",
            first.cases
        )?;
        outln!(
            "{:<30} {:>7} {:>7} {:>7}",
            "statistic",
            "input",
            "output",
            "closer"
        )?;
        for e in &errors {
            outln!(
                "{:<30} {:>7.2} {:>7.2} {:>7}",
                e.name,
                e.input,
                e.output,
                e.closer
            )?;
        }
    }
    Ok(())
}

pub fn run(args: Args) -> Result<()> {
    let cases = read_cases(&args.cases, args.data.as_deref())?;
    if let Some(manifest) = &args.library {
        if args.transfer != TransferArg::Auto {
            bail!("--transfer is for the cases' own pairs; --library chooses as query does");
        }
        return crate::eval_library::run(
            &cases,
            &crate::eval_library::Request {
                manifest,
                data: args.data.as_deref(),
                scale: args.scale,
                anchor: args.anchor,
                only: args.only,
                blend: args
                    .blend
                    .unwrap_or(styledb::library::choice::DEFAULT_BLEND),
                json: args.json,
                plot: args.plot.as_deref(),
            },
        );
    }
    let fixed = match args.transfer {
        TransferArg::Auto => None,
        TransferArg::Fixed(t) => Some(t),
    };
    let mut cache: Vec<(PathBuf, AnalysedMotion)> = Vec::new();
    let mut results = Vec::new();
    let mut failed = 0;
    for case in &cases {
        let outcome = (|| -> Result<CaseResult> {
            if case.files[..3].iter().any(Option::is_none) {
                bail!("only the truth may be '-': base, reference and input are needed");
            }
            let ids: Vec<usize> = case
                .files
                .iter()
                .map(|f| {
                    f.as_ref()
                        .map_or(Ok(usize::MAX), |f| prepared(&mut cache, f))
                })
                .collect::<Result<_>>()?;
            let get = |k: usize| &cache[ids[k]].1;
            let (parts, transfer) = match fixed {
                Some(t) => (args.only.unwrap_or_default(), t),
                None => {
                    let d = styledb::descriptors::distance(
                        &styledb::descriptors::describe(&get(0).analysis, None),
                        &styledb::descriptors::describe(&get(2).analysis, None),
                    );
                    let (parts, transfer, _) = plan_for(Some(d), args.only);
                    (parts, transfer)
                }
            };
            let options = ApplyOptions {
                scale: args.scale,
                parts,
                transfer,
                anchor: args.anchor,
            };
            let (result, _, _) = run_case(
                &case.case,
                &case.style,
                get(0),
                get(1),
                get(2),
                case.files[3].as_ref().map(|_| get(3)),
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
    styledb::evaluate::score_body_stats(&mut results);
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&results)?)?;
    } else {
        print_table(&results)?;
    }
    if let Some(path) = &args.plot {
        let groups: Vec<styledb::picture::BarGroup> = results
            .iter()
            .map(|r| styledb::picture::BarGroup {
                label: r.case.clone(),
                values: vec![
                    r.improvement.unwrap_or(0.0),
                    r.naive_improvement.unwrap_or(0.0),
                ],
            })
            .collect();
        let png = styledb::picture::bar_chart(
            "improvement over the unchanged input (1 - d(out, truth) / d(in, truth))",
            &["ours", "naive: mean joint rotation offsets"],
            &groups,
        );
        crate::output::write_file_and_say(path, &png)?;
    }
    if failed > 0 {
        bail!("{failed} of {} cases failed", cases.len());
    }
    Ok(())
}
