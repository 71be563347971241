//! A streaming BVH reader: a hand-written tokenizer for the hierarchy, then one line per frame
//! parsed in place with `fast-float2` (common values by an inlined exact fast path first, and
//! text in memory straight from the source, without finding each line's end first).
//!
//! Nothing here recurses, so a hostile file with a million nested `JOINT`s cannot overflow the
//! stack; every failure is a [`BvhError::Syntax`] with a 1-based line and byte column.

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use super::{Bvh, BvhError, BvhJoint, Channel};

/// The most frames a file may declare: over 23 hours at 120 fps. More is a corrupt or hostile
/// header (a file without channels would otherwise make that many empty frames).
pub const MAX_FRAMES: usize = 10_000_000;

/// Values reserved up front at most, whatever `Frames:` claims: a file may lie about its length.
const MAX_RESERVE: usize = 1 << 22;

/// The largest file [`read_file`] reads: 512 MiB, about ten times the longest real capture
/// we know of (hours of 120 fps motion). The limit keeps a wrong path (`/dev/zero`, a disk
/// image) from taking all memory before anything can be said about it.
pub const MAX_FILE_BYTES: u64 = 512 << 20;

/// The UTF-8 byte-order mark some editors write at the start of a text file.
const UTF8_BOM: &[u8] = b"\xEF\xBB\xBF";

/// One hierarchy token with where it starts.
struct Token {
    text: String,
    line: usize,
    col: usize,
}

/// What a frame-count or frame-time label looks like once spaces are removed.
const FRAMES_LABEL: &str = "frames:";
const FRAME_TIME_LABEL: &str = "frametime:";

/// Reads a BVH file incrementally: [`BvhReader::read_header`] first, then
/// [`BvhReader::read_frame`] once per frame, then [`BvhReader::finish`].
pub struct BvhReader<R> {
    src: R,
    file: String,
    line: Vec<u8>,
    line_no: usize,
    pos: usize,
    at_eof: bool,
    channel_count: usize,
    frames_declared: usize,
    frames_read: usize,
    frames_line: usize,
    /// Length of the last line read, for positions at the end of the file.
    last_len: usize,
}

/// The hierarchy and the `MOTION` header, before any frame values.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhHeader {
    pub joints: Vec<BvhJoint>,
    pub frame_count: usize,
    pub frame_time: f64,
}

fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n' | 0x0b | 0x0c)
}

/// A token for an error message: quoted and cut short.
fn quote(text: &str) -> String {
    const MAX: usize = 40;
    if text.chars().count() > MAX {
        let cut: String = text.chars().take(MAX).collect();
        format!("'{cut}…'")
    } else {
        format!("'{text}'")
    }
}

fn found(token: Option<&Token>) -> String {
    token.map_or_else(|| "end of file".to_string(), |t| quote(&t.text))
}

/// The powers of ten that are exact in an `f64`.
const EXACT_POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The digits at `s[*i..]` appended to `mantissa` (wrapping: the caller bounds the count).
#[inline(always)]
fn take_digits(s: &[u8], i: &mut usize, mantissa: &mut u64) {
    while let Some(&b) = s.get(*i) {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        *mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
        *i += 1;
    }
}

/// The number at the start of `s` when it is the common kind of motion value:
/// `[+-]digits[.digits][(e|E)[+-]digits]` with at most 19 digits, a mantissa of at most 2^53
/// and a decimal exponent within ±22. Such a value is one exact integer times or divided by
/// one exact power of ten, so a single IEEE operation rounds it correctly (Clinger's fast
/// path, the one `fast-float2` itself takes first); value and length are therefore exactly
/// what `fast_float2::parse_partial` returns. `None` for anything else, which then goes to
/// `fast-float2`. Inlined into the frame loop, it saves the call and its general set-up.
#[inline(always)]
fn parse_simple(s: &[u8]) -> Option<(f64, usize)> {
    let mut i = 0;
    let negative = match s.first() {
        Some(b'-') => {
            i = 1;
            true
        }
        Some(b'+') => {
            i = 1;
            false
        }
        _ => false,
    };
    let mut mantissa = 0_u64;
    let int_start = i;
    take_digits(s, &mut i, &mut mantissa);
    let mut digits = i - int_start;
    let mut exponent = 0_i64;
    if s.get(i) == Some(&b'.') {
        i += 1;
        let frac_start = i;
        take_digits(s, &mut i, &mut mantissa);
        digits += i - frac_start;
        exponent = -((i - frac_start) as i64);
    }
    if digits == 0 || digits > 19 {
        return None;
    }
    if let Some(b'e' | b'E') = s.get(i) {
        let mut j = i + 1;
        let negative_exponent = match s.get(j) {
            Some(b'-') => {
                j += 1;
                true
            }
            Some(b'+') => {
                j += 1;
                false
            }
            _ => false,
        };
        let exp_start = j;
        let mut e = 0_i64;
        while let Some(&b) = s.get(j) {
            let d = b.wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            if e < 0x10000 {
                e = 10 * e + i64::from(d);
            }
            j += 1;
        }
        if j == exp_start {
            return None;
        }
        exponent += if negative_exponent { -e } else { e };
        i = j;
    }
    if mantissa > 1 << 53 || !(-22..=22).contains(&exponent) {
        return None;
    }
    let m = mantissa as f64;
    let v = if exponent < 0 {
        m / EXACT_POW10[(-exponent) as usize]
    } else {
        m * EXACT_POW10[exponent as usize]
    };
    Some((if negative { -v } else { v }, i))
}

/// `fast_float2::parse_partial` for an `f64`, with [`parse_simple`] tried first.
#[inline(always)]
fn parse_value(s: &[u8]) -> Option<(f64, usize)> {
    match parse_simple(s) {
        Some(r) => Some(r),
        None => fast_float2::parse_partial::<f64, _>(s).ok(),
    }
}

/// The token starting at `start` of `line`, up to the next white space, for an error message.
fn token_text(line: &[u8], start: usize) -> String {
    let end = line[start..]
        .iter()
        .position(|&b| is_space(b))
        .map_or(line.len(), |p| start + p);
    String::from_utf8_lossy(&line[start..end]).into_owned()
}

fn parse_finite(text: &str) -> Option<f64> {
    fast_float2::parse::<f64, _>(text)
        .ok()
        .filter(|v| v.is_finite())
}

impl<R: BufRead> BvhReader<R> {
    /// Wraps `src`; `file` names the source in error messages.
    pub fn new(src: R, file: impl Into<String>) -> Self {
        BvhReader {
            src,
            file: file.into(),
            line: Vec::new(),
            line_no: 0,
            pos: 0,
            at_eof: false,
            channel_count: 0,
            frames_declared: 0,
            frames_read: 0,
            frames_line: 0,
            last_len: 0,
        }
    }

    fn error(&self, line: usize, col: usize, message: impl Into<String>) -> BvhError {
        BvhError::Syntax {
            file: self.file.clone(),
            line,
            col,
            message: message.into(),
        }
    }

    fn error_at(&self, token: Option<&Token>, message: impl Into<String>) -> BvhError {
        match token {
            Some(t) => self.error(t.line, t.col, message),
            None => self.error(self.line_no.max(1), self.end_col(), message),
        }
    }

    /// The column just past the text of the current line, or at the end of the file, of the
    /// last one.
    fn end_col(&self) -> usize {
        if self.at_eof {
            self.last_len + 1
        } else {
            self.line.len() + 1
        }
    }

    /// Loads the next line into `self.line`, without its line ending. Returns false at EOF.
    fn next_line(&mut self) -> Result<bool, BvhError> {
        if self.at_eof {
            return Ok(false);
        }
        self.last_len = self.line.len();
        self.line.clear();
        self.pos = 0;
        let n = self
            .src
            .read_until(b'\n', &mut self.line)
            .map_err(|source| BvhError::Io {
                path: self.file.clone(),
                cause: source,
            })?;
        if n == 0 {
            self.at_eof = true;
            return Ok(false);
        }
        self.line_no += 1;
        if self.line_no == 1 {
            // A byte-order mark is skipped; UTF-16 text is refused as such (it would
            // otherwise be read as bytes with a NUL between every letter and reported as
            // nonsense). Here rather than in `from_bytes` alone, so that a streamed file
            // reads as the same file held in memory.
            if self.line.starts_with(UTF8_BOM) {
                self.line.drain(..UTF8_BOM.len());
            }
            if let Some(order) = utf16_order(&self.line) {
                return Err(self.error(
                    1,
                    1,
                    format!(
                        "expected UTF-8 or ASCII text, found UTF-16 ({order}): convert the file to UTF-8"
                    ),
                ));
            }
        }
        while matches!(self.line.last(), Some(b'\n' | b'\r')) {
            self.line.pop();
        }
        Ok(true)
    }

    /// The next hierarchy token; `{` and `}` are tokens of their own even when glued to a word.
    fn next_token(&mut self) -> Result<Option<Token>, BvhError> {
        loop {
            while self.pos < self.line.len() && is_space(self.line[self.pos]) {
                self.pos += 1;
            }
            if self.pos < self.line.len() {
                let start = self.pos;
                if matches!(self.line[start], b'{' | b'}') {
                    self.pos += 1;
                } else {
                    while self.pos < self.line.len()
                        && !is_space(self.line[self.pos])
                        && !matches!(self.line[self.pos], b'{' | b'}')
                    {
                        self.pos += 1;
                    }
                }
                return Ok(Some(Token {
                    text: String::from_utf8_lossy(&self.line[start..self.pos]).into_owned(),
                    line: self.line_no,
                    col: start + 1,
                }));
            }
            if !self.next_line()? {
                return Ok(None);
            }
        }
    }

    /// True when nothing but white space is left on the current line.
    fn rest_of_line_is_blank(&self) -> bool {
        self.line[self.pos.min(self.line.len())..]
            .iter()
            .all(|&b| is_space(b))
    }

    fn expect_word(&mut self, word: &str, context: &str) -> Result<Token, BvhError> {
        let token = self.next_token()?;
        match token {
            Some(t) if t.text.eq_ignore_ascii_case(word) => Ok(t),
            other => {
                let shown = if matches!(word, "{" | "}") {
                    format!("'{word}'")
                } else {
                    word.to_string()
                };
                Err(self.error_at(
                    other.as_ref(),
                    format!("expected {shown}{context}, found {}", found(other.as_ref())),
                ))
            }
        }
    }

    fn expect_number(&mut self, what: &str) -> Result<f64, BvhError> {
        let token = self.next_token()?;
        match token.as_ref().and_then(|t| parse_finite(&t.text)) {
            Some(v) => Ok(v),
            None => Err(self.error_at(
                token.as_ref(),
                format!(
                    "expected {what} (a finite number), found {}",
                    found(token.as_ref())
                ),
            )),
        }
    }

    fn expect_offset(&mut self, owner: &str) -> Result<[f64; 3], BvhError> {
        let what = format!("an OFFSET value of {owner}");
        Ok([
            self.expect_number(&what)?,
            self.expect_number(&what)?,
            self.expect_number(&what)?,
        ])
    }

    /// A joint name: every token after `ROOT`/`JOINT` on the same line, up to a `{`.
    fn joint_name(&mut self, keyword: &Token) -> Result<String, BvhError> {
        let mut parts: Vec<String> = Vec::new();
        while self.pos < self.line.len() && self.line_no == keyword.line {
            if self.rest_of_line_is_blank() {
                break;
            }
            let save = self.pos;
            let Some(t) = self.next_token()? else { break };
            if t.text == "{" || t.text == "}" {
                self.pos = save;
                break;
            }
            parts.push(t.text);
        }
        if parts.is_empty() {
            let next = self.next_token()?;
            return Err(self.error_at(
                next.as_ref(),
                format!(
                    "expected a joint name after {}, found {}",
                    keyword.text,
                    found(next.as_ref())
                ),
            ));
        }
        let name = parts.join(" ");
        // Control characters would reach terminals that show the name (escape sequences), and
        // a NUL ends it in C and most tools we hand it to: refused, so that every skeleton
        // read can be written and printed as it is.
        if name.chars().any(char::is_control) {
            let shown: String = name
                .chars()
                .flat_map(|c| {
                    let escaped: Vec<char> = if c.is_control() {
                        c.escape_debug().collect()
                    } else {
                        vec![c]
                    };
                    escaped
                })
                .collect();
            let what = if name.contains('\0') {
                "NUL or control characters"
            } else {
                "control characters"
            };
            return Err(self.error_at(
                Some(keyword),
                format!(
                    "expected a joint name without {what} after {}, found {}",
                    keyword.text,
                    quote(&shown)
                ),
            ));
        }
        Ok(name)
    }

    /// Reads a `Frames:` / `Frame Time:` label however it is spaced, and returns the value
    /// token (which may have been glued to the colon).
    fn expect_label(&mut self, label: &str, shown: &str) -> Result<Token, BvhError> {
        let first = self.next_token()?;
        let Some(first) = first else {
            return Err(self.error_at(None, format!("expected '{shown}', found end of file")));
        };
        let (line, col) = (first.line, first.col);
        let mut seen = first.text.to_ascii_lowercase();
        let mut written = vec![first.text];
        while seen.len() < label.len() && label.starts_with(&seen) {
            match self.next_token()? {
                Some(t) => {
                    seen.push_str(&t.text.to_ascii_lowercase());
                    written.push(t.text);
                }
                None => break,
            }
        }
        if !seen.starts_with(label) {
            return Err(self.error(
                line,
                col,
                format!("expected '{shown}', found {}", quote(&written.join(" "))),
            ));
        }
        let rest = &seen[label.len()..];
        if !rest.is_empty() {
            return Ok(Token {
                text: rest.to_string(),
                line,
                col,
            });
        }
        let value = self.next_token()?;
        value.ok_or_else(|| {
            self.error_at(
                None,
                format!("expected a value after '{shown}', found end of file"),
            )
        })
    }

    /// Parses everything up to the first frame of motion.
    ///
    /// # Errors
    /// [`BvhError::Syntax`] naming the line, column, what was expected and what was found;
    /// [`BvhError::Io`] if the source cannot be read.
    pub fn read_header(&mut self) -> Result<BvhHeader, BvhError> {
        let first = self.next_token()?;
        match &first {
            Some(t) if t.text.eq_ignore_ascii_case("HIERARCHY") => {}
            None => return Err(self.error(1, 1, "expected HIERARCHY, found an empty file")),
            other => {
                return Err(self.error_at(
                    other.as_ref(),
                    format!("expected HIERARCHY, found {}", found(other.as_ref())),
                ));
            }
        }
        let joints = self.read_hierarchy()?;
        let frames_token = self.expect_label(FRAMES_LABEL, "Frames:")?;
        let digits =
            !frames_token.text.is_empty() && frames_token.text.bytes().all(|b| b.is_ascii_digit());
        let frame_count = frames_token
            .text
            .parse::<usize>()
            .ok()
            .filter(|&n| n <= MAX_FRAMES)
            .ok_or_else(|| {
                let expected = if digits {
                    format!("at most {MAX_FRAMES} frames")
                } else {
                    "a whole number of frames".to_string()
                };
                self.error(
                    frames_token.line,
                    frames_token.col,
                    format!(
                        "expected {expected} after 'Frames:', found {}",
                        quote(&frames_token.text)
                    ),
                )
            })?;
        self.frames_line = frames_token.line;
        let time_token = self.expect_label(FRAME_TIME_LABEL, "Frame Time:")?;
        let frame_time = match parse_finite(&time_token.text) {
            Some(t) if t > 0.0 => t,
            _ => {
                return Err(self.error(
                    time_token.line,
                    time_token.col,
                    format!(
                        "expected a positive frame time in seconds after 'Frame Time:', found {}",
                        quote(&time_token.text)
                    ),
                ));
            }
        };
        if !self.rest_of_line_is_blank() {
            let extra = self.next_token()?;
            return Err(self.error_at(
                extra.as_ref(),
                format!(
                    "expected the end of the 'Frame Time:' line, found {}",
                    found(extra.as_ref())
                ),
            ));
        }
        self.channel_count = joints.iter().map(|j| j.channels.len()).sum();
        self.frames_declared = frame_count;
        Ok(BvhHeader {
            joints,
            frame_count,
            frame_time,
        })
    }

    fn read_hierarchy(&mut self) -> Result<Vec<BvhJoint>, BvhError> {
        // Each open block: its joint index, the token that opened it, and whether OFFSET was seen.
        struct Open {
            joint: usize,
            line: usize,
            has_offset: bool,
            has_channels: bool,
        }
        let mut joints: Vec<BvhJoint> = Vec::new();
        let mut stack: Vec<Open> = Vec::new();
        loop {
            let token = self.next_token()?;
            if stack.is_empty() {
                match &token {
                    Some(t) if t.text.eq_ignore_ascii_case("ROOT") => {}
                    Some(t) if t.text.eq_ignore_ascii_case("MOTION") && !joints.is_empty() => {
                        return Ok(joints);
                    }
                    other => {
                        let expected = if joints.is_empty() {
                            "ROOT"
                        } else {
                            "ROOT or MOTION"
                        };
                        return Err(self.error_at(
                            other.as_ref(),
                            format!("expected {expected}, found {}", found(other.as_ref())),
                        ));
                    }
                }
            }
            let Some(t) = token else {
                let open = stack.last().expect("stack is not empty here");
                let name = joints[open.joint].name.clone();
                return Err(self.error_at(
                    None,
                    format!(
                        "expected '}}' closing joint '{name}' (opened at line {}), found end of file",
                        open.line
                    ),
                ));
            };
            let keyword = t.text.to_ascii_uppercase();
            match keyword.as_str() {
                "ROOT" | "JOINT" => {
                    if keyword == "ROOT" && !stack.is_empty() {
                        return Err(self.error_at(
                            Some(&t),
                            "expected JOINT inside a joint block, found 'ROOT'",
                        ));
                    }
                    let name = self.joint_name(&t)?;
                    self.expect_word("{", &format!(" after joint name '{name}'"))?;
                    let parent = stack.last().map(|o| o.joint);
                    joints.push(BvhJoint {
                        name,
                        parent,
                        offset: [0.0; 3],
                        channels: Vec::new(),
                        end_site: None,
                    });
                    stack.push(Open {
                        joint: joints.len() - 1,
                        line: t.line,
                        has_offset: false,
                        has_channels: false,
                    });
                }
                "OFFSET" => {
                    let open = stack.last_mut().expect("checked above");
                    if open.has_offset {
                        let name = joints[open.joint].name.clone();
                        return Err(self.error_at(
                            Some(&t),
                            format!("expected one OFFSET in joint '{name}', found a second"),
                        ));
                    }
                    open.has_offset = true;
                    let j = open.joint;
                    let name = joints[j].name.clone();
                    joints[j].offset = self.expect_offset(&format!("joint '{name}'"))?;
                }
                "CHANNELS" => {
                    let open = stack.last_mut().expect("checked above");
                    let j = open.joint;
                    if open.has_channels {
                        let name = joints[j].name.clone();
                        return Err(self.error_at(
                            Some(&t),
                            format!("expected one CHANNELS line in joint '{name}', found a second"),
                        ));
                    }
                    open.has_channels = true;
                    joints[j].channels = self.read_channels(&joints[j].name)?;
                }
                "END" => {
                    let j = stack.last().expect("checked above").joint;
                    let name = joints[j].name.clone();
                    self.expect_word("Site", " after End")?;
                    if joints[j].end_site.is_some() {
                        return Err(self.error_at(
                            Some(&t),
                            format!("expected one End Site in joint '{name}', found a second"),
                        ));
                    }
                    self.expect_word("{", " after End Site")?;
                    self.expect_word("OFFSET", " in End Site")?;
                    let offset = self.expect_offset(&format!("the End Site of '{name}'"))?;
                    self.expect_word("}", " closing End Site")?;
                    joints[j].end_site = Some(offset);
                }
                "}" => {
                    let open = stack.pop().expect("checked above");
                    if !open.has_offset {
                        let name = &joints[open.joint].name;
                        return Err(self.error_at(
                            Some(&t),
                            format!("expected OFFSET in joint '{name}' before '}}'"),
                        ));
                    }
                }
                _ => {
                    return Err(self.error_at(
                        Some(&t),
                        format!(
                            "expected OFFSET, CHANNELS, JOINT, End Site or '}}', found {}",
                            quote(&t.text)
                        ),
                    ));
                }
            }
        }
    }

    fn read_channels(&mut self, joint: &str) -> Result<Vec<Channel>, BvhError> {
        let count_token = self.next_token()?;
        let count = count_token
            .as_ref()
            .and_then(|t| t.text.parse::<usize>().ok())
            .filter(|&n| n <= 6);
        let Some(count) = count else {
            return Err(self.error_at(
                count_token.as_ref(),
                format!(
                    "expected a channel count from 0 to 6 in joint '{joint}', found {}",
                    found(count_token.as_ref())
                ),
            ));
        };
        let mut channels = Vec::with_capacity(count);
        for _ in 0..count {
            let token = self.next_token()?;
            let channel = token.as_ref().and_then(|t| Channel::from_name(&t.text));
            let Some(channel) = channel else {
                return Err(self.error_at(
                    token.as_ref(),
                    format!(
                        "expected a channel name (Xposition, Yposition, Zposition, Xrotation, \
                         Yrotation or Zrotation) in joint '{joint}', found {}",
                        found(token.as_ref())
                    ),
                ));
            };
            if channels.contains(&channel) {
                return Err(self.error_at(
                    token.as_ref(),
                    format!("expected each channel once in joint '{joint}', found {channel} twice"),
                ));
            }
            channels.push(channel);
        }
        Ok(channels)
    }

    /// Number of values in each frame.
    pub fn channel_count(&self) -> usize {
        self.channel_count
    }

    /// Appends the next frame's values to `out`. Returns `Ok(false)` once all the frames that
    /// `Frames:` declared have been read.
    ///
    /// # Errors
    /// A located [`BvhError::Syntax`] for a frame with too few or too many values, a value that
    /// is not a finite number, or motion data that ends before the declared frame count.
    pub fn read_frame(&mut self, out: &mut Vec<f64>) -> Result<bool, BvhError> {
        if self.frames_read >= self.frames_declared {
            return Ok(false);
        }
        if self.channel_count == 0 {
            // A frame of no values has no line of its own.
            self.frames_read += 1;
            return Ok(true);
        }
        loop {
            if !self.next_line()? {
                return Err(self.error(
                    self.line_no.max(1),
                    self.end_col(),
                    format!(
                        "expected {} frames ('Frames:' at line {}), found {}: the motion data is truncated",
                        self.frames_declared, self.frames_line, self.frames_read
                    ),
                ));
            }
            if !self.line.iter().all(|&b| is_space(b)) {
                break;
            }
        }
        let start_len = out.len();
        let n = self.channel_count;
        // The values go straight into their slots; `out` is cut back on any error.
        out.resize(start_len + n, 0.0);
        let line = self.line.as_slice();
        let len = line.len();
        let mut i = 0;
        let mut count = 0;
        loop {
            while i < len && is_space(line[i]) {
                i += 1;
            }
            if i == len {
                break;
            }
            if count == n {
                let text = token_text(line, i);
                let (line_no, frame) = (self.line_no, self.frames_read + 1);
                out.truncate(start_len);
                return Err(self.error(
                    line_no,
                    i + 1,
                    format!(
                        "expected {n} values in frame {frame}, found more, starting with {}",
                        quote(&text)
                    ),
                ));
            }
            // The number must be the whole token: it ends at white space or the line's end.
            // (A number never contains white space, so this is "used == token length".)
            match parse_value(&line[i..]) {
                Some((v, used))
                    if v.is_finite() && line.get(i + used).is_none_or(|&b| is_space(b)) =>
                {
                    out[start_len + count] = v;
                    i += used;
                    count += 1;
                }
                _ => {
                    let text = token_text(line, i);
                    let (line_no, frame) = (self.line_no, self.frames_read + 1);
                    out.truncate(start_len);
                    return Err(self.error(
                        line_no,
                        i + 1,
                        format!(
                            "expected a finite number (value {} of frame {frame}), found {}",
                            count + 1,
                            quote(&text)
                        ),
                    ));
                }
            }
        }
        if count < n {
            let (line_no, col, frame) = (self.line_no, self.line.len() + 1, self.frames_read + 1);
            out.truncate(start_len);
            return Err(self.error(
                line_no,
                col,
                format!("expected {n} values in frame {frame}, found {count}"),
            ));
        }
        self.frames_read += 1;
        Ok(true)
    }

    /// Checks that nothing but white space follows the last frame.
    ///
    /// # Errors
    /// A located [`BvhError::Syntax`] naming the first extra token.
    pub fn finish(&mut self) -> Result<(), BvhError> {
        if self.channel_count == 0 {
            // Without values, lines after the header cannot be frames; allow none.
            if !self.rest_of_line_is_blank() {
                let extra = self.next_token()?;
                return Err(self.error_at(
                    extra.as_ref(),
                    format!("expected end of file, found {}", found(extra.as_ref())),
                ));
            }
        }
        while self.next_line()? {
            if let Some(p) = self.line.iter().position(|&b| !is_space(b)) {
                let end = self.line[p..]
                    .iter()
                    .position(|&b| is_space(b))
                    .map_or(self.line.len(), |e| p + e);
                let text = String::from_utf8_lossy(&self.line[p..end]).into_owned();
                return Err(self.error(
                    self.line_no,
                    p + 1,
                    format!(
                        "expected end of file after {} frames ('Frames:' at line {}), found {}",
                        self.frames_declared,
                        self.frames_line,
                        quote(&text)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Reads the whole file into a [`Bvh`].
    ///
    /// # Errors
    /// As [`BvhReader::read_header`], [`BvhReader::read_frame`] and [`BvhReader::finish`].
    pub fn read_all(self) -> Result<Bvh, BvhError> {
        self.read_all_with(Self::read_frame)
    }

    /// [`BvhReader::read_all`] with `read_frame` reading each frame.
    fn read_all_with(
        mut self,
        mut read_frame: impl FnMut(&mut Self, &mut Vec<f64>) -> Result<bool, BvhError>,
    ) -> Result<Bvh, BvhError> {
        let header = self.read_header()?;
        let mut values = Vec::with_capacity(
            header
                .frame_count
                .saturating_mul(self.channel_count)
                .min(MAX_RESERVE),
        );
        if self.channel_count == 0 {
            // Frames of no values have no lines: all of them at once, the same as reading them
            // one by one, but without looping `Frames:` times (which may be 10^18).
            self.frames_read = self.frames_declared;
        }
        while read_frame(&mut self, &mut values)? {}
        self.finish()?;
        Ok(Bvh {
            joints: header.joints,
            frame_time: header.frame_time,
            frame_count: header.frame_count,
            values,
        })
    }
}

impl BvhReader<&[u8]> {
    /// [`BvhReader::read_frame`] for text in memory: the common frame (a non-blank line of
    /// exactly `channel_count` finite numbers) is parsed straight from the source, its end
    /// found by the parse itself rather than by a search for the newline first. Anything else
    /// (a blank line, a bad value, too few or too many values, the end of the text) leaves
    /// the source untouched and goes to [`BvhReader::read_frame`], so results and errors are
    /// the same by construction.
    fn read_frame_in_place(&mut self, out: &mut Vec<f64>) -> Result<bool, BvhError> {
        if self.frames_read < self.frames_declared
            && self.channel_count > 0
            && let Some(line_len) = self.parse_frame_in_place(out)
        {
            // As `next_line` would leave it: the line without its ending, the source after it.
            let src: &[u8] = self.src;
            let mut end = line_len;
            while end > 0 && src[end - 1] == b'\r' {
                end -= 1;
            }
            self.line.clear();
            self.line.extend_from_slice(&src[..end]);
            self.pos = 0;
            self.line_no += 1;
            self.src = &src[(line_len + 1).min(src.len())..];
            self.frames_read += 1;
            return Ok(true);
        }
        self.read_frame(out)
    }

    /// Parses one frame at the start of the source into `out`; on success returns the length
    /// of its line (up to, not including, the `\n` or the end of the text). `None`, with `out`
    /// as it was, for anything but a non-blank line of exactly `channel_count` finite numbers.
    #[inline(always)]
    fn parse_frame_in_place(&self, out: &mut Vec<f64>) -> Option<usize> {
        let src: &[u8] = self.src;
        let len = src.len();
        let n = self.channel_count;
        let start_len = out.len();
        out.resize(start_len + n, 0.0);
        let slots = &mut out[start_len..];
        let mut i = 0;
        let mut count = 0;
        let ok = loop {
            while i < len && src[i] != b'\n' && is_space(src[i]) {
                i += 1;
            }
            if i == len || src[i] == b'\n' {
                break count == n;
            }
            if count == n {
                break false;
            }
            // A number never holds white space, so it stops before any `\n`.
            match parse_value(&src[i..]) {
                Some((v, used))
                    if v.is_finite() && src.get(i + used).is_none_or(|&b| is_space(b)) =>
                {
                    slots[count] = v;
                    i += used;
                    count += 1;
                }
                _ => break false,
            }
        };
        if ok {
            Some(i)
        } else {
            out.truncate(start_len);
            None
        }
    }
}

/// Parses BVH text held in memory; `file` names it in error messages.
///
/// # Errors
/// A located [`BvhError::Syntax`] for anything that is not valid BVH.
/// A byte-order mark is skipped; UTF-16 text is refused as such (it would otherwise be read
/// as bytes with a NUL between every letter and reported as nonsense).
pub fn from_bytes(bytes: &[u8], file: &str) -> Result<Bvh, BvhError> {
    BvhReader::new(bytes, file).read_all_with(BvhReader::read_frame_in_place)
}

/// `Some("little-endian")` or `Some("big-endian")` when `bytes` look like UTF-16 text: a
/// UTF-16 byte-order mark, or an ASCII letter next to a NUL at the start (`H\0I\0` or
/// `\0H\0I`).
fn utf16_order(bytes: &[u8]) -> Option<&'static str> {
    match bytes {
        [0xFF, 0xFE, ..] => Some("little-endian"),
        [0xFE, 0xFF, ..] => Some("big-endian"),
        [a, 0, b, 0, ..] if a.is_ascii_graphic() && b.is_ascii_graphic() => Some("little-endian"),
        [0, a, 0, b, ..] if a.is_ascii_graphic() && b.is_ascii_graphic() => Some("big-endian"),
        _ => None,
    }
}

/// Parses BVH text held in memory; `file` names it in error messages.
///
/// # Errors
/// As [`from_bytes`].
pub fn from_str(text: &str, file: &str) -> Result<Bvh, BvhError> {
    from_bytes(text.as_bytes(), file)
}

/// Opens `path` for reading if it is a regular file of at most [`MAX_FILE_BYTES`] (also used
/// for the other text files styledb reads whole, such as batch manifests).
///
/// # Errors
/// [`BvhError::Io`] if it cannot be opened, [`BvhError::NotAFile`] for a folder, device or
/// pipe, [`BvhError::TooLarge`] beyond the limit.
pub fn open_checked(path: &Path) -> Result<File, BvhError> {
    let name = path.display().to_string();
    let io = |source| BvhError::Io {
        path: name.clone(),
        cause: source,
    };
    let file = File::open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    if !meta.is_file() {
        return Err(BvhError::NotAFile { path: name });
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(BvhError::TooLarge {
            path: name,
            bytes: meta.len(),
        });
    }
    Ok(file)
}

/// Reads and parses a BVH file.
///
/// # Errors
/// As [`open_checked`]; [`BvhError::Io`] if the file cannot be read, [`BvhError::Syntax`] if
/// it is not valid BVH.
pub fn read_file(path: impl AsRef<Path>) -> Result<Bvh, BvhError> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let file = open_checked(path)?;
    // Reading the file whole is faster than buffered line reads and BVH files fit in memory.
    // `take`, as well as the size check: a file may grow while it is read.
    let mut bytes = Vec::new();
    BufReader::new(file)
        .take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|source| BvhError::Io {
            path: name.clone(),
            cause: source,
        })?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(BvhError::TooLarge {
            path: name,
            bytes: bytes.len() as u64,
        });
    }
    from_bytes(&bytes, &name)
}

#[cfg(test)]
mod tests {
    use super::parse_simple;
    use proptest::prelude::*;

    /// Whatever `parse_simple` accepts, `fast-float2` reads to the same bits and length.
    fn check(text: &str) {
        let ours = parse_simple(text.as_bytes());
        let theirs = fast_float2::parse_partial::<f64, _>(text.as_bytes()).ok();
        if let Some((v, used)) = ours {
            let (w, their_used) = theirs.unwrap_or_else(|| panic!("{text:?}: fast-float rejects"));
            assert_eq!(
                (v.to_bits(), used),
                (w.to_bits(), their_used),
                "{text:?}: {v:e} vs {w:e}"
            );
        }
    }

    #[test]
    fn fast_path_matches_fast_float_on_edge_cases() {
        for text in [
            "0",
            "-0",
            "+0",
            "-0.000000",
            "0.",
            ".5",
            "-.5",
            "+.5",
            "5.",
            "-",
            "+",
            ".",
            "-.",
            "1e",
            "1e+",
            "1e-",
            "1E5",
            "1e22",
            "1e23",
            "1e-22",
            "1e-23",
            "9007199254740992",
            "9007199254740993",
            "9007199254740992e1",
            "1234567890123456789",
            "12345678901234567890",
            "0.0000000000000000001",
            "00000000000000000001",
            "5.1072e-06",
            "-1.3905e-06",
            "-407.123",
            "90.2704",
            "0.0333333",
            "1e99999999",
            "1e-99999999",
            "0e400",
            "inf",
            "-nan",
            "1.5e3x",
            "1.5 2",
            "1..2",
            "--1",
            "0x10",
            "1_0",
            "3.141592653589793",
            "-179.99999999999997",
            "1e0000000000000000000005",
        ] {
            check(text);
        }
        // The motion values of real files do take the fast path.
        for text in [
            "-407.123",
            "5.1072e-06",
            "-0",
            "0.000000",
            "16.3773",
            "-19.591942",
        ] {
            assert!(parse_simple(text.as_bytes()).is_some(), "{text}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        #[test]
        fn fast_path_matches_fast_float(
            text in r"[+-]?[0-9]{0,12}(\.[0-9]{0,12})?([eE][+-]?[0-9]{0,3})?[ a-z.]?"
        ) {
            check(&text);
        }

        #[test]
        fn fast_path_matches_fast_float_on_printed_values(v in any::<f64>(), p in 0_usize..20) {
            check(&format!("{v:.p$}"));
            check(&format!("{v:e}"));
            check(&format!("{v}"));
        }
    }
}
