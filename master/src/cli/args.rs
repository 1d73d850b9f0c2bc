//! The arguments several commands share: which truck to run, and where its units come from.

use anyhow::Result;
use master::truck::{self, Strategy, Truck};
use std::path::PathBuf;

/// Where the truck's units come from: the built-in six, any of them swapped for an FMU.
#[derive(clap::Args)]
pub struct UnitArgs {
    /// Folder with the six truck FMUs; default: $HEVESIM_FMU_DIR, else the FMUs this hevesim
    /// carries, else target/fmu.
    #[arg(long)]
    pub fmu_dir: Option<PathBuf>,
    /// Swap a component's unit for another FMU: COMPONENT=FILE (repeatable; controller,
    /// engine, driveline, motor, battery or vehicle), held to the truck's contract before
    /// anything runs (`hevesim contract` lists it).
    #[arg(long = "fmu", value_name = "COMPONENT=FILE")]
    pub fmu: Vec<String>,
}

impl UnitArgs {
    /// The folder of the units, for runs of `trucks`: the FMU folder, or the swapped set
    /// staged over it; the contract's warnings are printed.
    pub fn dir(&self, trucks: &[Truck]) -> Result<PathBuf> {
        let base = truck::fmu_dir(self.fmu_dir.as_deref())?;
        let staged =
            master::truck::swap::stage(&base, &self.fmu, trucks).map_err(anyhow::Error::msg)?;
        for w in &staged.warnings {
            eprintln!("warning: {w}");
        }
        Ok(staged.dir)
    }
}

/// Which truck, strategy, cycle and initial SOC: the arguments `fuds` and `pack-ssp` share.
#[derive(clap::Args)]
pub struct TruckArgs {
    #[arg(long, value_enum)]
    pub truck: Truck,
    /// Power management; default: conventional for the conventional truck, rule-based for the hybrid.
    #[arg(long, value_enum)]
    pub strategy: Option<Strategy>,
    /// Drive cycle: a built-in (udds = fuds, udds_hdv, hwfet, long_haul, accel_0_60, accel_30_50)
    /// or a CSV file with a time_s column, speed_m_s or speed_mph, and optionally the road as
    /// grade (rise over run), grade_percent, grade_rad or elevation_m.
    #[arg(long, default_value = "udds")]
    pub cycle: String,
    /// Initial battery SOC (hybrid) [1].
    #[arg(long, default_value_t = 0.6)]
    pub soc0: f64,
    /// Override a parameter: component.parameter=value (repeatable; wins over --params).
    /// `hevesim params` lists every parameter with its unit, default and range.
    #[arg(long = "set")]
    pub overrides: Vec<String>,
    /// A parameter file (what `hevesim calibrate` writes).
    #[arg(long)]
    pub params: Option<PathBuf>,
}

impl TruckArgs {
    /// The strategy asked for, else the paper's for this truck.
    pub fn strategy(&self) -> Strategy {
        self.strategy.unwrap_or(self.truck.paper_strategy())
    }

    /// The parameter file's overrides that apply to this truck, then the `--set` ones.
    pub fn overrides(&self) -> Result<Vec<String>> {
        let file = master::truck::params::file_overrides(self.params.as_deref())
            .map_err(anyhow::Error::msg)?;
        Ok(truck::applicable(&file, self.truck)
            .into_iter()
            .chain(self.overrides.iter().cloned())
            .collect())
    }
}

/// The FMU folder of a command that runs only the built-in units.
#[derive(clap::Args)]
pub struct FmuDirArg {
    /// Folder with the six truck FMUs; default: $HEVESIM_FMU_DIR, else target/fmu.
    #[arg(long)]
    fmu_dir: Option<PathBuf>,
}

impl FmuDirArg {
    /// The folder ([`truck::fmu_dir`]: the argument, else `$HEVESIM_FMU_DIR`, else the FMUs
    /// this hevesim carries, else target/fmu).
    pub fn dir(&self) -> Result<PathBuf> {
        Ok(truck::fmu_dir(self.fmu_dir.as_deref())?)
    }
}

/// `--step`, read: a finite step above 0 [s]; one outside the steps the truck is verified at
/// is warned of here, before any run, whichever command takes it.
pub fn step_seconds(text: &str) -> Result<f64, String> {
    let step: f64 = text
        .parse()
        .map_err(|_| format!("\"{text}\" is not a number of seconds"))?;
    if !(step.is_finite() && step > 0.0) {
        return Err(format!("{step} s: a communication step must be above 0"));
    }
    if let Some(w) = master::run::unverified_step(step) {
        eprintln!("warning: {w}");
    }
    Ok(step)
}

/// What the DP plans on and how finely, shared by the commands that solve it (`dp`, `fidelity`).
#[derive(clap::Args)]
pub struct PlanArgs {
    /// Initial battery SOC of the plan and of every run beside it [1].
    #[arg(long, default_value_t = master::run::SOC0)]
    pub soc0: f64,
    /// The DP's SOC grid points and engine torque levels.
    #[arg(long, default_value_t = master::optimal::DP_SOC_POINTS)]
    pub soc_points: usize,
    #[arg(long, default_value_t = master::optimal::DP_TORQUE_LEVELS)]
    pub torque_levels: usize,
    /// Decisions the rollout tries a stage on the truck, the simplified model's best first (1: the
    /// model's plan itself).
    #[arg(long, default_value_t = master::optimal::rollout::CANDIDATES)]
    pub rollout_candidates: usize,
    /// Override a parameter of the model (and of the truck the plan is carried onto):
    /// component.parameter=value (repeatable; wins over --params).
    #[arg(long = "set")]
    pub overrides: Vec<String>,
    /// A parameter file (what `hevesim calibrate` writes).
    #[arg(long)]
    pub params: Option<PathBuf>,
}

impl PlanArgs {
    /// The hybrid's overrides: the parameter file's, then `--set`; the grid checked first.
    pub fn overrides(&self) -> Result<Vec<String>> {
        master::optimal::check_grid(self.soc_points, self.torque_levels)
            .map_err(anyhow::Error::msg)?;
        let file =
            truck::params::file_overrides(self.params.as_deref()).map_err(anyhow::Error::msg)?;
        Ok(truck::applicable(&file, Truck::Hybrid)
            .into_iter()
            .chain(self.overrides.iter().cloned())
            .collect())
    }
}
