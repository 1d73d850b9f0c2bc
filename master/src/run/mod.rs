//! The paper's two trucks as six-FMU systems, their cycle runs, summaries and energy audits.
//!
//! Conventional: 7.3 L V8, conventional ratios, no motor or battery. Hybrid: the V8 with 6 of 8
//! cylinders (5.475 L), hybrid ratios, the 49 kW motor and the lead-acid pack. Both share the
//! vehicle, the driver and the shift schedule (paper).

use crate::charge_balance::ChargeBalance;
use cosim::simulate::{Probe, Progress, Recorder, RunError, Simulation};
use cosim::ssp::{ComponentDef, ConnectionDef, ParameterValue, Ssd};
use cosim::system::System;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Which truck.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Truck {
    Conventional,
    Hybrid,
}

impl Truck {
    /// The strategy the paper runs this truck with: conventional, or the rules for the hybrid.
    pub fn paper_strategy(self) -> Strategy {
        match self {
            Truck::Conventional => Strategy::Conventional,
            Truck::Hybrid => Strategy::RuleBased,
        }
    }

    /// The truck's name as the command line spells it.
    pub fn name(self) -> String {
        spelling(&self)
    }
}

/// A value's name as the command line spells it (clap's, the one list of spellings).
fn spelling(value: &impl clap::ValueEnum) -> String {
    value
        .to_possible_value()
        .map_or_else(String::new, |v| v.get_name().to_owned())
}

/// The value of `T` that `text` names, as the command line takes it (aliases included), or an
/// error listing the choices.
pub fn parse_choice<T: clap::ValueEnum>(what: &str, text: &str) -> Result<T, String> {
    T::from_str(text, false).map_err(|_| {
        let choices: Vec<String> = T::value_variants().iter().map(spelling).collect();
        format!("{what} \"{text}\": choose one of {}", choices.join(", "))
    })
}

/// The communication steps the truck is verified at [s]: the convergence study's range
/// (`hevesim convergence`; its audit closes within 0.5 % up to 40 ms).
pub const VERIFIED_STEPS: (f64, f64) = (0.0025, 0.04);

/// A warning when `step` [s] is outside [`VERIFIED_STEPS`].
pub fn unverified_step(step: f64) -> Option<String> {
    let (lo, hi) = VERIFIED_STEPS;
    (!(lo..=hi).contains(&step)).then(|| {
        format!(
            "a {step} s communication step is outside the {} to {} ms the truck is verified at (hevesim convergence): the run may fail or its audit may not close",
            1e3 * lo,
            1e3 * hi
        )
    })
}

/// Default communication step [s], from the convergence study in the README.
pub const DEFAULT_STEP: f64 = 0.01;

/// Which power management.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    Conventional,
    #[value(alias = "rule_based")]
    #[serde(alias = "rule-based")]
    RuleBased,
    /// Replays a dynamic-programming policy (controller.dp_policy_file).
    Dp,
    /// Adaptive ECMS: the split of least fuel + equivalence factor × electrical power, the
    /// factor adapted on the SOC error (beyond the paper).
    Ecms,
    /// Rules fitted to the DP's decisions (`hevesim learn`; beyond the paper).
    Learned,
}

impl Strategy {
    /// The strategy's name as the command line spells it.
    pub fn name(self) -> String {
        spelling(&self)
    }

    /// The controller FMU's `strategy` value.
    fn value(self) -> i32 {
        match self {
            Strategy::Conventional => 1,
            Strategy::RuleBased => 2,
            Strategy::Dp => 3,
            Strategy::Ecms => 4,
            Strategy::Learned => 5,
        }
    }
}

/// Diesel density [kg/L] and lower heating value [J/kg] of the ADVISOR map.
pub const FUEL_DENSITY: f64 = 0.843;
pub const FUEL_LHV: f64 = 43.0e6;
const LITRES_PER_GALLON: f64 = 3.785_411_784;
const METRES_PER_MILE: f64 = 1609.344;

/// US gallons of `fuel_kg` of diesel.
pub fn gallons(fuel_kg: f64) -> f64 {
    fuel_kg / FUEL_DENSITY / LITRES_PER_GALLON
}

/// Miles per US gallon of `fuel_kg` of diesel over `distance` [m].
pub fn mpg(distance: f64, fuel_kg: f64) -> f64 {
    distance / METRES_PER_MILE / gallons(fuel_kg)
}

const MPH: f64 = 0.44704;

/// The overrides of `overrides` that name a component `truck` has: a parameter set meant for
/// both trucks (a calibration, a sensitivity point) leaves the conventional truck's missing
/// motor and battery alone.
pub fn applicable(overrides: &[String], truck: Truck) -> Vec<String> {
    let ssd = system(truck, truck.paper_strategy(), "udds", 0.6);
    overrides
        .iter()
        .filter(|o| {
            let component = o.split_once('.').map_or(o.as_str(), |(c, _)| c);
            ssd.components.iter().any(|c| c.name == component)
        })
        .cloned()
        .collect()
}

/// The drive cycle `cycle` (a built-in name or a CSV path) as the controller FMU in
/// `fmu_dir` reads it, with the data files that FMU ships.
pub fn load_cycle(fmu_dir: &Path, cycle: &str) -> Result<fmu_controller::DriveCycle, RunError> {
    let resources = tempfile::tempdir().map_err(|e| RunError::Invalid(e.to_string()))?;
    crate::in_process::unpack_resources(&fmu_dir.join("controller.fmu"), resources.path())
        .map_err(RunError::Invalid)?;
    fmu_controller::DriveCycle::load(cycle, resources.path()).map_err(RunError::Invalid)
}

/// The truck as an SSD whose FMU sources are `<name>.fmu` in the FMU folder.
pub fn system(truck: Truck, strategy: Strategy, cycle: &str, soc_initial: f64) -> Ssd {
    use ParameterValue::*;
    let hybrid = truck == Truck::Hybrid;
    let ratio_set = Integer(if hybrid { 2 } else { 1 });
    // The controller's copies of these follow them (crate::linked); so does the engine's inertia.
    let c = |name: &str, parameters: Vec<(&str, ParameterValue)>| ComponentDef {
        name: name.into(),
        source: format!("{name}.fmu"),
        parameters: parameters
            .into_iter()
            .map(|(k, v)| (k.to_owned(), v))
            .collect(),
    };
    let mut components = vec![
        c(
            "controller",
            vec![
                ("strategy", Integer(strategy.value())),
                ("cycle", String(cycle.into())),
            ],
        ),
        c(
            "engine",
            if hybrid {
                vec![("cylinders", Integer(6))]
            } else {
                vec![]
            },
        ),
    ];
    if hybrid {
        components.push(c("motor", vec![]));
    }
    components.push(c(
        "driveline",
        if hybrid {
            vec![("ratio_set", ratio_set)]
        } else {
            vec![("motor_inertia", Real(0.0))]
        },
    ));
    components.push(c("vehicle", vec![]));
    if hybrid {
        components.push(c("battery", vec![("soc_initial", Real(soc_initial))]));
    }
    let wire = |from: &str, out: &str, to: &str, input: &str| ConnectionDef {
        start_element: from.into(),
        start_connector: out.into(),
        end_element: to.into(),
        end_connector: input.into(),
    };
    let mut connections = vec![
        wire(
            "controller",
            "engine_torque_demand",
            "engine",
            "torque_demand",
        ),
        wire("controller", "engine_on", "engine", "engine_on"),
        wire("controller", "gear_command", "driveline", "gear_command"),
        wire("controller", "brake_torque", "vehicle", "brake_torque"),
        wire("engine", "speed", "driveline", "engine_speed"),
        wire("engine", "speed", "controller", "engine_speed"),
        wire("engine", "max_torque", "controller", "engine_max_torque"),
        wire(
            "engine",
            "closed_throttle_torque",
            "controller",
            "engine_closed_throttle_torque",
        ),
        wire("driveline", "pump_torque", "engine", "load_torque"),
        wire(
            "driveline",
            "pump_torque_slope",
            "engine",
            "load_torque_slope",
        ),
        wire("driveline", "axle_torque", "vehicle", "axle_torque"),
        wire("driveline", "output_speed", "controller", "output_speed"),
        wire("driveline", "gear", "controller", "gear"),
        wire("vehicle", "wheel_speed", "driveline", "wheel_speed"),
        wire("vehicle", "speed", "controller", "vehicle_speed"),
        wire("vehicle", "distance", "controller", "vehicle_distance"),
        wire("controller", "road_grade", "vehicle", "grade"),
    ];
    if hybrid {
        connections.extend([
            wire(
                "controller",
                "motor_torque_request",
                "motor",
                "torque_request",
            ),
            wire("driveline", "motor_speed", "motor", "speed"),
            wire("driveline", "motor_speed", "controller", "motor_speed"),
            wire("motor", "torque", "driveline", "motor_torque"),
            wire("motor", "current", "battery", "current"),
            wire("motor", "max_torque", "controller", "motor_max_torque"),
            wire("motor", "min_torque", "controller", "motor_min_torque"),
            wire("battery", "terminal_voltage", "motor", "bus_voltage"),
            wire(
                "battery",
                "max_discharge_power",
                "motor",
                "max_discharge_power",
            ),
            wire("battery", "max_charge_power", "motor", "max_charge_power"),
            wire("battery", "soc", "controller", "soc"),
        ]);
    }
    let name = format!("hevesim_{}", if hybrid { "hybrid" } else { "conventional" });
    Ssd {
        name,
        system: "truck".into(),
        components,
        connections,
        default_experiment: None,
        default_step: None,
    }
}

/// [`system`] with `component.parameter=value` overrides applied and the linked parameters
/// ([`crate::linked`]) following the truck's settings and the overrides; with the warnings of
/// the linking (a controller copy set by hand to another value than the plant's).
pub fn assemble(
    truck: Truck,
    strategy: Strategy,
    cycle: &str,
    soc_initial: f64,
    overrides: &[String],
) -> Result<(Ssd, Vec<String>), String> {
    if truck == Truck::Conventional && strategy != Strategy::Conventional {
        return Err(format!(
            "the conventional truck has no motor or battery to manage: strategy {} needs the hybrid truck",
            strategy.name()
        ));
    }
    let mut ssd = system(truck, strategy, cycle, soc_initial);
    let overrides = crate::linked::expand(overrides)?;
    ssd.set_parameters(&overrides)?;
    let warnings = crate::linked::link(&mut ssd, &overrides)?;
    Ok((ssd, warnings))
}

/// The value of the Real parameter `name` (`component.parameter`) in `truck` assembled with
/// `overrides`: its binding there (the truck's own setting, an override, or what it follows),
/// else its FMU's start value in `fmu_dir`.
pub fn real_value(
    name: &str,
    truck: Truck,
    overrides: &[String],
    fmu_dir: &Path,
) -> Result<f64, String> {
    let (component, parameter) = name
        .split_once('.')
        .ok_or_else(|| format!("\"{name}\" is not component.parameter"))?;
    let (ssd, _) = assemble(truck, truck.paper_strategy(), "udds", 0.6, overrides)?;
    let def = ssd
        .components
        .iter()
        .find(|c| c.name == component)
        .ok_or_else(|| {
            format!(
                "the {} truck has no component \"{component}\"",
                truck.name()
            )
        })?;
    match def.parameters.iter().rev().find(|(n, _)| n == parameter) {
        Some((_, ParameterValue::Real(x))) => return Ok(*x),
        Some((_, ParameterValue::Integer(x))) => return Ok(f64::from(*x)),
        Some((_, other)) => return Err(format!("{name} is {}, not a number", other.describe())),
        None => {}
    }
    let md =
        cosim::importer::read_description(&fmu_dir.join(&def.source)).map_err(|e| e.to_string())?;
    md.model_variables
        .variables
        .iter()
        .find(|v| v.name == parameter)
        .ok_or_else(|| format!("{component} has no parameter \"{parameter}\""))?
        .real
        .as_ref()
        .and_then(|r| r.start)
        .ok_or_else(|| format!("{name} is not a Real parameter with a start value"))
}

/// The driveline's loss outputs, summed in the energy audit.
const DRIVELINE_LOSSES: [&str; 8] = [
    "driveline.converter_loss_power",
    "driveline.gear_loss_power",
    "driveline.churning_loss_power",
    "driveline.charging_pump_loss_power",
    "driveline.coupling_loss_power",
    "driveline.differential_loss_power",
    "driveline.axle_churning_loss_power",
    "driveline.damping_loss_power",
];

/// What a run reads of its units after every step for the summary's figures: required of
/// every unit (the contract, [`crate::contract`]).
pub const SUMMARY_READS: [&str; 17] = [
    "controller.cycle_speed",
    "controller.cycle_duration",
    "controller.tracking_saturated",
    "controller.engine_on",
    "vehicle.speed",
    "vehicle.distance",
    "driveline.gear",
    "engine.fuel_used",
    "engine.speed",
    "engine.brake_torque",
    "driveline.shift_time_total",
    "controller.dp_off_plan_stages",
    "driveline.shifts_timed_out",
    "driveline.shifts_dropped",
    "controller.route_climb",
    "controller.route_descent",
    "battery.soc",
];

/// The battery's mass [kg], which the truck's mass follows when the battery is another unit
/// ([`crate::linked::sprung_mass_with_pack`]); a unit without it leaves the paper pack's mass.
pub const PACK_MASS: &str = "battery.mass";

/// One term of the energy audit and the outputs it is made of.
pub struct AuditTerm {
    pub name: &'static str,
    pub outputs: &'static [&'static str],
}

/// The energy audit's terms: a unit that lacks an output leaves its term unknown, and the
/// audit then reports no residual (it would hide the unknown term).
pub const AUDIT_TERMS: &[AuditTerm] = &[
    AuditTerm {
        name: "starter work",
        outputs: &["engine.starter_work"],
    },
    AuditTerm {
        name: "battery energy",
        outputs: &["battery.chemical_power"],
    },
    AuditTerm {
        name: "engine losses",
        outputs: &["engine.brake_work"],
    },
    AuditTerm {
        name: "engine kinetic energy",
        outputs: &["engine.kinetic_energy"],
    },
    AuditTerm {
        name: "driveline losses",
        outputs: &DRIVELINE_LOSSES,
    },
    AuditTerm {
        name: "shift losses",
        outputs: &["driveline.shift_loss_energy"],
    },
    AuditTerm {
        name: "driveline stored energy",
        outputs: &["driveline.stored_energy"],
    },
    AuditTerm {
        name: "motor losses",
        outputs: &["motor.electrical_power", "motor.mechanical_power"],
    },
    AuditTerm {
        name: "battery losses",
        outputs: &["battery.loss_power", "battery.coulombic_loss_power"],
    },
    AuditTerm {
        name: "wheel work",
        outputs: &["vehicle.axle_power"],
    },
    AuditTerm {
        name: "aerodynamic drag",
        outputs: &["vehicle.aero_power"],
    },
    AuditTerm {
        name: "rolling resistance",
        outputs: &["vehicle.rolling_power"],
    },
    AuditTerm {
        name: "grade work",
        outputs: &["vehicle.grade_power"],
    },
    AuditTerm {
        name: "brakes",
        outputs: &["vehicle.brake_power"],
    },
    AuditTerm {
        name: "wheel losses",
        outputs: &[
            "vehicle.bearing_power",
            "vehicle.slip_power",
            "vehicle.heave_damping_power",
        ],
    },
    AuditTerm {
        name: "vehicle kinetic energy",
        outputs: &["vehicle.kinetic_energy"],
    },
];

/// Energy over a run [J], each term integrated from the FMUs' power outputs.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Audit {
    pub fuel_energy: f64,
    pub starter_work: f64,
    pub battery_energy_out: f64,
    pub engine_losses: f64,
    pub engine_kinetic_change: f64,
    pub driveline_losses: f64,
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
    pub shifts: u32,
    /// Shifts whose inertia phase timed out before the new gear synchronised, and shifts a
    /// neutral command dropped unfinished (both counted in `shifts` as well).
    pub shifts_timed_out: u32,
    pub shifts_dropped: u32,
    pub engine_starts: u32,
    /// Stages the DP replay decided from a SOC its plan had no decision for (0 for the other
    /// strategies).
    pub dp_off_plan_stages: u32,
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
    /// Whether the run passed its own checks (see [`crate::checks`]); `warnings` says why not.
    pub trusted: bool,
    pub warnings: Vec<String>,
    /// The units that are not the built-in ones (file and GUID); empty for the built-in truck.
    pub swapped: Vec<crate::swap::Swapped>,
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
    /// Time above 2400 rpm (the rated speed) and above 2700 rpm (the measured map's end) [s].
    pub engine_seconds_above_2400_rpm: f64,
    pub engine_seconds_above_2700_rpm: f64,
    /// Energy lost in the torque converter [J].
    pub converter_loss_energy: f64,
    /// Time spent shifting [s]; the clutches' slip energy is the audit's `shift_losses`.
    pub shift_seconds: f64,
}

/// The V8's rated speed and the end of its measured map (2400 and 2700 rpm) [rad/s].
const RATED_SPEED: f64 = 2400.0 * std::f64::consts::PI / 30.0;
const MAP_END_SPEED: f64 = 2700.0 * std::f64::consts::PI / 30.0;

/// How to run a truck over a cycle.
#[derive(Debug, Clone)]
pub struct RunSpec {
    pub truck: Truck,
    pub strategy: Strategy,
    pub cycle: String,
    pub soc_initial: f64,
    pub step: f64,
    pub fmu_dir: PathBuf,
    /// Results CSV and its output interval [s].
    pub output: Option<(PathBuf, f64)>,
    pub progress: bool,
    /// `component.parameter=value` overrides.
    pub overrides: Vec<String>,
    /// Run the models in process (no FMI boundary) instead of loading the FMUs.
    pub in_process: bool,
    /// The variables the results CSV records (`component.variable`); empty: the truck's usual
    /// set.
    pub record: Vec<String>,
}

impl RunSpec {
    /// `truck` over `cycle` with the paper's strategy, from SOC 0.6 at [`DEFAULT_STEP`], no
    /// results file, no progress bar, through the FMUs in `fmu_dir`; change fields for the rest.
    pub fn new(truck: Truck, cycle: &str, fmu_dir: &Path) -> RunSpec {
        RunSpec {
            truck,
            strategy: truck.paper_strategy(),
            cycle: cycle.into(),
            soc_initial: 0.6,
            step: DEFAULT_STEP,
            fmu_dir: fmu_dir.to_owned(),
            output: None,
            progress: false,
            overrides: Vec::new(),
            in_process: false,
            record: Vec::new(),
        }
    }
}

/// The variables recorded by default.
pub fn default_outputs(truck: Truck) -> Vec<String> {
    let mut v: Vec<&str> = vec![
        "controller.cycle_speed",
        "vehicle.speed",
        "vehicle.distance",
        "controller.pedal",
        "controller.brake_pedal",
        "controller.mode",
        "controller.gear_command",
        "driveline.gear",
        "engine.speed",
        "engine.brake_torque",
        "engine.fuel_rate",
        "engine.fuel_used",
        "driveline.axle_torque",
        "driveline.engine_power",
        "driveline.axle_power",
        "vehicle.brake_power",
    ];
    if truck == Truck::Hybrid {
        v.extend([
            "controller.engine_on",
            "controller.rule",
            "controller.power_request",
            "motor.torque",
            "motor.electrical_power",
            "battery.soc",
            "battery.terminal_voltage",
            "battery.current",
        ]);
    }
    v.into_iter().map(str::to_owned).collect()
}

/// The truck variables a run reads after every step, resolved to probes once: the summary's
/// reads by name from [`SUMMARY_READS`], the audit's from [`AUDIT_TERMS`] (absent where a unit
/// does not report them).
struct TruckProbes {
    cycle_speed: Probe,
    cycle_duration: Probe,
    route: [Probe; 2],
    saturated: Probe,
    engine_on: Probe,
    speed: Probe,
    distance: Probe,
    gear: Probe,
    fuel_used: Probe,
    shift_time: Probe,
    engine_speed: Probe,
    brake_torque: Probe,
    dp_off_plan: Probe,
    shifts_timed_out: Probe,
    shifts_dropped: Probe,
    brake_work: Option<Probe>,
    starter_work: Option<Probe>,
    shift_loss: Option<Probe>,
    /// Stored energies: engine kinetic, driveline kinetic + strain, vehicle kinetic [J].
    stored: [Option<Probe>; 3],
    driveline_losses: [Option<Probe>; 8],
    /// Wheel power in, aero, rolling, grade, brakes.
    vehicle: [Option<Probe>; 5],
    /// Bearing, slip and heave damping.
    vehicle_dissipation: [Option<Probe>; 3],
    hybrid: Option<HybridProbes>,
    /// The audit's terms no unit reports, each with the unit and the outputs it lacks.
    unknown_terms: Vec<String>,
}

/// The motor and battery variables of the hybrid.
struct HybridProbes {
    motor_electrical: Option<Probe>,
    motor_mechanical: Option<Probe>,
    chemical: Option<Probe>,
    losses: [Option<Probe>; 2],
    soc: Probe,
    /// The pack's terminals, for its net energy where it reports no chemical power.
    terminal_voltage: Probe,
    current: Probe,
}

impl TruckProbes {
    /// The probes of a truck with (`hybrid`) or without motor and battery, whose units in
    /// `fmu_dir` are named in messages as [`crate::swap::label`] names them.
    fn new(sim: &mut Simulation, hybrid: bool, fmu_dir: &Path) -> Result<TruckProbes, RunError> {
        let has =
            |name: &&&str| hybrid || !(name.starts_with("motor.") || name.starts_with("battery."));
        let mut summary = std::collections::HashMap::new();
        for name in SUMMARY_READS.iter().filter(has) {
            summary.insert(*name, sim.probe(name)?);
        }
        let mut audit = std::collections::HashMap::new();
        let mut unknown_terms = Vec::new();
        for term in AUDIT_TERMS {
            let mut missing: Vec<&str> = Vec::new();
            for name in term.outputs.iter().filter(has) {
                let probe = sim.probe(name).ok();
                if probe.is_none() {
                    missing.push(name);
                }
                audit.insert(*name, probe);
            }
            if let Some(first) = missing.first() {
                let component = first.split_once('.').map_or(*first, |(c, _)| c);
                let names: Vec<&str> = missing
                    .iter()
                    .map(|m| m.split_once('.').map_or(*m, |(_, v)| v))
                    .collect();
                unknown_terms.push(format!(
                    "{}: {} reports no {}",
                    term.name,
                    crate::swap::label(fmu_dir, component),
                    names.join(", ")
                ));
            }
        }
        let s = |name: &str| {
            summary.get(name).copied().ok_or_else(|| {
                RunError::Invalid(format!("{name} is not among the summary's reads"))
            })
        };
        let a = |name: &str| audit.get(name).copied().flatten();
        let hybrid = if hybrid {
            Some(HybridProbes {
                motor_electrical: a("motor.electrical_power"),
                motor_mechanical: a("motor.mechanical_power"),
                chemical: a("battery.chemical_power"),
                losses: [a("battery.loss_power"), a("battery.coulombic_loss_power")],
                soc: s("battery.soc")?,
                terminal_voltage: sim.probe("battery.terminal_voltage")?,
                current: sim.probe("battery.current")?,
            })
        } else {
            None
        };
        Ok(TruckProbes {
            cycle_speed: s("controller.cycle_speed")?,
            cycle_duration: s("controller.cycle_duration")?,
            saturated: s("controller.tracking_saturated")?,
            engine_on: s("controller.engine_on")?,
            speed: s("vehicle.speed")?,
            distance: s("vehicle.distance")?,
            gear: s("driveline.gear")?,
            fuel_used: s("engine.fuel_used")?,
            shift_time: s("driveline.shift_time_total")?,
            engine_speed: s("engine.speed")?,
            brake_torque: s("engine.brake_torque")?,
            dp_off_plan: s("controller.dp_off_plan_stages")?,
            shifts_timed_out: s("driveline.shifts_timed_out")?,
            shifts_dropped: s("driveline.shifts_dropped")?,
            route: [s("controller.route_climb")?, s("controller.route_descent")?],
            brake_work: a("engine.brake_work"),
            starter_work: a("engine.starter_work"),
            shift_loss: a("driveline.shift_loss_energy"),
            stored: [
                a("engine.kinetic_energy"),
                a("driveline.stored_energy"),
                a("vehicle.kinetic_energy"),
            ],
            driveline_losses: DRIVELINE_LOSSES.map(a),
            vehicle: [
                a("vehicle.axle_power"),
                a("vehicle.aero_power"),
                a("vehicle.rolling_power"),
                a("vehicle.grade_power"),
                a("vehicle.brake_power"),
            ],
            vehicle_dissipation: [
                a("vehicle.bearing_power"),
                a("vehicle.slip_power"),
                a("vehicle.heave_damping_power"),
            ],
            hybrid,
            unknown_terms,
        })
    }

    /// The powers the audit integrates, at the present communication point (0 for what no
    /// unit reports: [`Self::unknown_terms`] names those).
    fn flows(&self, sim: &Simulation) -> Flows {
        let v = |p: Option<Probe>| p.map_or(0.0, |p| sim.value(p));
        let (motor_losses, battery_chemical, battery_losses, battery_terminal) = match &self.hybrid
        {
            Some(h) => (
                v(h.motor_electrical) - v(h.motor_mechanical),
                v(h.chemical),
                h.losses.iter().map(|&p| v(p)).sum(),
                sim.value(h.terminal_voltage) * sim.value(h.current),
            ),
            None => (0.0, 0.0, 0.0, 0.0),
        };
        Flows {
            converter_loss: v(self.driveline_losses[0]),
            positive_brake_power: (sim.value(self.brake_torque) * sim.value(self.engine_speed))
                .max(0.0),
            driveline_losses: self.driveline_losses.iter().map(|&p| v(p)).sum(),
            motor_losses,
            battery_chemical,
            battery_losses,
            battery_terminal,
            wheel: v(self.vehicle[0]),
            aero: v(self.vehicle[1]),
            rolling: v(self.vehicle[2]),
            grade: v(self.vehicle[3]),
            brakes: v(self.vehicle[4]),
            wheel_losses: self.vehicle_dissipation.iter().map(|&p| v(p)).sum(),
            cycle_speed: sim.value(self.cycle_speed),
        }
    }

    fn stored(&self, sim: &Simulation) -> [f64; 3] {
        self.stored.map(|p| p.map_or(0.0, |p| sim.value(p)))
    }

    fn soc(&self, sim: &Simulation) -> f64 {
        self.hybrid.as_ref().map_or(f64::NAN, |h| sim.value(h.soc))
    }

    /// An energy the run reads once at its end [J], 0 where no unit reports it.
    fn energy(&self, sim: &Simulation, probe: Option<Probe>) -> f64 {
        probe.map_or(0.0, |p| sim.value(p))
    }
}

/// Powers at one communication point, or their integrals over a run [W or J].
#[derive(Debug, Clone, Copy, Default)]
struct Flows {
    converter_loss: f64,
    positive_brake_power: f64,
    driveline_losses: f64,
    motor_losses: f64,
    battery_chemical: f64,
    battery_losses: f64,
    /// Power at the pack's terminals, V·I, positive when discharging [W].
    battery_terminal: f64,
    wheel: f64,
    aero: f64,
    rolling: f64,
    grade: f64,
    brakes: f64,
    wheel_losses: f64,
    /// The cycle's speed, whose integral is the trace's distance [m/s].
    cycle_speed: f64,
}

impl Flows {
    /// Adds the trapezoid of `a` and `b` over `h` to every field.
    fn add_trapezoid(&mut self, a: &Flows, b: &Flows, h: f64) {
        let t = |x: f64, y: f64| 0.5 * h * (x + y);
        self.converter_loss += t(a.converter_loss, b.converter_loss);
        self.positive_brake_power += t(a.positive_brake_power, b.positive_brake_power);
        self.driveline_losses += t(a.driveline_losses, b.driveline_losses);
        self.motor_losses += t(a.motor_losses, b.motor_losses);
        self.battery_chemical += t(a.battery_chemical, b.battery_chemical);
        self.battery_losses += t(a.battery_losses, b.battery_losses);
        self.battery_terminal += t(a.battery_terminal, b.battery_terminal);
        self.wheel += t(a.wheel, b.wheel);
        self.aero += t(a.aero, b.aero);
        self.rolling += t(a.rolling, b.rolling);
        self.grade += t(a.grade, b.grade);
        self.brakes += t(a.brakes, b.brakes);
        self.wheel_losses += t(a.wheel_losses, b.wheel_losses);
        self.cycle_speed += t(a.cycle_speed, b.cycle_speed);
    }
}

/// Runs one truck over one cycle and summarizes it; a CSV, if asked for, is streamed as the
/// run goes and keeps every row up to a failure.
pub fn run(spec: &RunSpec) -> Result<Summary, RunError> {
    let wall = Instant::now();
    if let Some(w) = unverified_step(spec.step).filter(|_| spec.progress) {
        eprintln!("warning: {w}");
    }
    let (mut ssd, mut notes) = assemble(
        spec.truck,
        spec.strategy,
        &spec.cycle,
        spec.soc_initial,
        &spec.overrides,
    )
    .map_err(RunError::Invalid)?;
    crate::swap::fit(&mut ssd, &spec.fmu_dir, &spec.overrides).map_err(RunError::Invalid)?;
    // The cycle the controller runs: --cycle, unless an override named another.
    let cycle = ssd
        .components
        .iter()
        .find(|c| c.name == "controller")
        .and_then(|c| c.parameters.iter().find(|(n, _)| n == "cycle"))
        .map_or(spec.cycle.clone(), |(_, v)| match v {
            ParameterValue::String(s) => s.clone(),
            other => other.describe(),
        });
    if let Some((path, _)) = &spec.output {
        let same = |a: &Path, b: &Path| {
            a.canonicalize()
                .ok()
                .is_some_and(|a| Some(a) == b.canonicalize().ok())
        };
        if same(path, Path::new(&cycle)) {
            return Err(RunError::Invalid(format!(
                "the results CSV {} is the cycle file: writing it would destroy the cycle; name another",
                path.display()
            )));
        }
    }
    let scratch = tempfile::tempdir().map_err(|e| RunError::Invalid(e.to_string()))?;
    let system = if spec.in_process {
        crate::in_process::truck_system(&ssd, &spec.fmu_dir, scratch.path())
    } else {
        System::build(&ssd, &spec.fmu_dir, false)
    }
    .map_err(crate::linked::hint)?;
    let mut sim = Simulation::new(system, 0.0, spec.step)?;
    let p = TruckProbes::new(&mut sim, spec.truck == Truck::Hybrid, &spec.fmu_dir)?;
    let mut recorder = match &spec.output {
        Some((path, _)) => Some(Recorder::create(
            path,
            &mut sim,
            &if spec.record.is_empty() {
                default_outputs(spec.truck)
            } else {
                spec.record.clone()
            },
        )?),
        None => None,
    };
    sim.initialize(None)?;
    let steps = (sim.value(p.cycle_duration) / spec.step).round() as usize;
    let interval = spec
        .output
        .as_ref()
        .map_or(1, |(_, i)| ((i / spec.step).round() as usize).max(1));
    let mut bar = RunBar::new(
        spec.progress,
        steps as u64,
        &format!("{:?} {:?} {}", spec.truck, spec.strategy, cycle),
    );

    let start = p.stored(&sim);
    let soc_start = p.soc(&sim);
    let mut integral = Flows::default();
    let mut previous = p.flows(&sim);
    let (mut max_err, mut max_tracked, mut sq_err) = (0.0f64, 0.0f64, 0.0);
    let mut shortfall: Option<Shortfall> = None;
    let mut saturated_time = 0.0;
    let (mut shifts, mut starts) = (0u32, 0u32);
    let mut gear = sim.value(p.gear);
    let mut engine_on = sim.value(p.engine_on);
    let mut launch_time = None;
    let (mut above_2400, mut above_2700) = (0.0, 0.0);
    if let Some(r) = recorder.as_mut() {
        r.record(&sim)?;
    }
    let launch = fmu_controller::Launch::builtin(&cycle);
    for k in 1..=steps {
        let stepped = sim.advance().and_then(|progress| match progress {
            Progress::Stepped => Ok(()),
            Progress::Ended { component, time } => Err(RunError::Invalid(format!(
                "{component} ended the simulation at t = {time} s, before the cycle's end"
            ))),
        });
        if let Err(e) = stepped {
            return Err(match recorder.as_mut() {
                Some(r) => r.stopped(sim.time, e),
                None => e,
            });
        }
        let now = p.flows(&sim);
        integral.add_trapezoid(&previous, &now, spec.step);
        previous = now;
        let err = (now.cycle_speed - sim.value(p.speed)).abs();
        max_err = max_err.max(err);
        if sim.value(p.saturated) == 0.0 {
            max_tracked = max_tracked.max(err);
        } else if launch.is_none() {
            // A launch asks full pedal by design: nothing falls short of it.
            saturated_time += spec.step;
            if shortfall.is_none_or(|f| err > f.mph * MPH) {
                shortfall = Some(Shortfall {
                    mph: err / MPH,
                    time_s: sim.time,
                    cycle_speed_mph: now.cycle_speed / MPH,
                    full_pedal_seconds: 0.0,
                });
            }
        }
        sq_err += err * err * spec.step;
        let g = sim.value(p.gear);
        if g != gear && g != 0.0 {
            shifts += 1;
        }
        if g != 0.0 {
            gear = g;
        }
        let on = sim.value(p.engine_on);
        if on > engine_on {
            starts += 1;
        }
        engine_on = on;
        let engine_speed = sim.value(p.engine_speed);
        if engine_speed > RATED_SPEED {
            above_2400 += spec.step;
        }
        if engine_speed > MAP_END_SPEED {
            above_2700 += spec.step;
        }
        if let Some(l) = launch.filter(|_| launch_time.is_none()) {
            if sim.time > l.start && sim.value(p.speed) >= l.target {
                launch_time = Some(sim.time - l.start);
            }
        }
        if let Some(r) = recorder.as_mut() {
            if k.is_multiple_of(interval) {
                r.record(&sim)?;
            }
        }
        bar.tick(k as u64);
    }
    bar.finish();
    if let Some(r) = recorder.as_mut() {
        r.flush()?;
    }
    let end = p.stored(&sim);
    let fuel_kg = sim.value(p.fuel_used);
    let fuel_gal = gallons(fuel_kg);
    let miles = sim.value(p.distance) / METRES_PER_MILE;
    let i = &integral;
    let mut audit = Audit {
        fuel_energy: fuel_kg * FUEL_LHV,
        starter_work: p.energy(&sim, p.starter_work),
        battery_energy_out: i.battery_chemical,
        engine_losses: fuel_kg * FUEL_LHV - p.energy(&sim, p.brake_work),
        engine_kinetic_change: end[0] - start[0],
        driveline_losses: i.driveline_losses,
        shift_losses: p.energy(&sim, p.shift_loss),
        driveline_stored_change: end[1] - start[1],
        motor_losses: i.motor_losses,
        battery_losses: i.battery_losses,
        wheel_work: i.wheel,
        aero: i.aero,
        rolling: i.rolling,
        grade: i.grade,
        brakes: i.brakes,
        wheel_losses: i.wheel_losses,
        vehicle_kinetic_change: end[2] - start[2],
        residual_fraction: None,
        unknown_terms: p.unknown_terms.clone(),
    };
    let a = &audit;
    let into = a.fuel_energy + a.starter_work + a.battery_energy_out;
    let out = a.engine_losses
        + a.engine_kinetic_change
        + a.driveline_losses
        + a.shift_losses
        + a.driveline_stored_change
        + a.motor_losses
        + a.battery_losses
        + a.aero
        + a.rolling
        + a.grade
        + a.brakes
        + a.wheel_losses
        + a.vehicle_kinetic_change;
    if audit.unknown_terms.is_empty() {
        audit.residual_fraction = Some((into - out) / a.fuel_energy.max(1.0));
    }
    // NEC as the pack integrates it; from its terminals (J2711's form) if it reports no
    // chemical power.
    let chemical_known = p.hybrid.as_ref().is_none_or(|h| h.chemical.is_some());
    let net_battery_energy = if chemical_known {
        -audit.battery_energy_out
    } else {
        notes.push(format!(
            "the net battery energy is the pack's terminal energy (J2711's form, which includes the pack's losses): {} reports no chemical_power",
            crate::swap::label(&spec.fmu_dir, "battery")
        ));
        -integral.battery_terminal
    };
    let t = sim.time;
    Ok(Summary {
        truck: spec.truck,
        strategy: spec.strategy,
        cycle,
        step: spec.step,
        duration: t,
        fuel_kg,
        fuel_gal,
        miles,
        cycle_miles: integral.cycle_speed / METRES_PER_MILE,
        climb_m: sim.value(p.route[0]),
        descent_m: sim.value(p.route[1]),
        mpg: miles / fuel_gal,
        max_speed_error_mph: max_err / MPH,
        max_tracked_error_mph: max_tracked / MPH,
        shortfall: shortfall.map(|f| Shortfall {
            full_pedal_seconds: saturated_time,
            ..f
        }),
        rms_speed_error_mph: (sq_err / t).sqrt() / MPH,
        soc_start,
        soc_end: p.soc(&sim),
        shifts,
        engine_starts: starts,
        dp_off_plan_stages: sim.value(p.dp_off_plan) as u32,
        shifts_timed_out: sim.value(p.shifts_timed_out) as u32,
        shifts_dropped: sim.value(p.shifts_dropped) as u32,
        wall_seconds: wall.elapsed().as_secs_f64(),
        operation: Operation {
            engine_bsfc_g_per_kwh: fuel_kg * 1e3
                / (integral.positive_brake_power / 3.6e6).max(1e-9),
            engine_seconds_above_2400_rpm: above_2400,
            engine_seconds_above_2700_rpm: above_2700,
            converter_loss_energy: integral.converter_loss,
            shift_seconds: sim.value(p.shift_time),
        },
        net_battery_energy,
        audit,
        launch_time,
        charge_balance: None,
        swapped: crate::swap::swapped(&spec.fmu_dir),
        trusted: true,
        // A copy set by hand, or a step beyond the verified ones, is a user's choice: said, but
        // not a failed check (the checks themselves judge the run).
        warnings: {
            notes.extend(unverified_step(spec.step));
            notes
        },
    }
    .checked())
}

/// A progress bar that appears only for runs longer than a second.
struct RunBar {
    bar: Option<indicatif::ProgressBar>,
    started: Instant,
    total: u64,
    label: String,
    enabled: bool,
}

impl RunBar {
    fn new(enabled: bool, total: u64, label: &str) -> RunBar {
        RunBar {
            bar: None,
            started: Instant::now(),
            total,
            label: label.into(),
            enabled,
        }
    }

    fn tick(&mut self, k: u64) {
        if !self.enabled || !k.is_multiple_of(1000) {
            return;
        }
        match &self.bar {
            Some(b) => b.set_position(k),
            None if self.started.elapsed().as_secs_f64() > 1.0 => {
                let style = indicatif::ProgressStyle::with_template(
                    "{msg} [{bar:40}] {percent}% eta {eta}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
                let b = indicatif::ProgressBar::new(self.total)
                    .with_message(self.label.clone())
                    .with_style(style);
                b.set_position(k);
                self.bar = Some(b);
            }
            None => {}
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// The FMU folder: `--fmu-dir`, else `$HEVESIM_FMU_DIR`, else the FMUs this binary carries
/// (unpacked once into the cache folder), else `target/fmu`; it must hold the FMUs.
pub fn fmu_dir(given: Option<&Path>) -> Result<PathBuf, RunError> {
    let (dir, from) = match (given, std::env::var_os("HEVESIM_FMU_DIR")) {
        (Some(d), _) => (d.to_owned(), "--fmu-dir"),
        (None, Some(d)) => (PathBuf::from(d), "$HEVESIM_FMU_DIR"),
        (None, None) => match crate::embedded::dir() {
            Some(d) => (
                d.map_err(RunError::Invalid)?,
                "the FMUs this hevesim carries",
            ),
            None => (PathBuf::from("target/fmu"), "the default target/fmu"),
        },
    };
    if !dir.join("engine.fmu").is_file() {
        return Err(RunError::Invalid(format!(
            "no FMUs in {} ({from}): give the folder that holds engine.fmu and the other five with --fmu-dir or $HEVESIM_FMU_DIR, or build them with `cargo xtask fmus` in the repository{}",
            dir.display(),
            if crate::embedded::available() {
                ""
            } else {
                " (this hevesim was built without them; `cargo xtask fmus && cargo install --path master` makes one that carries them)"
            }
        )));
    }
    Ok(dir)
}
