//! Standard output of the command line. A reader that stops reading (`stride validate … |
//! head -1`) is not an error of stride's: output stops quietly, the command finishes and the
//! process exits with the command's own code (0 when all went well), never a panic.

use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once stdout is closed (or failed): later output is dropped.
static CLOSED: AtomicBool = AtomicBool::new(false);

/// A writer to stdout that reports a closed pipe once, as [`io::ErrorKind::BrokenPipe`] (so
/// a loop that writes can stop early), then drops whatever is written after.
pub struct Stdout;

impl Stdout {
    fn guard<T>(result: io::Result<T>, dropped: T) -> io::Result<T> {
        if CLOSED.load(Ordering::Relaxed) {
            return Ok(dropped);
        }
        if let Err(e) = &result {
            CLOSED.store(true, Ordering::Relaxed);
            if e.kind() != io::ErrorKind::BrokenPipe {
                eprintln!("warning: cannot write to standard output: {e}");
            }
        }
        result
    }
}

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if CLOSED.load(Ordering::Relaxed) {
            return Ok(buf.len());
        }
        Self::guard(io::stdout().lock().write(buf), buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        if CLOSED.load(Ordering::Relaxed) {
            return Ok(());
        }
        Self::guard(io::stdout().lock().flush(), ())
    }
}

/// Print `args` to stdout through [`Stdout`]; a closed stdout is not an error here.
pub fn print(args: std::fmt::Arguments) {
    let mut out = Stdout;
    let _ = out.write_fmt(args).and_then(|()| out.flush());
}

/// `print!` through [`Stdout`]: no panic when stdout is closed.
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::run::stdout::print(format_args!($($arg)*))
    };
}

/// `println!` through [`Stdout`]: no panic when stdout is closed.
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::run::stdout::print(format_args!("{}\n", format_args!($($arg)*)))
    };
}
