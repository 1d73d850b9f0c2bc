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

mod model;
mod plan;
mod problem;
mod rules;

pub use model::HybridModel;
pub use plan::{policy, solve, solve_to, study, DpResult, DpStudy, PlannedStage};
use problem::MODES;
pub use problem::{
    wheel_torque, Action, Demand, HybridDp, Penalties, SHIFT_PENALTY, SHORTFALL_PENALTY,
    SOC_WINDOW, STAGE, START_PENALTY,
};
pub use rules::{ecms, learned, rule_based, SimplifiedRun};
