//! What one run measured: the summary every command prints and writes, its energy audit, the
//! cycle's shortfall and how the engine and driveline were used.

use super::charge_balance::ChargeBalance;
use crate::truck::{Strategy, Truck};
use serde::Serialize;

/// Energy over a run [J], each term integrated from the FMUs' power outputs.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Audit {
    pub fuel_energy: f64,
    pub starter_work: f64,
    pub battery_energy_out: f64,
    pub engine_losses: f64,
    pub engine_kinetic_change: f64,
    pub driveline_losses: f64,
    /// The driveline's losses term by term, as its outputs give them.
    pub driveline_terms: DrivelineTerms,
    pub shift_losses: f64,
    pub driveline_stored_change: f64,
    pub motor_losses: f64,
    pub battery_losses: f64,
    pub wheel_work: f64,
    pub aero: f64,
    pub rolling: f64,
    pub grade: f64,
    pub brakes: f64,
    pub wheel_losses: f64,
    pub vehicle_kinetic_change: f64,
    /// In minus out, as a fraction of the fuel energy; none when a term is unknown (a unit
    /// that does not report it), since a residual would hide that term.
    pub residual_fraction: Option<f64>,
    /// The terms no unit reports, each with the unit and the outputs it lacks (empty for the
    /// built-in units).
    pub unknown_terms: Vec<String>,
}

impl Audit {
    /// The residual as tables print it: a percentage of the fuel energy with `decimals`, or
    /// "unknown" where a term is.
    pub fn residual_percent(&self, decimals: usize) -> String {
        self.residual_fraction.map_or_else(
            || "unknown".into(),
            |r| format!("{:.decimals$} %", 100.0 * r),
        )
    }
}

/// The driveline's losses over a run, one term per loss output of the driveline [J]: they sum
/// to [`Audit::driveline_losses`].
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct DrivelineTerms {
    pub converter: f64,
    pub gear_mesh: f64,
    pub churning: f64,
    pub charging_pump: f64,
    pub coupling: f64,
    pub differential: f64,
    pub axle_churning: f64,
    pub damping: f64,
}

impl DrivelineTerms {
    /// The terms from their integrals in the order of
    /// [`crate::truck::reads::DRIVELINE_LOSSES`].
    pub fn from_integrals(t: [f64; 8]) -> DrivelineTerms {
        let [converter, gear_mesh, churning, charging_pump, coupling, differential, axle_churning, damping] =
            t;
        DrivelineTerms {
            converter,
            gear_mesh,
            churning,
            charging_pump,
            coupling,
            differential,
            axle_churning,
            damping,
        }
    }
}

/// What one run measured.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub truck: Truck,
    pub strategy: Strategy,
    pub cycle: String,
    pub step: f64,
    pub duration: f64,
    pub fuel_kg: f64,
    pub fuel_gal: f64,
    pub miles: f64,
    pub cycle_miles: f64,
    /// The cycle's road: total climb and descent over the trace's distance, both ≥ 0 [m] (0 on
    /// a level road).
    pub climb_m: f64,
    pub descent_m: f64,
    pub mpg: f64,
    pub max_speed_error_mph: f64,
    /// Largest error while full pedal was enough to follow the cycle.
    pub max_tracked_error_mph: f64,
    /// Where full pedal was not enough to follow the cycle: how far the truck fell short at
    /// worst, and where (none if full pedal always sufficed).
    pub shortfall: Option<Shortfall>,
    pub rms_speed_error_mph: f64,
    pub soc_start: f64,
    pub soc_end: f64,
    /// Gear-to-gear shifts: the engaged gear changing from one gear to another (an engagement
    /// from neutral, after the engine was off, is not a shift).
    pub shifts: u32,
    /// Shifts whose inertia phase timed out before the new gear synchronised (counted in
    /// `shifts` as well), and shifts a neutral command dropped unfinished (not counted).
    pub shifts_timed_out: u32,
    pub shifts_dropped: u32,
    /// Engagements of a gear from neutral: the hybrid's engine coming back on.
    pub engagements: u32,
    pub engine_starts: u32,
    /// Stages the DP replay decided from a SOC its plan had no decision for (0 for the other
    /// strategies).
    pub dp_off_plan_stages: u32,
    /// Stages the DP replay took its plan's own decision in, and the first stage it left the
    /// plan at, if it did (the stage where the truck and the plan part).
    pub dp_plan_stages: u32,
    pub dp_parted_at: Option<u32>,
    pub wall_seconds: f64,
    pub audit: Audit,
    /// Time from full pedal to the launch's target speed [s], for launch cycles.
    pub launch_time: Option<f64>,
    /// How the engine and the driveline were used.
    pub operation: Operation,
    /// Net energy change of the battery pack [J], positive when it ends fuller (0 without one).
    pub net_battery_energy: f64,
    /// The J2711 charge-balanced result (hybrids, unless a raw run was asked for).
    pub charge_balance: Option<ChargeBalance>,
    /// Whether the run passed its own checks (see [`crate::run::checks`]); `warnings` says why not.
    pub trusted: bool,
    pub warnings: Vec<String>,
    /// Whether it passed every check but the DP replay's keeping to its plan: what a charge
    /// balance's run from another start SOC is judged by, since it starts off the plan on
    /// purpose and the policy's table deciding there is the policy at work.
    #[serde(skip)]
    pub trusted_but_for_the_plan: bool,
    /// The numerical fallbacks the units counted ([`crate::truck::reads::FALLBACKS`]), by
    /// output: each 0 in a sound run.
    pub fallbacks: std::collections::BTreeMap<String, u32>,
    /// The units that are not the built-in ones (file and GUID); empty for the built-in truck.
    pub swapped: Vec<crate::truck::swap::Swapped>,
    /// The run cut into stages, when its spec asked for them ([`super::RunSpec::stage_log`]).
    #[serde(skip)]
    pub stages: Vec<super::Stage>,
}

impl Summary {
    /// The figure to report: charge-balanced where there is a balance, else the raw run's.
    pub fn reported_mpg(&self) -> f64 {
        self.charge_balance.as_ref().map_or(self.mpg, |b| b.mpg)
    }

    /// The fuel to report [kg], like [`Self::reported_mpg`].
    pub fn reported_fuel_kg(&self) -> f64 {
        self.charge_balance
            .as_ref()
            .map_or(self.fuel_kg, |b| b.fuel_kg)
    }
}

/// The worst speed error of a run while full pedal was not enough to follow the cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Shortfall {
    /// How far below the cycle [mph].
    pub mph: f64,
    /// When [s], and what the cycle asked then [mph].
    pub time_s: f64,
    pub cycle_speed_mph: f64,
    /// Time spent at full pedal, short of the cycle, over the whole run [s].
    pub full_pedal_seconds: f64,
}

/// Where the engine ran and what the converter and the shifts cost over a run.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Operation {
    /// Fuel over positive brake work [g/kWh].
    pub engine_bsfc_g_per_kwh: f64,
    /// The engine's governed speed (where its measured map ends and the governor's droop
    /// begins) and its high idle (all fuel cut) as the run set them [rpm], and the time above
    /// each [s]; none for an engine unit that declares no such speed.
    pub engine_governed_speed_rpm: Option<f64>,
    pub engine_seconds_above_governed_speed: Option<f64>,
    pub engine_high_idle_rpm: Option<f64>,
    pub engine_seconds_above_high_idle: Option<f64>,
    /// Energy lost in the torque converter [J].
    pub converter_loss_energy: f64,
    /// Time spent shifting [s]; the clutches' slip energy is the audit's `shift_losses`.
    pub shift_seconds: f64,
    /// Time with the engine commanded on [s].
    pub engine_on_seconds: f64,
    /// Time in each engaged gear, neutral first (gears 1–4 after it) [s].
    pub gear_seconds: [f64; 5],
}
