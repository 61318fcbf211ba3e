//! Standard output that never panics: silent under `--quiet`, and once stdout is closed
//! (`cassie-rl train | head`, `> /dev/full`), later lines are dropped while the run goes on
//! and saves everything; `say!` is `println!` through it.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

static SILENT: AtomicBool = AtomicBool::new(false);

/// Whether output is off (`--quiet`, or stdout closed).
pub fn is_silent() -> bool {
    SILENT.load(Ordering::Relaxed)
}

/// Stops all further output.
pub fn silence() {
    SILENT.store(true, Ordering::Relaxed);
}

/// Writes one line, unless silenced or stdout is gone.
pub fn line(args: std::fmt::Arguments<'_>) {
    if is_silent() {
        return;
    }
    let mut out = std::io::stdout().lock();
    if writeln!(out, "{args}").and_then(|()| out.flush()).is_err() {
        silence();
    }
}

/// Writes `text` as asked for (`--print-config`), even under `--quiet`; a closed stdout is
/// not an error.
pub fn requested(text: &str) {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{text}").and_then(|()| out.flush());
}

/// `println!` that never panics (see the module docs).
macro_rules! say {
    ($($arg:tt)*) => { $crate::cli::output::line(format_args!($($arg)*)) };
}
pub(crate) use say;
