//! The 4-speed automatic: the paper's ratio sets, gear efficiencies and churning losses.
//!
//! Churning loss on the input shaft in gear g: `T = R1g·ω + R2g·ω²` [N·m] with ω the input
//! (turbine) speed in rad/s; the paper gives the coefficients R1x, R2x but not the formula, and
//! this form gives 3–7 N·m (0.5–2 kW) over the engine's speed range for every gear.
//!
//! Shifts are clutch to clutch, as in the AT-545's planetary gearbox: each gear has its clutch;
//! the shift's timing and clutch capacity are here, its dynamics in the driveline model.

use serde::{Deserialize, Serialize};

/// Which of the paper's ratio sets (Table 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RatioSet {
    /// 3.45 / 2.24 / 1.41 / 1.00, for the 7.3 L V8.
    Conventional = 1,
    /// 2.59 / 1.68 / 1.06 / 0.75, for the hybrid's V6.
    Hybrid = 2,
}

impl RatioSet {
    /// The set the driveline's `ratio_set` parameter names: 2 the hybrid's, else the
    /// conventional one (the model description bounds it to 1–2).
    pub fn of_parameter(ratio_set: i32) -> RatioSet {
        if ratio_set == 2 {
            RatioSet::Hybrid
        } else {
            RatioSet::Conventional
        }
    }

    /// The four ratios, input over output speed.
    pub fn ratios(self) -> [f64; 4] {
        match self {
            RatioSet::Conventional => [3.45, 2.24, 1.41, 1.00],
            RatioSet::Hybrid => [2.59, 1.68, 1.06, 0.75],
        }
    }
}

/// Gearbox parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GearboxParams {
    pub ratios: [f64; 4],
    /// Mesh efficiency per gear, applied in the direction power flows.
    pub efficiency: [f64; 4],
    /// R1 per gear [N·m·s/rad].
    pub churn_linear: [f64; 4],
    /// R2 per gear [N·m·s²/rad²].
    pub churn_quadratic: [f64; 4],
    /// Torque phase: the oncoming (or offgoing) clutch's torque ramps in (out) [s].
    pub torque_phase: f64,
    /// Inertia phase: the slipping clutch brings the input shaft to the new gear's speed [s].
    pub inertia_phase: f64,
    /// Torque each shift clutch holds at most, at the input shaft [N·m].
    pub clutch_capacity: f64,
}

impl Default for GearboxParams {
    /// Paper Table 2, conventional ratios.
    fn default() -> Self {
        GearboxParams {
            ratios: RatioSet::Conventional.ratios(),
            efficiency: [0.9893, 0.966, 0.9957, 1.0],
            churn_linear: [0.0192, 0.015, 0.031, 0.0367],
            churn_quadratic: [1.361e-5, 5.719e-6, -3.189e-5, -4.177e-5],
            torque_phase: 0.15,
            inertia_phase: 0.4,
            clutch_capacity: 2500.0,
        }
    }
}

impl GearboxParams {
    /// Ratio of gear 1–4.
    pub fn ratio(&self, gear: u8) -> f64 {
        self.ratios[gear as usize - 1]
    }

    /// Churning torque on the input shaft in gear 1–4 at input speed `w`, never negative [N·m].
    pub fn churn(&self, gear: u8, w: f64) -> f64 {
        let g = gear as usize - 1;
        let w = w.abs();
        (self.churn_linear[g] * w + self.churn_quadratic[g] * w * w).max(0.0) * w.signum()
    }

    /// Output torque from mesh input torque `t_in` in gear 1–4: `i·η·T` when the input drives,
    /// `i·T/η` when the output drives the input [N·m].
    pub fn output_torque(&self, gear: u8, t_in: f64) -> f64 {
        let g = gear as usize - 1;
        let eta = self.efficiency[g];
        self.ratios[g] * if t_in >= 0.0 { eta * t_in } else { t_in / eta }
    }
}
