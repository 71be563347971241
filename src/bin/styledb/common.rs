//! Argument handling shared by several subcommands.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use styledb::body::analysis::{AnalysedMotion, AnalysisError, GivenKeys};
use styledb::keytimes::KeySource;
use styledb::kinematics::{ClipPoses, forward_clip};
use styledb::library::validate::printable;
use styledb::roles::{RigFile, Roles};

/// The rig file at `rig`, or none.
pub fn rig_file(rig: Option<&PathBuf>) -> Result<RigFile> {
    Ok(match rig {
        Some(p) => RigFile::read(p)?,
        None => RigFile::default(),
    })
}

/// Reads a motion, runs forward kinematics once and finds its roles, naming the file in any
/// error. For commands that need no keytimes.
pub fn load(path: &Path, rig: Option<&PathBuf>) -> Result<(styledb::Motion, Roles, ClipPoses)> {
    let motion = styledb::read_motion(path)?;
    let poses = forward_clip(&motion.skeleton, &motion.clip);
    let roles = Roles::find_with(&motion.skeleton, Some(&poses), &rig_file(rig)?)
        .with_context(|| format!("{}: joint roles", path.display()))?;
    Ok((motion, roles, poses))
}

/// Where keytimes came from, in the command line's words.
pub fn key_source(source: &KeySource) -> String {
    match source {
        KeySource::Flag => "from --keys".to_string(),
        other => other.to_string(),
    }
}

/// A `--keys 0,14,29` list (commas or spaces).
#[derive(Clone, Debug)]
pub struct KeyList(pub Vec<usize>);

impl std::str::FromStr for KeyList {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        styledb::keytimes::parse_list(text).map(KeyList)
    }
}

/// A `--transfer` value: `auto` (as the library's rule chooses from how near the input is
/// to the features' base, [`styledb::library::choice::plan_for`]) or one transfer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TransferArg {
    Auto,
    Fixed(styledb::apply::Transfer),
}

impl std::str::FromStr for TransferArg {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "auto" => Ok(TransferArg::Auto),
            other => other.parse().map(TransferArg::Fixed).map_err(|_: String| {
                format!("'{other}': the transfers are auto, paper, statistics and shift")
            }),
        }
    }
}

/// How feature files carry over to one input (see `--transfer`), and what to tell the user
/// about it.
pub struct CarryOver {
    pub parts: styledb::apply::Parts,
    pub transfer: styledb::apply::Transfer,
    /// The choice in words, for stderr; none for the paper's way by choice.
    pub note: Option<String>,
    /// Whether the paper's way was taken because feature files that weigh are from before
    /// format 7 (the note then names them).
    pub from_older_files: bool,
}

/// How `files` (each with its path and weight) carry over to `input`: as asked, or with
/// `auto` as a query would choose for an input that far from the furthest weighing file's
/// base ([`styledb::library::choice::furthest_distance`]).
pub fn carry_over(
    files: &[(&Path, &styledb::features::StyleFeatures, f64)],
    input: &AnalysedMotion,
    how: TransferArg,
    only: Option<styledb::apply::Parts>,
) -> CarryOver {
    use styledb::library::choice::{applied_note, furthest_distance, plan_for, transfer_note};
    if let TransferArg::Fixed(transfer) = how {
        return CarryOver {
            parts: only.unwrap_or_default(),
            transfer,
            note: None,
            from_older_files: false,
        };
    }
    let sets: Vec<(&styledb::features::StyleFeatures, f64)> =
        files.iter().map(|&(_, f, w)| (f, w)).collect();
    let described = styledb::descriptors::describe(&input.analysis, None);
    let distance = furthest_distance(&sets, &described);
    let (parts, transfer, _) = plan_for(distance, only);
    let older_note = match distance {
        Some(_) => None,
        None if only.is_none() => {
            let older: Vec<String> = files
                .iter()
                .filter(|(_, f, w)| *w != 0.0 && f.base_descriptors.is_none())
                .map(|(path, ..)| printable(&path.display().to_string()).into_owned())
                .collect();
            (!older.is_empty()).then(|| {
                format!(
                    "{} {} from an older styledb, which did not record what motion the features \
                     were extracted from: applied the paper's way (extract again to let apply \
                     choose, or pass --transfer)",
                    older.join(", "),
                    if older.len() == 1 { "is" } else { "are" }
                )
            })
        }
        None => None,
    };
    let from_older_files = older_note.is_some();
    // Onto another kind of action than any weighted file's, say what carries.
    let other_kind = files
        .iter()
        .find(|(_, f, w)| *w != 0.0 && styledb::apply::is_other_kind(f, &input.analysis))
        .map(|&(_, f, _)| f);
    let note_of = |transfer| match other_kind {
        Some(f) => applied_note(transfer, f, &input.analysis),
        None => transfer_note(transfer),
    };
    let note = match distance {
        Some(d) => note_of(transfer).map(|n| format!("{n} (distance {d:.2})")),
        None => older_note,
    };
    CarryOver {
        parts,
        transfer,
        note,
        from_older_files,
    }
}

/// Reads a motion and analyses it once with its keytimes (flag, else sidecar, else
/// automatic), reporting on stderr which keytimes it used.
pub fn prepare(
    path: &Path,
    keys: Option<&KeyList>,
    rig: Option<&PathBuf>,
) -> Result<AnalysedMotion> {
    prepare_quietly(path, keys, rig, false)
}

/// As [`prepare`]; `quiet` keeps the keytime report off stderr (for progress-bar work).
pub fn prepare_quietly(
    path: &Path,
    keys: Option<&KeyList>,
    rig: Option<&PathBuf>,
    quiet: bool,
) -> Result<AnalysedMotion> {
    let motion = styledb::read_motion(path)?;
    let given = match keys {
        Some(k) => Some(GivenKeys {
            keys: k.0.clone(),
            source: KeySource::Flag,
        }),
        None => styledb::keytimes::read_sidecar(path)?.map(|(keys, file)| GivenKeys {
            keys,
            source: KeySource::Sidecar(file),
        }),
    };
    let from_flag = given.as_ref().is_some_and(|g| g.source == KeySource::Flag);
    let analysed = AnalysedMotion::new(
        &path.display().to_string(),
        motion.skeleton,
        motion.clip,
        &rig_file(rig)?,
        given,
    )
    .map_err(|e| {
        let hint = match &e {
            AnalysisError::Keys { .. } if from_flag => {
                " (--keys takes increasing frame numbers inside the clip, e.g. 0,14,29)"
            }
            AnalysisError::Keys { .. } => " (fix or delete the sidecar, or pass --keys)",
            AnalysisError::Roles { .. } => {
                " (name the joints in a rig file: styledb rig FILE --write rig.toml, then --rig)"
            }
        };
        anyhow::Error::new(e).context(format!("analysing {}{hint}", path.display()))
    })?;
    if !quiet && !self::quiet() {
        eprintln!(
            "{}: keytimes {:?} ({})",
            path.display(),
            analysed.keys(),
            key_source(&analysed.key_source)
        );
    }
    Ok(analysed)
}

/// A motion file prepared for the library: its record (hash, descriptors, …) and analysis.
pub struct Recorded {
    pub prepared: AnalysedMotion,
    pub record: styledb::store::MotionRecord,
}

/// Reads, analyses and describes a motion for the library.
pub fn record(
    path: &Path,
    keys: Option<&KeyList>,
    action: Option<&str>,
    rig: Option<&PathBuf>,
    quiet: bool,
) -> Result<Recorded> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let prepared = prepare_quietly(path, keys, rig, quiet)?;
    let descriptors = styledb::descriptors::describe(&prepared.analysis, action);
    let record = styledb::store::MotionRecord {
        content_hash: styledb::store::content_hash(&bytes),
        name: path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        ),
        source_path: Some(path.display().to_string()),
        skeleton_signature: styledb::store::skeleton_signature(&prepared.skeleton),
        frames: prepared.source_clip.frame_count(),
        frame_rate: 1.0 / prepared.source_clip.frame_time(),
        keytimes: prepared.analysis.keys.clone(),
        descriptors,
    };
    Ok(Recorded { prepared, record })
}

/// The `--db` option of the library commands.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct Library {
    /// The style library, a SQLite file [default: styledb.sqlite].
    #[arg(long = "db", env = "STYLEDB_DB", value_name = "FILE")]
    pub db: Option<PathBuf>,
}

impl Library {
    /// The library file: `--db` given before the subcommand, else this one, else the default.
    pub fn path(&self, before: Option<&PathBuf>) -> PathBuf {
        before
            .or(self.db.as_ref())
            .cloned()
            .unwrap_or_else(|| PathBuf::from("styledb.sqlite"))
    }
}

static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// `-q`: keep the notes on which keytimes were used off stderr.
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, std::sync::atomic::Ordering::Relaxed);
}

pub fn quiet() -> bool {
    QUIET.load(std::sync::atomic::Ordering::Relaxed)
}

/// The `-q/--quiet` flag of the commands that choose keytimes.
#[derive(clap::Args, Clone, Copy, Debug, Default)]
pub struct Quiet {
    /// Do not say on stderr which keytimes were used (nor, for apply, how the features
    /// were carried over).
    #[arg(short, long)]
    pub quiet: bool,
}

/// Words as a shell command line, each quoted when it needs to be.
pub fn shell_words(words: &[&str]) -> String {
    words
        .iter()
        .map(|w| {
            let plain = !w.is_empty()
                && w.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
            if plain {
                (*w).to_string()
            } else {
                format!("'{}'", w.replace('\'', "'\\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// A `--blend K` value: how many nearest feature sets to blend, at least 1.
pub fn parse_blend(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(k) if k >= 1 => Ok(k),
        _ => Err(format!(
            "'{}' is not a count of feature sets (1 or more)",
            styledb::library::validate::printable(text)
        )),
    }
}
