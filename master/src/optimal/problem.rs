//! The DP problem: per stage, gear and control, what the simplified model does, independent of SOC;
//! the SOC step solves the battery's quadratic for the current.

use super::HybridModel;
use dp::{Grid, Problem};
use fmu_controller::DriveCycle;
use fmu_vehicle::VehicleParams;

const GRAVITY: f64 = 9.80665;

/// What a control does during one stage, independent of SOC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Action {
    /// Fuel burnt in the stage [kg].
    pub fuel: f64,
    /// Stage cost: the fuel plus the penalty of any energy the truck falls short by [kg].
    pub cost: f64,
    /// Electrical power the motor draws, negative when generating [W].
    pub electrical_power: f64,
    /// A braking stage: regeneration is capped by the battery, friction brakes take the rest.
    pub braking: bool,
    /// The motor is at its envelope and still short of the cycle's demand.
    pub short: bool,
    /// Engine brake torque and speed [N·m, rad/s] (0 with the engine off).
    pub engine_torque: f64,
    pub engine_speed: f64,
}

/// Battery quantities at one SOC.
#[derive(Debug, Clone, Copy, Default)]
struct Pack {
    voc: f64,
    r_discharge: f64,
    r_charge: f64,
    max_discharge: f64,
    max_charge: f64,
}

/// The DP problem: stages of `dt` along a cycle, modes = gears 1–4, controls = engine off or
/// one of `levels − 1` engine torques.
pub struct HybridDp {
    pub dt: f64,
    levels: usize,
    /// The engine's peak torque, the top torque level [N·m].
    peak_torque: f64,
    actions: Vec<Option<Action>>,
    successors: Vec<Vec<(usize, f64)>>,
    pub grid: Grid,
    pack: Vec<Pack>,
    /// SOC a coulomb moves over one stage: dt / capacity [1/C·s].
    soc_per_coulomb: f64,
    coulombic_efficiency: f64,
    /// Distance of the cycle [m].
    pub distance: f64,
    /// What the cycle asks of the powertrain in each stage.
    pub demand: Vec<Demand>,
    penalties: Penalties,
}

/// Fuel-equivalent costs of drivability events [kg].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Penalties {
    pub shift: f64,
    pub start: f64,
}

impl Default for Penalties {
    fn default() -> Self {
        Penalties {
            shift: SHIFT_PENALTY,
            start: START_PENALTY,
        }
    }
}

/// The modes each mode may go to (one gear up or down, engine on or off) and what that costs.
fn successors(p: &Penalties) -> Vec<Vec<(usize, f64)>> {
    (0..MODES)
        .map(|m| {
            let (g, on) = (m / 2, m % 2 == 1);
            let mut next = Vec::new();
            for g2 in [g.wrapping_sub(1), g, g + 1].into_iter().filter(|&n| n < 4) {
                for on2 in [false, true] {
                    let cost = if g2 == g { 0.0 } else { p.shift }
                        + if on2 && !on { p.start } else { 0.0 };
                    next.push((mode(g2, on2), cost));
                }
            }
            next
        })
        .collect()
}

/// The cycle's demand in one stage, as the powertrain sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Demand {
    /// Mean vehicle speed [m/s].
    pub speed: f64,
    /// Transmission output (pinion) speed [rad/s].
    pub output_speed: f64,
    /// Motor speed [rad/s].
    pub motor_speed: f64,
    /// Power the pinion must deliver, negative when braking [W].
    pub pinion_power: f64,
}

/// Fuel-equivalent cost of one gear shift [kg]: keeps the DP from shifting for grams.
pub const SHIFT_PENALTY: f64 = 0.5e-3;

/// Fuel-equivalent cost of one engine start [kg]: the simplified model has no start, but in the
/// full model a start costs the starter's work, the governor's fuel to spin the engine to idle
/// (≈ 0.5 g) and about a second in which the motor alone carries the truck from the battery.
pub const START_PENALTY: f64 = 1.5e-3;

/// Modes: gear index 0–3 times engine off/on.
pub(super) const MODES: usize = 8;

pub(super) fn mode(gear: usize, on: bool) -> usize {
    2 * gear + on as usize
}

/// Fuel-equivalent cost of mechanical energy the truck cannot deliver [kg/J]: 1 kg per 10 MJ,
/// about four times what the engine spends on a joule, so falling short is never a saving.
pub const SHORTFALL_PENALTY: f64 = 1e-7;

/// Wheel torque that holds `speed` [m/s] at acceleration `accel` [m/s²] on a level road: inertia
/// of the truck and its wheels, aero and rolling resistance, bearing drag [N·m].
pub fn wheel_torque(v: &VehicleParams, speed: f64, accel: f64) -> f64 {
    let r = v.wheel_radius;
    let road = v.aero_coefficient * speed * speed
        + if speed > 0.0 {
            v.rolling_resistance * v.mass() * GRAVITY
        } else {
            0.0
        };
    r * (v.mass() * accel + road) + v.wheel_inertia * accel / r + v.bearing_damping * speed / r
}

/// Engine brake torque of control `u` of `levels` [N·m]: 0, then even steps up to `peak`.
fn level_torque(u: usize, levels: usize, peak: f64) -> f64 {
    u as f64 / (levels - 1) as f64 * peak
}

/// The SOC window the DP searches [1]: wide enough never to bind on FUDS.
pub const SOC_WINDOW: (f64, f64) = (0.4, 0.8);

/// Stage length of the DP [s]: the cycle's own sampling.
pub const STAGE: f64 = 1.0;

impl HybridDp {
    /// The problem of `cycle` at 1 s stages on `soc_points` points over [`SOC_WINDOW`].
    pub fn for_cycle(
        model: &HybridModel,
        cycle: &DriveCycle,
        soc_points: usize,
        levels: usize,
    ) -> HybridDp {
        let grid = Grid {
            min: SOC_WINDOW.0,
            max: SOC_WINDOW.1,
            points: soc_points,
        };
        HybridDp::new(model, cycle, STAGE, levels, grid)
    }

    /// Precomputes every stage, gear and control of `cycle` at steps of `dt`.
    pub fn new(
        model: &HybridModel,
        cycle: &DriveCycle,
        dt: f64,
        levels: usize,
        grid: Grid,
    ) -> HybridDp {
        let stages = (cycle.duration / dt).round() as usize;
        let v = &model.vehicle;
        let d = &model.driveline;
        let r = v.wheel_radius;
        let peak = (1..=60)
            .map(|k| model.engine.max_torque(k as f64 * 5.0))
            .fold(0.0, f64::max);
        let idle = model.engine.params().governor.idle_speed;
        let governed = model.engine.params().governor.governed_speed;
        let mut actions = Vec::with_capacity(stages * 4 * levels);
        let mut distance = 0.0;
        let mut demand = Vec::with_capacity(stages);
        for k in 0..stages {
            let (v0, v1) = (cycle.speed(k as f64 * dt), cycle.speed((k + 1) as f64 * dt));
            let speed = 0.5 * (v0 + v1);
            distance += speed * dt;
            let accel = (v1 - v0) / dt;
            let w_w = speed / r;
            let wheel = wheel_torque(v, speed, accel);
            let axle =
                wheel + d.axle_churn_constant * (w_w / 1.0).tanh() + d.axle_churn_linear * w_w;
            let (i_d, eta_d) = (d.differential_ratio, d.differential_efficiency);
            let pinion = if axle >= 0.0 {
                axle / (i_d * eta_d)
            } else {
                axle * eta_d / i_d
            };
            let w_o = i_d * w_w;
            let w_m = d.motor_ratio * w_o;
            let standing = speed < 0.05 && wheel.abs() < 1.0;
            demand.push(Demand {
                speed,
                output_speed: w_o,
                motor_speed: w_m,
                pinion_power: pinion * w_o,
            });
            for g in 1..=4u8 {
                for u in 0..levels {
                    let engine = if u == 0 {
                        Some((0.0, 0.0, 0.0, 0.0))
                    } else if pinion <= 0.0 || standing {
                        None
                    } else {
                        let t_e = level_torque(u, levels, peak);
                        let w_t = d.gearbox.ratio(g) * w_o;
                        model
                            .converter
                            .pump_speed(w_t, t_e - d.charging_pump_torque, governed)
                            .filter(|&w_e| w_e >= idle && t_e <= model.engine.max_torque(w_e))
                            .and_then(|w_e| {
                                let (_, t_turb) = model.converter.torques(w_e, w_t);
                                let t_go =
                                    d.gearbox.output_torque(g, t_turb - d.gearbox.churn(g, w_t));
                                model
                                    .engine
                                    .steady_fuel_rate(w_e, t_e)
                                    .map(|f| (f * dt, t_go, t_e, w_e))
                            })
                    };
                    let action = engine.and_then(|(fuel, t_go, t_e, w_e)| {
                        let t_mo = pinion - t_go;
                        let eta_c = d.motor_coupling_efficiency;
                        let t_m = if t_mo >= 0.0 {
                            t_mo / (d.motor_ratio * eta_c)
                        } else {
                            t_mo * eta_c / d.motor_ratio
                        };
                        let (t_min, t_max) = model.motor.envelope(w_m);
                        let braking = pinion < 0.0 && u == 0;
                        // Braking: friction takes what regeneration cannot. Short of torque (the
                        // cycle asks more than engine and motor can give): the motor gives its
                        // most and the truck falls slightly behind, as the full model does.
                        let t_m = if braking { t_m.max(t_min) } else { t_m };
                        let short = t_m > t_max;
                        let unmet = (t_m - t_max).max(0.0) * w_m * dt;
                        (t_min <= t_m).then(|| Action {
                            fuel,
                            cost: fuel + SHORTFALL_PENALTY * unmet,
                            electrical_power: model.motor.electrical_power(t_m.min(t_max), w_m),
                            braking,
                            short,
                            engine_torque: t_e,
                            engine_speed: w_e,
                        })
                    });
                    actions.push(action);
                }
            }
        }
        let penalties = Penalties::default();
        let successors = successors(&penalties);
        let pack = (0..grid.points)
            .map(|j| {
                let b = model.battery.with_soc(grid.value(j));
                let lim = b.power_limits();
                Pack {
                    voc: b.open_circuit_voltage(),
                    r_discharge: b.resistance(1.0),
                    r_charge: b.resistance(-1.0),
                    max_discharge: lim.discharge,
                    max_charge: lim.charge,
                }
            })
            .collect();
        let p = model.battery.params();
        HybridDp {
            dt,
            levels,
            peak_torque: peak,
            actions,
            successors,
            grid,
            pack,
            soc_per_coulomb: dt / (3600.0 * p.capacity_ah),
            coulombic_efficiency: p.coulombic_efficiency,
            distance,
            demand,
            penalties,
        }
    }

    /// Changes the drivability penalties of the objective.
    pub fn set_penalties(&mut self, penalties: Penalties) {
        self.successors = successors(&penalties);
        self.penalties = penalties;
    }

    /// The drivability penalties in the objective.
    pub fn penalties(&self) -> Penalties {
        self.penalties
    }

    /// Engine brake torque of control `u` [N·m]: 0 (engine off), then even steps to the peak.
    pub fn level_torque(&self, u: usize) -> f64 {
        level_torque(u, self.levels, self.peak_torque)
    }

    /// Number of controls: engine off, then the engine torque levels.
    pub fn levels(&self) -> usize {
        self.levels
    }

    /// The action of control `u` in gear index `g` (0–3) at stage `k`.
    pub fn action(&self, k: usize, g: usize, u: usize) -> Option<&Action> {
        self.actions[(k * 4 + g) * self.levels + u].as_ref()
    }

    fn pack_at(&self, soc: f64) -> Pack {
        let s =
            ((soc - self.grid.min) / self.grid.spacing()).clamp(0.0, (self.grid.points - 1) as f64);
        let j = (s as usize).min(self.grid.points - 2);
        let f = s - j as f64;
        let (a, b) = (&self.pack[j], &self.pack[j + 1]);
        let mix = |x: f64, y: f64| x + f * (y - x);
        Pack {
            voc: mix(a.voc, b.voc),
            r_discharge: mix(a.r_discharge, b.r_discharge),
            r_charge: mix(a.r_charge, b.r_charge),
            max_discharge: mix(a.max_discharge, b.max_discharge),
            max_charge: mix(a.max_charge, b.max_charge),
        }
    }
}

impl Problem for HybridDp {
    fn stages(&self) -> usize {
        self.actions.len() / (4 * self.levels)
    }

    fn modes(&self) -> usize {
        MODES
    }

    fn controls(&self) -> usize {
        self.levels
    }

    fn successors(&self, mode: usize) -> &[(usize, f64)] {
        &self.successors[mode]
    }

    #[inline]
    fn step(&self, k: usize, mode: usize, u: usize, soc: f64) -> Option<(f64, f64)> {
        // With the engine off only control 0 (engine off) exists; with it on, only torques.
        if (mode % 2 == 1) != (u > 0) {
            return None;
        }
        self.step_with(k, mode, u, soc, &self.pack_at(soc))
    }

    /// The battery at `soc` is looked up once for all controls.
    #[inline]
    fn for_each_control<F: FnMut(usize, f64, f64)>(
        &self,
        k: usize,
        mode: usize,
        soc: f64,
        mut each: F,
    ) {
        let pack = self.pack_at(soc);
        let controls = if mode % 2 == 1 { 1..self.levels } else { 0..1 };
        for u in controls {
            if let Some((next, cost)) = self.step_with(k, mode, u, soc, &pack) {
                each(u, next, cost);
            }
        }
    }
}

impl HybridDp {
    /// [`Problem::step`] with the battery at `soc` already looked up.
    #[inline]
    fn step_with(&self, k: usize, mode: usize, u: usize, soc: f64, b: &Pack) -> Option<(f64, f64)> {
        let a = self.action(k, mode / 2, u)?;
        // Braking: friction takes what the battery cannot. Driving beyond the battery's
        // discharge limit: the motor gives what it can and the truck falls short, at the
        // shortfall penalty, as in the full model, whose motor limits include the battery's.
        let power = if a.braking {
            a.electrical_power.max(-b.max_charge)
        } else {
            a.electrical_power
        };
        let unmet = (power - b.max_discharge).max(0.0);
        let power = power - unmet;
        if -power > b.max_charge {
            return None;
        }
        let r = if power >= 0.0 {
            b.r_discharge
        } else {
            b.r_charge
        };
        let disc = b.voc * b.voc - 4.0 * r * power;
        if disc < 0.0 {
            return None;
        }
        let current = (b.voc - disc.sqrt()) / (2.0 * r);
        let stored = if current < 0.0 {
            self.coulombic_efficiency * current
        } else {
            current
        };
        let cost = a.cost + SHORTFALL_PENALTY * unmet * self.dt;
        Some((soc - stored * self.soc_per_coulomb, cost))
    }
}
