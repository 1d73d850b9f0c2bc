//! Engine physics, free of FMI: `J·dω/dt = T_brake + T_starter − T_load`, with the brake torque
//! from the cylinder map at the fuel the controller injects.
//!
//! Off means no fuel: the engine coasts down under its closed-throttle friction. A restart with
//! the engine below its firing speed engages the starter (a constant torque) until the engine
//! fires; the cost of a restart is the starter's work plus the fuel the idle governor spends
//! bringing the engine to idle.

use crate::controller::{FuelCommand, FuelController, GovernorParams, TurboParams};
use crate::map::{cycles_per_second, CylinderMap};
use fmi_export::Shared;
use serde::{Deserialize, Serialize};

/// Engine parameters. The cylinder map is per cylinder, so `cylinders` scales torque and fuel
/// at the same fuel per cycle: the V6 is the V8 with 6 of its 8 cylinders.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EngineParams {
    pub cylinders: u32,
    /// Bore [m].
    pub bore: f64,
    /// Stroke [m].
    pub stroke: f64,
    /// Rotating inertia of engine, flywheel and torque-converter pump [kg·m²].
    pub inertia: f64,
    /// Speed above which the engine fires; below it, an engine that is on cranks [rad/s].
    pub firing_speed: f64,
    /// Starter torque while cranking [N·m].
    pub starter_torque: f64,
    /// Lower heating value of the fuel [J/kg].
    pub fuel_lhv: f64,
    pub governor: GovernorParams,
    pub turbo: TurboParams,
}

impl Default for EngineParams {
    /// The 7.3 L V8 of the conventional truck (paper Table 1; ADVISOR FC_CI163).
    fn default() -> Self {
        EngineParams {
            cylinders: 8,
            bore: 0.1044,
            stroke: 0.1062,
            inertia: V8_ENGINE_INERTIA + PUMP_INERTIA,
            firing_speed: 300.0 * std::f64::consts::PI / 30.0,
            starter_torque: 250.0,
            fuel_lhv: 43.0e6,
            governor: GovernorParams::default(),
            turbo: TurboParams::default(),
        }
    }
}

/// Inertia of the 7.3 L V8's crank, pistons and flywheel (ADVISOR's estimate) [kg·m²].
const V8_ENGINE_INERTIA: f64 = 1.70;
/// Inertia of the torque-converter pump, turning with the engine [kg·m²].
const PUMP_INERTIA: f64 = 0.109;

impl EngineParams {
    /// The V8 with `cylinders` of its 8 cylinders firing: the engine's inertia scales with them,
    /// the converter pump's does not.
    pub fn with_cylinders(cylinders: u32) -> EngineParams {
        let inertia = V8_ENGINE_INERTIA * cylinders as f64 / 8.0 + PUMP_INERTIA;
        EngineParams {
            cylinders,
            inertia,
            ..Default::default()
        }
    }

    /// Swept volume [m³].
    pub fn displacement(&self) -> f64 {
        self.cylinders as f64 * std::f64::consts::FRAC_PI_4 * self.bore * self.bore * self.stroke
    }
}

/// What one step did, for outputs and audits (values at the end of the step, integrals over it).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EngineState {
    /// Brake torque at the flywheel [N·m].
    pub brake_torque: f64,
    /// Fuel mass flow [kg/s].
    pub fuel_rate: f64,
    /// The controller's last decision.
    pub command: FuelCommand,
    /// Starter power delivered to the crankshaft [W].
    pub starter_power: f64,
}

/// The part of the engine a step changes ([`Engine::dynamics`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EngineDynamics {
    speed: f64,
    fuel_used: f64,
    brake_work: f64,
    starter_work: f64,
    state: EngineState,
    controller: (f64, f64),
}

/// The engine: speed, fuel integral, brake work, and its fuel controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Engine {
    params: EngineParams,
    /// The map, shared (read-only) between an engine, its snapshots and its copies.
    map: Shared<CylinderMap>,
    controller: FuelController,
    speed: f64,
    fuel_used: f64,
    brake_work: f64,
    starter_work: f64,
    state: EngineState,
}

/// Internal integration step: resolves the governor loop (≈ 0.2 s) and turbo lag (0.5 s);
/// 1 ms changes the hybrid's FUDS fuel by less than 0.03 %.
const MAX_SUBSTEP: f64 = 5e-3;

impl Engine {
    /// The engine of `cylinders` cylinders from the FMU's default tables in `resources`, at
    /// 100 rad/s and otherwise default parameters: the engine other models (a controller's
    /// plant, a figure's BSFC map) compute with.
    pub fn from_default_tables(
        resources: &std::path::Path,
        cylinders: u32,
    ) -> Result<Self, String> {
        let map = CylinderMap::read(
            &resources.join(crate::DEFAULT_FUEL_MAP),
            &resources.join(crate::DEFAULT_TORQUE_CURVES),
            8,
            1.0,
        )?;
        Engine::new(EngineParams::with_cylinders(cylinders), map, 100.0)
    }

    /// An engine turning at `speed` with the boost and governor settled for idle.
    pub fn new(
        params: EngineParams,
        map: impl Into<Shared<CylinderMap>>,
        speed: f64,
    ) -> Result<Self, String> {
        if params.cylinders == 0 {
            return Err("the engine needs at least one cylinder".into());
        }
        let positive = [
            ("inertia", params.inertia),
            ("fuel_lhv", params.fuel_lhv),
            ("turbo time_constant", params.turbo.time_constant),
        ];
        if let Some((name, v)) = positive.iter().find(|(_, v)| v.is_nan() || *v <= 0.0) {
            return Err(format!("{name} = {v} must be positive"));
        }
        let g = &params.governor;
        if !(g.idle_speed < g.governed_speed && g.governed_speed < g.high_idle_speed) {
            return Err("need idle_speed < governed_speed < high_idle_speed".into());
        }
        if speed.is_nan() || speed < 0.0 {
            return Err(format!("initial speed {speed} must be >= 0"));
        }
        Ok(Engine::settled(params, map.into(), speed))
    }

    /// An engine of checked parameters at `speed`, its boost settled without load and its
    /// counters at zero.
    fn settled(params: EngineParams, map: Shared<CylinderMap>, speed: f64) -> Engine {
        let mut controller =
            FuelController::new(params.governor.clone(), params.turbo.clone(), &map);
        controller.settle_boost(&map, speed, 0.0);
        Engine {
            params,
            map,
            controller,
            speed,
            fuel_used: 0.0,
            brake_work: 0.0,
            starter_work: 0.0,
            state: EngineState::default(),
        }
    }

    /// This engine turning at `speed` [rad/s, a negative or NaN one reads as 0] without load,
    /// its boost settled and its counters at zero: at rest where a restart begins, at idle where
    /// a start leaves it (the DP's model of a start runs both).
    pub fn unloaded_at(&self, speed: f64) -> Engine {
        let speed = if speed > 0.0 { speed } else { 0.0 };
        Engine::settled(self.params.clone(), self.map.clone(), speed)
    }

    fn n(&self) -> f64 {
        self.params.cylinders as f64
    }

    /// Crankshaft speed [rad/s].
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Fuel burnt since the start [kg].
    pub fn fuel_used(&self) -> f64 {
        self.fuel_used
    }

    /// Brake work delivered at the flywheel since the start [J].
    pub fn brake_work(&self) -> f64 {
        self.brake_work
    }

    /// Work the starter delivered since the start [J].
    pub fn starter_work(&self) -> f64 {
        self.starter_work
    }

    /// The last step's torque, fuel rate and controller decision.
    pub fn state(&self) -> &EngineState {
        &self.state
    }

    /// Boost (manifold over ambient pressure) [1].
    pub fn boost(&self) -> f64 {
        self.controller.boost()
    }

    /// The parameters.
    pub fn params(&self) -> &EngineParams {
        &self.params
    }

    /// Brake torque of the whole engine at `speed` with `fuel` per cylinder per cycle [N·m].
    pub fn brake_torque(&self, speed: f64, fuel: f64) -> f64 {
        self.n() * self.map.torque(speed, fuel)
    }

    /// Steady full-load torque at `speed` [N·m].
    pub fn max_torque(&self, speed: f64) -> f64 {
        self.n() * self.map.wot_torque(speed)
    }

    /// The lowest and highest speed of its map [rad/s]: the range ADVISOR's shift schedule
    /// is scaled over.
    pub fn map_speeds(&self) -> (f64, f64) {
        let speeds = self.map.speeds();
        (speeds[0], speeds[speeds.len() - 1])
    }

    /// The most power the engine gives in steady running, its full-load torque times speed at
    /// the best speed from idle to where the overspeed governor starts to cut fuel [W]: the
    /// engine's rating as this map has it (the paper's 210 hp at 2400 rpm is the real V8's).
    pub fn peak_power(&self) -> f64 {
        let g = &self.params.governor;
        self.map
            .wot_curve()
            .peak_product(g.idle_speed, g.governed_speed)
            .map_or(0.0, |per_cylinder| self.n() * per_cylinder)
    }

    /// Closed-throttle (motoring) torque at `speed`, ≤ 0 [N·m].
    pub fn friction_torque(&self, speed: f64) -> f64 {
        self.n() * self.map.friction(speed)
    }

    /// Largest torque the limiters allow now (boost, overspeed) [N·m].
    pub fn available_torque(&self) -> f64 {
        let (fuel, _) = self.controller.fuel_ceiling(&self.map, self.speed);
        self.brake_torque(self.speed, fuel)
    }

    /// Fuel mass flow for steady operation at `speed` and brake `torque` [kg/s], `None` above
    /// full load. For quasi-static models (dynamic programming); no transient limits.
    pub fn steady_fuel_rate(&self, speed: f64, torque: f64) -> Option<f64> {
        if torque > self.max_torque(speed) * (1.0 + 1e-12) {
            return None;
        }
        let fuel = self.map.fuel_for_torque(speed, torque / self.n());
        Some(self.n() * fuel * cycles_per_second(speed))
    }

    /// Whether the engine's state is one its step can go on from: a finite speed that is not
    /// backwards, finite totals and controller memory (the FMU checks it after every step and
    /// on a state read back).
    pub fn check_state(&self) -> Result<(), String> {
        let (integral, boost) = self.controller.memory();
        fmi_export::finite_state(&[
            ("speed [rad/s]", self.speed),
            ("fuel used [kg]", self.fuel_used),
            ("brake work [J]", self.brake_work),
            ("starter work [J]", self.starter_work),
            ("brake torque [N.m]", self.state.brake_torque),
            ("fuel rate [kg/s]", self.state.fuel_rate),
            ("governor's integrator", integral),
            ("boost", boost),
        ])?;
        if self.speed < 0.0 || self.fuel_used < 0.0 {
            return Err(format!(
                "its speed {} rad/s or fuel used {} kg is negative",
                self.speed, self.fuel_used
            ));
        }
        Ok(())
    }

    /// What a step changes: speed, counters, the last step's state, the controller's memory.
    pub fn dynamics(&self) -> EngineDynamics {
        EngineDynamics {
            speed: self.speed,
            fuel_used: self.fuel_used,
            brake_work: self.brake_work,
            starter_work: self.starter_work,
            state: self.state,
            controller: self.controller.memory(),
        }
    }

    /// Puts the engine back where [`Self::dynamics`] found it: a step that failed leaves the
    /// engine as it was before it.
    pub fn restore(&mut self, d: EngineDynamics) {
        self.speed = d.speed;
        self.fuel_used = d.fuel_used;
        self.brake_work = d.brake_work;
        self.starter_work = d.starter_work;
        self.state = d.state;
        self.controller.restore(d.controller);
    }

    /// Advances `dt` with the demand, on/off command and load held. The load is
    /// `load_torque + load_slope·(ω − ω₀)` with ω₀ the speed at the start of the step, and the
    /// speed is integrated implicitly in it: against a converter near coupling, stiff enough
    /// to make an explicit step oscillate and diverge, the step stays stable (`load_slope` ≥ 0,
    /// as the driveline gives it; 0 is the explicit step of a load held constant).
    pub fn step(
        &mut self,
        torque_demand: f64,
        on: bool,
        load_torque: f64,
        load_slope: f64,
        dt: f64,
    ) {
        // Not `max(0.0)`, which would turn a NaN slope into 0 and the step explicit without a
        // word: a slope that is not a number makes the speed one, which the FMU refuses,
        // naming the slope.
        let load_slope = if load_slope < 0.0 { 0.0 } else { load_slope };
        let w0 = self.speed;
        let substeps = (dt / MAX_SUBSTEP).ceil().max(1.0);
        let h = dt / substeps;
        let n = self.n();
        for _ in 0..substeps as usize {
            let w = self.speed;
            let cranking = on && w < self.params.firing_speed;
            let command =
                self.controller
                    .command(&self.map, w, torque_demand / n, on && !cranking, h);
            let brake = n * self.map.torque(w, command.fuel);
            let starter = if cranking {
                self.params.starter_torque
            } else {
                0.0
            };
            let fuel_rate = n * command.fuel * cycles_per_second(w);
            self.fuel_used += fuel_rate * h;
            self.brake_work += brake * w * h;
            self.starter_work += starter * w * h;
            self.controller
                .update_boost(w, command.fuel, command.full_load_fuel, h);
            let net = brake + starter - load_torque - load_slope * (w - w0);
            // Not `max(0.0)`: that would turn a NaN speed into a standing engine; a NaN must
            // reach the caller, which refuses the step.
            let next = w + h * net / (self.params.inertia + h * load_slope);
            self.speed = if next < 0.0 { 0.0 } else { next };
            // At standstill, friction only balances what would turn the shaft backwards.
            let brake = if w == 0.0 && net <= 0.0 { 0.0 } else { brake };
            self.state = EngineState {
                brake_torque: brake,
                fuel_rate,
                command,
                starter_power: starter * w,
            };
        }
    }

    /// Brake-specific fuel consumption at the last operating point [kg/J]; 0 below 1 kW.
    pub fn bsfc(&self) -> f64 {
        let power = self.state.brake_torque * self.speed;
        if power > 1e3 {
            self.state.fuel_rate / power
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::FuelLimit;
    use crate::map::MapData;
    use approx::assert_relative_eq;
    use std::path::Path;

    const RPM: f64 = std::f64::consts::PI / 30.0;

    fn map() -> CylinderMap {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
        let d = MapData::read(
            &data.join("engine_7p3L_fuel_map.csv"),
            &data.join("engine_7p3L_max_torque.csv"),
            8,
        )
        .unwrap();
        CylinderMap::from_data(&d).unwrap()
    }

    fn engine(cylinders: u32, speed: f64) -> Engine {
        Engine::new(
            EngineParams {
                cylinders,
                ..Default::default()
            },
            map(),
            speed,
        )
        .unwrap()
    }

    #[test]
    fn displacement_of_paper_table_1() {
        assert_relative_eq!(
            EngineParams::default().displacement() * 1e3,
            7.27,
            epsilon = 0.01
        );
        let v6 = EngineParams {
            cylinders: 6,
            ..Default::default()
        };
        assert_relative_eq!(v6.displacement() * 1e3, 5.45, epsilon = 0.01);
    }

    #[test]
    fn v6_is_six_eighths_of_v8_at_the_same_fuel_per_cycle() {
        let (v8, v6) = (engine(8, 100.0), engine(6, 100.0));
        for &(w, m) in &[(100.0, 20e-6), (180.0, 45e-6), (250.0, 5e-6)] {
            assert_relative_eq!(
                v6.brake_torque(w, m),
                0.75 * v8.brake_torque(w, m),
                max_relative = 1e-12
            );
        }
        let t = 300.0;
        let r8 = v8.steady_fuel_rate(150.0, t).unwrap();
        let r6 = v6.steady_fuel_rate(150.0, 0.75 * t).unwrap();
        assert_relative_eq!(r6, 0.75 * r8, max_relative = 1e-12);
        assert_relative_eq!(v6.max_torque(178.0), 0.75 * 672.934, max_relative = 1e-9);
    }

    #[test]
    fn the_idle_governor_holds_idle_with_zero_demand() {
        let mut e = engine(8, 600.0 * RPM);
        for _ in 0..1000 {
            e.step(0.0, true, 40.0, 0.0, 0.01);
        }
        assert_relative_eq!(e.speed(), 800.0 * RPM, max_relative = 2e-3);
        assert_eq!(e.state().command.limit, FuelLimit::IdleGovernor);
        assert_relative_eq!(e.state().brake_torque, 40.0, max_relative = 1e-2);
    }

    /// A load as stiff as a converter near coupling (5000 N·m·s/rad about a turbine at 150 rad/s):
    /// a 10 ms explicit step would multiply the speed error by 1 − h·k/J ≈ −27 each step;
    /// integrated against the load's slope, the engine settles where its torque meets the load.
    #[test]
    fn a_stiff_load_is_stable_at_a_10_ms_step_when_its_slope_is_given() {
        let (k, turbine) = (5000.0, 150.0);
        let mut e = engine(8, 200.0);
        for _ in 0..300 {
            let load = k * (e.speed() - turbine);
            e.step(300.0, true, load, k, 0.01);
            assert!(e.speed().is_finite() && e.speed() < 250.0, "{}", e.speed());
        }
        let load = k * (e.speed() - turbine);
        assert_relative_eq!(e.state().brake_torque, load, max_relative = 1e-2);
        assert!(
            (e.speed() - turbine).abs() < 0.2,
            "slip {}",
            e.speed() - turbine
        );
    }

    /// Speed held by a huge inertia: the torque response to a full-load step is the fuel
    /// controller's alone, smoke-limited until the boost builds.
    #[test]
    fn a_full_load_step_shows_the_turbo_lag_in_torque() {
        let params = EngineParams {
            inertia: 1e9,
            ..Default::default()
        };
        let mut e = Engine::new(params, map(), 1500.0 * RPM).unwrap();
        e.step(0.0, true, 0.0, 0.0, 1.0);
        let wot = e.max_torque(e.speed());
        let mut torque = Vec::new();
        for _ in 0..500 {
            e.step(2000.0, true, 0.0, 0.0, 0.01);
            torque.push(e.state().brake_torque);
        }
        assert!(
            torque[0] < 0.65 * wot,
            "first 10 ms: {} of {wot}",
            torque[0]
        );
        assert!(
            torque.windows(2).all(|p| p[1] >= p[0] - 1e-9),
            "rises monotonically"
        );
        let t90 = torque.iter().position(|&t| t > 0.9 * wot).unwrap() as f64 * 0.01;
        assert!((0.5..3.0).contains(&t90), "90 % of full load after {t90} s");
        assert_relative_eq!(
            *torque.last().unwrap(),
            e.max_torque(e.speed()),
            max_relative = 1e-9
        );
        assert_eq!(e.state().command.limit, FuelLimit::FullLoad);
    }

    #[test]
    fn off_means_no_fuel_and_a_restart_costs_starter_work_and_fuel() {
        let mut e = engine(8, 800.0 * RPM);
        e.step(0.0, false, 0.0, 0.0, 5.0);
        assert_eq!(e.speed(), 0.0, "coasts to rest under friction");
        assert_eq!(e.fuel_used(), 0.0);
        // Closed throttle (a demand below the motoring torque): only the idle governor fuels.
        e.step(-1e3, true, 0.0, 0.0, 8.0);
        assert_relative_eq!(e.speed(), 800.0 * RPM, max_relative = 0.01);
        assert!(e.starter_work() > 0.0 && e.fuel_used() > 0.0);
    }

    #[test]
    fn the_overspeed_governor_cuts_fuel_above_governed_speed() {
        let mut e = engine(8, 2850.0 * RPM);
        let full = e.map.wot_fuel(e.speed());
        e.controller.settle_boost(&e.map, e.speed(), full);
        e.step(2000.0, true, 0.0, 0.0, 0.001);
        assert_eq!(e.state().command.limit, FuelLimit::Overspeed);
        let mut free = engine(8, 2000.0 * RPM);
        for _ in 0..300 {
            free.step(2000.0, true, 0.0, 0.0, 0.01);
        }
        assert!(
            free.speed() > 2700.0 * RPM && free.speed() < 3000.0 * RPM,
            "{} rpm",
            free.speed() / RPM
        );
    }
}
