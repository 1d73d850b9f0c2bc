//! The truck: the paper's two trucks and their strategies, assembled as systems of six units,
//! the parameters that follow others, parameter files, the units themselves (carried in the
//! binary, or brought by a user and held to the truck's contract) and the listing of every
//! parameter.
//!
//! May use: [`cosim`], the unit crates and [`crate::units`]; nothing else of this crate (runs,
//! studies and reports are built on it).

pub mod catalog;
pub mod contract;
pub mod embedded;
pub mod identity;
pub mod linked;
pub mod params;
pub mod reads;
pub mod resources;
pub mod swap;
pub mod system;
mod trucks;

pub use embedded::fmu_dir;
pub use resources::load_cycle;
pub use system::{applicable, assemble, real_value, system};
pub use trucks::{parse_choice, Strategy, Truck};
