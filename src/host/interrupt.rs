//! Interruption: one process-wide flag that long work polls between GPU submissions (tiles of
//! a supersampled render, benchmark frames, viewer frames), so that Ctrl-C or SIGTERM ends it
//! within a frame and nothing half-written is left behind.
//!
//! The library installs no signal handler: a program registers [`flag`] with its own
//! (the `vkcrystal` command does, with `signal-hook`), or calls [`request`].

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

/// The flag; true once an interruption was asked for.
pub fn flag() -> &'static Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| Arc::new(AtomicBool::new(false)))
}

/// Asks the work in progress to stop (as a signal handler would).
pub fn request() {
    flag().store(true, Ordering::SeqCst);
}

/// Whether an interruption was asked for.
pub fn requested() -> bool {
    flag().load(Ordering::SeqCst)
}

/// Clears the flag (a program that goes on after an interrupted piece of work).
pub fn clear() {
    flag().store(false, Ordering::SeqCst);
}

/// [`crate::error::Error::Interrupted`] when an interruption was asked for.
pub fn check() -> Result<(), crate::error::Error> {
    if requested() {
        Err(crate::error::Error::Interrupted)
    } else {
        Ok(())
    }
}
