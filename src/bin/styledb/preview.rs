use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use styledb::apply::ApplyOptions;
use styledb::kinematics::forward_clip;
use styledb::library::choice::{ChoiceRequest, applied_note, choose};
use styledb::preview::{PageInfo, Track, html, scale_steps};
use styledb::store::Store;

use crate::common::{KeyList, TransferArg, carry_over, record, shell_words};
use crate::output::{MotionFormat, check_file, shown, styled_name, write_bytes};

#[derive(clap::Args)]
#[command(after_help = "\
Examples:
  styledb preview --feature tired.sfeat run.bvh -o preview.html
  styledb preview --style tired run.bvh -o preview.html")]
pub struct Args {
    /// The motion to style.
    input: PathBuf,
    /// Style features from `styledb extract`.
    #[arg(long, conflicts_with = "style")]
    feature: Option<PathBuf>,
    /// Or the nearest stored feature set of this style (from --db).
    #[arg(long, required_unless_present = "feature")]
    style: Option<String>,
    /// The HTML file to write (`-` for standard output).
    #[arg(short, long)]
    output: PathBuf,
    /// Overwrite the input when -o names it.
    #[arg(long)]
    force: bool,
    /// Keytimes of the input (else its sidecar, else automatic).
    #[arg(long, value_name = "LIST")]
    keys: Option<KeyList>,
    #[command(flatten)]
    pub talk: crate::common::Quiet,
    #[command(flatten)]
    pub library: crate::common::Library,
}

fn track(
    skeleton: &styledb::Skeleton,
    clip: &styledb::Clip,
    range: std::ops::Range<usize>,
) -> Track {
    let poses = forward_clip(skeleton, clip);
    Track {
        frames: range
            .filter(|&f| f < poses.frame_count())
            .map(|f| poses.global_positions(f).to_vec())
            .collect(),
    }
}

/// A path's last part, for titles.
fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

pub fn run(args: Args, db: &Path) -> Result<()> {
    crate::common::set_quiet(args.talk.quiet);
    check_file(&args.output, &[&args.input], args.force)?;
    let motion = styledb::read_motion(&args.input)?;
    if motion.clip.frame_count() < 2 {
        // A single pose has no segments to style: show it on both sides, and say so.
        let pose = track(&motion.skeleton, &motion.clip, 0..1);
        let same: Vec<Track> = scale_steps()
            .iter()
            .map(|_| Track {
                frames: pose.frames.clone(),
            })
            .collect();
        let input = file_name(&args.input);
        let page = html(
            &PageInfo {
                input: &input,
                style: "nothing",
                detail: "one frame: nothing to style",
                command: "",
            },
            &motion.skeleton,
            motion.clip.frame_time(),
            &pose,
            &same,
        );
        write_bytes(&args.output, page.as_bytes())?;
        eprintln!(
            "{}: one frame, shown unstyled; wrote {}",
            args.input.display(),
            shown(&args.output)
        );
        return Ok(());
    }
    let input = record(&args.input, args.keys.as_ref(), None, None, false)?;
    let input_path = args.input.display().to_string();
    let input_name = file_name(&args.input);
    let (features, style_name, label, command, (parts, transfer)) =
        match (&args.feature, &args.style) {
            (Some(path), _) => {
                let stem = path
                    .file_stem()
                    .map_or_else(|| "styled".into(), |s| s.to_string_lossy().into_owned());
                let command = shell_words(&[
                    "styledb",
                    "apply",
                    "--feature",
                    &path.display().to_string(),
                    &input_path,
                    "-o",
                    &styled_name(Path::new(""), &args.input, &stem, MotionFormat::Bvh)
                        .display()
                        .to_string(),
                ]);
                let features = styledb::codec::read_file(path)?;
                // As `apply` would carry the features over to this input (the command shown).
                let plan = carry_over(
                    &[(path.as_path(), &features, 1.0)],
                    &input.prepared,
                    TransferArg::Auto,
                    None,
                );
                let label = format!(
                    "features from {}{}",
                    path.display(),
                    plan.note.map(|n| format!(", {n}")).unwrap_or_default()
                );
                (features, stem, label, command, (plan.parts, plan.transfer))
            }
            (None, Some(style)) => {
                let store = Store::open_to_read(db)?;
                let choice = choose(
                    &store,
                    &ChoiceRequest {
                        style,
                        input: &input.record.descriptors,
                        pinned: None,
                        only: None,
                        top: 1,
                    },
                )?;
                let label = format!(
                    "style '{style}' from {}: feature set {}{}",
                    db.display(),
                    choice.id,
                    applied_note(choice.transfer, &choice.features, &input.prepared.analysis)
                        .map(|n| format!(", {n}"))
                        .unwrap_or_default()
                );
                let command = shell_words(&[
                    "styledb",
                    "query",
                    "--db",
                    &db.display().to_string(),
                    "--style",
                    style,
                    &input_path,
                    "-o",
                    &styled_name(Path::new(""), &args.input, style, MotionFormat::Bvh)
                        .display()
                        .to_string(),
                    "--feature",
                    &choice.id.to_string(),
                ]);
                let plan = (choice.parts, choice.transfer);
                (choice.features, style.clone(), label, command, plan)
            }
            (None, None) => bail!("give --feature FILE or --style NAME"),
        };
    let p = &input.prepared;
    let mut styled = Vec::new();
    let mut is_loop = false;
    for scale in scale_steps() {
        let out = p
            .styled(
                &features,
                ApplyOptions {
                    scale,
                    parts,
                    transfer,
                    anchor: styledb::style::statistics::ANCHOR_WEIGHT,
                },
            )
            .with_context(|| format!("applying at scale {scale}"))?;
        is_loop = out.is_loop;
        styled.push(track(&p.skeleton, &out.clip, 0..out.clip.frame_count()));
    }
    // A styled loop is one cycle: show the input's same cycle beside it.
    let keys = &p.analysis.keys;
    let range = if is_loop {
        keys[0]..*keys.last().expect("keys")
    } else {
        0..p.analysis.clip.frame_count()
    };
    let input_track = track(&p.skeleton, &p.analysis.clip, range);
    let page = html(
        &PageInfo {
            input: &input_name,
            style: &style_name,
            detail: &label,
            command: &command,
        },
        &p.skeleton,
        p.analysis.clip.frame_time(),
        &input_track,
        &styled,
    );
    write_bytes(&args.output, page.as_bytes())?;
    eprintln!(
        "wrote {} ({:.0} KB: {} frames, {} scale steps from -1 to 2)",
        shown(&args.output),
        page.len() as f64 / 1024.0,
        input_track.frames.len(),
        styled.len()
    );
    Ok(())
}
