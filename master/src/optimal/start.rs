//! An engine start as the truck makes it, for the DP's start stage: the engine FMU's own model
//! cranked from rest by its starter, fired and brought to idle by its governor while the gear
//! engages from neutral, then given the stage's torque against the torque converter, whose
//! turbine turns with the gear. Until the engine is ready (at 0.9 × idle with its gear in, the
//! controller's rule) the motor carries the truck; afterwards the engine spins up through the
//! converter, its inertia and the converter's slip taking what would have reached the wheels.
//!
//! The transient depends on the stage only through the turbine speed and the torque asked
//! for, so it is simulated once on a grid of turbine speeds for every torque level and
//! interpolated per stage and gear.

use fmu_driveline::TorqueConverter;
use fmu_engine::Engine;

/// Step of the start's simulation [s]: the controller's communication step.
const STEP: f64 = 0.01;

/// Spacing of the table's turbine speeds [rad/s].
const SPEED_STEP: f64 = 5.0;

/// What one start does over one of its stages.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StartStage {
    /// Fuel the engine burns [kg].
    pub fuel: f64,
    /// Turbine torque, averaged over the stage [N·m].
    pub turbine_torque: f64,
    /// Engine speed at the stage's end [rad/s].
    pub end_speed: f64,
    /// Work of the starter [J].
    pub starter_work: f64,
    /// Brake work at the flywheel, the converter pump's and the charging pump's work, and the
    /// change of the engine's kinetic energy over the stage [J].
    pub brake_work: f64,
    pub pump_work: f64,
    pub charging_work: f64,
    pub kinetic_change: f64,
}

/// Starts over their first stages of `dt` at every torque level, on a grid of turbine speeds.
pub struct StartTable {
    levels: usize,
    points: usize,
    stages: usize,
    cells: Vec<StartStage>,
}

/// `engine` (as it is at the start: at rest, or at idle) over `stages` stages of `dt` with the
/// turbine held at `turbine` [rad/s] and `torque` [N·m] asked of it once it is ready, stage by
/// stage. `engagement` is how long the gear takes to engage from neutral [s]; until then the
/// converter's turbine is free and the engine drives only the transmission's charging pump
/// (`charging_pump` [N·m]).
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    engine: &Engine,
    converter: &TorqueConverter,
    charging_pump: f64,
    engagement: f64,
    turbine: f64,
    torque: f64,
    dt: f64,
    stages: usize,
) -> Vec<StartStage> {
    let mut e = engine.clone();
    let ready_speed = fmu_controller::READY_SHARE_OF_IDLE * e.params().governor.idle_speed;
    let steps = (dt / STEP).round().max(1.0) as usize;
    let h = dt / steps as f64;
    let mut out = Vec::with_capacity(stages);
    let (mut impulse, mut fuel, mut starter) = (0.0, 0.0, 0.0);
    let (mut pump_work, mut charging_work, mut brake_work) = (0.0, 0.0, 0.0);
    let inertia = e.params().inertia;
    let kinetic = |w: f64| 0.5 * inertia * w * w;
    let mut begin = kinetic(e.speed());
    for i in 0..steps * stages {
        let engaged = i as f64 * h >= engagement - 1e-9;
        let w = e.speed();
        let (load, slope, turbine_torque) = if engaged {
            let (pump, turb) = converter.torques(w, turbine);
            pump_work += pump * w * h;
            (
                pump + charging_pump,
                converter.pump_torque_slope(w, turbine),
                turb,
            )
        } else {
            (charging_pump, 0.0, 0.0)
        };
        charging_work += charging_pump * w * h;
        let demand = if engaged && w >= ready_speed {
            torque
        } else {
            0.0
        };
        e.step(demand, true, load, slope, h);
        impulse += turbine_torque * h;
        if (i + 1) % steps == 0 {
            let end = kinetic(e.speed());
            out.push(StartStage {
                fuel: e.fuel_used() - fuel,
                turbine_torque: impulse / dt,
                end_speed: e.speed(),
                starter_work: e.starter_work() - starter,
                brake_work: e.brake_work() - brake_work,
                pump_work,
                charging_work,
                kinetic_change: end - begin,
            });
            (impulse, fuel, starter, brake_work) =
                (0.0, e.fuel_used(), e.starter_work(), e.brake_work());
            (pump_work, charging_work, begin) = (0.0, 0.0, end);
        }
    }
    out
}

impl StartTable {
    /// `engine` over `stages` stages of `dt` (see [`simulate`]) at every torque of `torques`
    /// for turbine speeds from 0 to `max_turbine`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        engine: &Engine,
        converter: &TorqueConverter,
        charging_pump: f64,
        engagement: f64,
        torques: &[f64],
        max_turbine: f64,
        dt: f64,
        stages: usize,
    ) -> StartTable {
        use rayon::prelude::*;
        let points = (max_turbine / SPEED_STEP).ceil() as usize + 2;
        let levels = torques.len();
        let cells = (0..points * levels)
            .into_par_iter()
            .flat_map_iter(|i| {
                let (p, u) = (i / levels, i % levels);
                simulate(
                    engine,
                    converter,
                    charging_pump,
                    engagement,
                    p as f64 * SPEED_STEP,
                    torques[u],
                    dt,
                    stages,
                )
            })
            .collect();
        StartTable {
            levels,
            points,
            stages,
            cells,
        }
    }

    /// Stage `stage` (0: the start's own) of the start at torque level `u` with the turbine at
    /// `turbine` [rad/s], interpolated linearly between the table's speeds.
    pub fn at(&self, turbine: f64, u: usize, stage: usize) -> StartStage {
        let s = (turbine / SPEED_STEP).clamp(0.0, (self.points - 1) as f64);
        let p = (s as usize).min(self.points - 2);
        let f = s - p as f64;
        let cell = |p: usize| &self.cells[(p * self.levels + u) * self.stages + stage];
        let (a, b) = (cell(p), cell(p + 1));
        let mix = |x: f64, y: f64| x + f * (y - x);
        StartStage {
            fuel: mix(a.fuel, b.fuel),
            turbine_torque: mix(a.turbine_torque, b.turbine_torque),
            end_speed: mix(a.end_speed, b.end_speed),
            starter_work: mix(a.starter_work, b.starter_work),
            brake_work: mix(a.brake_work, b.brake_work),
            pump_work: mix(a.pump_work, b.pump_work),
            charging_work: mix(a.charging_work, b.charging_work),
            kinetic_change: mix(a.kinetic_change, b.kinetic_change),
        }
    }
}
