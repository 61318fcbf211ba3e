//! Ctrl-C and SIGTERM: a request to stop after the current iteration, with everything saved.
//!
//! [`install`] sets a handler (the `ctrlc` crate) that only raises a flag; the training loop
//! of [`crate::experiment::run`] reads it after each iteration, evaluates the policy as it
//! would at the end, and stops, so the caller writes its run directory (progress, policy,
//! plots) as after a finished run. A second signal exits at once, with status 130.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Installs the handler for SIGINT and SIGTERM (once per process; later calls do nothing).
///
/// # Errors
/// If the platform refuses the handler.
#[cfg(feature = "cli")]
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

/// Asks the training loop to stop after the current iteration, as the signal handler does
/// (for a program that installs its own).
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Whether a stop was requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
