//! The paper's launches at full pedal: both trucks from 0 to 60 mph (recorded, for Figs. 10
//! and 11) and from 30 to 50 mph.

use crate::run::{self, RunSpec, Summary};
use crate::truck::{Strategy, Truck};
use anyhow::{anyhow, bail, Result};
use std::path::{Path, PathBuf};

/// One truck's launches.
pub struct Launch {
    pub truck: Truck,
    /// The 0–60 mph run, its time in `launch_time`.
    pub zero_to_sixty: Summary,
    /// That run's results CSV.
    pub csv: PathBuf,
    /// The 30–50 mph time [s].
    pub thirty_to_fifty: f64,
}

/// Both trucks' launches through the FMUs in `dir` at a `step` [s] communication step, the 0–60
/// mph runs recorded into `out` (`accel_0_60_<truck>.csv`); an error if a truck never reaches
/// its target speed.
pub fn launches(dir: &Path, out: &Path, step: f64) -> Result<Vec<Launch>> {
    let mut launches = Vec::new();
    for (truck, strategy) in [
        (Truck::Conventional, Strategy::Conventional),
        (Truck::Hybrid, Strategy::RuleBased),
    ] {
        let thirty_to_fifty = run::run(&RunSpec {
            strategy,
            step,
            ..RunSpec::new(truck, "accel_30_50", dir)
        })?
        .launch_time
        .ok_or_else(|| anyhow!("the {} truck never reached 50 mph", truck.name()))?;
        let csv = out.join(format!(
            "accel_0_60_{}.csv",
            format!("{truck:?}").to_lowercase()
        ));
        let zero_to_sixty = run::run(&RunSpec {
            strategy,
            step,
            output: Some((csv.clone(), 0.1)),
            ..RunSpec::new(truck, "accel_0_60", dir)
        })?;
        if zero_to_sixty.launch_time.is_none() {
            bail!("the {} truck never reached 60 mph", truck.name());
        }
        launches.push(Launch {
            truck,
            zero_to_sixty,
            csv,
            thirty_to_fifty,
        });
    }
    Ok(launches)
}
