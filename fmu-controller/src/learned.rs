//! Rules learned from the dynamic programme (the paper's stated next step): the DP's optimal
//! engine on/off and engine power over FUDS and HWFET, fitted (`hevesim learn`) as thresholds
//! in the rule-based controller's own terms — a power line that may move with SOC and a speed
//! below which the engine may stay off, and an engine power that follows the request and the
//! SOC error. The defaults are that fit, and a test refits and compares: the engine on above
//! 10 kW of request + 400 kW per unit SOC above 0.6, at any speed (the speed threshold lands at
//! 0, the grid's lowest), delivering 0.849 × the request + 8.9 kW + 106.6 kW × (0.6 − SOC) (the
//! fit on issue 40's simplified model, whose pack and rotating parts follow the truck's: the
//! power law now carries charge as well as the on-line).

use serde::{Deserialize, Serialize};

/// The learned rules' parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearnedRules {
    /// The engine runs when the request exceeds `p_on + p_on_soc × (SOC − soc_target)` [W] …
    pub p_on: f64,
    /// … [W per unit SOC] …
    pub p_on_soc: f64,
    /// … and the truck is at least this fast [m/s].
    pub v_on: f64,
    /// Engine power when on: `gain × P_req + offset + soc_gain × (soc_target − SOC)` [1, W, W].
    pub gain: f64,
    pub offset: f64,
    pub soc_gain: f64,
    /// The SOC both laws are centred on [1].
    pub soc_target: f64,
}

impl Default for LearnedRules {
    /// The fit over the DP's plans for FUDS and HWFET from SOC 0.6 (`hevesim learn`).
    fn default() -> Self {
        LearnedRules {
            p_on: 10_000.0,
            p_on_soc: 400_000.0,
            v_on: 0.0,
            gain: 0.8488,
            offset: 8_861.0,
            soc_gain: 106_559.0,
            soc_target: 0.6,
        }
    }
}

impl LearnedRules {
    /// Whether the rules want the engine on for request `p_req` [W] at `speed` [m/s] and `soc`.
    pub fn engine_wanted(&self, p_req: f64, speed: f64, soc: f64) -> bool {
        p_req > self.p_on + self.p_on_soc * (soc - self.soc_target) && speed >= self.v_on
    }

    /// The engine's power when it runs [W], never below 0.
    pub fn engine_power(&self, p_req: f64, soc: f64) -> f64 {
        (self.gain * p_req + self.offset + self.soc_gain * (self.soc_target - soc)).max(0.0)
    }

    /// The engine's share [W] of a traction request `p_req` > 0 at `speed` and `soc`, the motor
    /// able to give `p_m_min`..`p_m_max` now and the engine `p_e_max`: on when the rules want it
    /// or the motor alone falls short, then at least what the motor cannot give and at most the
    /// engine's rating (which wins when the two cross: the truck then falls short, as under the
    /// rules) and what the motor can absorb. The one law the controller FMU and the DP's causal
    /// runner both apply.
    pub fn engine_share(
        &self,
        p_req: f64,
        speed: f64,
        soc: f64,
        (p_m_min, p_m_max): (f64, f64),
        p_e_max: f64,
    ) -> f64 {
        if self.engine_wanted(p_req, speed, soc) || p_req > p_m_max {
            // max then min, not clamp: limits that cross must not panic.
            self.engine_power(p_req, soc)
                .max(p_req - p_m_max)
                .min(p_e_max.min(p_req - p_m_min))
                .max(0.0)
        } else {
            0.0
        }
    }
}
