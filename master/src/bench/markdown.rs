//! The bench's figures written as BENCHMARKS.md's Markdown: the heading, the figures beside
//! their targets, the micro-benchmarks.

use super::{Measured, Spread};
use anyhow::Result;
use master::run::reference::{REFERENCE_FUEL_KG, REFERENCE_RESIDUAL};
use master::run::DEFAULT_STEP;
use std::fmt::Write as _;
use std::path::Path;

/// What BENCHMARKS.md measured, on which machine, and the physics check.
pub(super) fn heading_markdown(md: &mut String, m: &Measured) -> Result<()> {
    let (fuel, residual, runs) = (m.fuel, m.residual, m.runs);
    writeln!(
        md,
        "# Benchmarks\n\nMeasured by `cargo xtask bench` (= `hevesim bench`) on {} at a {} ms \
         communication step, {runs} runs per figure: median (min–max), the compared figures \
         measured alternately in one process run. Physics: the models of the driveline-physics \
         issue (power shifts, the medium-duty converter) with the speed work of issue 20, \
         the DP of issue 19 (13 modes: the engine off, starting, held on by its minimum on time \
         or running, in each gear; the start simulated; idling; tyre slip) and the controller \
         of issue 27 (computing with the plant's own numbers); the rule-based \
         hybrid's FUDS fuel {fuel:.6} kg against {REFERENCE_FUEL_KG:.6} kg of the reference \
         ({:+.2e} relative), audit residual {:+.4} % against {:+.4} %. Regenerate with \
         `cargo xtask bench`.\n",
        machine(),
        DEFAULT_STEP * 1e3,
        fuel / REFERENCE_FUEL_KG - 1.0,
        100.0 * residual,
        100.0 * REFERENCE_RESIDUAL
    )?;
    Ok(())
}

/// The figures table of BENCHMARKS.md.
pub(super) fn figures_markdown(
    md: &mut String,
    m: &Measured,
    fmpy_runs: usize,
    python: &Path,
) -> Result<()> {
    let (hybrid_fmi, hybrid_direct) = (m.fuds[0].1, m.fuds[0].2);
    let Measured {
        fuds,
        load,
        fmpy,
        fmi_loop,
        local_loop,
        dp,
        dp_with_policy,
        evaluations,
        table1,
        one,
        sixteen,
        one_cycle,
        ten_cycles,
        alone,
        pair,
        ..
    } = m;
    heading_markdown(md, m)?;
    writeln!(md, "| what | wall time | ratio |\n|---|---|---|")?;
    for (truck, fmi, direct) in fuds.iter() {
        writeln!(
            md,
            "| {truck:?} FUDS, six FMUs through the master | {} | master / in process = {:.3} |",
            fmi.cell("s", 3),
            fmi.median / direct.median
        )?;
        writeln!(
            md,
            "| {truck:?} FUDS, the same models in process (no FMI boundary) | {} | |",
            direct.cell("s", 3)
        )?;
    }
    match &fmpy {
        Some(f) => writeln!(
            md,
            "| hybrid FUDS, the fmpy-driven script (`tests/cosim_fmpy.py`) on the same FMUs | {} | fmpy / master = {:.1} |",
            f.cell("s", 2),
            f.median / hybrid_fmi.median
        )?,
        None if fmpy_runs == 0 => {
            writeln!(md, "| hybrid FUDS, the fmpy-driven script | not run (--fmpy-runs 0) | |")?
        }
        None => writeln!(
            md,
            "| hybrid FUDS, the fmpy-driven script | not run ({} not found; `tests/run` makes it) | |",
            python.display()
        )?,
    }
    writeln!(
        md,
        "| loading the hybrid's six FMUs (unzip, dlopen, instantiate) | {} | {:.0} % of the hybrid run; stepping alone: master / in process = {:.3} |",
        load.cell("s", 3),
        100.0 * load.median / hybrid_fmi.median,
        (hybrid_fmi.median - load.median) / hybrid_direct.median
    )?;
    writeln!(
        md,
        "| battery FMU, set input + doStep + get 2 outputs, through FMI | {} | |",
        fmi_loop.cell("ns", 0)
    )?;
    writeln!(
        md,
        "| the same loop in process | {} | FMI call cost per FMU step = {:.0} ns |",
        local_loop.cell("ns", 0),
        fmi_loop.median - local_loop.median
    )?;
    writeln!(
        md,
        "| DP solve, 1001 SOC points × 13 modes (4 gears × engine phase) × 41 torque levels × FUDS | {} | {:.1} M evaluations/s ({:.1}–{:.1}) |",
        dp.cell("s", 2),
        evaluations.median / 1e6,
        evaluations.min / 1e6,
        evaluations.max / 1e6
    )?;
    writeln!(
        md,
        "| the same solve writing its policy table | {} | policy / solve = {:.3} |",
        dp_with_policy.cell("s", 2),
        (dp_with_policy.median - dp.median) / dp.median
    )?;
    writeln!(
        md,
        "| `hevesim table1` (both columns: 26 FUDS runs through the FMUs, 6 DP solves, figures) | {} | |",
        table1.cell("s", 2)
    )?;
    writeln!(md, "| hybrid FUDS, one run | {} | |", one.cell("s", 3))?;
    writeln!(
        md,
        "| 16 hybrid FUDS runs as one batch on one thread | {} | batch / (16 × one) = {:.3} |",
        sixteen.cell("s", 2),
        sixteen.median / (16.0 * one.median)
    )?;
    writeln!(
        md,
        "| hybrid over FUDS × 10 back to back, one run | {} | ten / (10 × one) = {:.3} |",
        ten_cycles.cell("s", 2),
        ten_cycles.median / (10.0 * one_cycle.median)
    )?;
    writeln!(
        md,
        "| two hybrid FUDS runs at once (two threads), against one run alternated with them | {} | pair / single = {:.2} (1.0: both cores used; 2.0: one) |",
        pair.cell("s", 3),
        pair.median / alone.median
    )?;

    Ok(())
}

/// The micro-benchmarks of BENCHMARKS.md: each model's step and the glue per value.
pub(super) fn micro_markdown(md: &mut String, m: &Measured) -> Result<()> {
    let (steps, glue) = (&m.steps, &m.glue);
    writeln!(
        md,
        "\n## Micro-benchmarks\n\nEach model's step timed inside one hybrid FUDS run, in \
         process and through its FMU (`fmi2DoStep`; 10 ms steps, the timer's own ≈ 20 ns \
         included), and the glue per value.\n\n\
         | what | in process | through the FMU |\n|---|---|---|"
    )?;
    let (mut local_total, mut fmi_total) = (0.0, 0.0);
    for (name, v, w) in steps.iter() {
        let (a, b) = (Spread::of(v.clone()), Spread::of(w.clone()));
        (local_total, fmi_total) = (local_total + a.median, fmi_total + b.median);
        writeln!(
            md,
            "| {name} step, per 10 ms | {} | {} |",
            a.cell("ns", 0),
            b.cell("ns", 0)
        )?;
    }
    writeln!(
        md,
        "| the six models together | {local_total:.0} ns | {fmi_total:.0} ns |"
    )?;
    writeln!(md, "\n| the glue | per value |\n|---|---|")?;
    let labels = [
        "fmi2GetReal per value (the vehicle's outputs), through FMI",
        "the same get in process",
        "fmi2SetReal per value (the vehicle's inputs), through FMI",
        "the same set in process",
    ];
    for (label, s) in labels.iter().zip(glue.iter()) {
        writeln!(md, "| {label} | {} |", s.cell("ns", 1))?;
    }

    Ok(())
}

/// The machine, named in the header: CPU model and the cores this process may use.
fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}, {cores} cores")
}
