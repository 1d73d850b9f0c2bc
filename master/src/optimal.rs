//! Dynamic-programming power management on the paper's simplified hybrid: states SOC and gear,
//! controls engine torque (or engine off) and the shift command, the cycle's speed and
//! acceleration followed exactly, cost = fuel plus a shift penalty, final SOC = initial SOC.
//!
//! The quasi-static model is built from the very component code of the FMUs (their crates'
//! library side) with the maps the packed FMUs ship: the V6 engine's steady fuel, the torque
//! converter solved for the pump speed that carries the engine's torque, the gearbox's
//! efficiency and churning, the differential and axle losses, the motor's envelope and
//! electrical power, and the battery's open-circuit voltage, resistances and power limits.
//! Everything that does not depend on SOC is computed once per stage, gear and control; the
//! SOC loop only solves the battery's quadratic for the current.

use dp::{Grid, Problem, Solution, Target};
use fmu_battery::{Battery, BatteryParams, ModuleMaps};
use fmu_controller::DpPolicy;
use fmu_controller::DriveCycle;
use fmu_driveline::{DrivelineParams, GearboxParams, RatioSet, TorqueConverter, CONVERTER_K_SCALE};
use fmu_engine::{CylinderMap, Engine, EngineParams, MapData};
use fmu_motor::{Motor, MotorMaps, MotorParams};
use fmu_vehicle::VehicleParams;
use rayon::prelude::*;
use std::io::Read;
use std::path::{Path, PathBuf};

const GRAVITY: f64 = 9.80665;

/// The hybrid's components as Rust models.
pub struct HybridModel {
    pub engine: Engine,
    pub motor: Motor,
    pub battery: Battery,
    pub converter: TorqueConverter,
    pub driveline: DrivelineParams,
    pub vehicle: VehicleParams,
}

/// Copies `file` out of the resources of `fmu` into `dir`.
fn resource(fmu: &Path, file: &str, dir: &Path) -> Result<PathBuf, String> {
    let archive = std::fs::File::open(fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut zip = zip::ZipArchive::new(archive).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut entry = zip
        .by_name(&format!("resources/{file}"))
        .map_err(|e| format!("{}: resources/{file}: {e}", fmu.display()))?;
    let mut bytes = Vec::new();
    entry
        .read_to_end(&mut bytes)
        .map_err(|e| format!("{}: {e}", fmu.display()))?;
    let path = dir.join(file);
    std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

impl HybridModel {
    /// The hybrid truck of the paper (V6, hybrid ratios, 49 kW motor, 25 × PB25), with the maps
    /// of the FMUs in `fmu_dir`.
    pub fn load(fmu_dir: &Path) -> Result<HybridModel, String> {
        let tmp = tempfile::tempdir().map_err(|e| e.to_string())?;
        let r = |fmu: &str, file: &str| resource(&fmu_dir.join(fmu), file, tmp.path());
        let err = |e: lookup::DataError| e.to_string();
        let data = MapData::read(
            &r("engine.fmu", "engine_7p3L_fuel_map.csv")?,
            &r("engine.fmu", "engine_7p3L_max_torque.csv")?,
            8,
        )
        .map_err(err)?;
        let engine_params = EngineParams::with_cylinders(6);
        let engine = Engine::new(engine_params, CylinderMap::from_data(&data)?, 100.0)?;
        let maps = MotorMaps::read(
            &r("motor.fmu", "motor_pm49_efficiency_map.csv")?,
            &r("motor.fmu", "motor_pm49_torque_limits.csv")?,
        )
        .map_err(err)?;
        let motor = Motor::new(MotorParams::default(), maps)?;
        let modules =
            ModuleMaps::read(&r("battery.fmu", "battery_module_pb25.csv")?).map_err(err)?;
        let battery = Battery::new(BatteryParams::default(), modules, 0.6)?;
        let converter = TorqueConverter::read(
            &r("driveline.fmu", "torque_converter_jdm_auto4.csv")?,
            &r("driveline.fmu", "torque_converter_jdm_coast.csv")?,
            CONVERTER_K_SCALE,
        )
        .map_err(err)?;
        let driveline = DrivelineParams {
            gearbox: GearboxParams {
                ratios: RatioSet::Hybrid.ratios(),
                ..Default::default()
            },
            ..Default::default()
        };
        Ok(HybridModel {
            engine,
            motor,
            battery,
            converter,
            driveline,
            vehicle: VehicleParams::default(),
        })
    }
}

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
    actions: Vec<Option<Action>>,
    successors: Vec<Vec<(usize, f64)>>,
    pub grid: Grid,
    pack: Vec<Pack>,
    capacity_coulombs: f64,
    coulombic_efficiency: f64,
    /// Distance of the cycle [m].
    pub distance: f64,
}

/// Fuel-equivalent cost of one gear shift [kg]: keeps the DP from shifting for grams.
pub const SHIFT_PENALTY: f64 = 0.5e-3;

/// Fuel-equivalent cost of one engine start [kg]: the simplified model has no start, but in the
/// full model a start costs the starter's work, the governor's fuel to spin the engine to idle
/// (≈ 0.5 g) and about a second in which the motor alone carries the truck from the battery.
pub const START_PENALTY: f64 = 1.5e-3;

/// Modes: gear index 0–3 times engine off/on.
const MODES: usize = 8;

fn mode(gear: usize, on: bool) -> usize {
    2 * gear + on as usize
}

/// Fuel-equivalent cost of mechanical energy the truck cannot deliver [kg/J]: 1 kg per 10 MJ,
/// about four times what the engine spends on a joule, so falling short is never a saving.
pub const SHORTFALL_PENALTY: f64 = 1e-7;

impl HybridDp {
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
        for k in 0..stages {
            let (v0, v1) = (cycle.speed(k as f64 * dt), cycle.speed((k + 1) as f64 * dt));
            let speed = 0.5 * (v0 + v1);
            distance += speed * dt;
            let accel = (v1 - v0) / dt;
            let w_w = speed / r;
            let road = v.aero_coefficient * speed * speed
                + if speed > 0.0 {
                    v.rolling_resistance * v.mass() * GRAVITY
                } else {
                    0.0
                };
            let wheel = r * (v.mass() * accel + road)
                + v.wheel_inertia * accel / r
                + v.bearing_damping * w_w;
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
            for g in 1..=4u8 {
                for u in 0..levels {
                    let engine = if u == 0 {
                        Some((0.0, 0.0, 0.0, 0.0))
                    } else if pinion <= 0.0 || standing {
                        None
                    } else {
                        let t_e = u as f64 / (levels - 1) as f64 * peak;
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
        let successors = (0..MODES)
            .map(|m| {
                let (g, on) = (m / 2, m % 2 == 1);
                let mut next = Vec::new();
                for g2 in [g.wrapping_sub(1), g, g + 1].into_iter().filter(|&n| n < 4) {
                    for on2 in [false, true] {
                        let cost = if g2 == g { 0.0 } else { SHIFT_PENALTY }
                            + if on2 && !on { START_PENALTY } else { 0.0 };
                        next.push((mode(g2, on2), cost));
                    }
                }
                next
            })
            .collect();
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
            actions,
            successors,
            grid,
            pack,
            capacity_coulombs: 3600.0 * p.capacity_ah,
            coulombic_efficiency: p.coulombic_efficiency,
            distance,
        }
    }

    /// The action of control `u` in gear index `g` (0–3) at stage `k`.
    pub fn action(&self, k: usize, g: usize, u: usize) -> Option<&Action> {
        let g = g % 4;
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
        let a = self.action(k, mode / 2, u)?;
        let b = self.pack_at(soc);
        let power = if a.braking {
            a.electrical_power.max(-b.max_charge)
        } else {
            a.electrical_power
        };
        if power > b.max_discharge || -power > b.max_charge {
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
        Some((soc - stored * self.dt / self.capacity_coulombs, a.cost))
    }
}

/// The result of a DP over a cycle.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DpResult {
    pub soc_points: usize,
    pub torque_levels: usize,
    pub fuel_kg: f64,
    pub mpg: f64,
    pub soc_end: f64,
    pub shifts: usize,
    pub engine_starts: usize,
    pub engine_on_stages: usize,
    /// Stages where the truck could not deliver the cycle's demand.
    pub short_stages: usize,
    pub solve_seconds: f64,
    /// Stage-model evaluations in the backward pass per second (4 gears × torque levels × SOC
    /// points per stage).
    pub evaluations_per_second: f64,
}

/// The policy table u*(stage, gear, SOC grid point) the controller replays.
pub fn policy(problem: &HybridDp, solution: &Solution) -> DpPolicy {
    let (n, stages) = (problem.grid.points, problem.stages());
    let decisions: Vec<(f32, u8)> = (0..stages * MODES * n)
        .into_par_iter()
        .map(|i| {
            let (k, m, j) = (i / (MODES * n), (i / n) % MODES, i % n);
            match solution.decide(problem, k, m, problem.grid.value(j)) {
                Some(d) => (
                    problem
                        .action(k, d.mode / 2, d.control)
                        .map_or(0.0, |a| a.engine_torque as f32),
                    (d.mode / 2) as u8 + 1,
                ),
                None => (0.0, (m / 2) as u8 + 1),
            }
        })
        .collect();
    DpPolicy {
        dt: problem.dt,
        soc_min: problem.grid.min,
        soc_max: problem.grid.max,
        soc_points: n,
        stages,
        engine_torque: decisions.iter().map(|d| d.0).collect(),
        gear: decisions.iter().map(|d| d.1).collect(),
    }
}

/// Solves the DP for `cycle` from `soc0` back to `soc0` (±0.001), runs its forward pass, and
/// writes the policy to `policy_file` if given. Returns the summary and the SOC trajectory.
pub fn solve(
    model: &HybridModel,
    cycle: &DriveCycle,
    soc0: f64,
    soc_points: usize,
    levels: usize,
    policy_file: Option<&Path>,
) -> Result<(DpResult, Vec<f64>), String> {
    let grid = Grid {
        min: 0.4,
        max: 0.8,
        points: soc_points,
    };
    let problem = HybridDp::new(model, cycle, 1.0, levels, grid);
    let start = std::time::Instant::now();
    let solution = dp::solve(
        &problem,
        grid,
        Target {
            lo: soc0 - 1e-3,
            hi: soc0 + 1e-3,
        },
    );
    let solve_seconds = start.elapsed().as_secs_f64();
    let trajectory = solution.trajectory(&problem, 0, soc0);
    if let Some(path) = policy_file {
        policy(&problem, &solution).write(path)?;
    }
    let socs: Vec<f64> = std::iter::once(soc0)
        .chain(trajectory.iter().map(|d| d.next))
        .collect();
    let fuel: f64 = trajectory
        .iter()
        .enumerate()
        .map(|(k, d)| problem.action(k, d.mode, d.control).map_or(0.0, |a| a.fuel))
        .sum();
    let shifts = trajectory
        .windows(2)
        .filter(|w| w[0].mode / 2 != w[1].mode / 2)
        .count();
    let starts = trajectory
        .windows(2)
        .filter(|w| w[0].mode % 2 == 0 && w[1].mode % 2 == 1)
        .count();
    let engine_on_stages = trajectory.iter().filter(|d| d.control > 0).count();
    let short_stages = trajectory
        .iter()
        .enumerate()
        .filter(|(k, d)| {
            problem
                .action(*k, d.mode, d.control)
                .is_some_and(|a| a.short)
        })
        .count();
    // Engine-on modes try every torque level, engine-off modes only "off".
    let evaluations = (problem.stages() * 4 * levels * soc_points) as f64;
    let gallons = fuel / crate::truck::FUEL_DENSITY / 3.785_411_784;
    Ok((
        DpResult {
            soc_points,
            torque_levels: levels,
            fuel_kg: fuel,
            mpg: problem.distance / 1609.344 / gallons,
            soc_end: trajectory.last().map_or(soc0, |d| d.next),
            shifts,
            engine_starts: starts,
            engine_on_stages,
            short_stages,
            solve_seconds,
            evaluations_per_second: evaluations / solve_seconds,
        },
        socs,
    ))
}
