//! A run's checks on itself: a result that fails them says so (`trusted: false` and a warning)
//! instead of passing as a number like any other.
//!
//! Two things make a run untrustworthy: an energy audit that does not close (the integration
//! was too coarse, or a component leaks energy), and a truck that did not follow its cycle
//! although it had the power to (a coarse step or a bad parameter upset the driver), so it
//! drove a different cycle from the one named.

use crate::run::Summary;

/// The largest energy-audit residual a trusted run may have, as a fraction of its fuel energy.
/// The convergence study gives −0.08 % at the 10 ms default and −0.43 % at 40 ms.
pub const AUDIT_LIMIT: f64 = 0.005;

/// The largest speed error [mph] a trusted run may have where full pedal was enough to follow
/// the cycle: the ±2 mph tolerance of the EPA dynamometer driving schedules (40 CFR 86.115).
pub const TRACKING_LIMIT_MPH: f64 = 2.0;

impl Summary {
    /// Records a failed check: the warning, and the result no longer trusted.
    pub fn warn(&mut self, warning: String) {
        self.warnings.push(warning);
        self.trusted = false;
    }

    /// The summary with its audit and its speed tracking checked.
    pub fn checked(mut self) -> Summary {
        match self.audit.residual_fraction {
            Some(residual) if residual.is_nan() || residual.abs() > AUDIT_LIMIT => {
                self.warn(format!(
                    "the energy audit does not close: residual {:+.2} % of the fuel energy (limit ±{} %); take a shorter step",
                    100.0 * residual,
                    100.0 * AUDIT_LIMIT
                ));
            }
            Some(_) => {}
            // An audit that cannot be closed has not been passed.
            None => {
                let terms = self.audit.unknown_terms.join("; ");
                self.warn(format!(
                    "the energy audit cannot be closed, so it gives no residual: {terms}"
                ));
            }
        }
        if !self.mpg.is_finite() {
            self.warn(format!(
                "the fuel economy is {} MPG: {} kg of fuel over {:.3} mi",
                self.mpg, self.fuel_kg, self.miles
            ));
        }
        let fell_back: Vec<String> = crate::truck::reads::FALLBACKS
            .iter()
            .filter_map(|(name, means)| {
                let n = *self.fallbacks.get(*name).filter(|&&n| n > 0)?;
                Some(format!("{name} = {n}: {n} {means}"))
            })
            .collect();
        for w in fell_back {
            self.warn(w);
        }
        if self.dp_off_plan_stages > 0 {
            self.warn(format!(
                "the DP replay left its plan: {} stage(s) began at a SOC the DP found no feasible decision for, and took the nearest SOC's",
                self.dp_off_plan_stages
            ));
        }
        if self.max_tracked_error_mph.is_nan() || self.max_tracked_error_mph > TRACKING_LIMIT_MPH {
            self.warn(format!(
                "the truck did not follow the cycle: {:.1} mph off where full pedal sufficed (limit {TRACKING_LIMIT_MPH} mph)",
                self.max_tracked_error_mph
            ));
        }
        // Last: every check before this one is what a run off the plan's start is judged by.
        self.trusted_but_for_the_plan = self.trusted;
        if let Some(k) = self.dp_parted_at {
            self.warn(format!(
                "the DP replay left its plan at stage {k} (t = {k} s, its SOC beyond the plan's band or in another mode) and followed the policy table from there: {} of its stages were the plan's",
                self.dp_plan_stages
            ));
        }
        self
    }
}

/// The error `--strict` turns failed checks into; the command line exits with status 2 on it.
#[derive(Debug)]
pub struct Untrusted(pub Vec<String>);

impl std::fmt::Display for Untrusted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} result(s) failed their own checks (--strict): {}",
            self.0.len(),
            self.0.join("; ")
        )
    }
}

impl std::error::Error for Untrusted {}

/// Prints every warning of `results` (label, summary) on stderr; with `strict`, any untrusted
/// result becomes an [`Untrusted`] error.
pub fn verdict<'a>(
    strict: bool,
    results: impl IntoIterator<Item = (&'a str, &'a Summary)>,
) -> Result<(), Untrusted> {
    let mut untrusted = Vec::new();
    for (label, s) in results {
        for w in &s.warnings {
            eprintln!("warning: {label}: {w}");
        }
        if !s.trusted {
            untrusted.push(label.to_owned());
        }
    }
    if strict && !untrusted.is_empty() {
        return Err(Untrusted(untrusted));
    }
    Ok(())
}
