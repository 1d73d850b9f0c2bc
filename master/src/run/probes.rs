//! The truck variables a run reads after every step, resolved to probes once, and the powers the
//! energy audit integrates.

use crate::truck::reads::{AUDIT_TERMS, DRIVELINE_LOSSES, SUMMARY_READS};
use cosim::simulate::{Probe, RunError, Simulation};
use std::path::Path;

/// The truck variables a run reads after every step, resolved to probes once: the summary's
/// reads by name from [`SUMMARY_READS`], the audit's from [`AUDIT_TERMS`] (absent where a unit
/// does not report them).
pub(super) struct TruckProbes {
    pub(super) cycle_speed: Probe,
    pub(super) cycle_duration: Probe,
    pub(super) route: [Probe; 2],
    pub(super) saturated: Probe,
    pub(super) engine_on: Probe,
    pub(super) speed: Probe,
    pub(super) distance: Probe,
    pub(super) gear: Probe,
    pub(super) fuel_used: Probe,
    pub(super) shift_time: Probe,
    pub(super) engine_speed: Probe,
    pub(super) brake_torque: Probe,
    pub(super) dp_off_plan: Probe,
    pub(super) dp_plan: Probe,
    pub(super) dp_parted_at: Probe,
    pub(super) shifts_timed_out: Probe,
    pub(super) shifts_dropped: Probe,
    pub(super) brake_work: Option<Probe>,
    pub(super) starter_work: Option<Probe>,
    pub(super) shift_loss: Option<Probe>,
    /// Stored energies: engine kinetic, driveline kinetic + strain, vehicle kinetic [J].
    pub(super) stored: [Option<Probe>; 3],
    pub(super) driveline_losses: [Option<Probe>; 8],
    /// Wheel power in, aero, rolling, grade, brakes.
    pub(super) vehicle: [Option<Probe>; 5],
    /// Bearing, slip and heave damping.
    pub(super) vehicle_dissipation: [Option<Probe>; 3],
    pub(super) hybrid: Option<HybridProbes>,
    /// The engine's governed and high-idle speeds (parameters), where its unit declares them.
    pub(super) engine_limits: [Option<Probe>; 2],
    /// The fallback counters of [`crate::truck::reads::FALLBACKS`] the units report.
    pub(super) fallbacks: Vec<(&'static str, Probe)>,
    /// The audit's terms no unit reports, each with the unit and the outputs it lacks.
    pub(super) unknown_terms: Vec<String>,
}

/// The motor and battery variables of the hybrid.
pub(super) struct HybridProbes {
    pub(super) motor_electrical: Option<Probe>,
    pub(super) motor_mechanical: Option<Probe>,
    pub(super) chemical: Option<Probe>,
    pub(super) losses: [Option<Probe>; 2],
    pub(super) soc: Probe,
    /// The pack's terminals, for its net energy where it reports no chemical power.
    pub(super) terminal_voltage: Probe,
    pub(super) current: Probe,
}

impl TruckProbes {
    /// The probes of a truck with (`hybrid`) or without motor and battery, whose units in
    /// `fmu_dir` are named in messages as [`crate::truck::swap::label`] names them.
    pub(super) fn new(
        sim: &mut Simulation,
        hybrid: bool,
        fmu_dir: &Path,
    ) -> Result<TruckProbes, RunError> {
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
                    crate::truck::swap::label(fmu_dir, component),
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
            dp_plan: s("controller.dp_plan_stages")?,
            dp_parted_at: s("controller.dp_parted_at")?,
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
            engine_limits: crate::truck::reads::ENGINE_LIMITS.map(|name| sim.probe(name).ok()),
            fallbacks: crate::truck::reads::FALLBACKS
                .iter()
                .filter(|(name, _)| has(&name))
                .filter_map(|(name, _)| Some((*name, sim.probe(name).ok()?)))
                .collect(),
        })
    }

    /// The powers the audit integrates, at the present communication point (0 for what no
    /// unit reports: [`Self::unknown_terms`] names those).
    pub(super) fn flows(&self, sim: &Simulation) -> Flows {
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
            driveline: self.driveline_losses.map(v),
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

    /// The motor's electrical and mechanical power now [W] (0 without a motor).
    pub(super) fn motor_powers(&self, sim: &Simulation) -> (f64, f64) {
        let v = |p: Option<Probe>| p.map_or(0.0, |p| sim.value(p));
        self.hybrid.as_ref().map_or((0.0, 0.0), |h| {
            (v(h.motor_electrical), v(h.motor_mechanical))
        })
    }

    pub(super) fn stored(&self, sim: &Simulation) -> [f64; 3] {
        self.stored.map(|p| p.map_or(0.0, |p| sim.value(p)))
    }

    pub(super) fn soc(&self, sim: &Simulation) -> f64 {
        self.hybrid.as_ref().map_or(f64::NAN, |h| sim.value(h.soc))
    }

    /// An energy the run reads once at its end [J], 0 where no unit reports it.
    pub(super) fn energy(&self, sim: &Simulation, probe: Option<Probe>) -> f64 {
        probe.map_or(0.0, |p| sim.value(p))
    }
}

/// Powers at one communication point, or their integrals over a run [W or J].
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Flows {
    /// The driveline's loss outputs, in the order of [`DRIVELINE_LOSSES`].
    pub(super) driveline: [f64; 8],
    pub(super) converter_loss: f64,
    pub(super) positive_brake_power: f64,
    pub(super) driveline_losses: f64,
    pub(super) motor_losses: f64,
    pub(super) battery_chemical: f64,
    pub(super) battery_losses: f64,
    /// Power at the pack's terminals, V·I, positive when discharging [W].
    pub(super) battery_terminal: f64,
    pub(super) wheel: f64,
    pub(super) aero: f64,
    pub(super) rolling: f64,
    pub(super) grade: f64,
    pub(super) brakes: f64,
    pub(super) wheel_losses: f64,
    /// The cycle's speed, whose integral is the trace's distance [m/s].
    pub(super) cycle_speed: f64,
}

impl Flows {
    /// Adds the trapezoid of `a` and `b` over `h` to every field.
    pub(super) fn add_trapezoid(&mut self, a: &Flows, b: &Flows, h: f64) {
        let t = |x: f64, y: f64| 0.5 * h * (x + y);
        for ((i, x), y) in self.driveline.iter_mut().zip(a.driveline).zip(b.driveline) {
            *i += t(x, y);
        }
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
