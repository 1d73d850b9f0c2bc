//! The simplified model's books: a trajectory of the DP's modes and controls (the DP's plan, or
//! a causal strategy's run on the model) booked stage by stage as the truck's energy audit books
//! a run — fuel, the pack's charge, shifts, engagements and starts, time in each gear, and every
//! joule from the fuel and the pack to the road — so that the fidelity check can hold the model
//! to the six FMUs term by term.
//!
//! A stage is recomputed from the very functions the DP's tables were built with
//! ([`StageLoad`]); the energies then follow the stage's torques and speeds through each
//! component. Where the pack caps regeneration or the motor's power, the motor's torque is
//! taken down in proportion to its electrical power (the model's tables hold no more).

use super::columns::{pack_step, stored_current};
use super::stage::{road_forces, EngineStage, StageLoad};
use super::{HybridDp, HybridModel};
use crate::run::ledger::{EnergyTerms, Ledger};
use crate::run::Stage;
use crate::units::FUEL_LHV;
use fmu_controller::DriveCycle;

/// Books `decisions` (one DP mode and control per stage) from `soc0` on `problem`, built from
/// `model` over `cycle`: the ledger and its stages. Refused, naming the stage, where a decision
/// is not one the model has.
pub fn ledger(
    problem: &HybridDp,
    model: &HybridModel,
    cycle: &DriveCycle,
    decisions: &[(usize, usize)],
    soc0: f64,
) -> Result<(Ledger, Vec<Stage>), String> {
    let dt = problem.dt;
    let mut books = Ledger {
        soc_start: soc0,
        ..Ledger::default()
    };
    let mut stages = Vec::with_capacity(decisions.len());
    let (mut soc, mut distance) = (soc0, 0.0);
    let mut before: Option<u8> = None;
    let mut speed_before = 0.0;
    for (k, &(mode, u)) in decisions.iter().enumerate() {
        let (demand, load) = StageLoad::of(model, cycle, k, dt, distance);
        distance += demand.speed * dt;
        let gear = problem.gear(mode);
        let engine = problem.engine_stage(&load, mode, u).ok_or_else(|| {
            format!(
                "stage {k} (t = {} s): mode {mode} has no control {u}",
                k as f64 * dt
            )
        })?;
        let booked = book(problem, &load, gear, &engine, soc).ok_or_else(|| {
            format!(
                "stage {k} (t = {} s): the motor cannot take the engine's drag in mode {mode}",
                k as f64 * dt
            )
        })?;
        books.energy.add(&booked.terms);
        if gear == 0 && before.is_some_and(|g| g > 0) {
            // The engine stops: what it still turned with runs down in its friction.
            let spin = 0.5 * model.engine.params().inertia * speed_before * speed_before;
            books.energy.engine_kinetic -= spin;
            books.energy.engine_losses += spin;
        }
        speed_before = engine.speed;
        books.fuel_kg += engine.fuel;
        books.gear_seconds[usize::from(gear)] += dt;
        if gear > 0 {
            books.engine_on_seconds += dt;
            match before {
                Some(g) if g > 0 && g != gear => books.shifts += 1,
                Some(g) if g > 0 => {}
                _ => {
                    books.engagements += 1;
                    books.engine_starts += 1;
                }
            }
        }
        before = Some(gear);
        stages.push(Stage {
            time_s: k as f64 * dt,
            soc,
            soc_next: booked.soc_next,
            gear,
            engine_on: gear > 0,
            engine_torque_nm: engine.torque,
            engine_speed_rad_s: engine.speed,
            fuel_kg: engine.fuel,
            motor_electrical_power_w: booked.electrical_power,
            shaft_power_w: engine.torque.max(0.0) * engine.speed + booked.motor_shaft_power,
        });
        soc = booked.soc_next;
    }
    books.soc_end = soc;
    books.net_battery_energy = -books.energy.battery_out;
    Ok((books, stages))
}

/// What one stage books: its energies, the SOC it ends at, the motor's electrical and shaft
/// power [W].
struct Booked {
    terms: EnergyTerms,
    soc_next: f64,
    electrical_power: f64,
    motor_shaft_power: f64,
}

/// Books a stage with the engine doing `e` from `soc`: the motor and the pack make up the rest,
/// the driveline carries it to the wheels, the road takes it.
fn book(
    problem: &HybridDp,
    load: &StageLoad,
    gear: u8,
    e: &EngineStage,
    soc: f64,
) -> Option<Booked> {
    let (m, d, dt) = (load.model, &load.model.driveline, load.dt);
    let share = load.motor_share(e)?;
    let (w_m, w_o) = (load.motor_speed, load.output_speed);
    let asked = m.motor.electrical_power(share.torque, w_m);
    let battery = problem.stage_battery(soc);
    let pack = pack_step(asked, share.braking, &battery.pack);
    let stored = stored_current(pack.current, &battery);
    // The motor's torque as the pack lets it: scaled with its electrical power.
    let scale = if asked != 0.0 {
        pack.power / asked
    } else {
        1.0
    };
    let t_m = share.torque * scale;
    let t_mo = share.output_torque * scale;
    let wh = &load.wheels;
    // What reaches the differential once the output's rotating parts are accelerated.
    let applied = e.output_torque + t_mo - wh.inertia_torque;
    let eta_d = d.differential_efficiency;
    let differential = if applied >= 0.0 {
        applied * w_o * (1.0 - eta_d)
    } else {
        applied * w_o * (1.0 - 1.0 / eta_d)
    };
    let w_w = wh.wheel_speed;
    let churn = wh.axle_torque - (wh.wheel_torque - wh.beyond_grip_torque);
    // The wheels get what the axle delivers less its churning; against the cycle's demand the
    // difference is friction braking (more delivered than a braking stage wants) or unmet.
    let delivered = applied * w_o - differential - churn * w_w;
    let gap = (delivered - wh.wheel_torque * w_w) * dt;
    let v = &m.vehicle;
    let (aero, rolling, grade) = road_forces(v, wh.speed, wh.sin_grade);
    let road = aero + rolling + grade;
    let r = v.wheel_radius;
    let chemical = battery.pack.voc * stored * dt;
    // The turbine accelerates with the truck while a gear is in.
    let turbine_kinetic = match gear {
        0 => 0.0,
        g => d.turbine_inertia * load.turbine_accel(g) * load.turbine_speed(g) * dt,
    };
    let terms = EnergyTerms {
        fuel: e.fuel * FUEL_LHV,
        starter: e.starter_work,
        battery_out: chemical,
        engine_losses: e.fuel * FUEL_LHV - e.brake_work,
        engine_kinetic: e.kinetic_change,
        converter: e.pump_work - e.turbine_work,
        charging_pump: e.charging_work,
        gearbox: e.turbine_work - turbine_kinetic - e.output_torque * w_o * dt,
        shafts: turbine_kinetic + wh.inertia_torque * w_o * dt,
        coupling: (t_m * w_m - t_mo * w_o) * dt,
        axle: differential * dt + churn * w_w * dt,
        motor: (pack.power - t_m * w_m) * dt,
        battery: chemical - pack.power * dt,
        brakes: gap.max(0.0),
        aero: aero * wh.speed * dt,
        rolling: rolling * wh.speed * dt,
        grade: grade * wh.speed * dt,
        bearings_and_tyres: (v.bearing_damping * wh.speed / r * w_w
            + (v.mass() * wh.accel + road) * (w_w * r - wh.speed))
            * dt,
        vehicle_kinetic: (v.mass() * wh.accel * wh.speed + v.wheel_inertia * wh.accel / r * w_w)
            * dt,
        unmet: (-gap).max(0.0),
        ..EnergyTerms::default()
    };
    Some(Booked {
        terms,
        soc_next: soc - stored * battery.soc_per_coulomb,
        electrical_power: pack.power,
        motor_shaft_power: t_m * w_m,
    })
}
