//! The sweep's files: the results table as CSV and JSON, the Pareto figure, and `report.md` —
//! what was studied, how long it took, the best design and the Pareto designs per cycle and
//! strategy, and every result that failed its own checks or could not be run.

use super::pareto::Pareto;
use crate::studies::sweep::table::{self, Row};
use crate::studies::sweep::task::Outcome;
use crate::studies::sweep::{Collected, Plan};
use crate::units::number;
use cosim::output::write_atomically;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

type Factors = [(String, Option<String>)];

/// Writes the sweep's table (`results.csv`, `results.json`), Pareto figure (`pareto.png`,
/// `.svg`) and `report.md` into `out` from what [`crate::studies::sweep::collect`] gathered of
/// `plan`; `wall_seconds` is the time the report gives for the sweep. Returns the files written.
pub fn write(
    plan: &Plan,
    collected: &Collected,
    fmu_dir: &Path,
    out: &Path,
    wall_seconds: f64,
) -> Result<Vec<PathBuf>, String> {
    let rows = &collected.rows;
    let units: Vec<String> = plan.study.design.units.keys().cloned().collect();
    let mut files = write_table(rows, &plan.factors, &units, out)?;
    let title = format!("{}: {} designs", plan.study.name, plan.designs.len());
    let pareto = Pareto { rows, title };
    files.extend(super::chart::both(
        &out.join("pareto"),
        pareto.size(),
        &pareto,
    )?);
    files.push(write_markdown(
        plan,
        rows,
        collected.missing,
        wall_seconds,
        out,
        &crate::truck::swap::swapped(fmu_dir)?,
    )?);
    Ok(files)
}

/// Writes `results.csv` and `results.json` (a list of rows keyed by the CSV's headers).
pub fn write_table(
    rows: &[Row],
    factors: &Factors,
    units: &[String],
    out: &Path,
) -> Result<Vec<PathBuf>, String> {
    let header = table::header(factors, units);
    let mut csv = csv::Writer::from_writer(Vec::new());
    let fail = |e: csv::Error| e.to_string();
    csv.write_record(&header).map_err(fail)?;
    let mut json = Vec::new();
    for r in rows {
        let cells = table::cells(r, factors, units);
        csv.write_record(cells.iter().map(table::csv_text))
            .map_err(fail)?;
        let object: serde_json::Map<String, serde_json::Value> =
            header.iter().cloned().zip(cells).collect();
        json.push(serde_json::Value::Object(object));
    }
    let bytes = csv.into_inner().map_err(|e| e.to_string())?;
    let (csv_path, json_path) = (out.join("results.csv"), out.join("results.json"));
    let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    write_atomically(&csv_path, &bytes).map_err(|e| io(&csv_path, e))?;
    let text = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?;
    write_atomically(&json_path, text.as_bytes()).map_err(|e| io(&json_path, e))?;
    Ok(vec![csv_path, json_path])
}

/// The factor values of a row as `name = value` text.
fn design_text(r: &Row) -> String {
    r.values
        .iter()
        .map(|(n, x)| format!("{n} = {}", number(*x)))
        .chain(r.units.iter().map(|(c, u)| format!("{c} unit = {u}")))
        .collect::<Vec<_>>()
        .join(", ")
}

fn cell(x: Option<f64>, decimals: usize) -> String {
    x.map_or_else(|| "—".into(), |x| format!("{x:.decimals$}"))
}

/// The groups of rows, one per cycle and strategy, in table order.
fn groups(rows: &[Row]) -> Vec<(String, String, Vec<&Row>)> {
    let mut g: Vec<(String, String, Vec<&Row>)> = Vec::new();
    for r in rows {
        let s = r.strategy.name();
        match g.iter_mut().find(|(c, st, _)| *c == r.cycle && *st == s) {
            Some(x) => x.2.push(r),
            None => g.push((r.cycle.clone(), s, vec![r])),
        }
    }
    g
}

fn design_rows(md: &mut String, rows: &[&Row]) {
    let _ = writeln!(
        md,
        "| design | factors | MPG (charge-balanced) | L/100 km | 0-60 mph [s] | motor [kW] | pack [kWh] |\n|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.design,
            design_text(r),
            cell(r.mpg(), 2),
            cell(r.litres_per_100km(), 1),
            cell(r.zero_to_sixty_s, 1),
            cell(r.sizes.map(|s| s.motor_peak_kw), 1),
            cell(r.sizes.map(|s| s.pack_kwh), 2),
        );
    }
}

/// Writes `report.md`.
pub fn write_markdown(
    plan: &Plan,
    rows: &[Row],
    missing: usize,
    wall_seconds: f64,
    out: &Path,
    swapped: &[crate::truck::swap::Swapped],
) -> Result<PathBuf, String> {
    let mut md = String::new();
    let _ = writeln!(md, "# Sweep: {}\n", plan.study.name);
    study_markdown(&mut md, plan, swapped);
    let failed: Vec<&Row> = rows
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::Failed { .. }))
        .collect();
    let untrusted: Vec<&Row> = rows
        .iter()
        .filter(|r| matches!(&r.outcome, Outcome::Cycle(c) if !c.trusted))
        .collect();
    let task_seconds: f64 = rows.iter().map(|r| r.seconds).sum();
    let _ = writeln!(
        md,
        "{} tasks ({} results in the table), {} not yet run, {} failed, {} that failed their own checks (drawn hollow, kept off the fronts). Wall time of the last invocation {:.1} s; the table's runs took {:.1} s of task time.\n",
        plan.tasks.len(),
        rows.len(),
        missing,
        failed.len(),
        untrusted.len(),
        wall_seconds,
        task_seconds
    );
    let _ = writeln!(md, "![Pareto fronts](pareto.png) ([SVG](pareto.svg)) — fuel economy against 0-60 mph time and against pack energy; filled: trusted results, hollow: results that failed their checks; lines join each strategy's front. Every row is in [results.csv](results.csv).\n");
    best_markdown(&mut md, rows);
    pareto_markdown(&mut md, rows);
    failed_markdown(&mut md, &failed, &untrusted);
    let path = out.join("report.md");
    write_atomically(&path, md.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

/// What was studied: the units swapped, the design, the cycles and strategies, the settings.
fn study_markdown(md: &mut String, plan: &Plan, swapped: &[crate::truck::swap::Swapped]) {
    let s = &plan.study;
    super::swapped_units(md, "The ", swapped);
    let factors: Vec<String> = s
        .design
        .factors
        .iter()
        .map(|(n, f)| match f {
            crate::studies::sweep::study::Factor::Levels(v) => format!(
                "`{n}` ∈ {{{}}}",
                v.iter().map(|x| number(*x)).collect::<Vec<_>>().join(", ")
            ),
            crate::studies::sweep::study::Factor::Range { from, to, levels } => format!(
                "`{n}` from {} to {}{}",
                number(*from),
                number(*to),
                levels.map_or(String::new(), |l| format!(" in {l} levels"))
            ),
        })
        .chain(
            s.design
                .units
                .iter()
                .map(|(c, units)| format!("the {c}'s unit ∈ {{{}}}", units.join(", "))),
        )
        .collect();
    let strategies: Vec<String> = s.strategies().iter().map(|x| x.name()).collect();
    let _ = writeln!(
        md,
        "The {} truck, a {} design ({} designs) over {}; cycles {}; strategies {}. {}Step {} s, start SOC {}.{}\n",
        s.truck.name(),
        match s.design.kind {
            crate::studies::sweep::study::DesignKind::Factorial => "full-factorial".to_string(),
            crate::studies::sweep::study::DesignKind::LatinHypercube =>
                format!("Latin-hypercube (seed {})", s.design.seed),
        },
        plan.designs.len(),
        factors.join(", "),
        s.cycles.join(", "),
        strategies.join(", "),
        match (s.truck, s.strategies().contains(&crate::truck::Strategy::Dp)) {
            (crate::truck::Truck::Conventional, _) => "",
            (_, false) => "Hybrids are charge-balanced per SAE J2711 (fuel regressed on the net battery energy to zero). ",
            (_, true) => "Hybrids are charge-balanced per SAE J2711 (fuel regressed on the net battery energy to zero); the DP is solved for each design and cycle on the simplified model, then replayed through the six FMUs and charge-balanced. ",
        },
        s.step,
        s.soc0,
        if s.launch {
            " Each design's 0-60 mph launch runs at full pedal under the truck's paper strategy."
        } else {
            ""
        }
    );
}

/// The best trusted design per cycle and strategy.
fn best_markdown(md: &mut String, rows: &[Row]) {
    let _ = writeln!(md, "## Best design per cycle and strategy\n\nThe trusted result with the highest charge-balanced MPG.\n");
    let _ = writeln!(md, "| cycle | strategy | design | factors | MPG | L/100 km | 0-60 mph [s] | pack [kWh] |\n|---|---|---|---|---|---|---|---|");
    for (cycle, strategy, g) in groups(rows) {
        let best = g
            .iter()
            .filter(|r| r.trusted())
            .max_by(|a, b| a.mpg().unwrap_or(0.0).total_cmp(&b.mpg().unwrap_or(0.0)));
        match best {
            Some(r) => {
                let _ = writeln!(
                    md,
                    "| {cycle} | {strategy} | {} | {} | {} | {} | {} | {} |",
                    r.design,
                    design_text(r),
                    cell(r.mpg(), 2),
                    cell(r.litres_per_100km(), 1),
                    cell(r.zero_to_sixty_s, 1),
                    cell(r.sizes.map(|s| s.pack_kwh), 2)
                );
            }
            None => {
                let _ = writeln!(
                    md,
                    "| {cycle} | {strategy} | — | no trusted result | | | | |"
                );
            }
        }
    }
}

/// The Pareto designs per cycle and strategy, for fuel against launch time and pack energy.
fn pareto_markdown(md: &mut String, rows: &[Row]) {
    for (title, on_front) in [
        (
            "fuel against 0-60 mph time",
            (|r: &Row| r.pareto_launch) as fn(&Row) -> bool,
        ),
        ("fuel against pack energy", |r: &Row| r.pareto_pack),
    ] {
        let _ = writeln!(md, "\n## Pareto designs: {title}\n\nNo other trusted design of the same cycle and strategy is better on both.\n");
        for (cycle, strategy, g) in groups(rows) {
            let mut front: Vec<&Row> = g.into_iter().filter(|r| on_front(r)).collect();
            front.sort_by(|a, b| b.mpg().unwrap_or(0.0).total_cmp(&a.mpg().unwrap_or(0.0)));
            let _ = writeln!(md, "### {cycle}, {strategy}\n");
            if front.is_empty() {
                let _ = writeln!(md, "No trusted design with both figures.\n");
            } else {
                design_rows(md, &front);
                md.push('\n');
            }
        }
    }
}

/// Every result that failed or failed its own checks, with why.
fn failed_markdown(md: &mut String, failed: &[&Row], untrusted: &[&Row]) {
    if !failed.is_empty() || !untrusted.is_empty() {
        let _ = writeln!(md, "## Results that failed\n\n| design | factors | cycle | strategy | why |\n|---|---|---|---|---|");
        for r in failed.iter().chain(untrusted) {
            let why = match &r.outcome {
                Outcome::Failed { error } => error.replace('\n', " "),
                Outcome::Cycle(c) => c.warnings.join("; "),
                Outcome::Launch { .. } => String::new(),
            };
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} |",
                r.design,
                design_text(r),
                r.cycle,
                r.strategy.name(),
                why.replace('|', "/")
            );
        }
    }
}
