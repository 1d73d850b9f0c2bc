//! The road load at a steady speed, as a quasi-static reckoning takes it: the controller's
//! driver feeds it forward and the DP's stages carry it. The vehicle model itself resolves the
//! same forces dynamically, with its own fades near standstill.

use crate::model::GRAVITY;

/// The resistances of a truck of `mass` [kg]: aero drag ½ρC_dA [kg/m] and the rolling
/// resistance coefficient [1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyRoadLoad {
    pub mass: f64,
    pub aero_coefficient: f64,
    pub rolling_resistance: f64,
}

impl SteadyRoadLoad {
    /// Aero drag at `speed` [m/s], and rolling resistance and grade on a road of grade sine
    /// `sin` and cosine `cos` weighted by `moving` (1 moving, 0 standing, where the brakes
    /// hold the truck on the hill) [N].
    pub fn force(&self, speed: f64, sin: f64, cos: f64, moving: f64) -> f64 {
        self.aero_coefficient * speed * speed
            + (self.rolling_resistance * cos + sin) * self.mass * GRAVITY * moving
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_steady_road_load_is_drag_rolling_and_grade_and_none_of_the_last_two_standing() {
        let r = SteadyRoadLoad {
            mass: 7000.0,
            aero_coefficient: 3.0,
            rolling_resistance: 0.009,
        };
        let level = r.force(20.0, 0.0, 1.0, 1.0);
        assert!((level - (3.0 * 400.0 + 0.009 * 7000.0 * GRAVITY)).abs() < 1e-9);
        let (sin, cos) = 0.03f64.atan().sin_cos();
        let hill = r.force(20.0, sin, cos, 1.0);
        assert!((hill - level - 7000.0 * GRAVITY * (sin + 0.009 * (cos - 1.0))).abs() < 1e-9);
        assert_eq!(r.force(0.0, sin, cos, 0.0), 0.0);
    }
}
