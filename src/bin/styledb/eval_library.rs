//! `styledb eval --library`: every case's input queried against a library built from a
//! manifest, through the same store and choice as `styledb add` and `styledb query`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Serialize;
use styledb::body::analysis::AnalysedMotion;
use styledb::evaluate::{CaseResult, score_body_stats, score_features};
use styledb::features::{StyleFeatures, extract};
use styledb::library::choice::{ChoiceRequest, Used, choose_blended, plan_for};
use styledb::library::validate::printable;
use styledb::store::{MotionRecord, Store};

use crate::common::record;
use crate::eval::{Case, mean, opt, prepared, print_table, read_table, resolve};

/// The library sizes (rows per style, in manifest order) the means are reported for.
pub const SIZES: [usize; 4] = [1, 2, 3, 5];

/// What `eval --library` is asked.
pub struct Request<'a> {
    pub manifest: &'a Path,
    pub data: Option<&'a Path>,
    pub scale: f64,
    pub anchor: f64,
    pub only: Option<styledb::apply::Parts>,
    pub blend: usize,
    pub json: bool,
    pub plot: Option<&'a Path>,
}

/// One manifest row, extracted once.
struct Entry {
    style: String,
    base: MotionRecord,
    reference: MotionRecord,
    features: StyleFeatures,
}

/// One stored set applied alone to a case's input.
#[derive(Serialize)]
pub struct Candidate {
    pub id: i64,
    pub action: Option<String>,
    pub distance: f64,
    pub improvement: Option<f64>,
    pub body_improvement: Option<f64>,
}

/// What the choice did for one case, and what each stored set alone would have scored.
#[derive(Serialize)]
pub struct Outcome {
    pub case: String,
    /// The sets blended, with their weights.
    pub used: Vec<Used>,
    /// Every stored set of the style, nearest first.
    pub candidates: Vec<Candidate>,
    /// The candidate that scored best alone on the signature and on the body statistics.
    pub best_signature: Option<i64>,
    pub best_body: Option<i64>,
}

/// The mean improvements of one library size.
#[derive(Serialize)]
pub struct SizeMeans {
    /// Rows per style (the first this many of each style in the manifest).
    pub actions: usize,
    pub improvement: Option<f64>,
    pub body_improvement: Option<f64>,
}

#[derive(Serialize)]
struct Report<'a> {
    blend: usize,
    cases: &'a [CaseResult],
    choices: &'a [Outcome],
    /// Share of cases whose nearest set is the best alone, per measure.
    first_is_best_signature: Option<f64>,
    first_is_best_body: Option<f64>,
    /// The mean over cases of the best single set's improvement: what a perfect choice of
    /// one set would score.
    best_alone_signature: Option<f64>,
    best_alone_body: Option<f64>,
    sizes: &'a [SizeMeans],
}

/// The mean over outcomes of the best candidate's score on `measure`.
fn best_alone(outcomes: &[Outcome], measure: fn(&Candidate) -> Option<f64>) -> Option<f64> {
    let v: Vec<f64> = outcomes
        .iter()
        .filter_map(|o| o.candidates.iter().filter_map(measure).reduce(f64::max))
        .collect();
    (!v.is_empty()).then(|| mean(v.into_iter()))
}

fn read_entries(manifest: &Path, data: Option<&Path>) -> Result<Vec<Entry>> {
    let (rows, folder) = read_table(manifest, data, &["style", "base", "reference", "action"])?;
    if rows.is_empty() {
        bail!("{}: no feature sets in the manifest", manifest.display());
    }
    let mut records: Vec<(
        (PathBuf, Option<String>),
        styledb::features::Analysis,
        MotionRecord,
    )> = Vec::new();
    let mut entries = Vec::new();
    for (line, cells) in rows {
        let action = (!cells[3].is_empty() && cells[3] != "-").then(|| cells[3].clone());
        let mut get = |cell: &str| -> Result<usize> {
            let key = (resolve(&folder, cell), action.clone());
            if let Some(i) = records.iter().position(|(k, _, _)| *k == key) {
                return Ok(i);
            }
            let r = record(&key.0, None, action.as_deref(), None, true)
                .with_context(|| format!("{}:{line}", manifest.display()))?;
            records.push((key, r.prepared.analysis, r.record));
            Ok(records.len() - 1)
        };
        let (b, r) = (get(&cells[1])?, get(&cells[2])?);
        let features = extract(
            &records[b].1,
            &records[b].2.name,
            &records[r].1,
            &records[r].2.name,
        )
        .with_context(|| format!("{}:{line}: extracting", manifest.display()))?;
        entries.push(Entry {
            style: cells[0].clone(),
            base: records[b].2.clone(),
            reference: records[r].2.clone(),
            features,
        });
    }
    Ok(entries)
}

/// A library of the first `size` entries of each style, in `dir`.
fn build(dir: &Path, entries: &[Entry], size: usize) -> Result<Store> {
    let mut store = Store::open(dir.join(format!("library-{size}.sqlite")))?;
    let mut counts: Vec<(&str, usize)> = Vec::new();
    for e in entries {
        let count = match counts.iter_mut().find(|(s, _)| *s == e.style) {
            Some((_, n)) => n,
            None => {
                counts.push((&e.style, 0));
                &mut counts.last_mut().expect("pushed").1
            }
        };
        if *count < size {
            *count += 1;
            store.add(&e.style, &e.base, &e.reference, &e.features, None)?;
        }
    }
    Ok(store)
}

/// The motions of a case: base, reference, input and (when there is one) truth.
type CaseMotions<'a> = [Option<&'a AnalysedMotion>; 4];

/// Queries one case against `store` with `k` blended and scores the output.
fn query(
    store: &Store,
    case: &Case,
    m: &CaseMotions,
    request: &Request,
    top: usize,
) -> Result<(CaseResult, styledb::library::choice::Choice)> {
    let [Some(base), Some(reference), Some(input), truth] = *m else {
        bail!("only the truth may be '-': base, reference and input are needed");
    };
    let descriptors = styledb::descriptors::describe(&input.analysis, None);
    let choice = choose_blended(
        store,
        &ChoiceRequest {
            style: &case.style,
            input: &descriptors,
            pinned: None,
            only: request.only,
            top,
        },
        request.blend,
    )?;
    let (result, _) = score_features(
        &case.case,
        &case.style,
        base,
        reference,
        input,
        truth,
        &choice.features,
        styledb::apply::ApplyOptions {
            anchor: request.anchor,
            ..choice.options(request.scale)
        },
        0.0,
    )?;
    Ok((result, choice))
}

/// Each stored set of the case's style applied alone (as the rule would apply it at its
/// distance), scored; none for a set that does not apply to the input (a non-cyclic action's
/// segments on a walk).
fn candidates(
    store: &Store,
    case: &Case,
    m: &CaseMotions,
    request: &Request,
    ranked: &[styledb::store::Ranked],
) -> Result<Vec<Option<CaseResult>>> {
    let [Some(base), Some(reference), Some(input), truth] = *m else {
        bail!("only the truth may be '-': base, reference and input are needed");
    };
    ranked
        .iter()
        .map(|r| {
            let (parts, transfer, _) = plan_for(Some(r.distance), request.only);
            let options = styledb::apply::ApplyOptions {
                scale: request.scale,
                parts,
                transfer,
                anchor: request.anchor,
            };
            let features = store.features(r.id)?;
            Ok(score_features(
                &case.case,
                &case.style,
                base,
                reference,
                input,
                truth,
                &features,
                options,
                0.0,
            )
            .ok()
            .map(|(result, _)| result))
        })
        .collect()
}

/// The id of the candidate best on `measure`.
fn best(candidates: &[Candidate], measure: fn(&Candidate) -> Option<f64>) -> Option<i64> {
    candidates
        .iter()
        .filter_map(|c| Some((c.id, measure(c)?)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(id, _)| id)
}

/// The share of outcomes whose nearest candidate is the best on one measure.
fn first_is_best(outcomes: &[Outcome], best: fn(&Outcome) -> Option<i64>) -> Option<f64> {
    let known: Vec<bool> = outcomes
        .iter()
        .filter_map(|o| Some(o.candidates.first()?.id == best(o)?))
        .collect();
    (!known.is_empty()).then(|| known.iter().filter(|&&b| b).count() as f64 / known.len() as f64)
}

pub fn run(cases: &[Case], request: &Request) -> Result<()> {
    let entries = read_entries(request.manifest, request.data)?;
    let dir = std::env::temp_dir().join(format!(
        "styledb-eval-{}-{}",
        std::process::id(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos())
    ));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let outcome = evaluate(cases, request, &entries, &dir);
    // The libraries are scratch: removed whatever happened.
    let _ = std::fs::remove_dir_all(&dir);
    outcome
}

fn evaluate(cases: &[Case], request: &Request, entries: &[Entry], dir: &Path) -> Result<()> {
    let most = {
        let mut styles: Vec<(&str, usize)> = Vec::new();
        for e in entries {
            match styles.iter_mut().find(|(s, _)| *s == e.style) {
                Some((_, n)) => *n += 1,
                None => styles.push((&e.style, 1)),
            }
        }
        styles.iter().map(|(_, n)| *n).max().unwrap_or(1)
    };
    let mut sizes: Vec<usize> = SIZES.iter().copied().filter(|&n| n < most).collect();
    sizes.push(most);
    let full = build(dir, entries, most)?;
    let smaller: Vec<(usize, Store)> = sizes[..sizes.len() - 1]
        .iter()
        .map(|&n| Ok((n, build(dir, entries, n)?)))
        .collect::<Result<_>>()?;

    let mut cache: Vec<(PathBuf, AnalysedMotion)> = Vec::new();
    let mut results: Vec<CaseResult> = Vec::new();
    let mut outcomes: Vec<Outcome> = Vec::new();
    // Per case: the candidates' results, then each smaller size's; scored together with the
    // main results so that the body statistics' spreads are the same for all.
    let mut alone: Vec<Vec<Option<CaseResult>>> = Vec::new();
    let mut by_size: Vec<Vec<CaseResult>> = vec![Vec::new(); smaller.len()];
    let mut failed = 0;
    for case in cases {
        let outcome = (|| -> Result<()> {
            let ids: Vec<Option<usize>> = case
                .files
                .iter()
                .map(|f| f.as_ref().map(|f| prepared(&mut cache, f)).transpose())
                .collect::<Result<_>>()?;
            let m: CaseMotions = std::array::from_fn(|k| ids[k].map(|i| &cache[i].1));
            let (result, choice) = query(&full, case, &m, request, usize::MAX)?;
            let scored = candidates(&full, case, &m, request, &choice.ranked)?;
            let mut small = Vec::new();
            for (_, store) in &smaller {
                small.push(query(store, case, &m, request, 1)?.0);
            }
            results.push(result);
            outcomes.push(Outcome {
                case: case.case.clone(),
                used: choice.used,
                candidates: choice
                    .ranked
                    .iter()
                    .map(|r| Candidate {
                        id: r.id,
                        action: r.descriptors.action.clone(),
                        distance: r.distance,
                        improvement: None,
                        body_improvement: None,
                    })
                    .collect(),
                best_signature: None,
                best_body: None,
            });
            alone.push(scored);
            for (k, r) in small.into_iter().enumerate() {
                by_size[k].push(r);
            }
            Ok(())
        })();
        if let Err(e) = outcome {
            eprintln!("error: case {}: {e:#}", printable(&case.case));
            failed += 1;
        }
    }
    // One scoring of the body statistics over everything, then split back.
    let applied: Vec<Vec<bool>> = alone
        .iter()
        .map(|c| c.iter().map(Option::is_some).collect())
        .collect();
    let mut all: Vec<CaseResult> = results.clone();
    all.extend(alone.into_iter().flatten().flatten());
    for size in &by_size {
        all.extend(size.iter().cloned());
    }
    score_body_stats(&mut all);
    let mut rest = all.split_off(results.len());
    results = all;
    for (o, applied) in outcomes.iter_mut().zip(&applied) {
        for (c, &ok) in o.candidates.iter_mut().zip(applied) {
            if ok {
                let r = rest.remove(0);
                c.improvement = r.improvement;
                c.body_improvement = r.body_improvement;
            }
        }
        o.best_signature = best(&o.candidates, |c| c.improvement);
        o.best_body = best(&o.candidates, |c| c.body_improvement);
    }
    let means = |rs: &[CaseResult], f: fn(&CaseResult) -> Option<f64>| {
        let v: Vec<f64> = rs.iter().filter_map(f).collect();
        (!v.is_empty()).then(|| mean(v.into_iter()))
    };
    let mut size_means: Vec<SizeMeans> = smaller
        .iter()
        .map(|(n, _)| {
            let rs: Vec<CaseResult> = rest.drain(..results.len()).collect();
            SizeMeans {
                actions: *n,
                improvement: means(&rs, |c| c.improvement),
                body_improvement: means(&rs, |c| c.body_improvement),
            }
        })
        .collect();
    size_means.push(SizeMeans {
        actions: most,
        improvement: means(&results, |c| c.improvement),
        body_improvement: means(&results, |c| c.body_improvement),
    });
    let first_signature = first_is_best(&outcomes, |o| o.best_signature);
    let first_body = first_is_best(&outcomes, |o| o.best_body);
    if request.json {
        let report = Report {
            blend: request.blend,
            cases: &results,
            choices: &outcomes,
            first_is_best_signature: first_signature,
            first_is_best_body: first_body,
            best_alone_signature: best_alone(&outcomes, |c| c.improvement),
            best_alone_body: best_alone(&outcomes, |c| c.body_improvement),
            sizes: &size_means,
        };
        outln!("{}", serde_json::to_string_pretty(&report)?)?;
    } else {
        print_table(&results)?;
        print_choices(
            &outcomes,
            first_signature,
            first_body,
            &size_means,
            request.blend,
        )?;
    }
    if let Some(path) = request.plot {
        let groups: Vec<styledb::picture::BarGroup> = size_means
            .iter()
            .map(|s| styledb::picture::BarGroup {
                label: s.actions.to_string(),
                values: vec![
                    s.improvement.unwrap_or(0.0),
                    s.body_improvement.unwrap_or(0.0),
                ],
            })
            .collect();
        let png = styledb::picture::bar_chart(
            "improvement by library size",
            &["signature", "   body"],
            &groups,
        );
        crate::output::write_file_and_say(path, &png)?;
    }
    if failed > 0 {
        bail!("{failed} of {} cases failed", cases.len());
    }
    Ok(())
}

fn print_choices(
    outcomes: &[Outcome],
    first_signature: Option<f64>,
    first_body: Option<f64>,
    sizes: &[SizeMeans],
    blend: usize,
) -> Result<()> {
    let label = |o: &Outcome, id: Option<i64>| -> String {
        let Some(c) = o.candidates.iter().find(|c| Some(c.id) == id) else {
            return "-".into();
        };
        printable(c.action.as_deref().unwrap_or("?")).into_owned()
    };
    outln!(
        "\nchoice ({blend} nearest blended, weights in brackets) against each stored set applied alone:"
    )?;
    outln!(
        "{:<30} {:<40} {:<12} {:<12} {:>7} {:<12} {:>7}",
        "case",
        "blended",
        "nearest",
        "best sig.",
        "ours",
        "best body",
        "body"
    )?;
    for o in outcomes {
        let used = o
            .used
            .iter()
            .map(|u| {
                let action = o
                    .candidates
                    .iter()
                    .find(|c| c.id == u.id)
                    .and_then(|c| c.action.as_deref())
                    .unwrap_or("?");
                format!("{}({:.2})", printable(action), u.weight)
            })
            .collect::<Vec<_>>()
            .join(" ");
        let score = |id: Option<i64>, f: fn(&Candidate) -> Option<f64>| {
            o.candidates.iter().find(|c| Some(c.id) == id).and_then(f)
        };
        outln!(
            "{:<30} {:<40} {:<12} {:<12} {} {:<12} {}",
            printable(&o.case),
            used,
            label(o, o.candidates.first().map(|c| c.id)),
            label(o, o.best_signature),
            opt(score(o.best_signature, |c| c.improvement), 7, 3, true),
            label(o, o.best_body),
            opt(score(o.best_body, |c| c.body_improvement), 7, 3, true),
        )?;
    }
    outln!(
        "the nearest set is the best alone in {} of cases on the signature, {} on the body statistics",
        opt(first_signature, 4, 2, false),
        opt(first_body, 4, 2, false)
    )?;
    outln!(
        "a perfect choice of one set would score {} on the signature, {} on the body statistics",
        opt(best_alone(outcomes, |c| c.improvement), 6, 3, true),
        opt(best_alone(outcomes, |c| c.body_improvement), 6, 3, true)
    )?;
    outln!("\nmean improvement by library size (the first N rows of each style):")?;
    outln!("{:<10} {:>9} {:>9}", "actions", "signature", "body")?;
    for s in sizes {
        outln!(
            "{:<10} {} {}",
            s.actions,
            opt(s.improvement, 9, 3, true),
            opt(s.body_improvement, 9, 3, true)
        )?;
    }
    Ok(())
}
