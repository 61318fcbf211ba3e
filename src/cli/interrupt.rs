//! Ctrl-C and SIGTERM: a request to stop after the current iteration, with everything saved.
//!
//! [`install`] sets a handler (the `ctrlc` crate) that only raises a flag; the console's run
//! observer answers `should_stop` with it after each iteration, so the runner evaluates the
//! policy as it would at the end and stops, and the run directory (progress, checkpoint,
//! policy, plots) is written as after a finished run. A second signal exits at once, with
//! status 130; the last checkpoint, written atomically, stays whole.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Installs the handler for SIGINT and SIGTERM (once per process; later calls do nothing).
///
/// # Errors
/// If the platform refuses the handler.
pub fn install() -> Result<(), String> {
    static INSTALLED: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    INSTALLED
        .get_or_init(|| {
            ctrlc::set_handler(|| {
                if REQUESTED.swap(true, Ordering::SeqCst) {
                    eprintln!("\ninterrupted again: exiting now");
                    std::process::exit(130);
                }
                eprintln!(
                    "\ninterrupted: stopping after this iteration and saving the run \
                     (interrupt again to quit at once)"
                );
            })
            .map_err(|e| format!("cannot install the Ctrl-C handler: {e}"))
        })
        .clone()
}

/// Whether a stop was requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
