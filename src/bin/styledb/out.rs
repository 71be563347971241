//! Standard output that reports failure instead of panicking: `println!` panics on a closed
//! pipe (`styledb info x.bvh | head -1`) or a full disk. [`outln!`] returns the error, `main`
//! ends quietly with status 0 on a closed pipe (as `grep` and `cat` do) and reports anything
//! else, with status 2.

use std::io::Write;

/// A failed write to standard output.
#[derive(Debug, thiserror::Error)]
#[error("writing to standard output")]
pub struct StdoutError(#[from] pub std::io::Error);

impl StdoutError {
    /// Whether the reader went away: not a failure of ours.
    pub fn is_closed_pipe(&self) -> bool {
        self.0.kind() == std::io::ErrorKind::BrokenPipe
    }
}

/// Whether `error` is standard output closed by its reader: a [`StdoutError`], or an
/// [`std::io::Error`] from commands that write through their own buffer (only they and
/// standard output are pipes a reader can close: files are opened by path).
pub fn is_closed_pipe(error: &anyhow::Error) -> bool {
    error.chain().any(|c| {
        c.downcast_ref::<StdoutError>()
            .is_some_and(StdoutError::is_closed_pipe)
            || c.downcast_ref::<std::io::Error>()
                .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Writes one formatted line to standard output.
///
/// # Errors
/// [`StdoutError`] when standard output cannot take it.
pub fn write_line(args: std::fmt::Arguments) -> Result<(), StdoutError> {
    let mut out = std::io::stdout().lock();
    out.write_fmt(args)?;
    out.write_all(b"\n")?;
    Ok(())
}

/// Flushes standard output (it is line-buffered: a last partial line may be waiting).
///
/// # Errors
/// [`StdoutError`] when standard output cannot take it.
pub fn flush() -> Result<(), StdoutError> {
    std::io::stdout().lock().flush()?;
    Ok(())
}

/// `println!` that returns a [`StdoutError`] instead of panicking.
macro_rules! outln {
    () => {
        $crate::out::write_line(format_args!(""))
    };
    ($($arg:tt)*) => {
        $crate::out::write_line(format_args!($($arg)*))
    };
}
