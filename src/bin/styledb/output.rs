//! Where results go: motion files by their name (BVH, or glTF for `.glb`/`.gltf`), `-` for
//! standard output, and the checks made before any work starts.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use styledb::gltf::Format;

/// The format a motion output is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MotionFormat {
    Bvh,
    Glb,
    Gltf,
}

impl MotionFormat {
    /// The format `path` names: glTF for `.glb`/`.gltf`, else BVH.
    pub fn of_path(path: &Path) -> MotionFormat {
        match Format::of_path(path) {
            Some(Format::Glb) => MotionFormat::Glb,
            Some(Format::Gltf) => MotionFormat::Gltf,
            None => MotionFormat::Bvh,
        }
    }

    pub fn extension(self) -> &'static str {
        match self {
            MotionFormat::Bvh => "bvh",
            MotionFormat::Glb => "glb",
            MotionFormat::Gltf => "gltf",
        }
    }
}

/// Is `path` the standard-output marker `-`?
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// The bytes of a motion in `format`; `hints` keeps a BVH's own angles where unedited.
pub fn encode_motion(
    skeleton: &styledb::Skeleton,
    clip: &styledb::Clip,
    hints: Option<&styledb::Bvh>,
    format: MotionFormat,
    name: &str,
) -> Result<Vec<u8>> {
    Ok(match format {
        MotionFormat::Bvh => styledb::bvh::to_string(&clip.to_bvh(skeleton, hints)?)?.into_bytes(),
        MotionFormat::Glb => styledb::gltf::encode(skeleton, clip, name, Format::Glb)?,
        MotionFormat::Gltf => styledb::gltf::encode(skeleton, clip, name, Format::Gltf)?,
    })
}

/// Writes a motion to `path` (or standard output for `-`) in the format its name asks for.
pub fn write_motion(
    skeleton: &styledb::Skeleton,
    clip: &styledb::Clip,
    hints: Option<&styledb::Bvh>,
    path: &Path,
) -> Result<MotionFormat> {
    let format = MotionFormat::of_path(path);
    let name = path
        .file_stem()
        .map_or_else(|| "motion".into(), |s| s.to_string_lossy().into_owned());
    let bytes = encode_motion(skeleton, clip, hints, format, &name)?;
    write_bytes(path, &bytes)?;
    Ok(format)
}

/// Writes `bytes` to `path`, or to standard output for `-`.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    if is_stdout(path) {
        let mut out = std::io::stdout().lock();
        out.write_all(bytes)
            .and_then(|()| out.flush())
            .context("writing to standard output")?;
        return Ok(());
    }
    std::fs::write(path, bytes).with_context(|| format!("writing {}", path.display()))
}

/// Writes `bytes` to the file `path` (a `-` is a file name here, not standard output) and
/// says so on stderr, the path escaped for the terminal.
pub fn write_file_and_say(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).with_context(|| format!("writing {}", path.display()))?;
    eprintln!(
        "wrote {}",
        styledb::library::validate::printable(&path.display().to_string())
    );
    Ok(())
}

/// The same file, if both exist (so `./a.bvh` and `a.bvh` are one).
fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// Checks an output file before any work: not one of the inputs (unless `force`), and in a
/// folder that exists.
pub fn check_file(output: &Path, inputs: &[&Path], force: bool) -> Result<()> {
    if is_stdout(output) {
        return Ok(());
    }
    if !force && inputs.iter().any(|i| same_file(i, output)) {
        bail!(
            "writing {}: that is an input; choose another -o (or pass --force to overwrite it)",
            output.display()
        );
    }
    if output.is_dir() {
        bail!(
            "writing {}: that is a folder; name a file, or end it with '/' for one file per input",
            output.display()
        );
    }
    let parent = output.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(parent) = parent
        && !parent.is_dir()
    {
        bail!(
            "writing {}: the folder {} does not exist",
            output.display(),
            parent.display()
        );
    }
    Ok(())
}

/// Checks (and creates) an output folder before any work starts.
pub fn check_dir(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        bail!("writing to {}: that is a file, not a folder", dir.display());
    }
    std::fs::create_dir_all(dir).with_context(|| format!("writing to {}", dir.display()))
}

/// Does `-o` name a folder: ends in a separator, or is an existing folder?
pub fn names_dir(path: &Path) -> bool {
    let text = path.as_os_str().to_string_lossy();
    text.ends_with('/') || text.ends_with(std::path::MAIN_SEPARATOR) || path.is_dir()
}

/// The input files: files as given, folders as the `.bvh` files directly inside them (sorted).
pub fn expand_inputs(inputs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for input in inputs {
        if input.is_dir() {
            let mut inside: Vec<PathBuf> = std::fs::read_dir(input)
                .with_context(|| format!("reading folder {}", input.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.is_file() && p.extension().is_some_and(|e| e.eq_ignore_ascii_case("bvh"))
                })
                .collect();
            if inside.is_empty() {
                bail!("{}: no .bvh files in this folder", input.display());
            }
            inside.sort();
            files.extend(inside);
        } else {
            files.push(input.clone());
        }
    }
    Ok(files)
}

/// The output file for `input` in folder `dir`: its stem, `_` and the style, in `format`.
pub fn styled_name(dir: &Path, input: &Path, style: &str, format: MotionFormat) -> PathBuf {
    let stem = input
        .file_stem()
        .map_or_else(|| "motion".into(), |s| s.to_string_lossy().into_owned());
    let style: String = style
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    dir.join(format!("{stem}_{style}.{}", format.extension()))
}

/// How an output is named in messages: its path, or "standard output" for `-`.
pub fn shown(path: &Path) -> String {
    if is_stdout(path) {
        "standard output".into()
    } else {
        path.display().to_string()
    }
}
