//! `hevesim`: run FMI 2.0 co-simulation systems, and the paper's trucks. The commands are
//! [`cli`]'s; this file sets up the process and reports a failure.

mod bench;
mod cli;

use clap::Parser;
use cosim::simulate::RunError;
use master::run::checks;

fn main() {
    // Output piped into `head` and closed early ends the program quietly, as other command-line
    // tools do, instead of a panic in println!. SAFETY: restoring a default signal disposition
    // before any thread exists.
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    if let Err(e) = cosim::interrupt::install() {
        log::warn!("runs cannot be stopped cleanly by a signal: {e}");
    }
    if let Err(e) = cli::run(cli::Cli::parse()) {
        // Our error messages already quote their causes; print each cause only once.
        let mut shown = String::new();
        for cause in e.chain().map(|c| c.to_string()) {
            if !shown.contains(&cause) {
                shown = if shown.is_empty() {
                    cause
                } else {
                    format!("{shown}: {cause}")
                };
            }
        }
        eprintln!("error: {shown}");
        // A run stopped by a signal exits as the shell reports a process the signal killed.
        let signal = e
            .chain()
            .find_map(|c| c.downcast_ref::<RunError>().and_then(RunError::signal));
        let untrusted = e.chain().any(|c| c.is::<checks::Untrusted>());
        std::process::exit(signal.map_or(if untrusted { 2 } else { 1 }, |s| 128 + s));
    }
}
