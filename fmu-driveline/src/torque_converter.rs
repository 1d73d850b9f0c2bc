//! The hydraulic torque converter: pump torque `T_p = C(SR)·ω_p²` with the capacity factor
//! `C = 1/K²` over the speed ratio `SR = ω_turbine/ω_pump`, turbine torque `T_t = TR(SR)·T_p`.
//!
//! Drive (SR < 1) follows the JDM/ADVISOR table with its capacity scaled to a medium-duty unit;
//! C falls to zero at SR = 1, where a converter transmits no torque, and turns negative in coast
//! (SR > 1, the turbine drives the pump) along ADVISOR's overrun table. Torque is continuous
//! through SR = 1, so a converter near coupling does not chatter.

use lookup::{DataError, DataFile, Table1D};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Pump speed below which the converter is taken as stopped (no torque) [rad/s].
const STOPPED: f64 = 1e-3;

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
            for ((&s, &t), &k) in sr.iter().zip(tr).zip(k) {
                if drive_side != (s < 1.0) || k <= 0.0 {
                    continue;
                }
                let cap = 1.0 / (k * k_scale).powi(2);
                rows.push((s, if drive_side { cap } else { -cap }, t));
            }
        }
        rows.push((1.0, 0.0, 1.0));
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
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
        let sr = turbine / pump;
        let t_pump = self.capacity.eval(sr) * pump * pump;
        (t_pump, self.torque_ratio.eval(sr) * t_pump)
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
