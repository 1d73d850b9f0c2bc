//! One DP stage's physics, independent of SOC: what the cycle asks of the wheels over the stage
//! (the trace's mean speed and acceleration on the road's mean grade), the driveline's load
//! back to the gearbox output, the engine's side in each gear and control (steady, at closed
//! throttle, or in a start's transient from the start tables) and the motor making up the rest.
//! Each engine stage carries its energies, so that the ledger books a stage as the truck's
//! audit books a run.

use super::start::StartTable;
use super::{Action, Demand, HybridModel, Phase, SHORTFALL_PENALTY, STARTER_FUEL_EQUIVALENT};
use fmu_controller::DriveCycle;
use fmu_vehicle::{VehicleParams, GRAVITY};

/// Wheel torque that holds `speed` [m/s] at acceleration `accel` [m/s²] on a road whose grade
/// has sine `sin_grade` (positive uphill): inertia of the truck and its wheels, aero, rolling
/// resistance and grade, bearing drag [N·m]. Standing, the brakes hold the truck on a hill.
pub fn wheel_torque(v: &VehicleParams, speed: f64, accel: f64, sin_grade: f64) -> f64 {
    let r = v.wheel_radius;
    r * (v.mass() * accel + road_force(v, speed, sin_grade))
        + v.wheel_inertia * accel / r
        + v.bearing_damping * speed / r
}

/// Aero drag, rolling resistance and grade at `speed` [m/s] on a grade of sine `sin_grade`, the
/// last two only while the truck moves [N].
fn road_force(v: &VehicleParams, speed: f64, sin_grade: f64) -> f64 {
    let cos = (1.0 - sin_grade * sin_grade).sqrt();
    let moving = if speed > 0.0 { 1.0 } else { 0.0 };
    v.steady_road_load().force(speed, sin_grade, cos, moving)
}

/// The three road forces of [`road_force`] apart: aero drag, rolling resistance and grade [N]
/// (the last two only while the truck moves), for the ledger.
pub(super) fn road_forces(v: &VehicleParams, speed: f64, sin_grade: f64) -> (f64, f64, f64) {
    let cos = (1.0 - sin_grade * sin_grade).sqrt();
    let moving = if speed > 0.0 { 1.0 } else { 0.0 };
    let load = v.steady_road_load();
    let aero = load.force(speed, 0.0, 0.0, 0.0);
    let rolling = load.force(0.0, 0.0, cos, moving);
    let grade = load.force(speed, sin_grade, cos, moving) - aero - rolling;
    (aero, rolling, grade)
}

/// The rear axle's tyres under the force the cycle asks of them: the share of the tyre law's
/// limit μ·N used (its grip, within ±[`GRIP_LIMIT`]), the driven wheels' speed [rad/s] and the
/// force beyond that limit the tyres cannot carry [N] (0 but on a road or a launch steeper than
/// the grip allows).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Traction {
    pub wheel_speed: f64,
    pub beyond_grip: f64,
}

/// The share of the tyre law's limit μ·N a planned stage may use: tanh reaches 1 only at
/// infinite slip, so a stage asking more is planned at this grip (slip atanh(0.99)/C·μ, 26 %
/// at the defaults) and the rest of its force is a shortfall, not a plan the vehicle FMU,
/// whose tyre saturates there, could follow.
pub const GRIP_LIMIT: f64 = 0.99;

/// [`Traction`] at `speed` [m/s] and acceleration `accel` [m/s²] on a grade of sine
/// `sin_grade`: the tyre force on the rear axle's normal load (static plus the load transfer)
/// through the vehicle model's own tyre law `F = μ·N·tanh(C·slip/μ)`, slip relative to the
/// faster of wheel and road speed; the driven wheels turn faster than rolling by that slip.
pub fn traction(v: &VehicleParams, speed: f64, accel: f64, sin_grade: f64) -> Traction {
    let rolling = speed / v.wheel_radius;
    if speed < 0.05 {
        return Traction {
            wheel_speed: rolling,
            beyond_grip: 0.0,
        };
    }
    let force = v.mass() * accel + road_force(v, speed, sin_grade);
    let normal = (v.rear_sprung_mass() + v.unsprung_mass_rear) * GRAVITY
        + v.mass() * accel * v.cg_height_over_wheelbase;
    let mu = v.friction_coefficient;
    let limit = GRIP_LIMIT * mu * normal.max(1.0);
    let grip = (force / limit).clamp(-1.0, 1.0) * GRIP_LIMIT;
    let slip = mu / v.slip_stiffness * grip.atanh();
    Traction {
        wheel_speed: if slip >= 0.0 {
            rolling / (1.0 - slip)
        } else {
            rolling * (1.0 + slip)
        },
        beyond_grip: (force.abs() - limit).max(0.0) * force.signum(),
    }
}

/// Driven-wheel speed at `speed` [m/s] and acceleration `accel` [m/s²] on a grade of sine
/// `sin_grade` [rad/s] ([`traction`]).
pub fn wheel_speed(v: &VehicleParams, speed: f64, accel: f64, sin_grade: f64) -> f64 {
    traction(v, speed, accel, sin_grade).wheel_speed
}

/// What the engine gives in a stage: fuel [kg], gearbox output torque [N·m], brake torque [N·m]
/// and speed [rad/s], and where its work goes over the stage [J]: the starter's work, the brake
/// work at the flywheel, the converter pump's and the charging pump's work, the turbine's work
/// and the change of the engine's kinetic energy.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct EngineStage {
    pub(super) fuel: f64,
    pub(super) output_torque: f64,
    pub(super) torque: f64,
    pub(super) speed: f64,
    pub(super) starter_work: f64,
    pub(super) brake_work: f64,
    pub(super) pump_work: f64,
    pub(super) charging_work: f64,
    pub(super) turbine_work: f64,
    pub(super) kinetic_change: f64,
}

/// The start and spin-up transients a stage's engine may be in, simulated once for every
/// torque level ([`StartTable`]), and the torque levels themselves [N·m].
pub(super) struct StartTables {
    pub(super) start: StartTable,
    pub(super) spin_up: StartTable,
    pub(super) torques: Vec<f64>,
}

/// Where in its run the engine is in a stage: which of the DP's action tables it is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Place {
    /// The start's own stage.
    Start,
    /// The `i`-th stage after the start that the minimum on time holds (0: the second).
    Young(usize),
    /// Running on, free to stop.
    Running,
}

impl Place {
    /// The place of an engine on in its `stage`-th stage since the start, of `phases` the modes
    /// count.
    pub(super) fn of(phase: Phase, phases: usize) -> Option<Place> {
        match phase {
            Phase::Off => None,
            Phase::On { stage: 1, .. } => Some(Place::Start),
            Phase::On { stage, .. } if stage < phases => Some(Place::Young(stage - 2)),
            Phase::On { .. } => Some(Place::Running),
        }
    }
}

/// The wheels' side of a stage: the trace's mean speed [m/s] and acceleration [m/s²], the
/// road's mean grade sine, the driven wheels' speed [rad/s], the torque the trace asks of them,
/// the part of it beyond the tyres' grip and the axle's torque (for what the tyres carry) [N·m],
/// and the torque at the transmission output that accelerates what always turns with the
/// wheels (the output shaft, the pinion and propshaft, the motor's rotor) [N·m].
#[derive(Debug, Clone, Copy)]
pub(super) struct Wheels {
    pub(super) speed: f64,
    pub(super) accel: f64,
    pub(super) sin_grade: f64,
    pub(super) wheel_speed: f64,
    pub(super) wheel_torque: f64,
    pub(super) beyond_grip_torque: f64,
    pub(super) axle_torque: f64,
    pub(super) inertia_torque: f64,
}

/// What the cycle asks of the powertrain in one stage, with the model that meets it: the
/// engine's and the motor's shares are computed from it.
pub(super) struct StageLoad<'a> {
    pub(super) model: &'a HybridModel,
    pub(super) dt: f64,
    /// Pinion torque the cycle asks [N·m] and transmission output speed [rad/s].
    pub(super) pinion: f64,
    pub(super) output_speed: f64,
    /// The transmission output's acceleration [rad/s²]: the gearbox's input and an engaged
    /// engine accelerate with it.
    pub(super) output_accel: f64,
    pub(super) motor_speed: f64,
    pub(super) standing: bool,
    pub(super) wheels: Wheels,
}

/// How the motor meets what the engine leaves of a stage's demand: its shaft torque [N·m]
/// within its envelope, the torque at the transmission output it gives [N·m], and the shaft
/// torque it cannot give (driving beyond its envelope) [N·m].
#[derive(Debug, Clone, Copy)]
pub(super) struct MotorShare {
    pub(super) torque: f64,
    pub(super) output_torque: f64,
    pub(super) unmet_torque: f64,
    pub(super) braking: bool,
}

impl<'a> StageLoad<'a> {
    /// Stage `k` of `cycle` at steps of `dt`, beginning `start` [m] along its road: what it
    /// demands of the truck, and its load on the driveline. The stage follows the trace's mean
    /// speed and acceleration over it, on the road's mean grade there (so its grade work is m·g
    /// times the road's rise over it); the driveline's rotating parts accelerate with it.
    pub(super) fn of(
        model: &'a HybridModel,
        cycle: &DriveCycle,
        k: usize,
        dt: f64,
        start: f64,
    ) -> (Demand, StageLoad<'a>) {
        let (v, d) = (&model.vehicle, &model.driveline);
        let (v0, v1) = (cycle.speed(k as f64 * dt), cycle.speed((k + 1) as f64 * dt));
        let speed = 0.5 * (v0 + v1);
        let end = start + speed * dt;
        let accel = (v1 - v0) / dt;
        let sin_grade = cycle
            .route
            .as_ref()
            .map_or(0.0, |r| r.mean_sin_grade(start, end));
        let tyres = traction(v, speed, accel, sin_grade);
        let w_w = tyres.wheel_speed;
        let wheel = wheel_torque(v, speed, accel, sin_grade);
        // The powertrain is asked for what the tyres carry; the rest is the stage's shortfall.
        let beyond_grip = tyres.beyond_grip * v.wheel_radius;
        let carried = wheel - beyond_grip;
        let axle = carried + d.axle_churn_constant * (w_w / 1.0).tanh() + d.axle_churn_linear * w_w;
        let (i_d, eta_d) = (d.differential_ratio, d.differential_efficiency);
        let alpha_o = i_d * accel / v.wheel_radius;
        let rotating =
            d.output_inertia + d.pinion_inertia + d.motor_inertia * d.motor_ratio * d.motor_ratio;
        let inertia = rotating * alpha_o;
        let pinion = inertia
            + if axle >= 0.0 {
                axle / (i_d * eta_d)
            } else {
                axle * eta_d / i_d
            };
        let w_o = i_d * w_w;
        let w_m = d.motor_ratio * w_o;
        let demand = Demand {
            speed,
            output_speed: w_o,
            motor_speed: w_m,
            pinion_power: pinion * w_o,
            wheel_power: wheel * w_w,
        };
        let load = StageLoad {
            model,
            dt,
            pinion,
            output_speed: w_o,
            output_accel: alpha_o,
            motor_speed: w_m,
            standing: speed < 0.05 && wheel.abs() < 1.0,
            wheels: Wheels {
                speed,
                accel,
                sin_grade,
                wheel_speed: w_w,
                wheel_torque: wheel,
                beyond_grip_torque: beyond_grip,
                axle_torque: axle,
                inertia_torque: inertia,
            },
        };
        (demand, load)
    }

    /// Turbine (gearbox input) speed in gear `g` (1–4) [rad/s].
    pub(super) fn turbine_speed(&self, g: u8) -> f64 {
        self.model.driveline.gearbox.ratio(g) * self.output_speed
    }

    /// The turbine's (the gearbox input's) acceleration in gear `g` [rad/s²].
    pub(super) fn turbine_accel(&self, g: u8) -> f64 {
        self.model.driveline.gearbox.ratio(g) * self.output_accel
    }

    /// Gearbox output torque in gear `g` from turbine torque `t_turb`, less the churning and
    /// what accelerates the turbine with the truck [N·m].
    pub(super) fn output_torque(&self, g: u8, t_turb: f64) -> f64 {
        let d = &self.model.driveline;
        let gb = &d.gearbox;
        let accelerating = d.turbine_inertia * self.turbine_accel(g);
        gb.output_torque(
            g,
            t_turb - gb.churn(g, self.turbine_speed(g)) - accelerating,
        )
    }

    /// The engine at brake torque `t_e` and speed `w_e` in gear `g` against the converter
    /// holding the turbine at its gear's speed, burning `fuel` [kg] over the stage, its kinetic
    /// energy changing by `kinetic_change` [J] (no starter).
    fn held(&self, g: u8, t_e: f64, w_e: f64, fuel: f64, kinetic_change: f64) -> EngineStage {
        let (m, d) = (self.model, &self.model.driveline);
        let w_t = self.turbine_speed(g);
        let (t_pump, t_turb) = m.converter.torques(w_e, w_t);
        let output_torque = if self.standing {
            0.0
        } else {
            self.output_torque(g, t_turb)
        };
        EngineStage {
            fuel,
            output_torque,
            torque: t_e,
            speed: w_e,
            brake_work: t_e * w_e * self.dt,
            pump_work: t_pump * w_e * self.dt,
            charging_work: d.charging_pump_torque * w_e * self.dt,
            turbine_work: if self.standing {
                0.0
            } else {
                t_turb * w_t * self.dt
            },
            kinetic_change,
            ..EngineStage::default()
        }
    }

    /// The engine at steady torque `t_e` in gear `g` (1–4): the converter solved for the pump
    /// speed that carries what is left of it once the engine has accelerated itself with the
    /// truck (at the rate its pump follows the turbine at that speed,
    /// [`fmu_driveline::TorqueConverter::pump_speed_follow`]); `None` while braking or
    /// standing, or where no speed does.
    pub(super) fn steady(&self, g: u8, t_e: f64) -> Option<EngineStage> {
        let (m, d) = (self.model, &self.model.driveline);
        if self.pinion <= 0.0 || self.standing {
            return None;
        }
        let idle = m.engine.params().governor.idle_speed;
        let governed = m.engine.params().governor.governed_speed;
        let inertia = m.engine.params().inertia;
        let w_t = self.turbine_speed(g);
        let pump = t_e - d.charging_pump_torque;
        let unaccelerated = m.converter.pump_speed(w_t, pump, governed)?;
        let alpha_e = m.converter.pump_speed_follow(unaccelerated, w_t) * self.turbine_accel(g);
        let w_e = m
            .converter
            .pump_speed(w_t, pump - inertia * alpha_e, governed)
            .filter(|&w_e| w_e >= idle && t_e <= m.engine.max_torque(w_e))?;
        let fuel = m.engine.steady_fuel_rate(w_e, t_e)? * self.dt;
        let kinetic = inertia * alpha_e * w_e * self.dt;
        Some(self.held(g, t_e, w_e, fuel, kinetic))
    }

    /// The engine on at closed throttle in gear `g`: dragged by the turbine above idle without
    /// fuel, or held at idle by its governor against the converter (at a stop the brakes hold
    /// the converter's creep); `None` where the turbine would over-speed it.
    pub(super) fn closed_throttle(&self, g: u8) -> Option<EngineStage> {
        let (m, d) = (self.model, &self.model.driveline);
        let gov = &m.engine.params().governor;
        let w_t = self.turbine_speed(g);
        if w_t > gov.governed_speed {
            return None;
        }
        let load = |w: f64| m.converter.torques(w, w_t).0 + d.charging_pump_torque;
        let friction = |w: f64| m.engine.friction_torque(w);
        let (w_e, t_e, fuel) = if load(gov.idle_speed) <= friction(gov.idle_speed) {
            let (mut lo, mut hi) = (gov.idle_speed, w_t.max(gov.idle_speed));
            for _ in 0..50 {
                let mid = 0.5 * (lo + hi);
                if friction(mid) > load(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            (lo, friction(lo), 0.0)
        } else {
            let t_e = load(gov.idle_speed);
            let fuel = m.engine.steady_fuel_rate(gov.idle_speed, t_e)? * self.dt;
            (gov.idle_speed, t_e, fuel)
        };
        Some(self.held(g, t_e, w_e, fuel, 0.0))
    }

    /// Stage `stage` of a start's transient in `table` at torque level `u` (torque `t_e`) in
    /// gear `g`: the engine spinning up through the converter whose turbine turns with the gear.
    fn transient(
        &self,
        table: &StartTable,
        g: u8,
        u: usize,
        t_e: f64,
        stage: usize,
    ) -> EngineStage {
        let s = table.at(self.turbine_speed(g), u, stage);
        EngineStage {
            fuel: s.fuel,
            output_torque: self.output_torque(g, s.turbine_torque),
            torque: t_e,
            speed: s.end_speed,
            starter_work: s.starter_work,
            brake_work: s.brake_work,
            pump_work: s.pump_work,
            charging_work: s.charging_work,
            turbine_work: s.turbine_torque * self.turbine_speed(g) * self.dt,
            kinetic_change: s.kinetic_change,
        }
    }

    /// The engine in gear `g` at control `u` in `place`, given this gear's closed throttle and
    /// this control's steady running (each computed once for every place): a start and its
    /// spin-up need the steady running to exist, as the truck needs the engine to carry its
    /// torque in that gear; control 0 is the closed throttle (a start has none).
    pub(super) fn engine_at(
        &self,
        tables: &StartTables,
        place: Place,
        g: u8,
        u: usize,
        closed: Option<EngineStage>,
        steady: Option<EngineStage>,
    ) -> Option<EngineStage> {
        let t_e = tables.torques[u];
        match (place, u) {
            (Place::Start, 0) => None,
            (_, 0) => closed,
            (Place::Start, _) => steady.map(|_| self.transient(&tables.start, g, u, t_e, 0)),
            (Place::Young(i), _) => steady.map(|_| self.transient(&tables.spin_up, g, u, t_e, i)),
            (Place::Running, _) => steady,
        }
    }

    /// How the motor makes up the pinion's demand with the engine doing `e`, within its
    /// envelope: braking, friction takes what regeneration cannot; short of torque (the cycle
    /// asks more than engine and motor can give), the motor gives its most and the truck falls
    /// slightly behind. `None` where the engine's drag alone exceeds what the motor can
    /// generate against.
    pub(super) fn motor_share(&self, e: &EngineStage) -> Option<MotorShare> {
        let (m, d) = (self.model, &self.model.driveline);
        let w_m = self.motor_speed;
        let t_mo = self.pinion - e.output_torque;
        let eta_c = d.motor_coupling_efficiency;
        let to_shaft = |t_mo: f64| {
            if t_mo >= 0.0 {
                t_mo / (d.motor_ratio * eta_c)
            } else {
                t_mo * eta_c / d.motor_ratio
            }
        };
        let to_output = |t_m: f64| {
            if t_m >= 0.0 {
                t_m * d.motor_ratio * eta_c
            } else {
                t_m * d.motor_ratio / eta_c
            }
        };
        let (t_min, t_max) = m.motor.envelope(w_m);
        let braking = self.pinion < 0.0;
        let t_m = to_shaft(t_mo);
        let t_m = if braking { t_m.max(t_min) } else { t_m };
        (t_min <= t_m).then(|| {
            let applied = t_m.min(t_max);
            MotorShare {
                torque: applied,
                output_torque: to_output(applied),
                unmet_torque: (t_m - t_max).max(0.0),
                braking,
            }
        })
    }

    /// The stage's action with the engine doing `e` and the motor the rest ([`Self::motor_share`]),
    /// a shortfall at its penalty, as the full model falls behind: the motor beyond its
    /// envelope, and a driving force beyond the tyres' grip.
    pub(super) fn drive(&self, e: EngineStage) -> Option<Action> {
        let share = self.motor_share(&e)?;
        let w_m = self.motor_speed;
        let wh = &self.wheels;
        let unmet = share.unmet_torque * w_m * self.dt
            + wh.beyond_grip_torque.max(0.0) * wh.wheel_speed * self.dt;
        Some(Action {
            fuel: e.fuel,
            cost: e.fuel + STARTER_FUEL_EQUIVALENT * e.starter_work + SHORTFALL_PENALTY * unmet,
            electrical_power: self.model.motor.electrical_power(share.torque, w_m),
            braking: share.braking,
            shortfall: unmet,
            engine_torque: e.torque,
            engine_speed: e.speed,
            motor_shaft_power: share.torque * w_m,
        })
    }
}
