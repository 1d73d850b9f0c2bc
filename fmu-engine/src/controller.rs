//! The diesel fuel injection controller: demand → fuel per cycle, with an idle governor, an
//! overspeed governor, the full-load stop and the smoke limiter that caps fuel at low boost.
//! Boost is tabulated over speed and load and reaches its nominal value through a first-order
//! turbo lag, so a sudden full-load demand is smoke-limited until the turbocharger spools up.

use crate::map::CylinderMap;
use lookup::Table1D;
use serde::{Deserialize, Serialize};

/// Governor settings (fuel quantities per cylinder per cycle).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GovernorParams {
    /// Idle speed the governor holds with zero demand [rad/s].
    pub idle_speed: f64,
    /// Proportional gain of the idle governor [kg/(rad/s)] per cylinder and cycle.
    pub idle_gain: f64,
    /// Integral time of the idle governor [s].
    pub idle_integral_time: f64,
    /// Speed where the overspeed governor starts to cut fuel [rad/s].
    pub governed_speed: f64,
    /// Speed where the overspeed governor has cut all fuel (high idle) [rad/s].
    pub high_idle_speed: f64,
}

impl Default for GovernorParams {
    fn default() -> Self {
        let rpm = std::f64::consts::PI / 30.0;
        GovernorParams {
            idle_speed: 800.0 * rpm,
            idle_gain: 1.0e-6,
            idle_integral_time: 0.5,
            governed_speed: 2700.0 * rpm,
            high_idle_speed: 3000.0 * rpm,
        }
    }
}

/// Turbocharger boost model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TurboParams {
    /// Boost (intake manifold over ambient pressure) at full load over speed [1].
    pub full_load_boost: Table1D,
    /// Time constant of the turbo lag [s].
    pub time_constant: f64,
    /// Ambient pressure [Pa].
    pub ambient_pressure: f64,
    /// Fuel the smoke limiter allows at full-load boost, relative to full-load fuel [1]: the
    /// limiter sits a little rich of steady full load so that in steady state the full-load
    /// stop, not the smoke limiter, bounds the fuel.
    pub smoke_margin: f64,
}

impl Default for TurboParams {
    /// A turbocharged, intercooled 7.3 L: ≈ 2.2 bar absolute at rated speed, little boost at idle.
    fn default() -> Self {
        let rpm = std::f64::consts::PI / 30.0;
        let speed = [700.0, 1000.0, 1500.0, 2000.0, 2400.0, 2700.0]
            .map(|n| n * rpm)
            .to_vec();
        let ratio = vec![1.15, 1.4, 1.9, 2.15, 2.2, 2.2];
        TurboParams {
            full_load_boost: Table1D::new(speed, ratio).expect("valid boost table"),
            time_constant: 0.5,
            ambient_pressure: 101_325.0,
            smoke_margin: 1.05,
        }
    }
}

/// What bounds the injected fuel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum FuelLimit {
    /// The demand is injected as asked.
    #[default]
    None = 0,
    /// The full-load (wide-open-throttle) stop.
    FullLoad = 1,
    /// The smoke limiter: not enough boost for more fuel.
    Smoke = 2,
    /// The overspeed governor.
    Overspeed = 3,
    /// The idle governor asks more fuel than the demand.
    IdleGovernor = 4,
    /// Engine off, or cranking below the firing speed: no fuel.
    Off = 5,
}

/// One decision of the controller.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FuelCommand {
    /// Fuel per cylinder per cycle to inject [kg].
    pub fuel: f64,
    /// What bounded it.
    pub limit: FuelLimit,
    /// Fuel per cycle at full load at this speed [kg]: the turbo's load reference.
    pub full_load_fuel: f64,
}

/// Controller state: the idle governor's integral and the boost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FuelController {
    pub governor: GovernorParams,
    pub turbo: TurboParams,
    integral: f64,
    boost: f64,
    /// Largest governor integral: half the full-load fuel at idle [kg].
    integral_limit: f64,
}

impl FuelController {
    /// A controller for `map` with the boost at ambient and the governor integral empty.
    pub fn new(governor: GovernorParams, turbo: TurboParams, map: &CylinderMap) -> Self {
        let integral_limit = 0.5 * map.wot_fuel(governor.idle_speed);
        FuelController {
            governor,
            turbo,
            integral: 0.0,
            boost: 1.0,
            integral_limit,
        }
    }

    /// Present boost ratio (manifold over ambient) [1].
    pub fn boost(&self) -> f64 {
        self.boost
    }

    /// The controller's memory: the governor's integral and the boost.
    pub(crate) fn memory(&self) -> (f64, f64) {
        (self.integral, self.boost)
    }

    /// Puts back a memory [`Self::memory`] gave.
    pub(crate) fn restore(&mut self, (integral, boost): (f64, f64)) {
        self.integral = integral;
        self.boost = boost;
    }

    /// Highest fuel per cycle the limiters allow now at `speed` [kg], and which limit it is.
    pub fn fuel_ceiling(&self, map: &CylinderMap, speed: f64) -> (f64, FuelLimit) {
        self.ceiling(map.wot_fuel(speed), speed)
    }

    /// The ceiling of [`Self::fuel_ceiling`] given the full-load fuel `wot` at `speed`.
    fn ceiling(&self, wot: f64, speed: f64) -> (f64, FuelLimit) {
        let g = &self.governor;
        let droop =
            ((g.high_idle_speed - speed) / (g.high_idle_speed - g.governed_speed)).clamp(0.0, 1.0);
        let smoke = self.turbo.smoke_margin * self.boost / self.turbo.full_load_boost.eval(speed);
        let candidates = [
            (wot, FuelLimit::FullLoad),
            (wot * smoke, FuelLimit::Smoke),
            (wot * droop, FuelLimit::Overspeed),
        ];
        candidates
            .into_iter()
            .fold((f64::INFINITY, FuelLimit::None), |best, c| {
                if c.0 < best.0 {
                    c
                } else {
                    best
                }
            })
    }

    /// The fuel to inject for a brake-torque demand per cylinder, advancing the governor
    /// integral by `h`. `firing` is false when the engine is off or still cranking.
    pub fn command(
        &mut self,
        map: &CylinderMap,
        speed: f64,
        torque_demand: f64,
        firing: bool,
        h: f64,
    ) -> FuelCommand {
        if !firing {
            self.integral = 0.0;
            return FuelCommand {
                fuel: 0.0,
                limit: FuelLimit::Off,
                full_load_fuel: map.wot_fuel(speed),
            };
        }
        let g = &self.governor;
        let error = g.idle_speed - speed;
        let demand = map.fuel_for_torque(speed, torque_demand);
        let governor = g.idle_gain * error + self.integral;
        let wot = map.wot_fuel(speed);
        let (ceiling, ceiling_limit) = self.ceiling(wot, speed);
        let (wanted, wanted_limit) = if governor > demand {
            (governor, FuelLimit::IdleGovernor)
        } else {
            (demand, FuelLimit::None)
        };
        // Anti-windup: the integral moves only while the governor is in command and unsaturated,
        // and bleeds away when the demand or the speed takes over.
        let in_command = wanted_limit == FuelLimit::IdleGovernor && wanted < ceiling;
        let ki = g.idle_gain / g.idle_integral_time;
        self.integral = if in_command {
            self.integral + ki * error * h
        } else {
            self.integral * (-h / g.idle_integral_time).exp()
        };
        // max then min, not clamp: a limit restored from a foreign state may be NaN or < 0.
        self.integral = self.integral.max(0.0).min(self.integral_limit);
        if wanted > ceiling {
            FuelCommand {
                fuel: ceiling,
                limit: ceiling_limit,
                full_load_fuel: wot,
            }
        } else {
            FuelCommand {
                fuel: wanted.max(0.0),
                limit: wanted_limit,
                full_load_fuel: wot,
            }
        }
    }

    /// Moves the boost toward its nominal value for this speed and load through the turbo lag
    /// (exactly, for a load held over `h`).
    pub fn update_boost(&mut self, speed: f64, fuel: f64, full_load_fuel: f64, h: f64) {
        let load = (fuel / full_load_fuel).clamp(0.0, 1.0);
        let nominal = 1.0 + (self.turbo.full_load_boost.eval(speed) - 1.0) * load;
        self.boost = nominal + (self.boost - nominal) * (-h / self.turbo.time_constant).exp();
    }

    /// Sets the boost to its steady value for this operating point (initial conditions).
    pub fn settle_boost(&mut self, map: &CylinderMap, speed: f64, fuel: f64) {
        self.boost = 1.0;
        self.update_boost(speed, fuel, map.wot_fuel(speed), f64::INFINITY);
    }
}
