//! The bench's targets: what each asks, what was measured, and whether it is met.

use super::Measured;
use master::run::reference::{is_reference, REFERENCE_FUEL_KG, REFERENCE_RESIDUAL};

/// One target: what it asks, what was measured, and whether it is met.
pub(super) struct Verdict {
    pub target: String,
    pub measured: String,
    pub met: Option<bool>,
    /// By how much a missed target is missed, in the target's own terms.
    pub short_by: String,
}

impl Verdict {
    /// A target `measured ≤ limit` (or `≥` when `at_least`), missed by the ratio.
    pub(super) fn bound(
        target: &str,
        measured: String,
        value: f64,
        limit: f64,
        at_least: bool,
    ) -> Verdict {
        let met = if at_least {
            value >= limit
        } else {
            value <= limit
        };
        let ratio = if at_least {
            limit / value
        } else {
            value / limit
        };
        Verdict {
            target: target.into(),
            measured,
            met: Some(met),
            short_by: format!("{ratio:.2} × the target"),
        }
    }

    pub(super) fn cell(&self) -> String {
        match self.met {
            Some(true) => "met".into(),
            Some(false) => format!("not met ({})", self.short_by),
            None => "not run".into(),
        }
    }
}

/// Every target with its measured figure and verdict.
pub(super) fn verdicts(m: &Measured) -> Vec<Verdict> {
    let (fuel, residual, fuds) = (m.fuel, m.residual, &m.fuds);
    let (hybrid_fmi, hybrid_direct) = (m.fuds[0].1, m.fuds[0].2);
    let fmpy = &m.fmpy;
    let conventional_ratio = fuds[1].1.median / fuds[1].2.median;
    let hybrid_ratio = hybrid_fmi.median / hybrid_direct.median;
    let mut verdicts = vec![
        Verdict::bound(
            "1. hybrid FUDS through the six FMUs ≤ 0.2 s",
            format!("{:.3} s", hybrid_fmi.median),
            hybrid_fmi.median,
            0.2,
            false,
        ),
        Verdict {
            target: "1. … fuel and audit residual the reference's, to the bit".into(),
            measured: format!(
                "fuel {:+.2e}, residual {:+.4} points",
                fuel / REFERENCE_FUEL_KG - 1.0,
                100.0 * (residual - REFERENCE_RESIDUAL)
            ),
            met: Some(is_reference(fuel, residual)),
            short_by: "the physics moved: move the reference in its own commit, with the reason"
                .into(),
        },
        Verdict::bound(
            "2. FMU run / in-process run ≤ 1.10, hybrid",
            format!("{hybrid_ratio:.3}"),
            hybrid_ratio,
            1.10,
            false,
        ),
        Verdict::bound(
            "2. FMU run / in-process run ≤ 1.10, conventional",
            format!("{conventional_ratio:.3}"),
            conventional_ratio,
            1.10,
            false,
        ),
    ];
    verdicts.push(match &fmpy {
        Some(f) => {
            let x = f.median / hybrid_fmi.median;
            Verdict::bound(
                "3. ≥ 100 × faster than the fmpy script",
                format!("{x:.1} ×"),
                x,
                100.0,
                true,
            )
        }
        None => Verdict {
            target: "3. ≥ 100 × faster than the fmpy script".into(),
            measured: "not run".into(),
            met: None,
            short_by: String::new(),
        },
    });
    verdicts.extend(dp_and_growth_verdicts(m));
    verdicts
}

/// The targets on the DP, `table1` and how the runs grow, with their verdicts.
fn dp_and_growth_verdicts(m: &Measured) -> [Verdict; 7] {
    let Measured {
        dp,
        dp_with_policy,
        table1,
        one,
        sixteen,
        one_cycle,
        ten_cycles,
        alone,
        pair,
        ..
    } = m;
    let policy_share = (dp_with_policy.median - dp.median) / dp.median;
    let batch_ratio = sixteen.median / (16.0 * one.median);
    let long_ratio = ten_cycles.median / (10.0 * one_cycle.median);
    let both = pair.median / alone.median;
    [
        Verdict::bound(
            "4. `hevesim table1` ≤ 6 s",
            format!("{:.2} s", table1.median),
            table1.median,
            6.0,
            false,
        ),
        Verdict::bound(
            "4. one DP solve (1001 × 4 × 41, FUDS) ≤ 1.5 s (set for the 8-mode DP before issue 19)",
            format!("{:.2} s", dp.median),
            dp.median,
            1.5,
            false,
        ),
        Verdict::bound(
            "issue 19: one solve of the DP the truck can follow (13 modes) ≤ 5 s",
            format!("{:.2} s", dp.median),
            dp.median,
            5.0,
            false,
        ),
        Verdict {
            target: "4. the policy table costs no second solve (≤ 10 % of one)".into(),
            measured: format!("{:.1} % of a solve", 100.0 * policy_share),
            met: Some(policy_share <= 0.10),
            short_by: format!("{:.1} × the allowance", policy_share / 0.10),
        },
        Verdict {
            target: "5. 16 FUDS in a batch cost 16 × one (± 10 %)".into(),
            measured: format!("{batch_ratio:.3} × 16 runs"),
            met: Some((0.9..=1.1).contains(&batch_ratio)),
            short_by: format!("{:.0} % off", 100.0 * (batch_ratio - 1.0).abs()),
        },
        Verdict {
            target: "5. a 10 × longer cycle costs 10 × (± 10 %)".into(),
            measured: format!("{long_ratio:.3} × 10 FUDS"),
            met: Some((0.9..=1.1).contains(&long_ratio)),
            short_by: format!("{:.0} % off", 100.0 * (long_ratio - 1.0).abs()),
        },
        Verdict::bound(
            "independent runs use both cores (pair / single ≤ 1.3)",
            format!("{both:.2}"),
            both,
            1.3,
            false,
        ),
    ]
}
