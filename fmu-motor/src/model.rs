//! Motor physics, free of FMI: the paper's eq. (1)–(3).
//!
//! (1) motoring: `T_m = min(T_request, T_max(ω), T_bat) · λ/(s+λ)`;
//! (2) generating: `T_m = max(T_request, T_min(ω), T_bat) · λ/(s+λ)`;
//! (3) bus current `i = ω·T_m/(e·η)` when motoring, `ω·T_m·η/e` when generating.
//! η(T, ω) is shaft-to-DC-bus (motor + controller). The size scale multiplies the torque
//! axis, as ADVISOR's `mc_trq_scale` does: same efficiency at the same fraction of torque.

use lookup::{DataError, DataFile, Table1D, Table2D};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The measured maps: efficiency over (speed, torque) and the torque envelope over speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotorMaps {
    /// η over (|ω| [rad/s], T [N·m]), unscaled.
    pub efficiency: Table2D,
    /// Largest motoring torque over |ω| [N·m], ≥ 0, unscaled.
    pub max_torque: Table1D,
    /// Largest generating torque over |ω| [N·m], ≤ 0, unscaled.
    pub min_torque: Table1D,
}

impl MotorMaps {
    /// Reads the efficiency map (`speed_rad_s`, `torque_Nm`, `efficiency`) and the envelope
    /// (`speed_rad_s`, `max_motoring_torque_Nm`, `max_generating_torque_Nm`).
    pub fn read(efficiency: &Path, limits: &Path) -> Result<Self, DataError> {
        let f = DataFile::read(efficiency)?;
        let eta = f.column("efficiency")?;
        if eta.iter().any(|&e| !(e > 0.0 && e <= 1.0)) {
            return Err(f.table_error("efficiency must lie in (0, 1]"));
        }
        let efficiency = Table2D::from_long(f.column("speed_rad_s")?, f.column("torque_Nm")?, eta)
            .map_err(|e| f.table_error(e))?;
        let l = DataFile::read(limits)?;
        let speed = l.column("speed_rad_s")?.to_vec();
        let max = l.column("max_motoring_torque_Nm")?.to_vec();
        let min = l.column("max_generating_torque_Nm")?.to_vec();
        if max.iter().any(|&t| t < 0.0) || min.iter().any(|&t| t > 0.0) {
            return Err(l.table_error("motoring torque must be >= 0 and generating torque <= 0"));
        }
        Ok(MotorMaps {
            efficiency,
            max_torque: Table1D::new(speed.clone(), max).map_err(|e| l.table_error(e))?,
            min_torque: Table1D::new(speed, min).map_err(|e| l.table_error(e))?,
        })
    }
}

/// Motor parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotorParams {
    /// Torque scale: 1 is the 49 kW motor; 2 doubles torque and power at the same speeds.
    pub scale: f64,
    /// Time constant 1/λ_m of the torque response [s].
    pub time_constant: f64,
    /// Highest speed the drive runs at; above it the drive gives no torque [rad/s].
    pub max_speed: f64,
    /// Lowest bus voltage the controller works at; below it the drive trips [V].
    pub min_voltage: f64,
}

impl Default for MotorParams {
    /// MC_PM49 (8500 rpm, 60 V minimum) with the project's 50 ms torque time constant.
    fn default() -> Self {
        MotorParams {
            scale: 1.0,
            time_constant: 0.05,
            max_speed: 8500.0 * std::f64::consts::PI / 30.0,
            min_voltage: 60.0,
        }
    }
}

/// Which limit bounds the torque.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Limit {
    /// The request is within every limit.
    #[default]
    None = 0,
    /// The motor's torque envelope at this speed.
    Envelope = 1,
    /// The battery's discharge or charge power limit (T_m_bat).
    Battery = 2,
    /// Bus voltage below the controller's minimum: the drive is off.
    Undervoltage = 3,
    /// Speed above the drive's maximum: the drive is off.
    Overspeed = 4,
}

/// The torque window at the present speed and battery limits.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TorqueLimits {
    /// Largest torque allowed now [N·m], ≥ 0: min(T_max(ω), T_bat).
    pub max: f64,
    /// Most negative torque allowed now [N·m], ≤ 0: max(T_min(ω), T_bat).
    pub min: f64,
    /// What bounds `max`.
    pub max_by: Limit,
    /// What bounds `min`.
    pub min_by: Limit,
}

/// The motor with its one state, the lagged torque.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Motor {
    params: MotorParams,
    /// The maps, shared (read-only) with snapshots and copies.
    maps: fmi_export::Shared<MotorMaps>,
    torque: f64,
}

impl Motor {
    /// A motor at rest (zero torque).
    pub fn new(
        params: MotorParams,
        maps: impl Into<fmi_export::Shared<MotorMaps>>,
    ) -> Result<Self, String> {
        let checks = [
            ("scale", params.scale),
            ("time_constant", params.time_constant),
            ("max_speed", params.max_speed),
            ("min_voltage", params.min_voltage),
        ];
        if let Some((name, v)) = checks.iter().find(|(_, v)| v.is_nan() || *v <= 0.0) {
            return Err(format!("{name} = {v} must be positive"));
        }
        Ok(Motor {
            params,
            maps: maps.into(),
            torque: 0.0,
        })
    }

    /// Whether the motor's state is one its step can go on from: a finite shaft torque.
    pub fn check_state(&self) -> Result<(), String> {
        fmi_export::finite_state(&[("shaft torque [N.m]", self.torque)])
    }

    /// Present shaft torque [N·m], positive propelling.
    pub fn torque(&self) -> f64 {
        self.torque
    }

    /// The parameters.
    pub fn params(&self) -> &MotorParams {
        &self.params
    }

    /// The motoring and generating envelope at `speed`: (T_min ≤ 0, T_max ≥ 0) [N·m].
    pub fn envelope(&self, speed: f64) -> (f64, f64) {
        let w = speed.abs();
        if w > self.params.max_speed {
            return (0.0, 0.0);
        }
        let s = self.params.scale;
        (
            s * self.maps.min_torque.eval(w),
            s * self.maps.max_torque.eval(w),
        )
    }

    /// The most mechanical power the envelope allows at any speed up to the motor's maximum:
    /// (generating ≤ 0, motoring ≥ 0) [W], the motor's rating in both directions.
    pub fn peak_powers(&self) -> (f64, f64) {
        let (s, top) = (self.params.scale, self.params.max_speed);
        let peak = |t: &lookup::Table1D, sign: f64| {
            sign * s * t.scaled(sign).peak_product(0.0, top).unwrap_or(0.0)
        };
        (
            peak(&self.maps.min_torque, -1.0),
            peak(&self.maps.max_torque, 1.0),
        )
    }

    /// Efficiency η at (torque, speed), shaft to DC bus.
    pub fn efficiency(&self, torque: f64, speed: f64) -> f64 {
        self.maps
            .efficiency
            .eval(speed.abs(), torque / self.params.scale)
    }

    /// Electrical power drawn from the bus [W] (negative when generating), eq. (3) × e.
    pub fn electrical_power(&self, torque: f64, speed: f64) -> f64 {
        let at_speed = self.maps.efficiency.at_x(speed.abs());
        self.power_at(&at_speed, torque, speed)
    }

    /// [`Self::electrical_power`] with the efficiency map already located at `speed`.
    #[inline]
    fn power_at(&self, at_speed: &lookup::AtX, torque: f64, speed: f64) -> f64 {
        Self::power_with(at_speed.eval(torque / self.params.scale), torque, speed)
    }

    /// Electrical power [W] of `torque` at `speed` with efficiency `eta`.
    #[inline]
    fn power_with(eta: f64, torque: f64, speed: f64) -> f64 {
        let mechanical = torque * speed;
        if mechanical > 0.0 {
            mechanical / eta
        } else {
            mechanical * eta
        }
    }

    /// Bus current [A] for `torque` at `speed` and bus voltage `voltage`, eq. (3).
    pub fn current(&self, torque: f64, speed: f64, voltage: f64) -> f64 {
        if voltage < self.params.min_voltage {
            return 0.0;
        }
        self.electrical_power(torque, speed) / voltage
    }

    /// The torque window: envelope at `speed` intersected with the torques whose electrical
    /// power stays within the battery's discharge and charge limits (T_m_bat) [N·m, W].
    pub fn limits(
        &self,
        speed: f64,
        voltage: f64,
        max_discharge: f64,
        max_charge: f64,
    ) -> TorqueLimits {
        if voltage < self.params.min_voltage {
            return TorqueLimits {
                max: 0.0,
                min: 0.0,
                max_by: Limit::Undervoltage,
                min_by: Limit::Undervoltage,
            };
        }
        if speed.abs() > self.params.max_speed {
            return TorqueLimits {
                max: 0.0,
                min: 0.0,
                max_by: Limit::Overspeed,
                min_by: Limit::Overspeed,
            };
        }
        let (t_min, t_max) = self.envelope(speed);
        let at_speed = self.maps.efficiency.at_x(speed.abs());
        let (max, max_by) = self.battery_bound(&at_speed, speed, t_max, max_discharge);
        let (min, min_by) = self.battery_bound(&at_speed, speed, t_min, -max_charge);
        TorqueLimits {
            max,
            min,
            max_by,
            min_by,
        }
    }

    /// The torque of largest magnitude between 0 and `edge` whose electrical power does not
    /// pass `power` (the discharge limit, or minus the charge limit) [N·m, W]. At fixed speed
    /// the efficiency is linear in torque between the map's breakpoints, so the power is
    /// T·ω/η or T·ω·η with η linear: the crossing is found by walking the breakpoints out from
    /// zero and solved in closed form in the segment that holds it (electrical power is
    /// monotonic in torque at fixed speed).
    fn battery_bound(
        &self,
        at_speed: &lookup::AtX,
        speed: f64,
        edge: f64,
        power: f64,
    ) -> (f64, Limit) {
        let sign = edge.signum();
        let excess = |t: f64| sign * (self.power_at(at_speed, t, speed) - power);
        if excess(edge) <= 0.0 {
            return (edge, Limit::Envelope);
        }
        if excess(0.0) > 0.0 {
            return (0.0, Limit::Battery);
        }
        let s = self.params.scale;
        let q_edge = edge / s;
        // Segment ends in map torque (q = T / scale), from zero outward to the edge.
        let knots = at_speed.breakpoints();
        let beyond = |q: f64| q * sign > 0.0 && q * sign < q_edge * sign;
        let (mut inner, mut outer) = (0.0, q_edge);
        let n = knots.len();
        for i in 0..n {
            let j = if sign > 0.0 { i } else { n - 1 - i };
            let q = knots[j];
            if !beyond(q) {
                continue;
            }
            let eta = at_speed.at_breakpoint(j);
            if sign * (Self::power_with(eta, s * q, speed) - power) > 0.0 {
                outer = q;
                break;
            }
            inner = q;
        }
        // η = η0 + k·(q − q0) on [inner, outer]; mechanical power s·q·ω.
        let (eta0, eta1) = (at_speed.eval(inner), at_speed.eval(outer));
        let k = (eta1 - eta0) / (outer - inner);
        let c = eta0 - k * inner;
        let sw = s * speed;
        let q = if sw * q_edge > 0.0 {
            // s·q·ω / (c + k·q) = P
            power * c / (sw - power * k)
        } else {
            // s·q·ω·(c + k·q) = P: the root between the segment's ends.
            let (a, b) = (sw * k, sw * c);
            if a == 0.0 {
                power / b
            } else {
                // The two roots without cancellation; the one in the segment is the crossing.
                let d = (b * b + 4.0 * a * power).max(0.0).sqrt();
                let big = -0.5 * (b + b.signum() * d);
                let (r1, r2) = (-power / big, big / a);
                let within = |r: f64| (r - inner) * (r - outer) <= 0.0;
                if within(r1) || !within(r2) {
                    r1
                } else {
                    r2
                }
            }
        };
        // max then min, not clamp: NaN ends (a map or state beyond the finite) must not panic.
        let mut t = s * q.max(inner.min(outer)).min(inner.max(outer));
        // Rounding may leave the root a hair outside: step back to the side that fits.
        while excess(t) > 0.0 && t * sign > 0.0 {
            t -= 4.0 * f64::EPSILON * t;
        }
        (t, Limit::Battery)
    }

    /// Advances `dt` with the inputs held: the request is limited as in eq. (1)/(2), the
    /// torque follows it through the first-order lag (exactly, for the held target), and
    /// stays inside the envelope at the present speed. Returns the limits used.
    pub fn step(
        &mut self,
        request: f64,
        speed: f64,
        voltage: f64,
        max_discharge: f64,
        max_charge: f64,
        dt: f64,
    ) -> TorqueLimits {
        let lim = self.limits(speed, voltage, max_discharge, max_charge);
        if lim.max_by == Limit::Undervoltage || lim.max_by == Limit::Overspeed {
            self.torque = 0.0;
            return lim;
        }
        // max-then-min, not clamp: a state restored from corrupted bytes may hold limits
        // that cross, and a step must then give a number, not a panic.
        let target = request.max(lim.min).min(lim.max);
        self.torque = target + (self.torque - target) * (-dt / self.params.time_constant).exp();
        let (t_min, t_max) = self.envelope(speed);
        self.torque = self.torque.max(t_min).min(t_max);
        lim
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn motor() -> Motor {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
        let maps = MotorMaps::read(
            &data.join("motor_pm49_efficiency_map.csv"),
            &data.join("motor_pm49_torque_limits.csv"),
        )
        .unwrap();
        Motor::new(MotorParams::default(), maps).unwrap()
    }

    const RPM: f64 = std::f64::consts::PI / 30.0;

    #[test]
    fn envelope_and_efficiency_are_the_advisor_map() {
        let m = motor();
        assert_eq!(m.envelope(1000.0 * RPM), (-170.0, 274.4));
        let (_, t) = m.envelope(3000.0 * RPM);
        assert_relative_eq!(t, 155.9, epsilon = 1e-3);
        assert_eq!(m.envelope(9000.0 * RPM), (0.0, 0.0));
    }

    #[test]
    fn bus_current_follows_eq_3() {
        let m = motor();
        let (w, e) = (2000.0 * RPM, 300.0);
        let eta = m.efficiency(100.0, w);
        assert_relative_eq!(
            m.current(100.0, w, e),
            w * 100.0 / (e * eta),
            max_relative = 1e-12
        );
        let eta = m.efficiency(-100.0, w);
        assert_relative_eq!(
            m.current(-100.0, w, e),
            w * -100.0 * eta / e,
            max_relative = 1e-12
        );
    }

    #[test]
    fn the_lag_is_first_order_with_the_time_constant() {
        let mut m = motor();
        let w = 1000.0 * RPM;
        let mut t = 0.0;
        for k in 1..=20 {
            m.step(100.0, w, 300.0, 1e9, 1e9, 0.005);
            t += 0.005;
            assert_relative_eq!(
                m.torque(),
                100.0 * (1.0 - (-t / 0.05f64).exp()),
                max_relative = 1e-9
            );
            assert!(k < 20 || m.torque() > 86.0);
        }
    }

    #[test]
    fn torque_is_clipped_by_the_envelope_and_by_the_battery() {
        let mut m = motor();
        let w = 3000.0 * RPM;
        for _ in 0..100 {
            m.step(500.0, w, 300.0, 1e9, 1e9, 0.01);
        }
        assert_relative_eq!(m.torque(), m.envelope(w).1, max_relative = 1e-6);
        let lim = m.limits(w, 300.0, 20_000.0, 1e9);
        assert_eq!(lim.max_by, Limit::Battery);
        assert_relative_eq!(
            m.electrical_power(lim.max, w),
            20_000.0,
            max_relative = 1e-9
        );
        for _ in 0..100 {
            m.step(500.0, w, 300.0, 20_000.0, 1e9, 0.01);
        }
        assert_relative_eq!(
            m.electrical_power(m.torque(), w),
            20_000.0,
            max_relative = 1e-6
        );
        for _ in 0..200 {
            m.step(-500.0, w, 300.0, 1e9, 10_000.0, 0.01);
        }
        assert_relative_eq!(
            -m.electrical_power(m.torque(), w),
            10_000.0,
            max_relative = 1e-6
        );
    }

    #[test]
    fn the_battery_bound_is_the_largest_torque_within_the_power_limit() {
        let m = motor();
        for rpm in [300.0, 1000.0, 2500.0, 4000.0, 6500.0] {
            let w = rpm * RPM;
            for limit in [2_000.0, 10_000.0, 30_000.0] {
                let lim = m.limits(w, 300.0, limit, limit);
                for (t, sign, by) in [(lim.max, 1.0, lim.max_by), (lim.min, -1.0, lim.min_by)] {
                    let drawn = |t: f64| sign * m.electrical_power(t, w);
                    assert!(drawn(t) <= limit, "{rpm} rpm: {} W over {limit}", drawn(t));
                    if by == Limit::Battery {
                        assert_relative_eq!(drawn(t), limit, max_relative = 1e-8);
                        assert!(drawn(t * (1.0 + 1e-6)) > limit);
                    }
                }
            }
        }
    }

    #[test]
    fn the_drive_trips_below_minimum_voltage() {
        let mut m = motor();
        m.step(100.0, 100.0, 300.0, 1e9, 1e9, 1.0);
        let lim = m.step(100.0, 100.0, 50.0, 1e9, 1e9, 0.01);
        assert_eq!(lim.max_by, Limit::Undervoltage);
        assert_eq!(m.torque(), 0.0);
        assert_eq!(m.current(100.0, 100.0, 50.0), 0.0);
    }

    #[test]
    fn scaling_multiplies_torque_at_the_same_efficiency() {
        let mut big = motor();
        big.params.scale = 2.0;
        let m = motor();
        assert_eq!(big.envelope(500.0).1, 2.0 * m.envelope(500.0).1);
        assert_eq!(big.efficiency(200.0, 300.0), m.efficiency(100.0, 300.0));
    }
}
