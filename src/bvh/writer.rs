//! Writes a [`Bvh`] back to text: the same hierarchy, channel layout and frame time, and numbers
//! with enough digits (10 significant) to read back to 5e-10 relative.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use super::{Bvh, BvhError};

/// Significant digits kept for every written number: far past the 1e-6 round-trip promise,
/// short enough that values computed from quaternions do not print 17 noisy digits.
const SIGNIFICANT_DIGITS: usize = 10;

/// Formats one value as it is written in BVH files: plain decimals for everyday magnitudes,
/// exponent form for tiny or huge ones (`1.87007e-5`), rounded to 10 significant digits, and
/// `0` for zero (including negative zero).
pub fn format_number(v: f64) -> String {
    let mut s = String::new();
    push_number(&mut s, v);
    s
}

fn push_number(out: &mut String, v: f64) {
    if v == 0.0 || !v.is_finite() {
        // Non-finite values never reach here from the reader; writing 0 keeps files valid.
        out.push('0');
        return;
    }
    // The 10 significant digits as `d.ddddddddde±x`, written once into a stack buffer: the
    // shortest form of the double nearest those digits is those digits without trailing
    // zeros (two decimals of at most 10 digits never share a double), so there is no need
    // to parse them back and format again. Near the ends of the double range, where the
    // rounding may overflow, the general path decides.
    let mut buf = Digits::default();
    if write!(buf, "{:.*e}", SIGNIFICANT_DIGITS - 1, v).is_err() {
        return push_number_general(out, v);
    }
    let text = buf.as_str();
    let Some((mantissa, exponent)) = text.split_once('e') else {
        return push_number_general(out, v);
    };
    let Ok(exponent) = exponent.parse::<i32>() else {
        return push_number_general(out, v);
    };
    if exponent.abs() > 300 {
        return push_number_general(out, v);
    }
    let (negative, mantissa) = match mantissa.strip_prefix('-') {
        Some(m) => (true, m),
        None => (false, mantissa),
    };
    let mut digits = [0u8; SIGNIFICANT_DIGITS];
    let mut n = 0;
    for b in mantissa.bytes().filter(u8::is_ascii_digit) {
        if n < digits.len() {
            digits[n] = b;
            n += 1;
        }
    }
    while n > 1 && digits[n - 1] == b'0' {
        n -= 1;
    }
    let digits = &digits[..n];
    if negative {
        out.push('-');
    }
    let push = |out: &mut String, d: &[u8]| out.extend(d.iter().map(|&b| b as char));
    if (-5..15).contains(&exponent) {
        if exponent < 0 {
            out.push_str("0.");
            out.extend(std::iter::repeat_n('0', (-exponent - 1) as usize));
            push(out, digits);
        } else {
            let whole = exponent as usize + 1;
            if digits.len() <= whole {
                push(out, digits);
                out.extend(std::iter::repeat_n('0', whole - digits.len()));
            } else {
                push(out, &digits[..whole]);
                out.push('.');
                push(out, &digits[whole..]);
            }
        }
    } else {
        push(out, &digits[..1]);
        if digits.len() > 1 {
            out.push('.');
            push(out, &digits[1..]);
        }
        let _ = write!(out, "e{exponent}");
    }
}

/// A small stack buffer for one formatted number.
struct Digits {
    bytes: [u8; 40],
    len: usize,
}

impl Default for Digits {
    fn default() -> Self {
        Digits {
            bytes: [0; 40],
            len: 0,
        }
    }
}

impl Digits {
    fn as_str(&self) -> &str {
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }
}

impl std::fmt::Write for Digits {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(std::fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// The general form of [`push_number`]: round to 10 significant digits through text, then
/// write the shortest form of the result.
fn push_number_general(out: &mut String, v: f64) {
    let rounded: f64 = format!("{:.*e}", SIGNIFICANT_DIGITS - 1, v)
        .parse()
        .ok()
        // Rounding the largest doubles up would overflow to infinity.
        .filter(|r: &f64| r.is_finite())
        .unwrap_or(v);
    let magnitude = rounded.abs();
    if (1e-5..1e15).contains(&magnitude) {
        let _ = write!(out, "{rounded}");
    } else {
        let _ = write!(out, "{rounded:e}");
    }
}

/// Checks that `bvh` can be written: parents before children in depth-first order, one row
/// of values per frame.
fn validate(bvh: &Bvh) -> Result<(), BvhError> {
    if bvh.joints.is_empty() {
        return Err(BvhError::Invalid("no joints".into()));
    }
    let mut open: Vec<usize> = Vec::new();
    for (i, joint) in bvh.joints.iter().enumerate() {
        match joint.parent {
            None => open.clear(),
            Some(p) => {
                while open.last().is_some_and(|&top| top != p) {
                    open.pop();
                }
                if open.is_empty() {
                    return Err(BvhError::Invalid(format!(
                        "joint {i} '{}' has parent {p}, which is not an open ancestor in \
                         depth-first order",
                        joint.name
                    )));
                }
            }
        }
        // Control characters would break the file's lines or reach a terminal that shows it.
        if joint.name.trim().is_empty()
            || joint.name.contains(['{', '}'])
            || joint.name.chars().any(char::is_control)
        {
            return Err(BvhError::Invalid(format!(
                "joint {i} has a name that cannot be written: {:?}",
                joint.name
            )));
        }
        open.push(i);
    }
    let expected = bvh.frame_count.checked_mul(bvh.channel_count());
    if expected != Some(bvh.values.len()) {
        return Err(BvhError::Invalid(format!(
            "{} values for {} frames of {} channels",
            bvh.values.len(),
            bvh.frame_count,
            bvh.channel_count()
        )));
    }
    if !(bvh.frame_time.is_finite() && bvh.frame_time > 0.0) {
        return Err(BvhError::Invalid(format!(
            "frame time {} is not positive",
            bvh.frame_time
        )));
    }
    Ok(())
}

fn push_offset(out: &mut String, indent: usize, offset: &[f64; 3]) {
    push_indent(out, indent);
    out.push_str("OFFSET");
    for &v in offset {
        out.push(' ');
        push_number(out, v);
    }
    out.push('\n');
}

fn push_indent(out: &mut String, depth: usize) {
    for _ in 0..depth {
        out.push('\t');
    }
}

fn hierarchy_text(bvh: &Bvh) -> String {
    let mut out = String::from("HIERARCHY\n");
    // Open blocks, innermost last; closing one means writing its End Site and brace.
    let mut open: Vec<usize> = Vec::new();
    let close = |out: &mut String, open: &mut Vec<usize>| {
        let j = open.pop().expect("caller checks");
        let depth = open.len();
        if let Some(end) = &bvh.joints[j].end_site {
            push_indent(out, depth + 1);
            out.push_str("End Site\n");
            push_indent(out, depth + 1);
            out.push_str("{\n");
            push_offset(out, depth + 2, end);
            push_indent(out, depth + 1);
            out.push_str("}\n");
        }
        push_indent(out, depth);
        out.push_str("}\n");
    };
    for (i, joint) in bvh.joints.iter().enumerate() {
        while let Some(&top) = open.last() {
            if Some(top) == joint.parent {
                break;
            }
            close(&mut out, &mut open);
        }
        let depth = open.len();
        push_indent(&mut out, depth);
        out.push_str(if joint.parent.is_none() {
            "ROOT "
        } else {
            "JOINT "
        });
        out.push_str(&joint.name);
        out.push('\n');
        push_indent(&mut out, depth);
        out.push_str("{\n");
        push_offset(&mut out, depth + 1, &joint.offset);
        // Always a CHANNELS line, even `CHANNELS 0`: Blender's importer expects one after OFFSET.
        push_indent(&mut out, depth + 1);
        let _ = write!(out, "CHANNELS {}", joint.channels.len());
        for c in &joint.channels {
            out.push(' ');
            out.push_str(c.as_str());
        }
        out.push('\n');
        open.push(i);
    }
    while !open.is_empty() {
        close(&mut out, &mut open);
    }
    out
}

/// Writes `bvh` as BVH text to `out`.
///
/// # Errors
/// [`BvhError::Invalid`] if `bvh` breaks the depth-first layout or its values do not fill its
/// frames; [`BvhError::Io`] (with `name` as the path) if writing fails.
pub fn write<W: Write>(bvh: &Bvh, out: W, name: &str) -> Result<(), BvhError> {
    validate(bvh)?;
    let io = |source| BvhError::Io {
        path: name.to_string(),
        cause: source,
    };
    let mut out = BufWriter::new(out);
    out.write_all(hierarchy_text(bvh).as_bytes()).map_err(io)?;
    let mut line = String::new();
    let _ = write!(
        line,
        "MOTION\nFrames: {}\nFrame Time: {}\n",
        bvh.frame_count,
        format_number(bvh.frame_time)
    );
    out.write_all(line.as_bytes()).map_err(io)?;
    let n = bvh.channel_count();
    if n > 0 {
        for row in bvh.values.chunks_exact(n) {
            line.clear();
            for (k, &v) in row.iter().enumerate() {
                if k > 0 {
                    line.push(' ');
                }
                push_number(&mut line, v);
            }
            line.push('\n');
            out.write_all(line.as_bytes()).map_err(io)?;
        }
    }
    out.flush().map_err(io)
}

/// The BVH text of `bvh`.
///
/// # Errors
/// [`BvhError::Invalid`] as for [`write()`].
pub fn to_string(bvh: &Bvh) -> Result<String, BvhError> {
    let mut bytes = Vec::new();
    write(bvh, &mut bytes, "<memory>")?;
    Ok(String::from_utf8(bytes).expect("the writer emits UTF-8 only"))
}

/// Writes `bvh` to the file at `path`, replacing it.
///
/// # Errors
/// As [`write()`], with the path in the message.
pub fn write_file(bvh: &Bvh, path: impl AsRef<Path>) -> Result<(), BvhError> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let file = File::create(path).map_err(|source| BvhError::Io {
        path: name.clone(),
        cause: source,
    })?;
    write(bvh, file, &name)
}

#[cfg(test)]
mod number_tests {
    use super::{push_number, push_number_general};

    #[test]
    fn the_fast_path_writes_what_the_general_path_writes() {
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut values: Vec<f64> = vec![
            1.0,
            -1.0,
            0.1,
            1e-5,
            9.9999999995e-6,
            1e15,
            999_999_999_999_999.9,
            1e14,
            123.45,
            -0.000_012_5,
            5e-324,
            f64::MAX,
            -f64::MAX,
            f64::MIN_POSITIVE,
            0.033_333_333_33,
            1.0 / 3.0,
            2.0 / 3.0,
            99.999_999_995,
            0.999_999_999_95,
        ];
        for _ in 0..300_000 {
            let bits = next();
            // Every bit pattern, and everyday magnitudes with many digits.
            values.push(f64::from_bits(bits));
            let scale = 10f64.powi((bits % 24) as i32 - 8);
            values.push((next() as f64 / u64::MAX as f64 - 0.5) * scale);
        }
        for v in values.into_iter().filter(|v| v.is_finite() && *v != 0.0) {
            let (mut fast, mut general) = (String::new(), String::new());
            push_number(&mut fast, v);
            push_number_general(&mut general, v);
            assert_eq!(fast, general, "{v:e}");
        }
    }
}
