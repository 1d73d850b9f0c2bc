//! Vehicle physics, free of FMI.
//!
//! States `[v, ω, z_s, ż_s, z_u, ż_u]` (and position, integrated alongside): body speed, driven
//! wheel speed, and the heave of the rear sprung mass share and of the rear unsprung mass. The
//! rear tyre's normal load comes from the tyre deflection, so heave and load transfer change the
//! force the tyre can transmit; the longitudinal tyre force saturates at μ times that load.
//!
//! ```text
//! m·dv/dt     = F_x − ½ρC_dA·v|v| − f_r·m·g·cosθ − m·g·sinθ
//! J_w·dω/dt   = T_axle − T_brake − c_b·ω − F_x·r
//! F_x         = μ·F_z·tanh(C_x·κ/μ),  κ = (ω·r − v)/max(|v|, |ω·r|, v_min)
//! m_sr·z̈_s    = −m_sr·g − m_s·a·h/L − k_s(z_s − z_u) − c_s(ż_s − ż_u)
//! m_ur·z̈_u    = −m_ur·g + k_s(z_s − z_u) + c_s(ż_s − ż_u) + F_z,  F_z = max(0, −k_t·z_u − c_t·ż_u)
//! ```
//! Heights are measured from the unloaded spring and tyre, positive up.

use nalgebra::{Matrix6, SVector};
use serde::{Deserialize, Serialize};

type State = SVector<f64, 6>;

/// Standard gravity [m/s²].
pub const GRAVITY: f64 = 9.80665;

/// Rolling resistance of the truck's tyres [1]: 9.0 kg/t, the vocational-vehicle (Class 2b–8)
/// baseline tyre of EPA's Greenhouse gas Emissions Model, phase 1 (EPA-420-B-10-039); the paper
/// gives none (docs/assumptions.md).
pub const ROLLING_RESISTANCE: f64 = 0.0090;

/// Vehicle parameters: paper Table 3 where it gives them, assumptions for the rest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VehicleParams {
    pub sprung_mass: f64,
    pub unsprung_mass_rear: f64,
    pub unsprung_mass_front: f64,
    /// CG location from the front axle as a fraction of the wheelbase.
    pub cg_from_front: f64,
    /// CG height over wheelbase, for load transfer [1].
    pub cg_height_over_wheelbase: f64,
    /// Driven wheels and tyres together [kg·m²].
    pub wheel_inertia: f64,
    pub wheel_radius: f64,
    /// Wheel bearing damping of the driven axle as a whole (the paper's 3.0, not per wheel)
    /// [N·m·s/rad].
    pub bearing_damping: f64,
    /// Road/tyre friction coefficient.
    pub friction_coefficient: f64,
    /// Longitudinal slip stiffness per unit normal load [1].
    pub slip_stiffness: f64,
    /// ½·ρ·C_d·A [kg/m].
    pub aero_coefficient: f64,
    /// Rolling resistance coefficient [1].
    pub rolling_resistance: f64,
    /// Rear suspension compliance [m/N].
    pub suspension_compliance: f64,
    /// Rear suspension damping [N·s/m].
    pub suspension_damping: f64,
    /// Rear tyre compliance [m/N].
    pub tire_compliance: f64,
    /// Rear tyre damping [N·s/m].
    pub tire_damping: f64,
}

impl Default for VehicleParams {
    fn default() -> Self {
        VehicleParams {
            sprung_mass: 6581.6,
            unsprung_mass_rear: 430.9,
            unsprung_mass_front: 244.9,
            cg_from_front: 0.61875,
            cg_height_over_wheelbase: 0.2,
            wheel_inertia: 18.755,
            wheel_radius: 0.4131,
            bearing_damping: 3.0,
            friction_coefficient: 0.7,
            slip_stiffness: 10.0,
            aero_coefficient: 2.081,
            rolling_resistance: ROLLING_RESISTANCE,
            suspension_compliance: 6.34461e-7,
            suspension_damping: 7000.0,
            tire_compliance: 2.97403e-7,
            tire_damping: 2000.0,
        }
    }
}

impl VehicleParams {
    /// Total translating mass [kg].
    pub fn mass(&self) -> f64 {
        self.sprung_mass + self.unsprung_mass_rear + self.unsprung_mass_front
    }

    /// The truck's road load at a steady speed, for quasi-static reckoning.
    pub fn steady_road_load(&self) -> crate::SteadyRoadLoad {
        crate::SteadyRoadLoad {
            mass: self.mass(),
            aero_coefficient: self.aero_coefficient,
            rolling_resistance: self.rolling_resistance,
        }
    }

    /// Share of the sprung mass carried by the rear axle at rest [kg].
    pub fn rear_sprung_mass(&self) -> f64 {
        self.cg_from_front * self.sprung_mass
    }

    /// Mass that a force along the road accelerates: the translating mass and the driven
    /// wheels' rotational inertia as an equivalent mass at their radius, J/r² [kg].
    pub fn effective_mass(&self) -> f64 {
        self.mass() + self.wheel_inertia / (self.wheel_radius * self.wheel_radius)
    }

    /// The driven (rear) tyres' normal load at rest [N].
    pub fn rear_static_load(&self) -> f64 {
        (self.rear_sprung_mass() + self.unsprung_mass_rear) * GRAVITY
    }

    /// The largest tyre force the driven axle gives at rest, μ times its normal load [N]; load
    /// transfer adds to it under acceleration.
    pub fn static_traction_limit(&self) -> f64 {
        self.friction_coefficient * self.rear_static_load()
    }

    /// Static heave states (z_s, z_u) [m], measured from the unloaded spring and tyre.
    pub fn static_heave(&self) -> (f64, f64) {
        let m_sr = self.rear_sprung_mass();
        let z_u = -(m_sr + self.unsprung_mass_rear) * GRAVITY * self.tire_compliance;
        (z_u - m_sr * GRAVITY * self.suspension_compliance, z_u)
    }
}

/// Inputs held over a step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct VehicleInputs {
    /// Driveshaft torque on the driven wheels [N·m].
    pub axle_torque: f64,
    /// Friction brake torque asked for at the wheels, ≥ 0 [N·m].
    pub brake_torque: f64,
    /// Road grade angle, positive uphill [rad].
    pub grade: f64,
}

/// Forces and powers at one state.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Forces {
    pub tire_force: f64,
    pub normal_load: f64,
    pub slip: f64,
    pub acceleration: f64,
    pub aero_force: f64,
    pub rolling_force: f64,
    pub grade_force: f64,
    /// Friction brake torque actually acting (opposes rotation) [N·m].
    pub brake_torque: f64,
    /// Power into the wheels from the driveshafts [W].
    pub axle_power: f64,
    /// Tyre force × body speed [W].
    pub tractive_power: f64,
    pub aero_power: f64,
    pub rolling_power: f64,
    pub grade_power: f64,
    pub brake_power: f64,
    pub bearing_power: f64,
    /// Power lost in tyre slip, F_x·(ω·r − v) [W].
    pub slip_power: f64,
    /// Power dissipated in suspension and tyre dampers [W].
    pub heave_damping_power: f64,
}

/// Speed scale of the slip definition at standstill [m/s].
const SLIP_SPEED: f64 = 0.5;
/// Speed scale over which rolling resistance and the brake build up from standstill [m/s], [rad/s].
const ROLLING_SPEED: f64 = 0.05;
const BRAKE_SPEED: f64 = 0.01;
/// Internal step: resolves the heave modes (16 and 107 rad/s, ω·h ≤ 0.54) and the slip
/// transients; 1 ms changes the hybrid's FUDS fuel by less than 0.01 % (10 ms is too coarse:
/// the energy audit then misses 3 %).
const MAX_SUBSTEP: f64 = 5e-3;

/// The vehicle and its states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vehicle {
    params: VehicleParams,
    x: State,
    distance: f64,
    /// Internal steps taken explicitly because `I − h·J` was singular (0 in a sound run).
    #[serde(default)]
    explicit_steps: u32,
}

impl Vehicle {
    /// A vehicle at `speed` with wheels rolling without slip and the heave at rest.
    pub fn new(params: VehicleParams, speed: f64) -> Result<Self, String> {
        let p = &params;
        let positive = [
            ("sprung_mass", p.sprung_mass),
            ("unsprung_mass_rear", p.unsprung_mass_rear),
            ("wheel_inertia", p.wheel_inertia),
            ("wheel_radius", p.wheel_radius),
            ("friction_coefficient", p.friction_coefficient),
            ("slip_stiffness", p.slip_stiffness),
            ("suspension_compliance", p.suspension_compliance),
            ("tire_compliance", p.tire_compliance),
        ];
        if let Some((name, v)) = positive.iter().find(|(_, v)| v.is_nan() || *v <= 0.0) {
            return Err(format!("{name} = {v} must be positive"));
        }
        if !(0.0..=1.0).contains(&p.cg_from_front) {
            return Err(format!(
                "cg_from_front = {} must lie in [0, 1]",
                p.cg_from_front
            ));
        }
        let (z_s, z_u) = p.static_heave();
        let x = State::from([speed, speed / p.wheel_radius, z_s, 0.0, z_u, 0.0]);
        Ok(Vehicle {
            params,
            x,
            distance: 0.0,
            explicit_steps: 0,
        })
    }

    /// Whether the vehicle's state is one its step can go on from: every one of its six states
    /// and its distance finite. A diverged vehicle says so itself, rather than the driveline
    /// refusing the NaN wheel speed it would pass on.
    pub fn check_state(&self) -> Result<(), String> {
        const NAMES: [&str; 6] = [
            "body speed [m/s]",
            "wheel speed [rad/s]",
            "rear heave [m]",
            "rear heave rate [m/s]",
            "rear axle heave [m]",
            "rear axle heave rate [m/s]",
        ];
        // On the stack: this runs after every step (a Vec and its push cost an allocation and
        // a reallocation a step).
        let mut values = [("distance [m]", self.distance); 7];
        for (v, (name, x)) in values.iter_mut().zip(NAMES.iter().zip(self.x.iter())) {
            *v = (name, *x);
        }
        fmi_export::finite_state(&values)
    }

    /// Internal steps taken explicitly because `I − h·J` was singular since the start.
    pub fn explicit_steps(&self) -> u32 {
        self.explicit_steps
    }

    /// Body speed [m/s].
    pub fn speed(&self) -> f64 {
        self.x[0]
    }

    /// Driven-wheel speed [rad/s].
    pub fn wheel_speed(&self) -> f64 {
        self.x[1]
    }

    /// Distance travelled [m].
    pub fn distance(&self) -> f64 {
        self.distance
    }

    /// Heave of the rear sprung mass and of the rear axle from their static positions [m].
    pub fn heave(&self) -> (f64, f64) {
        let (z_s, z_u) = self.params.static_heave();
        (self.x[2] - z_s, self.x[4] - z_u)
    }

    /// The parameters.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }

    /// Kinetic energy of body and wheels plus heave energy relative to rest [J].
    pub fn kinetic_energy(&self) -> f64 {
        let p = &self.params;
        0.5 * (p.mass() * self.x[0] * self.x[0] + p.wheel_inertia * self.x[1] * self.x[1])
    }

    /// The state derivative, the forces and powers, and the slopes the Jacobian is built from,
    /// at state `x` for inputs `u` on `road`: one evaluation serves all three.
    #[inline]
    fn evaluate(&self, x: &State, u: &VehicleInputs, road: Road) -> Evaluation {
        let p = &self.params;
        let (v, w) = (x[0], x[1]);
        let r = p.wheel_radius;
        let m = p.mass();
        let k_s = 1.0 / p.suspension_compliance;
        let k_t = 1.0 / p.tire_compliance;
        let compressed = -k_t * x[4] - p.tire_damping * x[5];
        let normal = compressed.max(0.0);
        let reference = v.abs().max((w * r).abs()).max(SLIP_SPEED);
        let slip = (w * r - v) / reference;
        let mu = p.friction_coefficient;
        let grip = (p.slip_stiffness * slip / mu).tanh();
        let f_x = mu * normal * grip;
        let f_aero = p.aero_coefficient * v * v.abs();
        let roll_fade = (v / ROLLING_SPEED).tanh();
        let f_roll = p.rolling_resistance * m * GRAVITY * road.cos * roll_fade;
        let f_grade = m * GRAVITY * road.sin;
        let a = (f_x - f_aero - f_roll - f_grade) / m;
        let brake_fade = (w / BRAKE_SPEED).tanh();
        let t_brake = u.brake_torque.max(0.0) * brake_fade;
        let t_bearing = p.bearing_damping * w;
        let dw = (u.axle_torque - t_brake - t_bearing - f_x * r) / p.wheel_inertia;
        let m_sr = p.rear_sprung_mass();
        let suspension = k_s * (x[2] - x[4]) + p.suspension_damping * (x[3] - x[5]);
        let transfer = p.sprung_mass * a * p.cg_height_over_wheelbase;
        let dz_s = (-m_sr * GRAVITY - transfer - suspension) / m_sr;
        let dz_u = (-p.unsprung_mass_rear * GRAVITY + suspension + normal) / p.unsprung_mass_rear;
        let dx = State::from([a, dw, x[3], dz_s, x[5], dz_u]);

        // Slopes of the nonlinear terms (one side of each kink, as the max() picks it).
        let d_slip_d_ref = -slip / reference;
        let (d_ref_dv, d_ref_dw) = if reference == SLIP_SPEED {
            (0.0, 0.0)
        } else if v.abs() >= (w * r).abs() {
            (v.signum(), 0.0)
        } else {
            (0.0, r * w.signum())
        };
        let d_fx_d_slip = normal * p.slip_stiffness * (1.0 - grip * grip);
        let (d_normal_dz, d_normal_dzdot) = if compressed > 0.0 {
            (-k_t, -p.tire_damping)
        } else {
            (0.0, 0.0)
        };
        let slopes = Slopes {
            d_fx_dv: d_fx_d_slip * (-1.0 / reference + d_slip_d_ref * d_ref_dv),
            d_fx_dw: d_fx_d_slip * (r / reference + d_slip_d_ref * d_ref_dw),
            d_fx_d_normal: mu * grip,
            d_normal_dz,
            d_normal_dzdot,
            d_road_load_dv: 2.0 * p.aero_coefficient * v.abs()
                + p.rolling_resistance * m * GRAVITY * road.cos * (1.0 - roll_fade * roll_fade)
                    / ROLLING_SPEED,
            d_brake_dw: u.brake_torque.max(0.0) * (1.0 - brake_fade * brake_fade) / BRAKE_SPEED,
        };

        let heave_damping = p.suspension_damping * (x[3] - x[5]).powi(2)
            + if normal > 0.0 {
                p.tire_damping * x[5] * x[5]
            } else {
                0.0
            };
        let forces = Forces {
            tire_force: f_x,
            normal_load: normal,
            slip,
            acceleration: a,
            aero_force: f_aero,
            rolling_force: f_roll,
            grade_force: f_grade,
            brake_torque: t_brake,
            axle_power: u.axle_torque * w,
            tractive_power: f_x * v,
            aero_power: f_aero * v,
            rolling_power: f_roll * v,
            grade_power: f_grade * v,
            brake_power: t_brake * w,
            bearing_power: t_bearing * w,
            slip_power: f_x * (w * r - v),
            heave_damping_power: heave_damping,
        };
        Evaluation { dx, forces, slopes }
    }

    /// The exact Jacobian ∂f/∂x from an evaluation's slopes: the heave block is linear, the
    /// rest follows the tyre force, the road load and the brake through the chain rule.
    fn jacobian(&self, s: &Slopes) -> Matrix6<f64> {
        let p = &self.params;
        let m = p.mass();
        let (r, j_w) = (p.wheel_radius, p.wheel_inertia);
        let (k_s, c_s) = (1.0 / p.suspension_compliance, p.suspension_damping);
        let (m_sr, m_ur) = (p.rear_sprung_mass(), p.unsprung_mass_rear);
        // The tyre force over the states [v, ω, z_s, ż_s, z_u, ż_u].
        let d_fx = [
            s.d_fx_dv,
            s.d_fx_dw,
            0.0,
            0.0,
            s.d_fx_d_normal * s.d_normal_dz,
            s.d_fx_d_normal * s.d_normal_dzdot,
        ];
        let mut jac = Matrix6::zeros();
        for k in 0..6 {
            let da = (d_fx[k] - if k == 0 { s.d_road_load_dv } else { 0.0 }) / m;
            jac[(0, k)] = da;
            jac[(1, k)] = -r * d_fx[k] / j_w;
            jac[(3, k)] = -p.sprung_mass * p.cg_height_over_wheelbase * da / m_sr;
        }
        jac[(1, 1)] -= (s.d_brake_dw + p.bearing_damping) / j_w;
        jac[(2, 3)] = 1.0;
        jac[(3, 2)] -= k_s / m_sr;
        jac[(3, 3)] -= c_s / m_sr;
        jac[(3, 4)] += k_s / m_sr;
        jac[(3, 5)] += c_s / m_sr;
        jac[(4, 5)] = 1.0;
        jac[(5, 2)] = k_s / m_ur;
        jac[(5, 3)] = c_s / m_ur;
        jac[(5, 4)] = (-k_s + s.d_normal_dz) / m_ur;
        jac[(5, 5)] = (-c_s + s.d_normal_dzdot) / m_ur;
        jac
    }

    /// Forces and powers now, for inputs `u`.
    pub fn forces(&self, u: &VehicleInputs) -> Forces {
        self.evaluate(&self.x, u, Road::of(u.grade)).forces
    }

    /// Advances `dt` with the inputs held: linearly implicit Euler sub-steps with the exact
    /// Jacobian of each sub-step's start.
    pub fn step(&mut self, u: &VehicleInputs, dt: f64) {
        let substeps = (dt / MAX_SUBSTEP).ceil().max(1.0);
        let h = dt / substeps;
        let road = Road::of(u.grade);
        for _ in 0..substeps as usize {
            let e = self.evaluate(&self.x, u, road);
            let (next, explicit) =
                ode::step_with_jacobian(&self.x, &e.dx, &self.jacobian(&e.slopes), h);
            self.explicit_steps += u32::from(explicit);
            self.distance += 0.5 * h * (self.x[0] + next[0]);
            self.x = next;
        }
    }
}

/// The grade's sine and cosine, taken once per step rather than at every evaluation.
#[derive(Debug, Clone, Copy)]
struct Road {
    sin: f64,
    cos: f64,
}

impl Road {
    fn of(grade: f64) -> Road {
        let (sin, cos) = grade.sin_cos();
        Road { sin, cos }
    }
}

/// Partial derivatives of the nonlinear terms at one state [SI units of force or torque per
/// state unit].
#[derive(Debug, Clone, Copy)]
struct Slopes {
    d_fx_dv: f64,
    d_fx_dw: f64,
    d_fx_d_normal: f64,
    d_normal_dz: f64,
    d_normal_dzdot: f64,
    /// Aero drag plus rolling resistance over body speed.
    d_road_load_dv: f64,
    d_brake_dw: f64,
}

/// What one evaluation of the model gives.
struct Evaluation {
    dx: State,
    forces: Forces,
    slopes: Slopes,
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const MPH: f64 = 0.44704;

    /// Road-load deceleration of a free-rolling truck: aero, rolling resistance and bearing drag
    /// on the mass plus the wheels' rotational inertia.
    fn road_load_decel(p: &VehicleParams, v: f64) -> f64 {
        let r = p.wheel_radius;
        let drag = p.aero_coefficient * v * v
            + p.rolling_resistance * p.mass() * GRAVITY
            + p.bearing_damping * v / (r * r);
        drag / (p.mass() + p.wheel_inertia / (r * r))
    }

    #[test]
    fn coast_down_from_60_mph_matches_road_load() {
        let p = VehicleParams::default();
        let mut car = Vehicle::new(p.clone(), 60.0 * MPH).unwrap();
        let u = VehicleInputs::default();
        car.step(&u, 0.5);
        let mut v_analytic = car.speed();
        let mut t = 0.0;
        while car.speed() > 30.0 * MPH {
            let v0 = car.speed();
            car.step(&u, 0.1);
            // Reference: RK2 on the analytic road-load law from the same speed.
            let k1 = road_load_decel(&p, v_analytic);
            let k2 = road_load_decel(&p, v_analytic - 0.1 * k1);
            v_analytic -= 0.05 * (k1 + k2);
            t += 0.1;
            let measured = (v0 - car.speed()) / 0.1;
            assert_relative_eq!(
                measured,
                road_load_decel(&p, 0.5 * (v0 + car.speed())),
                max_relative = 0.01
            );
        }
        assert_relative_eq!(car.speed(), v_analytic, max_relative = 0.01);
        assert!((50.0..60.0).contains(&t), "{t} s from 60 to 30 mph");
    }

    #[test]
    fn constant_drive_torque_reaches_the_balancing_speed() {
        let p = VehicleParams::default();
        let r = p.wheel_radius;
        let torque = 2000.0;
        // T/r = c_a v² + f_r m g + c_b v / r²  (slip losses are tiny at this force)
        let (a, b, c) = (
            p.aero_coefficient,
            p.bearing_damping / (r * r),
            p.rolling_resistance * p.mass() * GRAVITY - torque / r,
        );
        let v_balance = (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
        let mut car = Vehicle::new(p, v_balance * 0.8).unwrap();
        let u = VehicleInputs {
            axle_torque: torque,
            ..Default::default()
        };
        for _ in 0..6000 {
            car.step(&u, 0.1);
        }
        assert_relative_eq!(car.speed(), v_balance, max_relative = 1e-3);
        let f = car.forces(&u);
        assert!(f.slip > 0.0 && f.slip < 0.01, "driving slip {}", f.slip);
    }

    #[test]
    fn a_diverged_vehicle_says_so_itself() {
        let mut car = Vehicle::new(VehicleParams::default(), 15.0).unwrap();
        assert_eq!(car.check_state(), Ok(()));
        car.x[1] = f64::INFINITY;
        let e = car.check_state().unwrap_err();
        assert!(e.contains("wheel speed [rad/s] is inf"), "{e}");
    }

    #[test]
    fn braking_to_standstill_stops_without_reversing() {
        let mut car = Vehicle::new(VehicleParams::default(), 15.0).unwrap();
        let u = VehicleInputs {
            brake_torque: 12_000.0,
            ..Default::default()
        };
        let mut min_speed = f64::INFINITY;
        for _ in 0..2000 {
            car.step(&u, 0.01);
            min_speed = min_speed.min(car.speed()).min(car.wheel_speed());
        }
        assert!(min_speed > -1e-3, "reversed to {min_speed}");
        assert!(car.speed().abs() < 1e-3 && car.wheel_speed().abs() < 1e-2);
        let stopped_at = car.distance();
        car.step(&u, 5.0);
        assert!((car.distance() - stopped_at).abs() < 1e-3, "stays stopped");
    }

    #[test]
    fn the_exact_jacobian_agrees_with_finite_differences() {
        let p = VehicleParams::default();
        let scale = State::from([10.0, 10.0, 1e-2, 1e-1, 1e-2, 1e-1]);
        let u = VehicleInputs {
            axle_torque: 3000.0,
            brake_torque: 500.0,
            grade: 0.03,
        };
        let road = Road::of(u.grade);
        let (z_s, z_u) = p.static_heave();
        // Driving, braking near standstill, coasting with a light tyre load, wheelspin.
        for (v, w, dz) in [
            (12.0, 29.3, 0.0),
            (0.02, 0.03, 1e-3),
            (8.0, 19.0, 4e-3),
            (3.0, 20.0, 0.0),
        ] {
            let mut car = Vehicle::new(p.clone(), v).unwrap();
            car.x = State::from([v, w, z_s + dz, 0.01, z_u + 0.5 * dz, -0.02]);
            let e = car.evaluate(&car.x, &u, road);
            let f = |x: &State| car.evaluate(x, &u, road).dx;
            let numeric = ode::jacobian(&f, &car.x, &e.dx, &scale);
            let exact = car.jacobian(&e.slopes);
            for (i, k) in (0..6).flat_map(|i| (0..6).map(move |k| (i, k))) {
                let tolerance = 1e-5 * numeric[(i, k)].abs().max(1.0);
                assert!(
                    (exact[(i, k)] - numeric[(i, k)]).abs() < tolerance,
                    "v {v}: d(f{i})/d(x{k}) exact {} numeric {}",
                    exact[(i, k)],
                    numeric[(i, k)]
                );
            }
        }
    }

    #[test]
    fn heave_settles_at_the_static_deflection() {
        let p = VehicleParams::default();
        let mut car = Vehicle::new(p.clone(), 0.0).unwrap();
        car.x[2] += 0.02;
        car.x[4] -= 0.005;
        // The paper's suspension damping gives the sprung heave mode ζ ≈ 0.05: it rings ~20 s.
        for _ in 0..3000 {
            car.step(&VehicleInputs::default(), 0.01);
        }
        let (ds, du) = car.heave();
        assert!(ds.abs() < 1e-6 && du.abs() < 1e-6, "{ds} {du}");
        let f = car.forces(&VehicleInputs::default());
        assert_relative_eq!(
            f.normal_load,
            (p.rear_sprung_mass() + p.unsprung_mass_rear) * GRAVITY,
            max_relative = 1e-6
        );
    }

    #[test]
    fn accelerating_loads_the_rear_axle_and_the_tyre_saturates_at_mu() {
        let p = VehicleParams::default();
        let mut car = Vehicle::new(p.clone(), 5.0).unwrap();
        let u = VehicleInputs {
            axle_torque: 40_000.0,
            ..Default::default()
        };
        for _ in 0..100 {
            car.step(&u, 0.01);
        }
        let f = car.forces(&u);
        let static_load = (p.rear_sprung_mass() + p.unsprung_mass_rear) * GRAVITY;
        assert!(f.normal_load > static_load, "load transfer to the rear");
        assert!(f.tire_force <= p.friction_coefficient * f.normal_load * (1.0 + 1e-9));
        assert!(f.slip > 0.3, "wheelspin: slip {}", f.slip);
    }
}
