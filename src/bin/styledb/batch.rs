//! Many inputs to an output folder: the plan (checked before any work), the parallel run
//! behind a progress bar, a line per failure, a summary, and an error if any failed.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Result, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use styledb::library::validate::printable;

use crate::output::{MotionFormat, check_dir, check_file, expand_inputs, names_dir, styled_name};

/// One input and where its result goes.
pub struct Job {
    pub input: PathBuf,
    pub output: PathBuf,
}

/// What the arguments ask for: one file to one output, or many into a folder.
pub enum Plan {
    One(Job),
    Many(Vec<Job>),
}

/// Plans the work and checks every output before any starts: a file `-o` takes exactly one
/// input file; a folder `-o` (ending in `/`, or existing) gets `STEM_LABEL.EXT` per input.
pub fn plan(
    inputs: &[PathBuf],
    output: &Path,
    label: &str,
    format: Option<MotionFormat>,
    force: bool,
) -> Result<Plan> {
    let files = expand_inputs(inputs)?;
    let single_file = inputs.len() == 1 && !inputs[0].is_dir();
    if !names_dir(output) {
        if !single_file {
            bail!(
                "writing {}: {} inputs need an output folder; end -o with '/' (e.g. -o {}/)",
                output.display(),
                files.len(),
                output.display()
            );
        }
        if format.is_some() {
            bail!("--format is for an output folder; a file's format comes from its name");
        }
        let inputs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
        check_file(output, &inputs, force)?;
        return Ok(Plan::One(Job {
            input: files[0].clone(),
            output: output.to_path_buf(),
        }));
    }
    check_dir(output)?;
    let format = format.unwrap_or(MotionFormat::Bvh);
    let mut jobs = Vec::with_capacity(files.len());
    let mut seen: HashMap<PathBuf, &Path> = HashMap::new();
    for input in &files {
        let out = styled_name(output, input, label, format);
        if let Some(other) = seen.insert(out.clone(), input) {
            bail!(
                "writing {}: both {} and {} would be written there; give them different names",
                out.display(),
                other.display(),
                input.display()
            );
        }
        check_file(&out, &[input.as_path()], force)?;
        jobs.push(Job {
            input: input.clone(),
            output: out,
        });
    }
    Ok(Plan::Many(jobs))
}

/// Runs `work` on every job in parallel behind a progress bar (on a terminal), prints each
/// failure and a summary, and fails if any job failed. `work` returns a one-line note.
pub fn run<F>(jobs: &[Job], verb: &str, work: F) -> Result<()>
where
    F: Fn(&Job) -> Result<String> + Sync,
{
    let started = Instant::now();
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_draw_target(ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} {msg} [{elapsed}, {eta} left]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message(verb.to_string());
    let results: Vec<Result<String>> = jobs
        .par_iter()
        .map(|job| {
            let r = work(job);
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let mut failed = 0;
    for (job, result) in jobs.iter().zip(&results) {
        if let Err(e) = result {
            failed += 1;
            eprintln!(
                "skipped {}: {}",
                printable(&job.input.display().to_string()),
                printable(&format!("{e:#}"))
            );
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    let dir = jobs
        .first()
        .and_then(|j| j.output.parent())
        .map_or_else(String::new, |d| {
            printable(&d.display().to_string()).into_owned()
        });
    eprintln!(
        "{verb} {} of {} files into {dir}/ in {seconds:.2} s{}",
        jobs.len() - failed,
        jobs.len(),
        if failed > 0 {
            format!("; {failed} failed (above)")
        } else {
            String::new()
        }
    );
    if failed > 0 {
        bail!("{failed} of {} files failed", jobs.len());
    }
    Ok(())
}
