//! What a DP's tables take, checked against the memory the machine has before a solve starts.
//!
//! The solver keeps, for every stage, mode and SOC point, the cost-to-go and its level set (two
//! f32) and the decision (two u16): 12 bytes a cell, (stages + 1) × modes × SOC points of them.
//! FUDS at the default grid is 0.2 GB; the long haul (83 042 stages × 13 modes) at 1001 SOC
//! points would be 13 GB, at 201 points 2.6 GB. A solve that would not fit is refused before it
//! starts, not killed by the system half way.
//!
//! The memory available is MemAvailable of /proc/meminfo on Linux, hand-read: the crate for it
//! (sysinfo) needs a newer Rust than this project's 1.85 and brings the windows crate into the
//! win64 build, for one number. Elsewhere no check is made.

use super::HybridDp;
use dp::Problem;

/// Bytes the solver keeps per stage, mode and SOC point.
pub const BYTES_PER_CELL: u64 = 12;

/// The memory a DP over `stages` stages of `modes` modes at `points` SOC points keeps [bytes].
pub fn needed(stages: usize, modes: usize, points: usize) -> u64 {
    (stages as u64 + 1)
        .saturating_mul(modes as u64)
        .saturating_mul(points as u64)
        .saturating_mul(BYTES_PER_CELL)
}

/// Refuses a DP that `available` bytes do not hold, with its estimate and the SOC points that
/// would fit.
pub fn verdict(stages: usize, modes: usize, points: usize, available: u64) -> Result<(), String> {
    let need = needed(stages, modes, points);
    if need <= available {
        return Ok(());
    }
    let per_point = needed(stages, modes, 1);
    let fits = available / per_point.max(1);
    let gb = |b: u64| b as f64 / 1e9;
    let instead = if fits >= 2 {
        format!("--soc-points {fits} fits in it, or solve a shorter cycle")
    } else {
        "not even 2 SOC points fit in it: solve a shorter cycle".to_owned()
    };
    Err(format!(
        "the DP would need about {:.1} GB ({} stages × {modes} modes × {points} SOC points × {BYTES_PER_CELL} bytes), more than the {:.1} GB this machine has available; {instead}",
        gb(need),
        stages + 1,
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
        // FUDS at the default grid: 1370 × 13 × 1001 cells, 0.21 GB.
        assert_eq!(needed(1369, 13, 1001), 1370 * 13 * 1001 * 12);
        assert!(verdict(1369, 13, 1001, 1 << 30).is_ok());
        // The long haul at 1001 points on a machine with 2 GB free.
        let e = verdict(83_042, 13, 1001, 2_000_000_000).unwrap_err();
        assert!(e.contains("13.0 GB") && e.contains("2.0 GB"), "{e}");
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
            needed(83_042, 13, fits) <= 2_000_000_000,
            "{fits} points fit"
        );
        assert!(
            needed(83_042, 13, fits + 1) > 2_000_000_000,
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
