//! A sweep's results as one table: a row per design, cycle and strategy with every input (the
//! factors, the design's motor and pack sizes) and every output (charge-balanced and raw fuel,
//! checks, the launch), `name [unit]` columns as in every hevesim CSV, and which rows are on
//! the Pareto fronts of fuel against launch time and against pack size.

use super::design::Values;
use super::study::Study;
use super::task::{Outcome, Record, Run};
use crate::optimal::HybridModel;
use crate::truck::{Strategy, Truck};
use serde::Serialize;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// The hybrid's hardware sizes that a design sets.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sizes {
    /// The motor's largest shaft power over its speed range [kW].
    pub motor_peak_kw: f64,
    /// Energy the pack stores from empty to full at its open-circuit voltage [kWh].
    pub pack_kwh: f64,
}

impl Sizes {
    /// The sizes of the hybrid with `overrides`, from its FMUs' own models.
    pub fn of(fmu_dir: &Path, overrides: &[String]) -> Result<Sizes, String> {
        let m = HybridModel::with_overrides(fmu_dir, overrides)?;
        let top = m.motor.params().max_speed;
        let motor_peak_w = (0..=1000)
            .map(|i| top * f64::from(i) / 1000.0)
            .map(|w| m.motor.envelope(w).1 * w)
            .fold(0.0, f64::max);
        // ∫ Voc dSOC over [0, 1] (midpoint rule) times the capacity.
        let n = 200;
        let mean_voc = (0..n)
            .map(|i| m.battery.open_circuit_voltage((i as f64 + 0.5) / n as f64))
            .sum::<f64>()
            / n as f64;
        let capacity_c = m.battery.capacity_ah() * 3600.0;
        Ok(Sizes {
            motor_peak_kw: motor_peak_w / 1e3,
            pack_kwh: mean_voc * capacity_c / 3.6e6,
        })
    }
}

/// One row of the results table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub design: usize,
    pub values: Values,
    /// The design's units (component → unit); empty when the study compares none.
    pub units: super::units::Units,
    pub cycle: String,
    pub strategy: Strategy,
    pub sizes: Option<Sizes>,
    pub outcome: Outcome,
    pub zero_to_sixty_s: Option<f64>,
    pub seconds: f64,
    pub key: String,
    /// On the front of fuel against 0–60 mph time, and against pack energy, within its cycle
    /// and strategy.
    pub pareto_launch: bool,
    pub pareto_pack: bool,
}

impl Row {
    /// Fuel per distance as the fronts compare it [L/100 km]; none for a failed row.
    pub fn litres_per_100km(&self) -> Option<f64> {
        match &self.outcome {
            Outcome::Cycle(c) => Some(litres_per_100km(c.mpg)),
            _ => None,
        }
    }

    /// Whether the row passed its own checks.
    pub fn trusted(&self) -> bool {
        matches!(&self.outcome, Outcome::Cycle(c) if c.trusted)
    }

    pub fn mpg(&self) -> Option<f64> {
        match &self.outcome {
            Outcome::Cycle(c) => Some(c.mpg),
            _ => None,
        }
    }
}

/// US miles per gallon as litres per 100 km.
pub fn litres_per_100km(mpg: f64) -> f64 {
    const LITRES_PER_GALLON: f64 = 3.785_411_784;
    const KM_PER_MILE: f64 = 1.609_344;
    100.0 * LITRES_PER_GALLON / (mpg * KM_PER_MILE)
}

/// The table of `records`: one row per cycle task, with its design's launch and sizes joined,
/// sorted by design, cycle and strategy; the fronts marked.
pub fn rows(study: &Study, records: &[Record], sizes: &BTreeMap<usize, Sizes>) -> Vec<Row> {
    let truck = study.truck;
    let launch: BTreeMap<usize, Option<f64>> = records
        .iter()
        .filter_map(|r| match (&r.task.run, &r.outcome) {
            (Run::Launch, Outcome::Launch { zero_to_sixty_s }) => {
                Some((r.task.design, *zero_to_sixty_s))
            }
            _ => None,
        })
        .collect();
    let mut rows: Vec<Row> = records
        .iter()
        .filter_map(|r| match &r.task.run {
            Run::Cycle { cycle, strategy } => Some(Row {
                design: r.task.design,
                values: r.task.values.clone(),
                units: r.task.units.clone(),
                cycle: cycle.clone(),
                strategy: *strategy,
                sizes: (truck == Truck::Hybrid)
                    .then(|| sizes.get(&r.task.design).copied())
                    .flatten(),
                outcome: r.outcome.clone(),
                zero_to_sixty_s: launch.get(&r.task.design).copied().flatten(),
                seconds: r.seconds,
                key: r.key.clone(),
                pareto_launch: false,
                pareto_pack: false,
            }),
            Run::Launch => None,
        })
        .collect();
    let strategies = study.strategies();
    let order = |r: &Row| {
        (
            r.design,
            study.cycles.iter().position(|c| *c == r.cycle),
            strategies.iter().position(|s| *s == r.strategy),
        )
    };
    rows.sort_by_key(order);
    mark_fronts(&mut rows);
    rows
}

/// Marks, within each cycle and strategy, the trusted rows no other trusted row beats on both
/// fuel and launch time (and on both fuel and pack energy).
fn mark_fronts(rows: &mut [Row]) {
    let x_launch = |r: &Row| r.zero_to_sixty_s;
    let x_pack = |r: &Row| r.sizes.map(|s| s.pack_kwh);
    let front = |rows: &[Row], x: &dyn Fn(&Row) -> Option<f64>| -> Vec<bool> {
        let point = |r: &Row| Some((x(r)?, r.litres_per_100km()?)).filter(|_| r.trusted());
        rows.iter()
            .map(|r| {
                let Some((rx, ry)) = point(r) else {
                    return false;
                };
                !rows.iter().any(|o| {
                    o.cycle == r.cycle
                        && o.strategy == r.strategy
                        && point(o)
                            .is_some_and(|(ox, oy)| ox <= rx && oy <= ry && (ox < rx || oy < ry))
                })
            })
            .collect()
    };
    let launch = front(rows, &x_launch);
    let pack = front(rows, &x_pack);
    for ((r, l), p) in rows.iter_mut().zip(launch).zip(pack) {
        r.pareto_launch = l;
        r.pareto_pack = p;
    }
}

/// The table's columns as `name [unit]`, the factors with their parameters' units, then each
/// component whose unit is a factor (`battery unit`).
pub fn header(factors: &[(String, Option<String>)], units: &[String]) -> Vec<String> {
    let mut h = vec!["design".to_string()];
    h.extend(
        factors
            .iter()
            .map(|(name, unit)| format!("{name} [{}]", unit.as_deref().unwrap_or("1"))),
    );
    h.extend(units.iter().map(|c| format!("{c} unit")));
    h.extend(
        [
            "cycle",
            "strategy",
            "motor_peak_power [kW]",
            "pack_energy [kWh]",
            "mpg [mi/gal]",
            "fuel [L/100 km]",
            "mpg_raw [mi/gal]",
            "fuel [kg]",
            "fuel_raw [kg]",
            "soc_end [1]",
            "charge_balance",
            "trusted",
            "engine_starts [1]",
            "shifts [1]",
            "rms_speed_error [mph]",
            "audit_residual [%]",
            "dp_plan_mpg [mi/gal]",
            "zero_to_sixty [s]",
            "pareto_fuel_launch",
            "pareto_fuel_pack",
            "error",
            "run_time [s]",
            "key",
        ]
        .map(String::from),
    );
    h
}

/// A row's cells, in [`header`]'s order, typed: numbers, booleans, text, or null for none.
pub fn cells(row: &Row, factors: &[(String, Option<String>)], units: &[String]) -> Vec<Value> {
    let num = |x: Option<f64>| x.map_or(Value::Null, |x| json!(x));
    let text = |t: String| Value::String(t);
    let mut c = vec![json!(row.design)];
    c.extend(factors.iter().map(|(n, _)| num(row.values.get(n).copied())));
    c.extend(
        units
            .iter()
            .map(|u| row.units.get(u).map_or(Value::Null, |v| text(v.clone()))),
    );
    c.push(text(row.cycle.clone()));
    c.push(text(row.strategy.name()));
    c.push(num(row.sizes.map(|s| s.motor_peak_kw)));
    c.push(num(row.sizes.map(|s| s.pack_kwh)));
    match &row.outcome {
        Outcome::Cycle(r) => c.extend([
            json!(r.mpg),
            num(row.litres_per_100km()),
            json!(r.mpg_raw),
            json!(r.fuel_kg),
            json!(r.fuel_kg_raw),
            num(r.soc_end),
            r.balance.clone().map_or(Value::Null, text),
            json!(r.trusted),
            json!(r.engine_starts),
            json!(r.shifts),
            json!(r.rms_speed_error_mph),
            num(r.audit_residual.map(|x| 100.0 * x)),
            num(r.dp_plan_mpg),
        ]),
        _ => c.extend(std::iter::repeat_n(Value::Null, 13)),
    }
    c.push(num(row.zero_to_sixty_s));
    c.push(json!(row.pareto_launch));
    c.push(json!(row.pareto_pack));
    c.push(match &row.outcome {
        Outcome::Failed { error } => text(error.clone()),
        _ => Value::Null,
    });
    c.push(json!((row.seconds * 1e3).round() / 1e3));
    c.push(text(row.key.clone()));
    c
}

/// A cell as the CSV writes it: counts as integers, other numbers in the shortest form that
/// reads back exactly (20, 0.8), null as nothing.
pub fn csv_text(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        Value::Number(n) if n.is_f64() => n.as_f64().map_or_else(String::new, |x| format!("{x}")),
        other => other.to_string(),
    }
}
