//! What the library checks before it stores anything, from a command line or a bundle: names
//! that print safely, motion records whose numbers are usable, and the text form that
//! terminals get.
//!
//! A style name with a newline can fake a row of `styledb list`; one with an escape sequence
//! can rewrite the terminal; a NaN speed cannot be stored at all (SQLite turns NaN into NULL).
//! So these are refused on the way in, and whatever is printed is escaped on the way out.

use std::borrow::Cow;

use crate::library::store::MotionRecord;

/// The longest style or action name accepted, in bytes.
pub const MAX_NAME_BYTES: usize = 200;

/// Whether `c` must not reach a terminal as it is: control characters (C0, DEL, C1) and the
/// Unicode bidirectional overrides, which reorder what a terminal shows.
pub fn is_unsafe_char(c: char) -> bool {
    c.is_control() || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// `text` with every [`is_unsafe_char`] written as a Rust-style escape (`\n`, `\u{1b}`), so
/// that it shows as one line and cannot move the cursor or change colours. Borrowed when
/// there is nothing to escape.
pub fn printable(text: &str) -> Cow<'_, str> {
    if !text.chars().any(is_unsafe_char) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if is_unsafe_char(c) {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// Checks a name the user chose (a style, an action): not blank, no control characters, not
/// absurdly long.
///
/// # Errors
/// A message saying what is wrong, with the name escaped.
pub fn check_name(kind: &str, name: &str) -> Result<(), String> {
    if name.trim().is_empty() {
        return Err(format!("a {kind} name must not be blank"));
    }
    if let Some(c) = name.chars().find(|&c| is_unsafe_char(c)) {
        return Err(format!(
            "the {kind} name '{}' holds the control character {}; names must be printable",
            printable(name),
            c.escape_unicode()
        ));
    }
    if name.len() > MAX_NAME_BYTES {
        return Err(format!(
            "the {kind} name is {} bytes long; at most {MAX_NAME_BYTES} are allowed",
            name.len()
        ));
    }
    Ok(())
}

/// Checks text stored beside a name (a file name, a path, notes): no control characters.
///
/// # Errors
/// A message naming the field.
pub fn check_text(kind: &str, text: &str) -> Result<(), String> {
    match text.chars().find(|&c| is_unsafe_char(c)) {
        Some(c) => Err(format!(
            "the {kind} '{}' holds the control character {}",
            printable(text),
            c.escape_unicode()
        )),
        None => Ok(()),
    }
}

fn is_sha256_hex(text: &str) -> bool {
    text.len() == 64 && text.bytes().all(|b| b.is_ascii_hexdigit())
}

/// Checks a motion record before it is stored: hashes, names and every number.
///
/// # Errors
/// A message saying which field is wrong and its value.
pub fn check_motion(m: &MotionRecord) -> Result<(), String> {
    if !is_sha256_hex(&m.content_hash) {
        return Err("the content hash is not a SHA-256 in hex".into());
    }
    if !is_sha256_hex(&m.skeleton_signature) {
        return Err("the skeleton signature is not a SHA-256 in hex".into());
    }
    if m.name.is_empty() {
        return Err("the motion has no name".into());
    }
    check_text("file name", &m.name)?;
    if let Some(p) = &m.source_path {
        check_text("path", p)?;
    }
    if !(m.frame_rate.is_finite() && m.frame_rate > 0.0) {
        return Err(format!(
            "the frame rate is {:e} frames per second (is the frame time 0 or tiny?)",
            m.frame_rate
        ));
    }
    if let Some(&k) = m.keytimes.iter().find(|&&k| k > m.frames.max(1) * 2) {
        return Err(format!(
            "keytime {k} is far past the last of {} frames",
            m.frames
        ));
    }
    let d = &m.descriptors;
    d.check_numbers()?;
    if let Some(a) = &d.action {
        check_name("action", a)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printable_escapes_controls_and_bidi_only() {
        assert_eq!(printable("walk_tired.bvh"), "walk_tired.bvh");
        assert_eq!(printable("a\n   99  fake"), "a\\n   99  fake");
        assert_eq!(printable("x\u{1b}[31my"), "x\\u{1b}[31my");
        assert_eq!(printable("\u{202e}abc"), "\\u{202e}abc");
        assert_eq!(printable("müde Gänge"), "müde Gänge");
    }

    #[test]
    fn names_must_be_printable_and_not_blank() {
        assert!(check_name("style", "tired").is_ok());
        assert!(check_name("style", "  ").is_err());
        assert!(check_name("style", "").is_err());
        assert!(check_name("style", "a\n   99  fake").is_err());
        assert!(check_name("style", "a\u{7f}").is_err());
        assert!(check_name("style", &"x".repeat(MAX_NAME_BYTES + 1)).is_err());
    }
}
