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
mod model;
mod pack;
mod plan;
mod problem;
mod rules;
mod start;

/// The DP grid the comparison, the sweeps and the learned fit solve on: SOC points and engine
/// torque levels (the grid study's).
pub const DP_SOC_POINTS: usize = 1001;
/// See [`DP_SOC_POINTS`].
pub const DP_TORQUE_LEVELS: usize = 41;

pub use model::HybridModel;
pub use pack::{PackAt, PlannedPack};
pub use plan::{policy, solve, solve_to, study, DpResult, DpStudy, PlannedStage};
pub use problem::{
    wheel_speed, wheel_torque, Action, Demand, HybridDp, Penalties, Phase, SHIFT_PENALTY,
    SHORTFALL_PENALTY, SOC_WINDOW, STAGE, STARTER_FUEL_EQUIVALENT, START_PENALTY,
};
pub use rules::{ecms, learned, rule_based, SimplifiedRun};
pub use start::{simulate as simulate_start, StartStage};
