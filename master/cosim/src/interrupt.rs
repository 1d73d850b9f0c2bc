//! Stopping runs cleanly on SIGINT, SIGTERM or SIGHUP (on Windows: Ctrl-C, SIGTERM and
//! Ctrl-Break, the console's signals).
//!
//! A run that is killed outright leaves its unpacked FMU folders behind and its last results
//! in a buffer. With [`install`] the first such signal only raises a flag; every simulation
//! checks it before each step and ends with [`crate::simulate::RunError::Interrupted`], so the
//! results file is flushed and the temporary folders are removed on the way out. A second
//! signal ends the process at once, for a run that does not get to its next step.

use signal_hook::consts::{SIGINT, SIGTERM};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

/// The signals that stop a run.
#[cfg(unix)]
const SIGNALS: [i32; 3] = [SIGINT, SIGTERM, signal_hook::consts::SIGHUP];
/// The signals that stop a run.
#[cfg(windows)]
const SIGNALS: [i32; 3] = [SIGINT, SIGTERM, signal_hook::consts::SIGBREAK];

/// `which` holds the number of the last stopping signal (0: none yet); `any` is the same fact
/// as a flag, which signal-hook's conditional default action reads.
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
        // The first handler sees `any` as it was before this signal: set means a second signal.
        let registered =
            signal_hook::flag::register_conditional_default(signal, Arc::clone(&flags.any))
                .and_then(|_| signal_hook::flag::register(signal, Arc::clone(&flags.any)))
                .and_then(|_| {
                    signal_hook::flag::register_usize(
                        signal,
                        Arc::clone(&flags.which),
                        signal as usize,
                    )
                });
        match registered {
            Ok(_) => {}
            // Ctrl-C must stop a run cleanly; a C runtime that knows no other console signal
            // (wine's lacks SIGTERM's and Ctrl-Break's) only loses those.
            Err(e) if signal != SIGINT => {
                log::debug!("{} cannot stop runs cleanly here: {e}", name(signal));
            }
            Err(e) => return Err(e),
        }
    }
    let _ = FLAGS.set(flags);
    Ok(())
}

/// The signal that asked the process to stop, if one did.
#[inline]
pub fn requested() -> Option<i32> {
    match FLAGS.get()?.which.load(Ordering::Relaxed) {
        0 => None,
        signal => Some(signal as i32),
    }
}

/// The signal's name (SIGTERM), for messages.
pub fn name(signal: i32) -> &'static str {
    signal_hook::low_level::signal_name(signal).unwrap_or("a signal")
}
