//! The truck's run cut into the DP's stages: per stage the fuel, the SOC at its ends, the gear
//! and engine state it spent most of it in, and the means of the engine's and the motor's
//! powers — what the fidelity check lays beside the simplified model's stages to find where
//! the two part.

use super::probes::TruckProbes;
use cosim::simulate::Simulation;

/// One stage of a run, the truck's (means over the stage, from its 10 ms steps) or the DP
/// model's (one value a stage): what the fidelity check sets side by side.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct Stage {
    /// Stage start [s].
    pub time_s: f64,
    /// SOC at the stage's start and end [1].
    pub soc: f64,
    pub soc_next: f64,
    /// The engaged gear the stage spent most of its time in (0: neutral).
    pub gear: u8,
    /// The engine commanded on for most of the stage.
    pub engine_on: bool,
    /// Means over the stage: engine brake torque [N·m] and speed [rad/s].
    pub engine_torque_nm: f64,
    pub engine_speed_rad_s: f64,
    /// Fuel burnt in the stage [kg].
    pub fuel_kg: f64,
    /// Mean motor electrical power, negative generating [W].
    pub motor_electrical_power_w: f64,
    /// Mean power the engine's and the motor's shafts deliver [W].
    pub shaft_power_w: f64,
}

/// Stages of `length` [s] as the run goes.
pub(super) struct StageLog {
    length: f64,
    stages: Vec<Stage>,
    open: Stage,
    /// Time in the stage, in each gear and with the engine on [s]; fuel used at its start [kg].
    elapsed: f64,
    in_gear: [f64; 5],
    on: f64,
    fuel_at_start: f64,
}

impl StageLog {
    /// A log of stages of `length` [s] from the initialized `sim`.
    pub(super) fn new(length: f64, sim: &Simulation, p: &TruckProbes) -> StageLog {
        StageLog {
            length,
            stages: Vec::new(),
            open: Stage {
                soc: p.soc(sim),
                ..Stage::default()
            },
            elapsed: 0.0,
            in_gear: [0.0; 5],
            on: 0.0,
            fuel_at_start: sim.value(p.fuel_used),
        }
    }

    /// Takes the communication point `sim` has just reached, a `step` [s] after the last.
    pub(super) fn observe(&mut self, sim: &Simulation, p: &TruckProbes, step: f64) {
        let o = &mut self.open;
        let (w, t) = (sim.value(p.engine_speed), sim.value(p.brake_torque));
        let motor = p.motor_powers(sim);
        o.engine_torque_nm += t * step;
        o.engine_speed_rad_s += w * step;
        o.motor_electrical_power_w += motor.0 * step;
        o.shaft_power_w += (t * w + motor.1) * step;
        self.in_gear[(sim.value(p.gear).clamp(0.0, 4.0) as usize).min(4)] += step;
        self.on += step * f64::from(u8::from(sim.value(p.engine_on) > 0.0));
        self.elapsed += step;
        if self.elapsed >= self.length * (1.0 - 1e-9) {
            self.close(sim, p);
        }
    }

    fn close(&mut self, sim: &Simulation, p: &TruckProbes) {
        let span = self.elapsed;
        let fuel = sim.value(p.fuel_used);
        let gear = (0..5)
            .max_by(|&a, &b| self.in_gear[a].total_cmp(&self.in_gear[b]))
            .unwrap_or(0);
        let o = self.open;
        let closed = Stage {
            time_s: self.stages.len() as f64 * self.length,
            soc_next: p.soc(sim),
            gear: gear as u8,
            engine_on: self.on > 0.5 * span,
            engine_torque_nm: o.engine_torque_nm / span,
            engine_speed_rad_s: o.engine_speed_rad_s / span,
            fuel_kg: fuel - self.fuel_at_start,
            motor_electrical_power_w: o.motor_electrical_power_w / span,
            shaft_power_w: o.shaft_power_w / span,
            ..o
        };
        self.stages.push(closed);
        self.open = Stage {
            soc: closed.soc_next,
            ..Stage::default()
        };
        (self.elapsed, self.in_gear, self.on, self.fuel_at_start) = (0.0, [0.0; 5], 0.0, fuel);
    }

    /// The stages closed so far.
    pub(super) fn stages(self) -> Vec<Stage> {
        self.stages
    }
}
