//! Dynamic-programming power management on the paper's simplified hybrid: states SOC, gear and
//! the engine's phase (off, starting, held on by the minimum on time, running), controls engine
//! torque (or engine off, or closed throttle) and the shift command, the cycle's speed and
//! acceleration followed exactly, cost = fuel plus shift and start penalties, final SOC =
//! initial SOC.
//!
//! The quasi-static model is built from the very component code of the FMUs (their crates'
//! library side) with the maps the packed FMUs ship: the V6 engine's steady fuel, the torque
//! converter solved for the pump speed that carries the engine's torque, the gearbox's
//! efficiency and churning, the differential and axle losses, the motor's envelope and
//! electrical power, and the battery's open-circuit voltage, resistances and power limits. A
//! start is the engine model's own start, simulated: cranking, the governor to idle, the gear
//! engaging, the spin-up through the converter while the motor carries the truck.
//! Everything that does not depend on SOC is computed once per stage, gear and control; the
//! SOC loop only solves the battery's quadratic for the current.
//!
//! May use: [`crate::truck`], [`crate::run`] (the six models in process) and [`crate::units`];
//! the studies run it.

mod columns;
pub mod learned;
mod ledger;
mod memory;
mod model;
mod pack;
mod plan;
mod problem;
pub mod rollout;
mod rules;
mod stage;
mod start;
mod study;
mod tables;

/// Refuses a DP grid the solver cannot use, saying why: at least 2 SOC points (a grid with
/// one has no spacing), 2 to 4096 torque levels (off and one torque at least; a policy codes a
/// decision of 13 modes × levels in two bytes).
pub fn check_grid(soc_points: usize, levels: usize) -> Result<(), String> {
    if soc_points < 2 {
        return Err(format!(
            "{soc_points} SOC points: the DP's SOC grid needs at least 2"
        ));
    }
    if !(2..=4096).contains(&levels) {
        return Err(format!(
            "{levels} torque levels: the DP needs 2 to 4096 (the engine off or at closed throttle, then even steps to its peak)"
        ));
    }
    Ok(())
}

/// The DP grid the comparison, the sweeps and the learned fit solve on: SOC points and engine
/// torque levels (the grid study's).
pub const DP_SOC_POINTS: usize = 1001;
/// See [`DP_SOC_POINTS`].
pub const DP_TORQUE_LEVELS: usize = 41;

pub use columns::Action;
pub use ledger::ledger;
pub use model::HybridModel;
pub use pack::{PackAt, PlannedPack};
pub use plan::{
    policy, solve, solve_model, solve_to, write_policy, DpResult, Plan, PlannedStage, Solved,
};
pub use problem::{
    Demand, HybridDp, Penalties, Phase, SHIFT_PENALTY, SHORTFALL_PENALTY, SOC_WINDOW, STAGE,
    STARTER_FUEL_EQUIVALENT, START_PENALTY,
};
pub use rollout::solve_on_truck;
pub use rules::{ecms, learned, rule_based, SimplifiedRun};
pub use stage::{traction, wheel_speed, wheel_torque, Traction, GRIP_LIMIT};
pub use start::{simulate as simulate_start, StartStage};
pub use study::{plan_only, study, DpPlan, DpStudy, LikeForLike, OnTruck, PlanSpec, SAME_WORK_J};

#[cfg(test)]
mod tests {
    use super::check_grid;

    #[test]
    fn a_grid_the_solver_cannot_use_is_refused_saying_why() {
        assert!(check_grid(super::DP_SOC_POINTS, super::DP_TORQUE_LEVELS).is_ok());
        let one_point = check_grid(1, 41).unwrap_err();
        assert!(one_point.contains("at least 2"), "{one_point}");
        for levels in [0, 1, 5000] {
            let e = check_grid(1001, levels).unwrap_err();
            assert!(e.contains("2 to 4096"), "{e}");
        }
    }
}
