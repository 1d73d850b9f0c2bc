//! The hydraulic torque converter: pump torque `T_p = C(SR)·ω_p²` with the capacity factor
//! `C = 1/K²` over the speed ratio `SR = ω_turbine/ω_pump`, turbine torque `T_t = TR(SR)·T_p`.
//!
//! Drive (SR < 1) follows the drive table: by default the medium-duty converter of
//! `torque_converter_medium_duty.csv` (stall torque ratio 1.96, full-load stall of the 7.3 L at
//! 1800 rpm, a fluid coupling's capacity above the coupling point). C reaches zero at SR = 1,
//! where a converter transmits no torque, and turns negative in coast (SR > 1, the turbine drives
//! the pump) along the coast table. Torque is continuous through SR = 1, so a converter near
//! coupling does not chatter.
//!
//! Near coupling a fluid coupling is stiff: a few per cent of slip carry the engine's torque.
//! [`TorqueConverter::pump_torque_slope`] tells the engine how stiff, so that it can integrate
//! its speed implicitly against the converter (see `fmu-engine`), whatever the table.

use lookup::{DataError, DataFile, Table1D};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Pump speed below which the converter is taken as stopped (no torque) [rad/s].
const STOPPED: f64 = 1e-3;

/// The largest capacity a table may reach, over the stall capacity: K never below half its
/// stall value (a converter's K rises from stall to coupling).
const MAX_CAPACITY: f64 = 4.0;

/// The steepest capacity slope a table may have per unit speed ratio, over the stall capacity:
/// a fluid coupling carrying its stall capacity at 1 % slip. Steeper, the converter near
/// coupling joins the engine to the turbine more stiffly than a co-simulation step of the two
/// FMUs resolves (the audit misses energy), so such a table is refused.
const MAX_CAPACITY_SLOPE: f64 = 100.0;

/// Capacity and torque ratio over speed ratio.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TorqueConverter {
    /// C(SR) = sign/K² [N·m/(rad/s)²]: positive in drive, zero at SR = 1, negative in coast.
    capacity: Table1D,
    /// Turbine over pump torque.
    torque_ratio: Table1D,
}

impl TorqueConverter {
    /// Reads drive (`speed_ratio`, `torque_ratio`, `K_input_rad_s_per_sqrtNm`, SR < 1 used) and
    /// coast (`speed_ratio` > 1, `torque_ratio`, `K_input_rad_s_per_sqrtNm`) tables; every K is
    /// multiplied by `k_scale`.
    pub fn read(drive: &Path, coast: &Path, k_scale: f64) -> Result<Self, DataError> {
        let d = DataFile::read(drive)?;
        let c = DataFile::read(coast)?;
        if k_scale.is_nan() || k_scale <= 0.0 {
            return Err(d.table_error(format!("K scale {k_scale} must be positive")));
        }
        let mut rows: Vec<(f64, f64, f64)> = Vec::new();
        for (file, drive_side) in [(&d, true), (&c, false)] {
            let sr = file.column("speed_ratio")?;
            let tr = file.column("torque_ratio")?;
            let k = file.column("K_input_rad_s_per_sqrtNm")?;
            for (row, ((&s, &t), &k)) in sr.iter().zip(tr).zip(k).enumerate() {
                if drive_side != (s < 1.0) {
                    continue;
                }
                if k.is_nan() || t.is_nan() || k <= 0.0 || t < 0.0 || s < 0.0 {
                    return Err(file.table_error(format!(
                        "data row {}: speed ratio {s}, torque ratio {t} and K {k} must be a speed ratio >= 0, a torque ratio >= 0 and a K > 0",
                        row + 1
                    )));
                }
                let cap = 1.0 / (k * k_scale).powi(2);
                rows.push((s, if drive_side { cap } else { -cap }, t));
            }
        }
        rows.push((1.0, 0.0, 1.0));
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        let stall = rows[0].1;
        if rows[0].0 != 0.0 || stall <= 0.0 {
            return Err(d.table_error("the drive table must start at speed ratio 0 (stall)"));
        }
        if let Some(r) = rows.iter().find(|r| r.1 > MAX_CAPACITY * stall) {
            return Err(d.table_error(format!(
                "at speed ratio {} the capacity 1/K^2 = {:.4} is more than {MAX_CAPACITY} times the stall capacity {:.4} (K below half its stall value)",
                r.0, r.1, stall
            )));
        }
        for w in rows.windows(2) {
            let slope = (w[1].1 - w[0].1) / (w[1].0 - w[0].0);
            if slope.abs() > MAX_CAPACITY_SLOPE * stall {
                let file = if w[1].0 <= 1.0 { &d } else { &c };
                return Err(file.table_error(format!(
                    "between speed ratios {} and {} the capacity 1/K^2 changes from {:.4} to {:.4}, a slope {:.3} per unit speed ratio, more than {MAX_CAPACITY_SLOPE} times the stall capacity {:.4}: steeper than a fluid coupling carrying its stall capacity at 1 % slip, which joins engine and turbine more stiffly than the co-simulation resolves",
                    w[0].0, w[1].0, w[0].1, w[1].1, slope, stall
                )));
            }
        }
        let sr: Vec<f64> = rows.iter().map(|r| r.0).collect();
        let capacity = Table1D::new(sr.clone(), rows.iter().map(|r| r.1).collect())
            .map_err(|e| d.table_error(e))?;
        let torque_ratio =
            Table1D::new(sr, rows.iter().map(|r| r.2).collect()).map_err(|e| d.table_error(e))?;
        Ok(TorqueConverter {
            capacity,
            torque_ratio,
        })
    }

    /// (pump torque, turbine torque) [N·m] for pump and turbine speeds [rad/s].
    #[inline]
    pub fn torques(&self, pump: f64, turbine: f64) -> (f64, f64) {
        if pump < STOPPED {
            return (0.0, 0.0);
        }
        // Both tables are built on one speed-ratio axis: located once.
        let at = lookup::locate(self.capacity.x(), turbine / pump);
        let t_pump = self.capacity.eval_located(at) * pump * pump;
        (t_pump, self.torque_ratio.eval_located(at) * t_pump)
    }

    /// ∂T_pump/∂ω_pump at pump and turbine speeds [N·m·s/rad]: how stiffly the converter holds
    /// the engine, `2·C·ω_p − C'(SR)·ω_t`; never below 0 (a negative slope would not damp the
    /// engine and is left to its explicit part).
    #[inline]
    pub fn pump_torque_slope(&self, pump: f64, turbine: f64) -> f64 {
        if pump < STOPPED {
            return 0.0;
        }
        let sr = turbine / pump;
        (2.0 * self.capacity.eval(sr) * pump - self.capacity.slope(sr) * turbine).max(0.0)
    }

    /// How the pump speed that carries a held pump torque moves with the turbine speed,
    /// dω_p/dω_t = −(∂T_p/∂ω_t)/(∂T_p/∂ω_p) = −C'(SR)·ω_p / (2C·ω_p − C'(SR)·ω_t) [1]: 0 at
    /// stall, where the pump turns at the speed its torque sets whatever the turbine does, up to
    /// about 1/SR in the coupling range, where the pump follows the turbine. For quasi-static
    /// models (dynamic programming): how fast an engine in gear accelerates with the truck.
    pub fn pump_speed_follow(&self, pump: f64, turbine: f64) -> f64 {
        if pump < STOPPED {
            return 0.0;
        }
        let sr = turbine / pump;
        let (c, dc) = (self.capacity.eval(sr), self.capacity.slope(sr));
        let stiffness = 2.0 * c * pump - dc * turbine;
        if stiffness > 0.0 {
            (-dc * pump / stiffness).max(0.0)
        } else {
            0.0
        }
    }

    /// The pump speed at which the converter carries `pump_torque` (> 0, drive) with the turbine
    /// at `turbine` ≥ 0 [rad/s], by bisection on the monotonic drive characteristic; `None` if it
    /// would exceed `max_pump`. For quasi-static models (dynamic programming).
    pub fn pump_speed(&self, turbine: f64, pump_torque: f64, max_pump: f64) -> Option<f64> {
        let carried = |w: f64| self.torques(w, turbine).0;
        if pump_torque <= 0.0 || carried(max_pump) < pump_torque {
            return None;
        }
        let (mut lo, mut hi) = (turbine.max(STOPPED), max_pump);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if carried(mid) < pump_torque {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(hi)
    }

    /// Stall capacity K = ω_p/√T_p at SR = 0 [rad/s/√(N·m)].
    pub fn stall_k(&self) -> f64 {
        1.0 / self.capacity.eval(0.0).sqrt()
    }

    /// Torque ratio at stall.
    pub fn stall_torque_ratio(&self) -> f64 {
        self.torque_ratio.eval(0.0)
    }

    /// Speed ratio of pump and turbine speeds (0 when the pump stands).
    pub fn speed_ratio(pump: f64, turbine: f64) -> f64 {
        if pump < STOPPED {
            0.0
        } else {
            turbine / pump
        }
    }

    /// Torque ratio at a speed ratio.
    pub fn torque_ratio(&self, speed_ratio: f64) -> f64 {
        self.torque_ratio.eval(speed_ratio)
    }
}

#[cfg(test)]
mod tests {
    use crate::model::tests::converter;

    #[test]
    fn the_pump_follows_the_turbine_as_the_held_torque_says() {
        let tc = converter();
        // At a held pump torque, the pump speed's change with the turbine's, by finite
        // differences of the converter's own solution.
        for (turbine, torque) in [(20.0, 300.0), (120.0, 200.0), (160.0, 150.0), (180.0, 60.0)] {
            let w = |t: f64| tc.pump_speed(t, torque, 400.0).unwrap();
            let h = 0.01;
            let numeric = (w(turbine + h) - w(turbine - h)) / (2.0 * h);
            let analytic = tc.pump_speed_follow(w(turbine), turbine);
            assert!(
                (analytic - numeric).abs() < 0.02 + 0.02 * numeric.abs(),
                "turbine {turbine} rad/s, {torque} N·m: {analytic} against {numeric}"
            );
        }
        // Near stall the pump hardly follows; in the coupling range about one for one.
        let stall = tc.pump_speed_follow(tc.pump_speed(5.0, 300.0, 400.0).unwrap(), 5.0);
        let coupling = tc.pump_speed_follow(tc.pump_speed(180.0, 60.0, 400.0).unwrap(), 180.0);
        assert!(stall < 0.2 && coupling > 0.8, "{stall}, {coupling}");
    }
}
