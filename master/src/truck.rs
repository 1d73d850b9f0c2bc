//! The paper's two trucks as six-FMU systems, their cycle runs, summaries and energy audits.
//!
//! Conventional: 7.3 L V8, conventional ratios, no motor or battery. Hybrid: the V8 with 6 of 8
//! cylinders (5.475 L), hybrid ratios, the 49 kW motor and the lead-acid pack. Both share the
//! vehicle, the driver and the shift schedule (paper).

use crate::simulate::{Probe, Recorder, RunError, Simulation};
use crate::ssp::{ComponentDef, ConnectionDef, ParameterValue, Ssd};
use crate::system::System;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Which truck.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Truck {
    Conventional,
    Hybrid,
}

/// Which power management.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    Conventional,
    RuleBased,
    /// Replays a dynamic-programming policy (controller.dp_policy_file).
    Dp,
}

impl Strategy {
    fn item(self) -> &'static str {
        match self {
            Strategy::Conventional => "conventional",
            Strategy::RuleBased => "rule_based",
            Strategy::Dp => "dp_policy",
        }
    }
}

/// Diesel density [kg/L] and lower heating value [J/kg] of the ADVISOR map.
pub const FUEL_DENSITY: f64 = 0.843;
pub const FUEL_LHV: f64 = 43.0e6;
const LITRES_PER_GALLON: f64 = 3.785_411_784;
const METRES_PER_MILE: f64 = 1609.344;
const MPH: f64 = 0.44704;

/// The truck as an SSD whose FMU sources are `<name>.fmu` in the FMU folder.
pub fn system(truck: Truck, strategy: Strategy, cycle: &str, soc_initial: f64) -> Ssd {
    use ParameterValue::*;
    let hybrid = truck == Truck::Hybrid;
    let ratio_set = Enumeration(if hybrid { "hybrid" } else { "conventional" }.into());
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
                ("strategy", Enumeration(strategy.item().into())),
                ("cycle", String(cycle.into())),
                ("ratio_set", ratio_set.clone()),
            ],
        ),
        c(
            "engine",
            if hybrid {
                // 6 of 8 cylinders; the engine's part of the inertia scales with them, the pump's not.
                vec![
                    ("cylinders", Integer(6)),
                    ("inertia", Real(0.75 * 1.70 + 0.109)),
                ]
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
        wire("driveline", "axle_torque", "vehicle", "axle_torque"),
        wire("driveline", "output_speed", "controller", "output_speed"),
        wire("driveline", "gear", "controller", "gear"),
        wire("vehicle", "wheel_speed", "driveline", "wheel_speed"),
        wire("vehicle", "speed", "controller", "vehicle_speed"),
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
    }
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
    /// In minus out, as a fraction of the fuel energy.
    pub residual_fraction: f64,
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
    pub mpg: f64,
    pub max_speed_error_mph: f64,
    /// Largest error while full pedal was enough to follow the cycle.
    pub max_tracked_error_mph: f64,
    pub rms_speed_error_mph: f64,
    pub soc_start: f64,
    pub soc_end: f64,
    pub shifts: u32,
    pub engine_starts: u32,
    pub wall_seconds: f64,
    pub audit: Audit,
    /// Time from full pedal to the launch's target speed [s], for launch cycles.
    pub launch_time: Option<f64>,
}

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

struct Probes {
    names: Vec<&'static str>,
    probes: Vec<Probe>,
}

impl Probes {
    fn new(sim: &mut Simulation, names: &[&'static str]) -> Result<Probes, RunError> {
        Ok(Probes {
            names: names.to_vec(),
            probes: names
                .iter()
                .map(|n| sim.probe(n))
                .collect::<Result<_, _>>()?,
        })
    }

    fn get(&self, sim: &Simulation, name: &str) -> f64 {
        let k = self
            .names
            .iter()
            .position(|n| *n == name)
            .expect("probe declared");
        sim.value(self.probes[k])
    }
}

/// Runs one truck over one cycle and summarizes it; a CSV, if asked for, is streamed as the
/// run goes and keeps every row up to a failure.
pub fn run(spec: &RunSpec) -> Result<Summary, RunError> {
    let wall = Instant::now();
    let mut ssd = system(spec.truck, spec.strategy, &spec.cycle, spec.soc_initial);
    ssd.set_parameters(&spec.overrides)
        .map_err(RunError::Invalid)?;
    let system = System::build(&ssd, &spec.fmu_dir, false)?;
    let mut sim = Simulation::new(system, 0.0, spec.step)?;
    let hybrid = spec.truck == Truck::Hybrid;
    let mut names = vec![
        "controller.cycle_speed",
        "controller.cycle_duration",
        "controller.tracking_saturated",
        "controller.engine_on",
        "vehicle.speed",
        "vehicle.distance",
        "vehicle.axle_power",
        "vehicle.aero_power",
        "vehicle.rolling_power",
        "vehicle.grade_power",
        "vehicle.brake_power",
        "vehicle.bearing_power",
        "vehicle.slip_power",
        "vehicle.heave_damping_power",
        "vehicle.kinetic_energy",
        "engine.fuel_used",
        "engine.brake_work",
        "engine.starter_work",
        "engine.kinetic_energy",
        "driveline.engine_power",
        "driveline.motor_power",
        "driveline.axle_power",
        "driveline.shift_loss_energy",
        "driveline.stored_energy",
        "driveline.gear",
    ];
    names.extend(DRIVELINE_LOSSES);
    if hybrid {
        names.extend([
            "motor.electrical_power",
            "motor.mechanical_power",
            "battery.chemical_power",
            "battery.loss_power",
            "battery.coulombic_loss_power",
            "battery.soc",
        ]);
    }
    let p = Probes::new(&mut sim, &names)?;
    let mut recorder = match &spec.output {
        Some((path, _)) => Some(Recorder::create(
            path,
            &mut sim,
            &default_outputs(spec.truck),
        )?),
        None => None,
    };
    sim.initialize(None)?;
    let duration = p.get(&sim, "controller.cycle_duration");
    let steps = (duration / spec.step).round() as usize;
    let interval = spec
        .output
        .as_ref()
        .map_or(1, |(_, i)| ((i / spec.step).round() as usize).max(1));
    let mut bar = Progress::new(
        spec.progress,
        steps as u64,
        &format!("{:?} {:?} {}", spec.truck, spec.strategy, spec.cycle),
    );

    let powers = |sim: &Simulation| -> [f64; 12] {
        let g = |n| p.get(sim, n);
        let (motor_e, motor_m, batt_chem, batt_l) = if hybrid {
            (
                g("motor.electrical_power"),
                g("motor.mechanical_power"),
                g("battery.chemical_power"),
                g("battery.loss_power") + g("battery.coulombic_loss_power"),
            )
        } else {
            (0.0, 0.0, 0.0, 0.0)
        };
        [
            DRIVELINE_LOSSES.iter().map(|n| g(n)).sum(),
            motor_e - motor_m,
            batt_chem,
            batt_l,
            g("vehicle.axle_power"),
            g("vehicle.aero_power"),
            g("vehicle.rolling_power"),
            g("vehicle.grade_power"),
            g("vehicle.brake_power"),
            g("vehicle.bearing_power") + g("vehicle.slip_power") + g("vehicle.heave_damping_power"),
            (g("controller.cycle_speed") - g("vehicle.speed")).abs(),
            g("controller.cycle_speed"),
        ]
    };
    let start_values = |sim: &Simulation| {
        [
            p.get(sim, "engine.kinetic_energy"),
            p.get(sim, "driveline.stored_energy"),
            p.get(sim, "vehicle.kinetic_energy"),
        ]
    };
    let start = start_values(&sim);
    let soc_start = if hybrid {
        p.get(&sim, "battery.soc")
    } else {
        f64::NAN
    };
    let mut integral = [0.0; 12];
    let mut previous = powers(&sim);
    let (mut max_err, mut max_tracked, mut sq_err) = (0.0f64, 0.0f64, 0.0);
    let (mut shifts, mut starts) = (0u32, 0u32);
    let mut gear = p.get(&sim, "driveline.gear");
    let mut engine_on = p.get(&sim, "controller.engine_on");
    let mut launch_time = None;
    if let Some(r) = recorder.as_mut() {
        r.record(&sim)?;
    }
    let launch = spec.cycle.starts_with("accel");
    let (launch_start, launch_target) = match spec.cycle.as_str() {
        "accel_0_60" => (2.0, 60.0 * MPH),
        "accel_30_50" => (40.0, 50.0 * MPH),
        _ => (0.0, f64::INFINITY),
    };
    for k in 1..=steps {
        let failed = sim.advance();
        if let Err(e) = failed {
            if let Some(r) = recorder.as_mut() {
                r.flush()?;
            }
            return Err(e.into());
        }
        let now = powers(&sim);
        for i in 0..12 {
            integral[i] += 0.5 * spec.step * (previous[i] + now[i]);
        }
        previous = now;
        let err = now[10];
        max_err = max_err.max(err);
        if p.get(&sim, "controller.tracking_saturated") == 0.0 {
            max_tracked = max_tracked.max(err);
        }
        sq_err += err * err * spec.step;
        let g = p.get(&sim, "driveline.gear");
        if g != gear && g != 0.0 {
            shifts += 1;
        }
        if g != 0.0 {
            gear = g;
        }
        let on = p.get(&sim, "controller.engine_on");
        if on > engine_on {
            starts += 1;
        }
        engine_on = on;
        if launch
            && launch_time.is_none()
            && sim.time > launch_start
            && p.get(&sim, "vehicle.speed") >= launch_target
        {
            launch_time = Some(sim.time - launch_start);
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
    let end = start_values(&sim);
    let fuel_kg = p.get(&sim, "engine.fuel_used");
    let fuel_gal = fuel_kg / FUEL_DENSITY / LITRES_PER_GALLON;
    let miles = p.get(&sim, "vehicle.distance") / METRES_PER_MILE;
    let mut audit = Audit {
        fuel_energy: fuel_kg * FUEL_LHV,
        starter_work: p.get(&sim, "engine.starter_work"),
        battery_energy_out: integral[2],
        engine_losses: fuel_kg * FUEL_LHV - p.get(&sim, "engine.brake_work"),
        engine_kinetic_change: end[0] - start[0],
        driveline_losses: integral[0],
        shift_losses: p.get(&sim, "driveline.shift_loss_energy"),
        driveline_stored_change: end[1] - start[1],
        motor_losses: integral[1],
        battery_losses: integral[3],
        wheel_work: integral[4],
        aero: integral[5],
        rolling: integral[6],
        grade: integral[7],
        brakes: integral[8],
        wheel_losses: integral[9],
        vehicle_kinetic_change: end[2] - start[2],
        residual_fraction: 0.0,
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
    audit.residual_fraction = (into - out) / a.fuel_energy.max(1.0);
    let t = sim.time;
    Ok(Summary {
        truck: spec.truck,
        strategy: spec.strategy,
        cycle: spec.cycle.clone(),
        step: spec.step,
        duration: t,
        fuel_kg,
        fuel_gal,
        miles,
        cycle_miles: integral[11] / METRES_PER_MILE,
        mpg: miles / fuel_gal,
        max_speed_error_mph: max_err / MPH,
        max_tracked_error_mph: max_tracked / MPH,
        rms_speed_error_mph: (sq_err / t).sqrt() / MPH,
        soc_start,
        soc_end: if hybrid {
            p.get(&sim, "battery.soc")
        } else {
            f64::NAN
        },
        shifts,
        engine_starts: starts,
        wall_seconds: wall.elapsed().as_secs_f64(),
        audit,
        launch_time,
    })
}

/// A charge-sustaining run: the start SOC is found by a safeguarded secant on
/// `f(SOC₀) = SOC_end − SOC₀` until `|f| < tolerance`, within `max_runs` runs. Returns the run
/// from `spec.soc_initial` (the raw figure), the charge-sustaining run, and the runs made.
pub fn charge_sustaining(
    spec: &RunSpec,
    tolerance: f64,
    max_runs: usize,
) -> Result<(Summary, Summary, usize), RunError> {
    let mut s = spec.clone();
    let first = run(&s)?;
    let swing = |r: &Summary| r.soc_end - r.soc_start;
    let (mut a, mut fa) = (first.soc_start, swing(&first));
    let mut best = first.clone();
    let mut runs = 1;
    // Second point: where the first run ended (a fixed-point step).
    let mut b = first.soc_end;
    while swing(&best).abs() >= tolerance && runs < max_runs {
        s.soc_initial = b.clamp(0.35, 0.85);
        let r = run(&s)?;
        runs += 1;
        let fb = swing(&r);
        if fb.abs() < swing(&best).abs() {
            best = r;
        }
        let next = if (fb - fa).abs() > 1e-12 {
            b - fb * (b - a) / (fb - fa)
        } else {
            b + fb
        };
        // Safeguard: never move more than 0.05 SOC in one iteration.
        let next = b + (next - b).clamp(-0.05, 0.05);
        (a, fa, b) = (b, fb, next);
    }
    Ok((first, best, runs))
}

/// A progress bar that appears only for runs longer than a second.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    started: Instant,
    total: u64,
    label: String,
    enabled: bool,
}

impl Progress {
    fn new(enabled: bool, total: u64, label: &str) -> Progress {
        Progress {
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

/// The FMU folder: `--fmu-dir`, else `$HEVESIM_FMU_DIR`, else `target/fmu`; it must hold the FMUs.
pub fn fmu_dir(given: Option<&Path>) -> Result<PathBuf, RunError> {
    let dir = given
        .map(Path::to_owned)
        .or_else(|| std::env::var_os("HEVESIM_FMU_DIR").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("target/fmu"));
    if !dir.join("engine.fmu").is_file() {
        return Err(RunError::Invalid(format!(
            "no FMUs in {}: build them with `cargo xtask fmus`",
            dir.display()
        )));
    }
    Ok(dir)
}
