//! What a DP's solve keeps, checked against the memory the machine has before a solve starts.
//!
//! The solver keeps every stage's decisions as runs, and the cost-to-go and level set (two f32
//! a stage, mode and SOC point) of every stage while they fit in 0.27 GB, of checkpoint stages
//! beyond ([`dp::memory_estimate`]): FUDS at the default grid keeps 0.14 GB of values, the long
//! haul (83 042 stages × 13 modes × 1001 SOC points) about 0.06 GB of them and its decisions.
//! A solve that would not fit is refused before it starts, not killed by the system half way.
//!
//! The memory available is MemAvailable of /proc/meminfo on Linux, hand-read: the crate for it
//! (sysinfo) needs a newer Rust than this project's 1.85 and brings the windows crate into the
//! win64 build, for one number. Elsewhere no check is made.

use super::HybridDp;
use dp::{memory_estimate, Problem};

/// Refuses a DP that `available` bytes do not hold, with its estimate and the SOC points that
/// would fit.
pub fn verdict(stages: usize, modes: usize, points: usize, available: u64) -> Result<(), String> {
    let need = memory_estimate(stages, modes, points);
    if need <= available {
        return Ok(());
    }
    // The most points that fit: the estimate grows with them.
    let (mut fits, mut over) = (1, points);
    while over - fits > 1 {
        let mid = (fits + over) / 2;
        if memory_estimate(stages, modes, mid) <= available {
            fits = mid;
        } else {
            over = mid;
        }
    }
    let gb = |b: u64| b as f64 / 1e9;
    let instead = if fits >= 2 && memory_estimate(stages, modes, fits) <= available {
        format!("--soc-points {fits} fits in it, or solve a shorter cycle")
    } else {
        "not even 2 SOC points fit in it: solve a shorter cycle".to_owned()
    };
    Err(format!(
        "the DP would need about {:.1} GB ({stages} stages × {modes} modes × {points} SOC points), more than the {:.1} GB this machine has available; {instead}",
        gb(need),
        gb(available)
    ))
}

/// [`verdict`] on `problem` against the memory this machine has available now.
pub fn check(problem: &HybridDp) -> Result<(), String> {
    match available() {
        Some(bytes) => verdict(
            problem.stages(),
            problem.modes(),
            problem.grid.points,
            bytes,
        ),
        None => Ok(()),
    }
}

/// The memory a new allocation can take without swapping, where the system says [bytes].
fn available() -> Option<u64> {
    if !cfg!(target_os = "linux") {
        return None;
    }
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dp_that_does_not_fit_is_refused_with_the_grid_that_would() {
        assert!(verdict(1369, 13, 1001, 1 << 30).is_ok(), "FUDS in 1 GiB");
        // The long haul at 20 001 points on a machine with 0.5 GB free.
        let budget = 500_000_000;
        let e = verdict(83_042, 13, 20_001, budget).unwrap_err();
        assert!(
            e.contains(" GB (83042 stages") && e.contains("0.5 GB"),
            "{e}"
        );
        let fits: usize = e
            .split("--soc-points ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(
            memory_estimate(83_042, 13, fits) <= budget,
            "{fits} points fit"
        );
        assert!(
            memory_estimate(83_042, 13, fits + 1) > budget,
            "{} points do not",
            fits + 1
        );
        let none = verdict(83_042, 13, 1001, 1_000_000).unwrap_err();
        assert!(none.contains("not even 2 SOC points"), "{none}");
    }

    #[test]
    fn this_machine_says_what_it_has() {
        if cfg!(target_os = "linux") {
            let bytes = available().expect("MemAvailable in /proc/meminfo");
            assert!(bytes > 1 << 20, "{bytes} bytes");
        }
    }
}
