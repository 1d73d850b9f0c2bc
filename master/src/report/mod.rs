//! What hevesim draws and writes for people: the shared chart style, the paper's figures and
//! `report.md`, the sensitivity study's tornado, and a sweep's table, Pareto figure and report.
//!
//! May use: [`crate::truck`], [`crate::run`], [`crate::optimal`], [`crate::studies`]'s typed
//! results and [`crate::units`]; it simulates nothing (the launches its figures show are
//! [`crate::studies::launch`]'s).

pub mod chart;
pub mod fidelity;
pub mod figures;
pub mod pareto;
pub mod sweep;
pub mod tornado;

use crate::truck::swap::Swapped;
use std::fmt::Write as _;

/// The sentence every report.md gives each unit that is not the built-in one: `whose` its
/// component (`"The hybrid's "`), its file, model name and GUID.
fn swapped_units(md: &mut String, whose: &str, units: &[Swapped]) {
    for u in units {
        let _ = writeln!(
            md,
            "{whose}{} is not the built-in unit: `{}` ({}, GUID `{}`).\n",
            u.component,
            u.file.display(),
            u.model_name,
            u.guid
        );
    }
}
