//! How P_e_on and P_m_a are derived from the engine's BSFC map, which the paper only draws.
//!
//! For each power P, the best BSFC the engine can reach at any speed of its operating range
//! (1000–2400 rpm, torque within full load) traces the engine's efficiency against power. The
//! engine is "efficient" where that best BSFC is close to the engine's minimum:
//! `P_e_on` is the lowest power with best BSFC within 25 % of the minimum (80 % of the peak
//! efficiency), `P_m_a` the highest power within 10 % (the upper edge of the best island).

/// A steady fuel rate [kg/s] at (speed [rad/s], torque [N·m]), `None` above full load.
pub trait FuelMap {
    fn fuel_rate(&self, speed: f64, torque: f64) -> Option<f64>;
}

impl<F: Fn(f64, f64) -> Option<f64>> FuelMap for F {
    fn fuel_rate(&self, speed: f64, torque: f64) -> Option<f64> {
        self(speed, torque)
    }
}

/// Best BSFC [kg/J] over `speeds` at each of `powers` [W] (None where no speed reaches it).
pub fn best_bsfc(map: &impl FuelMap, speeds: &[f64], powers: &[f64]) -> Vec<Option<f64>> {
    powers
        .iter()
        .map(|&p| {
            speeds
                .iter()
                .filter_map(|&w| map.fuel_rate(w, p / w).map(|f| f / p))
                .min_by(f64::total_cmp)
        })
        .collect()
}

/// (P_e_on, P_m_a) [W] by the rule above, interpolated between grid powers.
pub fn derive(map: &impl FuelMap, speeds: &[f64], powers: &[f64]) -> (f64, f64) {
    let best = best_bsfc(map, speeds, powers);
    let min = best.iter().flatten().copied().fold(f64::INFINITY, f64::min);
    let ratio: Vec<(f64, f64)> = powers
        .iter()
        .zip(&best)
        .filter_map(|(&p, b)| b.map(|b| (p, b / min)))
        .collect();
    let crossing = |limit: f64, rising: bool| -> f64 {
        let pairs = ratio.windows(2);
        let hit = |w: &&[(f64, f64)]| {
            if rising {
                w[0].1 <= limit && w[1].1 > limit
            } else {
                w[0].1 > limit && w[1].1 <= limit
            }
        };
        let w = if rising {
            pairs.rev().find(hit)
        } else {
            pairs.clone().find(hit)
        };
        let w = w.expect("the best-BSFC curve crosses the limit");
        w[0].0 + (w[1].0 - w[0].0) * (limit - w[0].1) / (w[1].1 - w[0].1)
    };
    (crossing(1.25, false), crossing(1.10, true))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rule_based::Thresholds;
    use fmu_engine::{CylinderMap, Engine, EngineParams, MapData};
    use std::path::Path;

    #[test]
    fn the_default_thresholds_are_the_v6_map_derivation() {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
        let d = MapData::read(
            &data.join("engine_7p3L_fuel_map.csv"),
            &data.join("engine_7p3L_max_torque.csv"),
            8,
        )
        .unwrap();
        let v6 = Engine::new(
            EngineParams {
                cylinders: 6,
                ..Default::default()
            },
            CylinderMap::from_data(&d).unwrap(),
            100.0,
        )
        .unwrap();
        let rpm = std::f64::consts::PI / 30.0;
        let speeds: Vec<f64> = (0..=140)
            .map(|k| (1000.0 + 10.0 * k as f64) * rpm)
            .collect();
        let powers: Vec<f64> = (1..=130).map(|k| k as f64 * 1e3).collect();
        let (p_e_on, p_m_a) = derive(
            &|w: f64, t: f64| v6.steady_fuel_rate(w, t),
            &speeds,
            &powers,
        );
        let t = Thresholds::default();
        assert!(
            (p_e_on - t.p_e_on).abs() < 500.0,
            "derived P_e_on {p_e_on} W"
        );
        assert!((p_m_a - t.p_m_a).abs() < 500.0, "derived P_m_a {p_m_a} W");
    }
}
