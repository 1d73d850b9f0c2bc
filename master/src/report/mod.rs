//! What hevesim draws and writes for people: the shared chart style, the paper's figures and
//! `report.md`, the sensitivity study's tornado, and a sweep's table, Pareto figure and report.
//!
//! May use: [`crate::truck`], [`crate::run`], [`crate::optimal`], [`crate::studies`]'s typed
//! results and [`crate::units`].

pub mod chart;
pub mod figures;
pub mod pareto;
pub mod sweep;
pub mod tornado;
