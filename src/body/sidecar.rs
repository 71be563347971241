//! Keytime sidecar files: the keytimes a person gives a motion, stored beside its BVH file.
//!
//! Keytimes for `walk.bvh` live beside it in `walk.keys`: frame numbers (0-based) separated by
//! white space or commas, `#` starting a comment. `walk.keys.json` is read too:
//! `{"keytimes": [0, 14, 29]}` (other fields are ignored). A keytime may reach past the last
//! frame of a clip that loops (a one-cycle neutral walk): frame `N + k` is frame `k` of the
//! next repetition (see [`crate::body::loops`]).

use std::path::{Path, PathBuf};

use crate::body::keytimes::KeyError;

/// Parses a keytime list: numbers separated by commas or white space, `#` comments.
///
/// # Errors
/// A message naming the first token that is not a whole frame number.
pub fn parse_list(text: &str) -> Result<Vec<usize>, String> {
    let mut keys = Vec::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("");
        for token in line.split(|c: char| c == ',' || c.is_whitespace()) {
            if token.is_empty() {
                continue;
            }
            keys.push(
                token
                    .parse::<usize>()
                    .map_err(|_| format!("expected a frame number, found '{token}'"))?,
            );
        }
    }
    Ok(keys)
}

/// The sidecar paths looked for beside `bvh`: `X.keys`, then `X.keys.json`.
pub fn sidecar_paths(bvh: &Path) -> [PathBuf; 2] {
    [bvh.with_extension("keys"), bvh.with_extension("keys.json")]
}

#[derive(serde::Deserialize)]
struct JsonKeys {
    keytimes: Vec<usize>,
}

/// The largest sidecar or rig file read: either is a few hundred bytes of text, so anything
/// near this is not one.
pub const MAX_SMALL_FILE_BYTES: u64 = 1 << 20;

/// The text of a small file that must be a regular file of at most
/// [`MAX_SMALL_FILE_BYTES`], read no further than that.
///
/// # Errors
/// The I/O error, or one of kind `InvalidData` for a file that is not regular or too large.
pub(crate) fn read_small_text(path: &Path) -> std::io::Result<String> {
    use std::io::Read;
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "not a regular file",
        ));
    }
    let too_large = || {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("larger than {MAX_SMALL_FILE_BYTES} bytes"),
        )
    };
    if meta.len() > MAX_SMALL_FILE_BYTES {
        return Err(too_large());
    }
    let mut text = String::new();
    std::fs::File::open(path)?
        .take(MAX_SMALL_FILE_BYTES + 1)
        .read_to_string(&mut text)?;
    if text.len() as u64 > MAX_SMALL_FILE_BYTES {
        return Err(too_large());
    }
    Ok(text)
}

/// Reads the keytimes sidecar of `bvh`, if it has one, with the path it came from.
///
/// # Errors
/// [`KeyError`] if a sidecar exists but cannot be read or parsed.
pub fn read_sidecar(bvh: &Path) -> Result<Option<(Vec<usize>, PathBuf)>, KeyError> {
    for path in sidecar_paths(bvh) {
        if !path.is_file() {
            continue;
        }
        let name = path.display().to_string();
        let text = read_small_text(&path).map_err(|source| KeyError::Io {
            path: name.clone(),
            cause: source,
        })?;
        let keys = if name.ends_with(".json") {
            serde_json::from_str::<JsonKeys>(&text)
                .map(|j| j.keytimes)
                .map_err(|e| e.to_string())
        } else {
            parse_list(&text)
        }
        .map_err(|message| KeyError::Parse {
            path: name.clone(),
            message,
        })?;
        return Ok(Some((keys, path)));
    }
    Ok(None)
}

/// Writes `keys` to the `X.keys` sidecar of `bvh`, with a comment saying how they were found.
///
/// # Errors
/// [`KeyError::Io`] if the file cannot be written.
pub fn write_sidecar(bvh: &Path, keys: &[usize], comment: &str) -> Result<PathBuf, KeyError> {
    let path = bvh.with_extension("keys");
    let list: Vec<String> = keys.iter().map(|k| k.to_string()).collect();
    let text = format!("# {comment}\n{}\n", list.join(" "));
    std::fs::write(&path, text).map_err(|source| KeyError::Io {
        path: path.display().to_string(),
        cause: source,
    })?;
    Ok(path)
}
