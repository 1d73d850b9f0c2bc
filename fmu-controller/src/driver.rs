//! The driver (the paper's IVS): follows the cycle's speed with a feed-forward from the cycle's
//! acceleration and the road load, plus PI on the speed error with anti-windup, and turns the
//! result into a pedal demand in [0, 1] and a brake demand in [0, 1].
//!
//! The feed-forward force is `m_eff·a_cycle + ½ρC_dA·v² + f_r·m·g·cosθ + m·g·sinθ` at the
//! cycle's speed and the grade θ of the road under the truck, where the cycle's acceleration is
//! taken over a short preview (a driver looks ahead). It is turned
//! into pedal through the strategy's full-pedal force at the present speed, so the PI only
//! corrects what the driver's model of the truck gets wrong.

use fmu_vehicle::{SteadyRoadLoad, GRAVITY};
use serde::{Deserialize, Serialize};

/// The driver's own settings: its gains, and how it expects the truck's pedals to act.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriverParams {
    /// Proportional gain [1/(m/s)] of pedal (brake negative) per speed error.
    pub kp: f64,
    /// Integral gain [1/m].
    pub ki: f64,
    /// How far ahead the driver reads the cycle's acceleration [s].
    pub preview: f64,
    /// Brake demand held at standstill when the cycle asks for 0 [1].
    pub standstill_brake: f64,
    /// Share of the full-pedal power the driver expects at the wheels [1]: converter slip,
    /// gear and axle losses in one number, the driver's estimate, not a plant parameter.
    pub driveline_efficiency: f64,
    /// Deceleration a full brake pedal gives [m/s²].
    pub max_brake_deceleration: f64,
}

impl Default for DriverParams {
    fn default() -> Self {
        DriverParams {
            kp: 1.5,
            ki: 0.5,
            preview: 1.0,
            standstill_brake: 0.3,
            driveline_efficiency: 0.85,
            max_brake_deceleration: 0.6 * GRAVITY,
        }
    }
}

/// The truck's road load as the driver reckons it, from the controller's copies of the
/// vehicle's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RoadLoad {
    /// Translating mass [kg]: rolling resistance.
    pub mass: f64,
    /// The same with the driven wheels' inertia [kg]: acceleration.
    pub effective_mass: f64,
    /// ½ρC_dA [kg/m].
    pub aero_coefficient: f64,
    pub rolling_resistance: f64,
}

/// Wheel force of full pedal at `speed` [N], as a driver expects it: the full pedal's
/// `power` [W] times the `efficiency` it expects to reach the wheels, over the speed (held at
/// 3 m/s or more: near standstill the force is the tyres' `traction_limit` [N], which caps it).
pub fn full_pedal_force(power: f64, efficiency: f64, traction_limit: f64, speed: f64) -> f64 {
    (efficiency * power / speed.max(3.0)).min(traction_limit)
}

/// The driver's decision at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DriverCommand {
    /// Accelerator pedal [0, 1].
    pub pedal: f64,
    /// Brake pedal [0, 1].
    pub brake: f64,
    /// Speed the cycle asks for [m/s].
    pub cycle_speed: f64,
    /// Cycle speed minus vehicle speed [m/s].
    pub speed_error: f64,
    /// Full pedal was not enough to follow the cycle.
    pub saturated: bool,
}

/// The driver and its integrator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Driver {
    pub params: DriverParams,
    pub road: RoadLoad,
    integral: f64,
}

/// Below this cycle speed and vehicle speed the truck is taken as standing [m/s].
const STANDSTILL: f64 = 0.2;

impl Driver {
    /// A driver of a truck of `road` load, its integrator empty.
    pub fn new(params: DriverParams, road: RoadLoad) -> Self {
        Driver {
            params,
            road,
            integral: 0.0,
        }
    }

    /// The integrator's content, the driver's one memory.
    pub(crate) fn integral(&self) -> f64 {
        self.integral
    }

    /// Puts back an integrator content [`Self::integral`] gave.
    pub(crate) fn restore(&mut self, integral: f64) {
        self.integral = integral;
    }

    /// Wheel force of a full brake pedal [N].
    pub fn max_brake_force(&self) -> f64 {
        self.params.max_brake_deceleration * self.road.effective_mass
    }

    /// Wheel force to follow the cycle from `v_now` to `v_ahead` over the preview, at road load
    /// on a grade of `grade` [rad]. Standing, the brakes hold the truck on the hill.
    pub fn feed_forward_force(&self, v_now: f64, v_ahead: f64, grade: f64) -> f64 {
        let r = &self.road;
        let accel = (v_ahead - v_now) / self.params.preview;
        let (sin, cos) = grade.sin_cos();
        let moving = (v_now / 0.05).tanh();
        let road = SteadyRoadLoad {
            mass: r.mass,
            aero_coefficient: r.aero_coefficient,
            rolling_resistance: r.rolling_resistance,
        };
        r.effective_mass * accel + road.force(v_now, sin, cos, moving)
    }

    /// Follows the cycle speed: `v_cycle` now and `v_ahead` a preview later, vehicle at `v` on
    /// a grade of `grade` [rad]. `full_force` is the wheel force of full pedal now [N].
    /// Advances the integrator by `h`.
    pub fn follow(
        &mut self,
        v_cycle: f64,
        v_ahead: f64,
        v: f64,
        grade: f64,
        full_force: f64,
        h: f64,
    ) -> DriverCommand {
        let p = &self.params;
        let error = v_cycle - v;
        if v_cycle < STANDSTILL && v_ahead < STANDSTILL && v < STANDSTILL {
            self.integral = 0.0;
            return DriverCommand {
                pedal: 0.0,
                brake: p.standstill_brake,
                cycle_speed: v_cycle,
                speed_error: error,
                saturated: false,
            };
        }
        let force = self.feed_forward_force(v_cycle, v_ahead, grade);
        let feed_forward = if force >= 0.0 {
            force / full_force.max(1.0)
        } else {
            force / self.max_brake_force()
        };
        let unclipped = feed_forward + p.kp * error + self.integral;
        let u = unclipped.clamp(-1.0, 1.0);
        // Anti-windup: integrate only while the command is not saturated in the error's direction.
        let winding = (unclipped >= 1.0 && error > 0.0) || (unclipped <= -1.0 && error < 0.0);
        if !winding {
            self.integral += p.ki * error * h;
        }
        DriverCommand {
            pedal: u.max(0.0),
            brake: (-u).max(0.0),
            cycle_speed: v_cycle,
            speed_error: error,
            saturated: unclipped > 1.0 && error > 0.0,
        }
    }

    /// Full pedal (a launch): the integrator is held empty.
    pub fn full_pedal(&mut self, v_target: f64, v: f64) -> DriverCommand {
        self.integral = 0.0;
        DriverCommand {
            pedal: 1.0,
            brake: 0.0,
            cycle_speed: v_target,
            speed_error: v_target - v,
            saturated: true,
        }
    }

    /// Pedal released after a launch reached its target.
    pub fn release(&mut self, v_target: f64, v: f64) -> DriverCommand {
        self.integral = 0.0;
        DriverCommand {
            pedal: 0.0,
            brake: 0.0,
            cycle_speed: v_target,
            speed_error: v_target - v,
            saturated: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's truck as the driver reckons it.
    fn truck() -> Driver {
        let v = fmu_vehicle::VehicleParams::default();
        Driver::new(
            DriverParams::default(),
            RoadLoad {
                mass: v.mass(),
                effective_mass: v.effective_mass(),
                aero_coefficient: v.aero_coefficient,
                rolling_resistance: v.rolling_resistance,
            },
        )
    }

    /// A point-mass truck whose wheel force is pedal × 20 kN or −brake × max brake force.
    fn simulate(driver: &mut Driver, target: impl Fn(f64) -> f64, seconds: f64) -> Vec<(f64, f64)> {
        let (mut v, h) = (target(0.0), 0.01);
        let (p, r, brake) = (driver.params.clone(), driver.road, driver.max_brake_force());
        let mut trace = Vec::new();
        for k in 0..(seconds / h) as usize {
            let t = k as f64 * h;
            let cmd = driver.follow(target(t), target(t + p.preview), v, 0.0, 20_000.0, h);
            let force = cmd.pedal * 20_000.0 - cmd.brake * brake;
            let road = r.aero_coefficient * v * v + r.rolling_resistance * r.mass * GRAVITY;
            v = (v + h * (force - road) / r.effective_mass).max(0.0);
            trace.push((t, v));
        }
        trace
    }

    #[test]
    fn a_step_in_cycle_speed_is_followed_without_steady_error() {
        let mut d = truck();
        let trace = simulate(&mut d, |t| if t < 1.0 { 10.0 } else { 12.0 }, 40.0);
        let (_, v_end) = *trace.last().unwrap();
        assert!(
            (v_end - 12.0).abs() < 0.02,
            "settles at the new speed: {v_end}"
        );
        let overshoot = trace.iter().map(|p| p.1).fold(0.0, f64::max) - 12.0;
        assert!(
            overshoot < 0.45,
            "overshoot {overshoot} m/s stays inside 1 mph"
        );
    }

    #[test]
    fn a_ramp_is_tracked_within_one_mph_by_the_feed_forward() {
        let mut d = truck();
        let ramp = |t: f64| (t * 1.0).min(15.0);
        let trace = simulate(&mut d, ramp, 30.0);
        let worst = trace
            .iter()
            .map(|&(t, v)| (ramp(t) - v).abs())
            .fold(0.0, f64::max);
        assert!(worst < 0.447, "worst error {worst} m/s");
    }

    #[test]
    fn the_feed_forward_carries_the_truck_up_the_grade_and_the_brakes_hold_it_standing() {
        let d = truck();
        let theta = 0.03f64.atan();
        let (flat, hill) = (
            d.feed_forward_force(17.9, 17.9, 0.0),
            d.feed_forward_force(17.9, 17.9, theta),
        );
        let expected =
            d.road.mass * GRAVITY * (theta.sin() + d.road.rolling_resistance * (theta.cos() - 1.0));
        assert!(
            (hill - flat - expected).abs() < 1e-6,
            "{} N against {expected} N",
            hill - flat
        );
        assert_eq!(d.feed_forward_force(0.0, 0.0, theta), 0.0);
    }

    #[test]
    fn the_integrator_does_not_wind_up_at_full_pedal() {
        let mut d = truck();
        for _ in 0..1000 {
            d.follow(30.0, 30.0, 5.0, 0.0, 1000.0, 0.01);
        }
        let before = d.integral;
        let cmd = d.follow(30.0, 30.0, 5.0, 0.0, 1000.0, 0.01);
        assert!(cmd.saturated && cmd.pedal == 1.0);
        assert_eq!(d.integral, before);
    }
}
