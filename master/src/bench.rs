//! `hevesim bench`: what the master and the models cost, measured side by side in one process
//! run and written as a Markdown table (BENCHMARKS.md). Every figure is the median of several
//! runs with their min and max; the machine is shared and noisy, so the ratios are what count.

use anyhow::{Context, Result};
use cosim::importer::{Fmu, Instance, Unit};
use cosim::ssp::ComponentDef;
use cosim::system::System;
use master::in_process;
use master::optimal::{solve, HybridDp, HybridModel};
use master::truck::{self, RunSpec, Strategy, Truck, DEFAULT_STEP};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// Median, min and max of repeated measurements.
#[derive(Debug, Clone, Copy)]
struct Spread {
    median: f64,
    min: f64,
    max: f64,
}

impl Spread {
    fn of(mut v: Vec<f64>) -> Spread {
        v.sort_by(f64::total_cmp);
        Spread {
            median: v[v.len() / 2],
            min: v[0],
            max: v[v.len() - 1],
        }
    }

    fn cell(&self, unit: &str, digits: usize) -> String {
        format!(
            "{:.d$} {unit} ({:.d$}–{:.d$})",
            self.median,
            self.min,
            self.max,
            d = digits
        )
    }
}

/// Runs `f` `n` times and returns the spread of what it reports.
fn repeat(n: usize, mut f: impl FnMut() -> Result<f64>) -> Result<Spread> {
    let v = (0..n).map(|_| f()).collect::<Result<Vec<_>>>()?;
    Ok(Spread::of(v))
}

/// Runs `f` and `g` alternately `n` times each, so both meet the same machine noise.
fn alternate(
    n: usize,
    mut f: impl FnMut() -> Result<f64>,
    mut g: impl FnMut() -> Result<f64>,
) -> Result<(Spread, Spread)> {
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for _ in 0..n {
        a.push(f()?);
        b.push(g()?);
    }
    Ok((Spread::of(a), Spread::of(b)))
}

fn spec(dir: &Path, truck: Truck, cycle: &str, in_process: bool) -> RunSpec {
    RunSpec {
        in_process,
        ..RunSpec::new(truck, cycle, dir)
    }
}

/// Wall time of one truck run [s], from loading the FMUs to the summary.
fn wall(spec: &RunSpec) -> Result<f64> {
    let start = Instant::now();
    truck::run(spec)?;
    Ok(start.elapsed().as_secs_f64())
}

/// FUDS repeated `k` times back to back, as a cycle file in `dir`.
fn repeated_fuds(fuds: &fmu_controller::DriveCycle, k: usize, dir: &Path) -> Result<PathBuf> {
    let n = fuds.duration.round() as usize;
    let mut csv = String::from("time_s,speed_m_s\n");
    for t in 0..=k * n {
        let local = if t > 0 && t % n == 0 { n } else { t % n };
        writeln!(csv, "{t},{}", fuds.speed(local as f64))?;
    }
    let path = dir.join(format!("fuds_x{k}.csv"));
    std::fs::write(&path, csv)?;
    Ok(path)
}

/// Nanoseconds per (set input, doStep, get outputs) of the battery through `unit`.
fn unit_loop(unit: &mut dyn Unit, iterations: usize) -> Result<f64> {
    let md = unit.description();
    let vr = |name: &str| {
        md.variable(name)
            .map(|v| v.value_reference)
            .with_context(|| format!("the battery has no {name}"))
    };
    let (current, outputs) = (vr("current")?, [vr("soc")?, vr("terminal_voltage")?]);
    unit.enter_initialization(0.0, None)?;
    unit.exit_initialization()?;
    let mut out = [0.0; 2];
    let start = Instant::now();
    for k in 0..iterations {
        // ±40 A alternating every 1000 steps keeps the pack near its initial SOC.
        let i = if (k / 1000) % 2 == 0 { 40.0 } else { -40.0 };
        unit.set_real(&[current], &[i])?;
        unit.do_step(k as f64 * 0.01, 0.01)?;
        unit.get_real(&outputs, &mut out)?;
    }
    let ns = start.elapsed().as_secs_f64() * 1e9 / iterations as f64;
    anyhow::ensure!(out[0] > 0.0 && out[1] > 0.0, "the battery loop went wrong");
    Ok(ns)
}

/// Runs every benchmark over the FMUs in `dir` and writes the table to `output`.
pub fn bench(
    dir: &Path,
    runs: usize,
    fmpy_runs: usize,
    python: &Path,
    output: &Path,
) -> Result<()> {
    let runs = runs.max(1);
    let mut md = String::new();
    let tmp = tempfile::tempdir()?;
    let say = |what: &str| eprintln!("bench: {what}");

    say("FUDS runs through the FMUs and in process");
    let mut fuds = Vec::new();
    for truck in [Truck::Hybrid, Truck::Conventional] {
        let (fmi, direct) = alternate(
            runs,
            || wall(&spec(dir, truck, "udds", false)),
            || wall(&spec(dir, truck, "udds", true)),
        )?;
        fuds.push((truck, fmi, direct));
    }

    say("loading the hybrid's six FMUs");
    let ssd = truck::system(Truck::Hybrid, Strategy::RuleBased, "udds", 0.6);
    let load = repeat(runs, || {
        let start = Instant::now();
        drop(System::build(&ssd, dir, false)?);
        Ok(start.elapsed().as_secs_f64())
    })?;

    let fmpy = if fmpy_runs > 0 && python.is_file() {
        say("the fmpy-driven co-simulation script");
        let ssp = tmp.path().join("hybrid.ssp");
        let ssd = truck::system(Truck::Hybrid, Strategy::RuleBased, "udds", 0.6);
        ssd.write_ssp(&ssp, |c| dir.join(&c.source))?;
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/cosim_fmpy.py");
        Some(repeat(fmpy_runs, || {
            let start = Instant::now();
            let status = std::process::Command::new(python)
                .arg(&script)
                .arg(&ssp)
                .arg(DEFAULT_STEP.to_string())
                .args([
                    "controller",
                    "engine",
                    "motor",
                    "driveline",
                    "vehicle",
                    "battery",
                ])
                .stdout(std::process::Stdio::null())
                .status()
                .with_context(|| format!("cannot run {}", python.display()))?;
            anyhow::ensure!(status.success(), "the fmpy script failed ({status})");
            Ok(start.elapsed().as_secs_f64())
        })?)
    } else {
        None
    };

    say("one FMU in a Reference-style loop");
    let iterations = 200_000;
    let battery = Arc::new(Fmu::load(&dir.join("battery.fmu"))?);
    let resources = tmp.path().join("battery-resources");
    in_process::unpack_resources(&dir.join("battery.fmu"), &resources)
        .map_err(anyhow::Error::msg)?;
    let def = ComponentDef {
        name: "battery".into(),
        source: "battery.fmu".into(),
        parameters: Vec::new(),
    };
    let (fmi_loop, local_loop) = alternate(
        runs,
        || {
            let mut inst = Instance::new(battery.clone(), "battery", false)?;
            unit_loop(&mut inst, iterations)
        },
        || {
            let mut unit = in_process::truck_unit(&def, &resources)?;
            unit_loop(unit.as_mut(), iterations)
        },
    )?;

    say("the DP solve");
    let model = HybridModel::load(dir).map_err(anyhow::Error::msg)?;
    let cycle = master::comparison::fuds(dir)?;
    let problem = HybridDp::for_cycle(&model, &cycle, 1001, 41);
    let mut evaluations = Vec::new();
    let dp = repeat(runs, || {
        let (r, _) = solve(&problem, 0.6, None).map_err(anyhow::Error::msg)?;
        evaluations.push(r.evaluations_per_second);
        Ok(r.solve_seconds)
    })?;
    let evaluations = Spread::of(evaluations);

    say("growth with the cycle length and with parallel runs");
    let mut growth = Vec::new();
    for k in [1, 4, 16] {
        let cycle = repeated_fuds(&cycle, k, tmp.path())?;
        let s = spec(dir, Truck::Hybrid, &cycle.display().to_string(), false);
        growth.push((k, repeat(runs, || wall(&s))?));
    }
    let single = spec(dir, Truck::Hybrid, "udds", false);
    let (alone, pair) = alternate(
        runs,
        || wall(&single),
        || {
            let start = Instant::now();
            std::thread::scope(|scope| {
                let a = scope.spawn(|| truck::run(&single));
                let b = scope.spawn(|| truck::run(&single));
                for h in [a, b] {
                    h.join()
                        .map_err(|_| anyhow::anyhow!("a parallel run panicked"))??;
                }
                Ok::<(), anyhow::Error>(())
            })?;
            Ok(start.elapsed().as_secs_f64())
        },
    )?;

    let (hybrid_fmi, hybrid_direct) = (fuds[0].1, fuds[0].2);
    writeln!(
        md,
        "# Benchmarks\n\nMeasured by `cargo xtask bench` (= `hevesim bench`) on {} at a {} ms \
         communication step, {runs} runs per figure: median (min–max). Regenerate with \
         `cargo xtask bench`.\n",
        std::env::consts::ARCH,
        DEFAULT_STEP * 1e3
    )?;
    writeln!(md, "| what | wall time | ratio |\n|---|---|---|")?;
    for (truck, fmi, direct) in &fuds {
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
        "| DP solve, 1001 SOC points × 4 gears × 41 torque levels × FUDS | {} | {:.1} M evaluations/s ({:.1}–{:.1}) |",
        dp.cell("s", 2),
        evaluations.median / 1e6,
        evaluations.min / 1e6,
        evaluations.max / 1e6
    )?;
    // Linear growth: the cost of each further FUDS, from the 4x and 16x runs, against the
    // single run, which also carries the fixed cost of loading and initializing.
    let marginal = (growth[2].1.median - growth[1].1.median) / 12.0;
    for (k, s) in &growth {
        writeln!(
            md,
            "| hybrid, FUDS × {k} through the master | {} | {:.3} s per FUDS |",
            s.cell("s", 2),
            s.median / *k as f64
        )?;
    }
    writeln!(
        md,
        "| two hybrid FUDS runs at once (two threads), against one run alternated with them | {} | pair / single = {:.2} (1.0: both cores used; 2.0: one) |",
        pair.cell("s", 3),
        pair.median / alone.median
    )?;

    let overhead = hybrid_fmi.median / hybrid_direct.median;
    let call_cost = (fmi_loop.median - local_loop.median) / 1e3;
    let linear = marginal / (growth[1].1.median / 4.0);
    let met = |ok: bool| if ok { "met" } else { "not met" };
    writeln!(md, "\n| target | measured | |\n|---|---|---|")?;
    writeln!(
        md,
        "| master / in process ≤ 1.15 | {overhead:.3} | {} |",
        met(overhead <= 1.15)
    )?;
    writeln!(
        md,
        "| FMI call cost per FMU step ≤ 0.2 µs | {call_cost:.3} µs | {} |",
        met(call_cost <= 0.2)
    )?;
    match &fmpy {
        Some(f) => {
            let x = f.median / hybrid_fmi.median;
            writeln!(
                md,
                "| ≥ 100 × faster than the fmpy script | {x:.1} × | {} |",
                met(x >= 100.0)
            )?
        }
        None => writeln!(md, "| ≥ 100 × faster than the fmpy script | not run | |")?,
    }
    writeln!(
        md,
        "| hybrid FUDS ≤ 0.3 s wall | {:.3} s | {} |",
        hybrid_fmi.median,
        met(hybrid_fmi.median <= 0.3)
    )?;
    writeln!(
        md,
        "| linear growth with cycle length | each FUDS beyond the 4th costs {marginal:.3} s, {linear:.2} × the 4× run's average | {} |",
        met((0.85..=1.15).contains(&linear))
    )?;
    let both = pair.median / alone.median;
    writeln!(
        md,
        "| independent runs use both cores | pair / single {both:.2} | {} |",
        met(both <= 1.3)
    )?;
    cosim::output::write_atomically(output, md.as_bytes())?;
    print!("{md}");
    Ok(())
}
