//! Stopping runs cleanly on SIGINT, SIGTERM or SIGHUP.
//!
//! A run that is killed outright leaves its unpacked FMU folders behind and its last results
//! in a buffer. With [`install`] the first such signal only raises a flag; every simulation
//! checks it before each step and ends with [`crate::simulate::RunError::Interrupted`], so the
//! results file is flushed and the temporary folders are removed on the way out. A second
//! signal ends the process at once, for a run that does not get to its next step.

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

/// The signals that stop a run.
const SIGNALS: [i32; 3] = [SIGINT, SIGTERM, SIGHUP];

/// Set once a stopping signal arrived; the number of the last one.
struct Flags {
    any: Arc<AtomicBool>,
    which: Arc<AtomicUsize>,
}

static FLAGS: OnceLock<Flags> = OnceLock::new();

/// Installs the handlers (once per process; later calls do nothing).
pub fn install() -> std::io::Result<()> {
    if FLAGS.get().is_some() {
        return Ok(());
    }
    let flags = Flags {
        any: Arc::new(AtomicBool::new(false)),
        which: Arc::new(AtomicUsize::new(0)),
    };
    for signal in SIGNALS {
        // Handlers run in this order: the first sees the flag as it was before this signal,
        // and the signal's number is stored before the flag that announces it.
        signal_hook::flag::register_conditional_default(signal, Arc::clone(&flags.any))?;
        signal_hook::flag::register_usize(signal, Arc::clone(&flags.which), signal as usize)?;
        signal_hook::flag::register(signal, Arc::clone(&flags.any))?;
    }
    let _ = FLAGS.set(flags);
    Ok(())
}

/// The signal that asked the process to stop, if one did.
#[inline]
pub fn requested() -> Option<i32> {
    let flags = FLAGS.get()?;
    if flags.any.load(Ordering::Relaxed) {
        Some(flags.which.load(Ordering::Relaxed) as i32)
    } else {
        None
    }
}

/// The conventional name of a stopping signal, for messages.
pub fn name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        SIGHUP => "SIGHUP",
        _ => "a signal",
    }
}
