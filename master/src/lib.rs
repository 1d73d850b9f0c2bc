//! The hevesim co-simulation master: an FMI 2.0 importer for any co-simulation FMU, SSP 1.0
//! systems, Gauss–Seidel stepping along the causal chain, streamed results, and the truck runs.

pub mod importer;
pub mod in_process;
pub mod interrupt;
pub mod optimal;
pub mod output;
pub mod simulate;
pub mod ssp;
pub mod system;
pub mod truck;
