//! The engine as an FMI 2.0 co-simulation FMU: its variables, declared once, bound to the
//! [`Engine`] model.

use crate::controller::{GovernorParams, TurboParams};
use crate::map::CylinderMap;
use crate::model::{Engine, EngineParams};
use fmi_export::{Declare, FmuModel, LogSink, ModelInfo, StepError, Variable};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The FMU's default fuel map and torque curves (the 8-cylinder measurement), in resources/.
pub const DEFAULT_FUEL_MAP: &str = "engine_7p3L_fuel_map.csv";
pub const DEFAULT_TORQUE_CURVES: &str = "engine_7p3L_max_torque.csv";

/// Inputs, held over a step.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Inputs {
    torque_demand: f64,
    engine_on: bool,
    load_torque: f64,
    load_torque_slope: f64,
}

/// Outputs, refreshed at initialization and at the end of every step.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Outputs {
    speed: f64,
    brake_torque: f64,
    fuel_rate: f64,
    fuel_used: f64,
    boost_pressure: f64,
    bsfc: f64,
    fuel_per_cycle: f64,
    max_torque: f64,
    closed_throttle_torque: f64,
    available_torque: f64,
    fuel_limit: i32,
    starter_power: f64,
    brake_work: f64,
    starter_work: f64,
    kinetic_energy: f64,
}

/// FMU state: parameters, inputs, the engine once built, and the outputs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EngineFmu {
    resources: PathBuf,
    params: EngineParams,
    cylinders: i32,
    map_cylinders: i32,
    fuel_map_scale: f64,
    initial_speed: f64,
    fuel_map_table: String,
    torque_curve_table: String,
    u: Inputs,
    engine: Option<Engine>,
    out: Outputs,
}

impl EngineFmu {
    /// The engine as built at initialization from the parameters, for Rust code that uses the
    /// model directly (the DP); `None` before initialization.
    pub fn engine(&self) -> Option<&Engine> {
        self.engine.as_ref()
    }

    fn update_outputs(&mut self) {
        let Some(e) = &self.engine else { return };
        let s = e.state();
        self.out = Outputs {
            speed: e.speed(),
            brake_torque: s.brake_torque,
            fuel_rate: s.fuel_rate,
            fuel_used: e.fuel_used(),
            boost_pressure: e.boost() * e.params().turbo.ambient_pressure,
            bsfc: e.bsfc(),
            fuel_per_cycle: s.command.fuel,
            max_torque: e.max_torque(e.speed()),
            closed_throttle_torque: e.friction_torque(e.speed()),
            available_torque: e.available_torque(),
            fuel_limit: s.command.limit as i32,
            starter_power: s.starter_power,
            brake_work: e.brake_work(),
            starter_work: e.starter_work(),
            kinetic_energy: 0.5 * e.params().inertia * e.speed() * e.speed(),
        };
    }
}

impl FmuModel for EngineFmu {
    /// Ten minutes of 5 ms sub-steps bound the work of one call.
    const MAX_COMMUNICATION_STEP: f64 = 600.0;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "hevesim.Engine",
            model_identifier: "hevesim_engine",
            description: "Turbocharged DI diesel (7.3 L V8 T444E by default; 6 cylinders give the hybrid's 5.5 L V6): \
                          brake torque from (speed, fuel per cylinder per cycle) inverted from ADVISOR FC_CI163, \
                          fuel injection controller with idle and overspeed governors and smoke limiter on a \
                          lagging boost, rotational dynamics with closed-throttle friction",
            version: env!("CARGO_PKG_VERSION"),
            resources: &[DEFAULT_FUEL_MAP, DEFAULT_TORQUE_CURVES],
            default_experiment: Some((0.0, 1369.0, 0.01)),
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        let d = Declare::<Self>::default();
        let p = EngineParams::default();
        let g = GovernorParams::default();
        let t = TurboParams::default();
        vec![
            d.real("torque_demand", "N.m", "Brake torque demanded; the fuel controller injects the fuel for it, none at or below the closed-throttle torque (fuel cut) [N.m]")
                .input(0.0)
                .rw(|m| m.u.torque_demand, |m, v| m.u.torque_demand = v),
            d.boolean("engine_on", "Fuel enabled; false = no fuel, the engine coasts down; true below the firing speed cranks with the starter")
                .input(true)
                .rw(|m| m.u.engine_on, |m, v| m.u.engine_on = v),
            d.real("load_torque", "N.m", "Load on the crankshaft: torque-converter pump torque plus the transmission's charging pump [N.m]")
                .input(0.0)
                .rw(|m| m.u.load_torque, |m, v| m.u.load_torque = v),
            d.real("load_torque_slope", "N.m.s/rad", "Derivative of load_torque with respect to the engine speed, >= 0 (the driveline's pump_torque_slope): the speed is integrated implicitly in it, stable against a stiff converter; 0 holds the load constant over the step [N.m.s/rad]")
                .input(0.0)
                .min(0.0)
                .rw(|m| m.u.load_torque_slope, |m, v| m.u.load_torque_slope = v),
            d.real("speed", "rad/s", "Crankshaft speed [rad/s]").output().display("rpm").ro(|m| m.out.speed),
            d.real("brake_torque", "N.m", "Brake torque at the flywheel; negative = closed-throttle friction [N.m]")
                .output()
                .ro(|m| m.out.brake_torque),
            d.real("fuel_rate", "kg/s", "Fuel mass flow [kg/s]").output().display("g/s").ro(|m| m.out.fuel_rate),
            d.real("fuel_used", "kg", "Fuel burnt since the start time [kg]").output().ro(|m| m.out.fuel_used),
            d.real("boost_pressure", "Pa", "Intake manifold absolute pressure [Pa]").output().display("bar").ro(|m| m.out.boost_pressure),
            d.real("bsfc", "kg/J", "Brake-specific fuel consumption at the operating point; 0 below 1 kW [kg/J]")
                .output()
                .display("g/kWh")
                .ro(|m| m.out.bsfc),
            d.real("fuel_per_cycle", "kg", "Fuel injected per cylinder per cycle [kg]").output().ro(|m| m.out.fuel_per_cycle),
            d.real("max_torque", "N.m", "Steady full-load torque at the present speed [N.m]").output().ro(|m| m.out.max_torque),
            d.real("closed_throttle_torque", "N.m", "Brake torque with no fuel (motoring friction) at the present speed, <= 0 [N.m]")
                .output()
                .ro(|m| m.out.closed_throttle_torque),
            d.real("available_torque", "N.m", "Largest torque the smoke limiter and governors allow now [N.m]")
                .output()
                .ro(|m| m.out.available_torque),
            d.integer("fuel_limit", "What bounds the fuel: 0 none, 1 full load, 2 smoke (boost), 3 overspeed governor, 4 idle governor, 5 off or cranking")
                .output()
                .ro(|m| m.out.fuel_limit),
            d.real("starter_power", "W", "Power the starter delivers to the crankshaft while cranking [W]")
                .output()
                .ro(|m| m.out.starter_power),
            d.real("brake_work", "J", "Brake work delivered at the flywheel since the start time [J]").output().ro(|m| m.out.brake_work),
            d.real("starter_work", "J", "Work delivered by the starter since the start time [J]").output().ro(|m| m.out.starter_work),
            d.real("kinetic_energy", "J", "Kinetic energy of the engine's rotating parts [J]").output().ro(|m| m.out.kinetic_energy),
            d.integer("cylinders", "Cylinders firing: 8 is the 7.3 L V8, 6 the hybrid's 5.475 L V6 [1]")
                .parameter(p.cylinders as i32)
                .min(1.0)
                .rw(|m| m.cylinders, |m, v| m.cylinders = v),
            d.real("bore", "m", "Cylinder bore; with stroke and cylinders gives the displacement [m]")
                .parameter(p.bore)
                .min(1e-3)
                .rw(|m| m.params.bore, |m, v| m.params.bore = v),
            d.real("stroke", "m", "Piston stroke [m]").parameter(p.stroke).min(1e-3).rw(|m| m.params.stroke, |m, v| m.params.stroke = v),
            d.real("inertia", "kg.m2", "Rotating inertia of engine, flywheel and torque-converter pump [kg.m2]")
                .parameter(p.inertia)
                .min(1e-3)
                .rw(|m| m.params.inertia, |m, v| m.params.inertia = v),
            d.real("initial_speed", "rad/s", "Crankshaft speed at the start time [rad/s]")
                .parameter(g.idle_speed)
                .min(0.0)
                .display("rpm")
                .rw(|m| m.initial_speed, |m, v| m.initial_speed = v),
            d.real("idle_speed", "rad/s", "Speed the idle governor holds at zero demand [rad/s]")
                .parameter(g.idle_speed)
                .min(1.0)
                .display("rpm")
                .rw(|m| m.params.governor.idle_speed, |m, v| m.params.governor.idle_speed = v),
            d.real("idle_gain", "kg.s/rad", "Idle governor proportional gain: fuel per cylinder per cycle per rad/s of speed error [kg.s/rad]")
                .parameter(g.idle_gain)
                .min(0.0)
                .rw(|m| m.params.governor.idle_gain, |m, v| m.params.governor.idle_gain = v),
            d.real("idle_integral_time", "s", "Idle governor integral time [s]")
                .parameter(g.idle_integral_time)
                .min(1e-3)
                .rw(|m| m.params.governor.idle_integral_time, |m, v| m.params.governor.idle_integral_time = v),
            d.real("governed_speed", "rad/s", "Speed where the overspeed governor starts to cut fuel [rad/s]")
                .parameter(g.governed_speed)
                .display("rpm")
                .rw(|m| m.params.governor.governed_speed, |m, v| m.params.governor.governed_speed = v),
            d.real("high_idle_speed", "rad/s", "Speed where the overspeed governor has cut all fuel [rad/s]")
                .parameter(g.high_idle_speed)
                .display("rpm")
                .rw(|m| m.params.governor.high_idle_speed, |m, v| m.params.governor.high_idle_speed = v),
            d.real("turbo_time_constant", "s", "Time constant of the turbo lag between nominal and actual boost [s]")
                .parameter(t.time_constant)
                .min(1e-3)
                .rw(|m| m.params.turbo.time_constant, |m, v| m.params.turbo.time_constant = v),
            d.real("smoke_margin", "1", "Fuel the smoke limiter allows at full-load boost, relative to full-load fuel [1]")
                .parameter(t.smoke_margin)
                .min(1.0)
                .rw(|m| m.params.turbo.smoke_margin, |m, v| m.params.turbo.smoke_margin = v),
            d.real("firing_speed", "rad/s", "Speed above which the engine fires; below it an engine that is on cranks [rad/s]")
                .parameter(p.firing_speed)
                .min(0.0)
                .display("rpm")
                .rw(|m| m.params.firing_speed, |m, v| m.params.firing_speed = v),
            d.real("starter_torque", "N.m", "Starter torque on the crankshaft while cranking [N.m]")
                .parameter(p.starter_torque)
                .min(0.0)
                .rw(|m| m.params.starter_torque, |m, v| m.params.starter_torque = v),
            d.integer("map_cylinders", "Cylinders of the engine the fuel map was measured on [1]")
                .parameter(8)
                .min(1.0)
                .rw(|m| m.map_cylinders, |m, v| m.map_cylinders = v),
            d.real("fuel_map_scale", "1", "Multiplier on the fuel map's fuel rates: 1 burns what the map measured; 1.1 burns 10 % more for the same torque, an engine 1/1.1 as efficient [1]")
                .parameter(1.0)
                .min(0.5)
                .max(2.0)
                .rw(|m| m.fuel_map_scale, |m, v| m.fuel_map_scale = v),
            d.string("fuel_map_table", "Fuel map CSV (speed_rad_s, torque_Nm, fuel_g_s): a file in resources/ or a path")
                .parameter(DEFAULT_FUEL_MAP)
                .rw(|m| &m.fuel_map_table, |m, v| m.fuel_map_table = v.to_owned()),
            d.string("torque_curve_table", "Full-load and closed-throttle torque CSV (speed_rad_s, max_torque_Nm, closed_throttle_torque_Nm): a file in resources/ or a path")
                .parameter(DEFAULT_TORQUE_CURVES)
                .rw(|m| &m.torque_curve_table, |m, v| m.torque_curve_table = v.to_owned()),
        ]
    }

    fn instantiate(resources: &Path) -> Result<Self, String> {
        for f in [DEFAULT_FUEL_MAP, DEFAULT_TORQUE_CURVES] {
            if !resources.join(f).is_file() {
                return Err(format!("cannot read {}", resources.join(f).display()));
            }
        }
        Ok(EngineFmu {
            resources: resources.to_owned(),
            params: EngineParams::default(),
            cylinders: 0,
            map_cylinders: 0,
            fuel_map_scale: 1.0,
            initial_speed: 0.0,
            fuel_map_table: String::new(),
            torque_curve_table: String::new(),
            u: Inputs::default(),
            engine: None,
            out: Outputs::default(),
        })
    }

    fn check_state(&self) -> Result<(), String> {
        self.engine.as_ref().map_or(Ok(()), Engine::check_state)
    }

    fn initialize(&mut self, _start_time: f64, log: &LogSink) -> Result<(), String> {
        let map = CylinderMap::read(
            &fmi_export::resource_path(&self.resources, &self.fuel_map_table),
            &fmi_export::resource_path(&self.resources, &self.torque_curve_table),
            self.map_cylinders as u32,
            self.fuel_map_scale,
        )?;
        if !map.pooled().is_empty() {
            log.event(|| {
                format!(
                    "fuel map made monotone at {} points (speed, torque): {:?}",
                    map.pooled().len(),
                    map.pooled()
                )
            });
        }
        self.params.cylinders = self.cylinders as u32;
        self.engine = Some(Engine::new(self.params.clone(), map, self.initial_speed)?);
        self.update_outputs();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &LogSink) -> Result<(), StepError> {
        let engine = self
            .engine
            .as_mut()
            .ok_or_else(|| StepError::Error("not initialized".into()))?;
        let before = self.out.fuel_limit;
        let dynamics = engine.dynamics();
        engine.step(
            self.u.torque_demand,
            self.u.engine_on,
            self.u.load_torque,
            self.u.load_torque_slope,
            h,
        );
        if !engine.speed().is_finite() {
            let speed = engine.speed();
            engine.restore(dynamics);
            return Err(StepError::Error(format!(
                "engine speed became {speed} at t = {} s (load {} N.m, load slope {} N.m.s/rad); the engine is left as it was before the step",
                t + h,
                self.u.load_torque,
                self.u.load_torque_slope
            )));
        }
        self.update_outputs();
        if self.out.fuel_limit != before {
            let (limit, speed) = (self.out.fuel_limit, self.out.speed);
            log.event(|| format!("fuel limit {before} -> {limit} at {speed:.1} rad/s"));
        }
        Ok(())
    }
}
