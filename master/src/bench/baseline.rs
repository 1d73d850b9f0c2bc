//! The build a speed issue starts from, measured beside this one in the same bench run, so the
//! machine's speed cancels out of every "× faster": its `hevesim` binary and its FMUs, run as
//! a user runs them (child processes, each command's own figures read from its JSON), and its
//! FMUs stepped in this bench's own harness.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// A built checkout of another commit: `target/release/hevesim` and `target/fmu/` in `root`
/// (`cargo xtask bench --baseline REV` makes one).
pub struct Baseline {
    root: PathBuf,
    /// The commit it was built from, for the report.
    pub commit: String,
}

impl Baseline {
    /// The build in `root`, refused naming what is missing.
    pub fn at(root: &Path) -> Result<Baseline> {
        let b = Baseline {
            root: root.to_owned(),
            commit: String::new(),
        };
        for (what, path) in [("hevesim binary", b.exe()), ("FMU folder", b.fmus())] {
            if !path.exists() {
                bail!(
                    "the baseline {} has no {what} at {} (build it there with `cargo build --release -p master` and `cargo xtask fmus`, or let `cargo xtask bench --baseline REV` do it)",
                    root.display(),
                    path.display()
                );
            }
        }
        let commit = Command::new("git")
            .args(["rev-parse", "--short", "HEAD"])
            .current_dir(root)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
            .unwrap_or_else(|| root.display().to_string());
        Ok(Baseline { commit, ..b })
    }

    /// Its `hevesim`.
    pub fn exe(&self) -> PathBuf {
        self.root.join("target/release/hevesim")
    }

    /// Its FMUs.
    pub fn fmus(&self) -> PathBuf {
        self.root.join("target/fmu")
    }
}

/// What a child process cost: wall time [s] and peak resident memory [bytes].
#[derive(Debug, Clone, Copy)]
pub struct ChildCost {
    pub seconds: f64,
    pub peak_bytes: f64,
}

/// Runs `exe args…` with the FMUs in `fmus`, output discarded, and measures it; a failure is
/// an error with the command's last lines of stderr.
pub fn child(exe: &Path, fmus: &Path, args: &[&str]) -> Result<ChildCost> {
    child_on(exe, fmus, args, None)
}

/// [`child`] on `threads` worker threads (rayon's `RAYON_NUM_THREADS`; `None`: as many as
/// the machine has cores).
pub fn child_on(
    exe: &Path,
    fmus: &Path,
    args: &[&str],
    threads: Option<usize>,
) -> Result<ChildCost> {
    let start = Instant::now();
    let mut command = Command::new(exe);
    if let Some(n) = threads {
        command.env("RAYON_NUM_THREADS", n.to_string());
    }
    let mut process = command
        .args(args)
        .env("HEVESIM_FMU_DIR", fmus)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .with_context(|| format!("cannot run {}", exe.display()))?;
    let stderr = process.stderr.take();
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        if let Some(mut e) = stderr {
            use std::io::Read;
            let _ = e.read_to_string(&mut text);
        }
        text
    });
    let (status, peak_bytes) = wait_with_peak(process)?;
    let seconds = start.elapsed().as_secs_f64();
    let stderr = reader.join().unwrap_or_default();
    if !status {
        let tail: Vec<&str> = stderr.lines().rev().take(5).collect();
        bail!(
            "{} {} failed: {}",
            exe.display(),
            args.join(" "),
            tail.into_iter().rev().collect::<Vec<_>>().join(" / ")
        );
    }
    Ok(ChildCost {
        seconds,
        peak_bytes,
    })
}

/// Waits for `process`, reading its peak resident set (VmHWM of /proc/PID/status) every 5 ms
/// while it runs; whether it succeeded. Not `wait4`'s rusage: a child started by vfork
/// inherits the parent's peak at its exec, so a child of a big bench would report the bench's.
/// The last reading misses at most the child's final 5 ms; NaN where there is no /proc.
fn wait_with_peak(mut process: std::process::Child) -> Result<(bool, f64)> {
    let status_file = format!("/proc/{}/status", process.id());
    let mut peak = f64::NAN;
    loop {
        if let Some(kb) = std::fs::read_to_string(&status_file)
            .ok()
            .and_then(|t| vm_hwm_kb(&t))
        {
            peak = peak.max(kb); // f64::max: NaN (no reading yet) gives way
        }
        if let Some(status) = process.try_wait()? {
            return Ok((status.success(), peak * 1024.0));
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// The `VmHWM:` figure of a /proc status text [kB].
fn vm_hwm_kb(status: &str) -> Option<f64> {
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// One `hevesim dp` over FUDS by `exe` with the FMUs in `fmus` on `threads` threads: the solve
/// of the DP back to the start SOC [s] and its plan's fuel [kg], as the command reports them in
/// its JSON.
pub fn dp_solve(exe: &Path, fmus: &Path, tmp: &Path, threads: usize) -> Result<(f64, f64)> {
    let json = tmp.join("dp.json");
    let json_arg = json.display().to_string();
    child_on(exe, fmus, &["dp", "--json", &json_arg], Some(threads))?;
    let text =
        std::fs::read_to_string(&json).with_context(|| format!("{json_arg}: not written"))?;
    let v: serde_json::Value = serde_json::from_str(&text)?;
    let read = |key: &str| {
        v["dp"][key]
            .as_f64()
            .with_context(|| format!("{json_arg}: no dp.{key}"))
    };
    Ok((read("solve_seconds")?, read("fuel_kg")?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_peak_is_read_from_a_proc_status_text() {
        let status =
            "Name:\thevesim\nVmPeak:\t  40000 kB\nVmHWM:\t   15188 kB\nVmRSS:\t   9000 kB\n";
        assert_eq!(vm_hwm_kb(status), Some(15188.0));
        assert_eq!(vm_hwm_kb("Name:\tzombie\n"), None);
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_child_that_holds_memory_reports_its_own_peak_not_ours() {
        // This test process holds 64 MB; a shell holding almost nothing must not inherit it.
        let ballast = vec![1u8; 64 << 20];
        let cost = child(Path::new("/bin/sh"), Path::new("."), &["-c", "sleep 0.05"]).unwrap();
        assert!(ballast.iter().all(|&b| b == 1));
        assert!(cost.peak_bytes < 32e6, "peak {} bytes", cost.peak_bytes);
        assert!(cost.seconds >= 0.05);
        assert!(child(Path::new("/bin/sh"), Path::new("."), &["-c", "exit 3"]).is_err());
    }
}
