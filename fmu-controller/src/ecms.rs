//! Adaptive ECMS, the equivalent consumption minimisation strategy (Paganelli et al. 2002; the
//! adaptive equivalence factor of Onori, Serrao and Rizzoni, *Hybrid Electric Vehicles: Energy
//! Management Strategies*, 2016, ch. 5): at every step the split of the driver's request that
//! minimises fuel power plus s(t) × electrical power, with the engine's fuel map, the torque
//! converter's slip and the motor's efficiency map, and s adapted on the SOC error so that the
//! pack is charge sustaining. Causal: nothing of the cycle ahead is known.

use crate::plant::PlantMaps;
use serde::{Deserialize, Serialize};

/// What a watt of unmet request costs in the minimisation [W/W]: more than any fuel.
const SHORTFALL_PRICE: f64 = 1.0e3;

/// The strategy's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EcmsParams {
    /// Equivalence factor at the SOC target [1]: fuel power per electrical power.
    pub s0: f64,
    /// Change of the factor per unit SOC below the target [1].
    pub kp: f64,
    /// Change of the factor per unit SOC × second below the target [1/s].
    pub ki: f64,
    /// The SOC the factor steers to [1].
    pub soc_target: f64,
    /// Engine speeds tried between the turbine's (or idle) and the governor's [1].
    pub candidates: usize,
    /// Added to the cost of running the engine while it is off [W]: a start pays its cranking,
    /// its idling until the gear is in, and its minimum on time.
    pub start_penalty: f64,
    /// Stored over electrical energy when charging [1]: the pack's coulombic efficiency (0.9)
    /// and its resistance; a watt spent discharging counts in full.
    pub charge_efficiency: f64,
}

impl Default for EcmsParams {
    /// s0 = 1 / (0.40 × 0.90): electrical energy is worth the fuel that makes it at the V6's
    /// best efficiency (≈ 210 g/kWh) through one motor pass. The start penalty, kp and ki were
    /// chosen on HWFET and the heavy-duty UDDS, never on FUDS, which Table 1 reports
    /// (docs/studies/ecms_tuning.toml): of 80 designs, the one of least charge-balanced fuel
    /// over both whose runs end within ±0.02 of their start SOC.
    fn default() -> Self {
        EcmsParams {
            s0: 2.8,
            kp: 20.0,
            ki: 0.0,
            soc_target: 0.6,
            candidates: 41,
            start_penalty: 0.0,
            charge_efficiency: 0.87,
        }
    }
}

/// The decision of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    /// Engine and motor shaft powers [W]; the engine 0 when it should be off.
    pub p_e: f64,
    pub p_m: f64,
    /// The equivalence factor used [1].
    pub s: f64,
}

/// The strategy's memory: the SOC error's integral.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Ecms {
    integral: f64,
}

impl Ecms {
    /// Whether the equivalence factor's integrator is a number.
    pub(crate) fn check(&self) -> Result<(), String> {
        fmi_export::finite_state(&[("ECMS integrator", self.integral)])
    }

    /// The equivalence factor at `soc` after a step `h` [1], never below 0.
    pub fn factor(&mut self, p: &EcmsParams, soc: f64, h: f64) -> f64 {
        let error = p.soc_target - soc;
        self.integral += error * h;
        (p.s0 + p.kp * error + p.ki * self.integral).max(0.0)
    }

    /// The split of a traction request `p_req` > 0 [W] that minimises fuel power + s × motor
    /// electrical power: the engine drives the converter, whose turbine turns at `w_t` (the
    /// gear's input speed), at a pump speed that sets its torque; the turbine's power reaches
    /// the output, the motor (at `w_m`, within [`p_m_min`, `p_m_max`]) gives the rest.
    /// `p_e` is the engine's shaft power, within `p_e_max`: the converter's pump torque and the
    /// transmission's charging pump's, which the engine drives as well. When no split meets the request, the
    /// one closest to it. With the engine off (`running` false), its candidates pay the start
    /// penalty. `plant` is the controller's model of the engine, converter and motor, `idle`
    /// the engine's idle speed [rad/s].
    #[allow(clippy::too_many_arguments)]
    pub fn choose(
        plant: &PlantMaps,
        idle: f64,
        p: &EcmsParams,
        running: bool,
        s: f64,
        p_req: f64,
        w_t: f64,
        w_m: f64,
        p_m_max: f64,
        p_m_min: f64,
        p_e_max: f64,
    ) -> Choice {
        let lhv = plant.engine.params().fuel_lhv;
        let electric = |p_m: f64| {
            let e = plant.motor.electrical_power(p_m / w_m, w_m);
            if e < 0.0 {
                e * p.charge_efficiency
            } else {
                e
            }
        };
        // Power the truck cannot deliver is priced far above any fuel: a split that meets the
        // request always wins over one that does not, and the one that comes closest otherwise.
        let cost = |fuel_power: f64, delivered: f64, p_m: f64| {
            fuel_power + s * electric(p_m) + SHORTFALL_PRICE * (p_req - delivered - p_m).max(0.0)
        };
        let motor_only = p_req.min(p_m_max);
        let mut best = (cost(0.0, 0.0, motor_only), 0.0, motor_only);
        let engine = &plant.engine;
        let governed = engine.params().governor.governed_speed;
        // The converter ties the engine's torque to its speed: each pump speed from the
        // turbine's (or idle) to the governor's is one candidate, its torque read off the
        // converter directly.
        let low = w_t.max(idle);
        let n = p.candidates.max(2);
        for i in 0..n {
            let w_e = low + (governed - low) * i as f64 / (n - 1) as f64;
            let (t_pump, t_turbine) = plant.converter.torques(w_e, w_t);
            let t_e = t_pump + plant.charging_pump_torque;
            let p_e = t_e * w_e;
            if t_pump <= 0.0 || p_e > p_e_max {
                continue;
            }
            let Some(fuel) = engine.steady_fuel_rate(w_e, t_e) else {
                continue;
            };
            let delivered = t_turbine * w_t;
            // max then min, not clamp: limits that cross (or are NaN) must not panic.
            let p_m = (p_req - delivered).max(p_m_min).min(p_m_max);
            let start = if running { 0.0 } else { p.start_penalty };
            let c = cost(fuel * lhv + start, delivered, p_m);
            if c < best.0 {
                best = (c, p_e, p_m);
            }
        }
        Choice {
            p_e: best.1,
            p_m: best.2,
            s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::tests::hybrid;

    fn plant() -> PlantMaps {
        (*hybrid().maps).clone()
    }

    const RPM: f64 = std::f64::consts::PI / 30.0;
    const IDLE: f64 = 800.0 * RPM;

    #[test]
    fn a_dear_battery_makes_the_engine_carry_and_charge_a_cheap_one_makes_the_motor_drive() {
        let (p, plant) = (EcmsParams::default(), plant());
        let (w_t, w_m) = (1400.0 * RPM, 3000.0 * RPM);
        let cheap = Ecms::choose(
            &plant, IDLE, &p, true, 0.5, 20e3, w_t, w_m, 49e3, -45e3, 117e3,
        );
        assert_eq!((cheap.p_e, cheap.p_m), (0.0, 20e3), "electric driving");
        let dear = Ecms::choose(
            &plant, IDLE, &p, true, 6.0, 20e3, w_t, w_m, 49e3, -45e3, 117e3,
        );
        assert!(
            dear.p_e > 20e3 && dear.p_m < 0.0,
            "the engine also charges: {dear:?}"
        );
    }

    /// The engine drives the transmission's charging pump besides the converter: ECMS prices
    /// and commands it, as the plant and the DP carry it (issue 41, item 10).
    #[test]
    fn the_engine_power_ecms_asks_carries_the_charging_pump() {
        let p = EcmsParams::default();
        let with = plant();
        assert_eq!(with.charging_pump_torque, 6.12);
        let without = PlantMaps {
            charging_pump_torque: 0.0,
            ..with.clone()
        };
        let (w_t, w_m) = (1400.0 * RPM, 3000.0 * RPM);
        let choose = |plant: &PlantMaps| {
            Ecms::choose(
                plant, IDLE, &p, true, 6.0, 40e3, w_t, w_m, 49e3, -45e3, 117e3,
            )
        };
        let (a, b) = (choose(&with), choose(&without));
        // The same pump speed is best either way; the engine then gives 6.12 N·m more at it.
        let pump_speed = (a.p_e - b.p_e) / 6.12;
        assert!(
            (w_t.max(IDLE)..=2700.0 * RPM).contains(&pump_speed),
            "{a:?} vs {b:?}: {} rpm",
            pump_speed / RPM
        );
    }

    #[test]
    fn a_request_beyond_the_motor_needs_the_engine_and_the_split_stays_in_the_limits() {
        let (p, plant) = (EcmsParams::default(), plant());
        let c = Ecms::choose(
            &plant,
            IDLE,
            &p,
            true,
            0.5,
            90e3,
            1800.0 * RPM,
            4000.0 * RPM,
            49e3,
            -45e3,
            117e3,
        );
        assert!(c.p_e >= 90e3 - 49e3 && c.p_m <= 49e3 + 1e-6, "{c:?}");
        // Beyond both, near standstill: the engine against a stalled converter, the motor at
        // its most.
        let c = Ecms::choose(
            &plant,
            IDLE,
            &p,
            true,
            2.8,
            166e3,
            50.0 * RPM,
            300.0 * RPM,
            49e3,
            -45e3,
            117e3,
        );
        assert!(c.p_e > 0.0 && c.p_m == 49e3, "{c:?}");
    }

    #[test]
    fn the_factor_rises_below_the_target_and_falls_above_it() {
        let p = EcmsParams::default();
        let (mut low, mut high) = (Ecms::default(), Ecms::default());
        assert!(low.factor(&p, 0.55, 1.0) > p.s0);
        assert!(high.factor(&p, 0.65, 1.0) < p.s0);
        assert_eq!(Ecms::default().factor(&p, 0.6, 1.0), p.s0);
    }
}
