//! Where the power flows at each instant of a run, as the bands that shade Fig. 13.

use super::columns::Columns;
use super::panels::Band;
use anyhow::Result;
use plotters::prelude::*;
use std::ops::Range;

/// Shaft power above which the engine or the motor counts as delivering, or as absorbing [W]:
/// below it the flow is the idle's and the converter's drag, not a choice of the strategy.
pub(super) const FLOW_THRESHOLD: f64 = 1e3;

/// Where the power flows at one instant: from the engine's shaft power and the motor's
/// electrical power (positive driving, negative charging) [W], and the speed [m/s].
pub(super) fn flow(engine: f64, motor: f64, speed: f64) -> (&'static str, RGBColor) {
    let delivers = |p: f64| p > FLOW_THRESHOLD;
    match (delivers(engine), delivers(motor), delivers(-motor)) {
        (true, true, _) => ("both driving", RGBColor(215, 190, 230)),
        (true, _, true) => (
            "engine driving and charging the pack",
            RGBColor(200, 230, 201),
        ),
        (true, _, _) => ("engine alone", RGBColor(224, 224, 224)),
        (false, true, _) => ("motor alone", RGBColor(187, 222, 251)),
        (false, _, true) => ("regenerating", RGBColor(255, 214, 153)),
        _ if speed < 0.1 => ("stopped", RGBColor(255, 248, 205)),
        _ => ("coasting or friction braking", RGBColor(250, 218, 221)),
    }
}

/// The energy flows over `window` of `run` as bands, one per stretch of the same [`flow`],
/// each reaching the next so that every instant is shaded.
pub(super) fn flow_bands(run: &Columns, window: &Range<f64>) -> Result<Vec<Band>> {
    let engine = run.series("driveline.engine_power", window, |v| v)?;
    let motor = run.series("motor.electrical_power", window, |v| v)?;
    let speed = run.series("vehicle.speed", window, |v| v)?;
    let mut bands: Vec<Band> = Vec::new();
    for ((&(t, e), &(_, m)), &(_, v)) in engine.iter().zip(&motor).zip(&speed) {
        let (label, color) = flow(e, m, v);
        match bands.last_mut() {
            Some(b) if b.label == label => b.span.end = t,
            last => {
                let start = last.map_or(t, |b| b.span.end);
                bands.push(Band {
                    span: start..t,
                    color,
                    label,
                });
            }
        }
    }
    Ok(bands)
}
