//! One run of a truck over a cycle: what to run ([`RunSpec`]), the run itself with its summary
//! and energy audit ([`run`]), the checks a run makes of itself, the J2711 charge balance, and
//! the six models run in process.
//!
//! May use: [`crate::truck`] and [`crate::units`]; the DP, the studies and the reports are
//! built on it.

pub mod charge_balance;
pub mod checks;
pub mod in_process;
pub mod ledger;
mod probes;
mod progress;
pub mod reference;
mod stage_log;
mod summary;
mod tracking;

pub use stage_log::Stage;
pub use summary::{Audit, DrivelineTerms, Operation, Shortfall, Summary};

use crate::truck::{assemble, Strategy, Truck};
use crate::units::{gallons, FUEL_LHV, METRES_PER_MILE, MPH, RPM};
use cosim::record::Recorder;
use cosim::simulate::{Progress, RunError, Simulation};
use cosim::ssp::{ParameterValue, Ssd};
use cosim::system::System;
use probes::{Flows, TruckProbes};
use progress::RunBar;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tracking::Tracking;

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

/// The start SOC of every raw run and of the DP's plan (paper) [1].
pub const SOC0: f64 = 0.6;

/// Default communication step [s], from the convergence study in the README.
pub const DEFAULT_STEP: f64 = 0.01;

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
    /// Cut the run into stages of this length [s] ([`Summary::stages`]): the fidelity check's
    /// view of the truck beside the DP's stages.
    pub stage_log: Option<f64>,
}

impl RunSpec {
    /// `truck` over `cycle` with the paper's strategy, from [`SOC0`] at [`DEFAULT_STEP`], no
    /// results file, no progress bar, through the FMUs in `fmu_dir`; change fields for the rest.
    pub fn new(truck: Truck, cycle: &str, fmu_dir: &Path) -> RunSpec {
        RunSpec {
            truck,
            strategy: truck.paper_strategy(),
            cycle: cycle.into(),
            soc_initial: SOC0,
            step: DEFAULT_STEP,
            fmu_dir: fmu_dir.to_owned(),
            output: None,
            progress: false,
            overrides: Vec::new(),
            in_process: false,
            record: Vec::new(),
            stage_log: None,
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

/// A truck assembled, built (through its FMUs or in process), probed and initialized: what a
/// run steps, and what the DP's rollout steps stage by stage.
pub struct Started {
    pub sim: Simulation,
    probes: TruckProbes,
    /// The notes of the truck's linking, and the cycle its controller runs.
    pub notes: Vec<String>,
    pub cycle: String,
    /// The results CSV, when the spec asks for one (created before the initialization, which
    /// it records).
    pub recorder: Option<Recorder>,
    /// Where the in-process units unpacked their resources, kept while they run.
    _scratch: tempfile::TempDir,
}

impl Started {
    /// Fuel the engine has burnt [kg], the pack's SOC [1], the starter's work [J] (0 where no
    /// unit reports it).
    pub fn fuel_used(&self) -> f64 {
        self.sim.value(self.probes.fuel_used)
    }

    /// The pack's SOC [1] (NaN without a pack).
    pub fn soc(&self) -> f64 {
        self.probes.soc(&self.sim)
    }

    /// The starter's work so far [J] (0 where no unit reports it).
    pub fn starter_work(&self) -> f64 {
        self.probes.energy(&self.sim, self.probes.starter_work)
    }

    /// How far the truck is below the cycle's speed [m/s] (negative ahead of it), and the
    /// cycle's speed [m/s].
    pub fn speed_behind(&self) -> (f64, f64) {
        let cycle = self.sim.value(self.probes.cycle_speed);
        (cycle - self.sim.value(self.probes.speed), cycle)
    }

    /// Sets input `component.variable` of the truck to `value`, by name: an input no
    /// connection feeds keeps it until set again.
    pub fn set_input(
        &mut self,
        name: &str,
        value: &cosim::importer::Value,
    ) -> Result<(), RunError> {
        let (component, variable) = name
            .split_once('.')
            .ok_or_else(|| RunError::Invalid(format!("\"{name}\" is not component.variable")))?;
        let k =
            self.sim.system.component(component).ok_or_else(|| {
                RunError::Invalid(format!("the truck has no component {component}"))
            })?;
        let unit = &mut self.sim.system.components[k].instance;
        let (v, _) = cosim::system::variable(unit.description(), variable)
            .ok_or_else(|| RunError::Invalid(format!("{component} has no variable {variable}")))?;
        let vr = v.value_reference;
        Ok(unit.set(vr, value)?)
    }
}

/// Assembles, builds and initializes the truck `spec` describes.
pub fn start(spec: &RunSpec) -> Result<Started, RunError> {
    let (ssd, notes, cycle) = prepare(spec)?;
    let scratch = tempfile::tempdir().map_err(|e| RunError::Invalid(e.to_string()))?;
    let system = if spec.in_process {
        in_process::truck_system(&ssd, &spec.fmu_dir, scratch.path())
    } else {
        System::build(&ssd, &spec.fmu_dir, false)
    }
    .map_err(crate::truck::linked::hint)?;
    let mut sim = Simulation::new(system, 0.0, spec.step)?;
    let probes = TruckProbes::new(&mut sim, spec.truck == Truck::Hybrid, &spec.fmu_dir)?;
    let recorder = recorder(spec, &mut sim)?;
    sim.initialize(None)?;
    Ok(Started {
        sim,
        probes,
        notes,
        cycle,
        recorder,
        _scratch: scratch,
    })
}

/// Runs one truck over one cycle and summarizes it; a CSV, if asked for, is streamed as the
/// run goes and keeps every row up to a failure.
pub fn run(spec: &RunSpec) -> Result<Summary, RunError> {
    let wall = Instant::now();
    let Started {
        mut sim,
        probes: p,
        mut notes,
        cycle,
        mut recorder,
        _scratch,
    } = start(spec)?;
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
    let mut tracking = Tracking::new(&sim, &p, fmu_controller::Launch::builtin(&cycle));
    let mut stage_log = spec
        .stage_log
        .map(|length| stage_log::StageLog::new(length, &sim, &p));
    if let Some(r) = recorder.as_mut() {
        r.record(&sim)?;
    }
    for k in 1..=steps {
        step_within_cycle(&mut sim, recorder.as_mut())?;
        let now = p.flows(&sim);
        integral.add_trapezoid(&previous, &now, spec.step);
        previous = now;
        tracking.observe(&sim, &p, now.cycle_speed, spec.step);
        if let Some(log) = stage_log.as_mut() {
            log.observe(&sim, &p, spec.step);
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
    let fuel_kg = sim.value(p.fuel_used);
    let audit = audit(&sim, &p, &integral, start, fuel_kg);
    let net_battery_energy = net_battery_energy(&p, &audit, &integral, spec, &mut notes);
    let t = sim.time;
    let fuel_gal = gallons(fuel_kg);
    let miles = sim.value(p.distance) / METRES_PER_MILE;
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
        max_speed_error_mph: tracking.max_err / MPH,
        max_tracked_error_mph: tracking.max_tracked / MPH,
        shortfall: tracking.shortfall(),
        rms_speed_error_mph: (tracking.sq_err / t).sqrt() / MPH,
        soc_start,
        soc_end: p.soc(&sim),
        shifts: tracking.shifts,
        engine_starts: tracking.starts,
        dp_off_plan_stages: sim.value(p.dp_off_plan) as u32,
        dp_plan_stages: sim.value(p.dp_plan) as u32,
        dp_parted_at: u32::try_from(sim.value(p.dp_parted_at) as i64).ok(),
        shifts_timed_out: sim.value(p.shifts_timed_out) as u32,
        shifts_dropped: sim.value(p.shifts_dropped) as u32,
        engagements: tracking.engagements,
        wall_seconds: wall.elapsed().as_secs_f64(),
        operation: Operation {
            engine_bsfc_g_per_kwh: fuel_kg * 1e3
                / (integral.positive_brake_power / 3.6e6).max(1e-9),
            engine_governed_speed_rpm: tracking.engine_limits[0].map(|(w, _)| w / RPM),
            engine_seconds_above_governed_speed: tracking.engine_limits[0].map(|(_, t)| t),
            engine_high_idle_rpm: tracking.engine_limits[1].map(|(w, _)| w / RPM),
            engine_seconds_above_high_idle: tracking.engine_limits[1].map(|(_, t)| t),
            converter_loss_energy: integral.converter_loss,
            shift_seconds: sim.value(p.shift_time),
            engine_on_seconds: tracking.engine_on_time,
            gear_seconds: tracking.gear_time,
        },
        net_battery_energy,
        audit,
        launch_time: tracking.launch_time,
        charge_balance: None,
        stages: stage_log.map_or_else(Vec::new, stage_log::StageLog::stages),
        fallbacks: p
            .fallbacks
            .iter()
            .map(|&(name, probe)| (name.to_owned(), sim.value(probe) as u32))
            .collect(),
        swapped: crate::truck::swap::swapped(&spec.fmu_dir).map_err(RunError::Invalid)?,
        trusted: true,
        trusted_but_for_the_plan: true,
        // A copy set by hand, or a step beyond the verified ones, is a user's choice: said, but
        // not a failed check (the checks themselves judge the run).
        warnings: {
            notes.extend(unverified_step(spec.step));
            notes
        },
    }
    .checked())
}

/// One communication step of a run that must last its cycle: a unit ending the simulation
/// early is an error, and any error keeps the results CSV's rows so far.
pub fn step_within_cycle(
    sim: &mut Simulation,
    recorder: Option<&mut Recorder>,
) -> Result<(), RunError> {
    let stepped = sim.advance().and_then(|progress| match progress {
        Progress::Stepped => Ok(()),
        Progress::Ended { component, time } => Err(RunError::Invalid(format!(
            "{component} ended the simulation at t = {time} s, before the cycle's end"
        ))),
    });
    stepped.map_err(|e| match recorder {
        Some(r) => r.stopped(sim.time, e),
        None => e,
    })
}

/// The results CSV `spec` asks for, recording its variables (the truck's usual set if it names
/// none) from `sim`.
fn recorder(spec: &RunSpec, sim: &mut Simulation) -> Result<Option<Recorder>, RunError> {
    let Some((path, _)) = &spec.output else {
        return Ok(None);
    };
    let record = if spec.record.is_empty() {
        default_outputs(spec.truck)
    } else {
        spec.record.clone()
    };
    Ok(Some(Recorder::create(path, sim, &record)?))
}

/// The pack's net energy change over the run [J]: as the pack integrates it, or from its
/// terminals (J2711's form) if it reports no chemical power, which a note then says.
fn net_battery_energy(
    p: &TruckProbes,
    audit: &Audit,
    integral: &Flows,
    spec: &RunSpec,
    notes: &mut Vec<String>,
) -> f64 {
    if p.hybrid.as_ref().is_none_or(|h| h.chemical.is_some()) {
        -audit.battery_energy_out
    } else {
        notes.push(format!(
            "the net battery energy is the pack's terminal energy (J2711's form, which includes the pack's losses): {} reports no chemical_power",
            crate::truck::swap::label(&spec.fmu_dir, "battery")
        ));
        -integral.battery_terminal
    }
}

/// The truck `spec` runs, fitted to its units, with the notes of its linking and the cycle
/// its controller runs (`spec.cycle`, unless an override named another); refused if the
/// results CSV would overwrite that cycle.
fn prepare(spec: &RunSpec) -> Result<(Ssd, Vec<String>, String), RunError> {
    let overrides =
        crate::truck::swap::fitted_overrides(spec.truck, &spec.fmu_dir, &spec.overrides)
            .map_err(RunError::Invalid)?;
    let (mut ssd, notes) = assemble(
        spec.truck,
        spec.strategy,
        &spec.cycle,
        spec.soc_initial,
        &overrides,
    )
    .map_err(RunError::Invalid)?;
    crate::truck::swap::fit(&mut ssd, &spec.fmu_dir).map_err(RunError::Invalid)?;
    policy_of_this_truck(&ssd, &spec.fmu_dir, &overrides)?;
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
    Ok((ssd, notes, cycle))
}

/// Refuses a DP policy `ssd`'s controller replays that was solved for another truck than the
/// one `ssd` is (the units of `fmu_dir` with `overrides`), naming what differs; the
/// controller itself refuses one of another cycle.
fn policy_of_this_truck(ssd: &Ssd, fmu_dir: &Path, overrides: &[String]) -> Result<(), RunError> {
    let file = ssd
        .components
        .iter()
        .find(|c| c.name == "controller")
        .and_then(|c| c.parameters.iter().find(|(n, _)| n == "dp_policy_file"))
        .and_then(|(_, v)| match v {
            ParameterValue::String(s) if !s.is_empty() => Some(PathBuf::from(s)),
            _ => None,
        });
    let Some(file) = file else {
        return Ok(());
    };
    let planned = fmu_controller::DpPolicy::read_provenance(&file).map_err(RunError::Invalid)?;
    let driven = crate::truck::identity::identity(fmu_dir, overrides).map_err(RunError::Invalid)?;
    match crate::truck::identity::differences(&planned.truck, &driven) {
        None => Ok(()),
        Some(why) => Err(RunError::Invalid(format!(
            "dp_policy_file {} was solved for another truck: {why}; solve it again for this one (`hevesim dp` with the same --set, --params and units), or replay it on its own",
            file.display()
        ))),
    }
}

/// The energy audit of a run that ended in `sim`: the integrals of the power flows, the
/// energies read at the end, the stored energies against `start`, and the residual (none when
/// a term is unknown).
fn audit(
    sim: &Simulation,
    p: &TruckProbes,
    integral: &Flows,
    start: [f64; 3],
    fuel_kg: f64,
) -> Audit {
    let end = p.stored(sim);
    let i = integral;
    let mut audit = Audit {
        fuel_energy: fuel_kg * FUEL_LHV,
        starter_work: p.energy(sim, p.starter_work),
        battery_energy_out: i.battery_chemical,
        engine_losses: fuel_kg * FUEL_LHV - p.energy(sim, p.brake_work),
        engine_kinetic_change: end[0] - start[0],
        driveline_losses: i.driveline_losses,
        driveline_terms: summary::DrivelineTerms::from_integrals(i.driveline),
        shift_losses: p.energy(sim, p.shift_loss),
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
    audit
}
