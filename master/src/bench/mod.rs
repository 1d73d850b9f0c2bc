//! `hevesim bench`: what the master and the models cost, measured side by side in one process
//! run and written as Markdown (BENCHMARKS.md): the figures, the micro-benchmarks of each model
//! and of the FMI glue, and every target with its verdict. Every figure is the median of several
//! runs with their min and max; the machine is shared and noisy, so the ratios are what count.
//!
//! May use the whole library; only the command line uses it.

mod baseline;
mod markdown;
mod models;
mod scale;
mod start;
mod verdict;

use anyhow::{Context, Result};
use baseline::{Baseline, ChildCost};
use cosim::importer::{Fmu, Instance, Unit};
use cosim::ssp::ComponentDef;
use cosim::system::System;
use markdown::{figures_markdown, micro_markdown};
use master::optimal::{solve, HybridDp, HybridModel};
use master::run;
use master::run::in_process;
use master::run::{RunSpec, DEFAULT_STEP};
use master::studies::batch::BatchRun;
use master::truck::{self, Strategy, Truck};
use models::{glue_per_value, hybrid_physics, model_steps, paired_steps};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;
use verdict::verdicts;

pub use scale::Scale;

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
    run::run(spec)?;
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

/// Wall time of `hevesim table1` by `exe` over the FMUs in `dir`, as a user runs it [s].
fn table1_wall(exe: &Path, dir: &Path, out: &Path) -> Result<f64> {
    let start = Instant::now();
    let status = std::process::Command::new(exe)
        .arg("table1")
        .arg("--out")
        .arg(out)
        .arg("--fmu-dir")
        .arg(dir)
        .stdout(std::process::Stdio::null())
        .status()
        .with_context(|| format!("cannot run {} table1", exe.display()))?;
    anyhow::ensure!(
        status.success(),
        "{} table1 failed ({status})",
        exe.display()
    );
    Ok(start.elapsed().as_secs_f64())
}

/// Everything the bench measured, each figure the spread of `runs` repetitions.
struct Measured {
    runs: usize,
    /// The hybrid's FUDS fuel [kg] and audit residual [1], against the reference.
    fuel: f64,
    residual: f64,
    /// Per truck: FUDS through the FMUs, and in process [s].
    fuds: Vec<(Truck, Spread, Spread)>,
    /// Loading the hybrid's six FMUs [s].
    load: Spread,
    /// The fmpy script over FUDS [s], if it ran.
    fmpy: Option<Spread>,
    /// Per model: its name, ns per step in process and through its FMU.
    steps: Vec<(String, Vec<f64>, Vec<f64>)>,
    /// The long-haul route and FUDS as a user runs them (`hevesim fuds`, the hybrid, its
    /// 0.1 s CSV written): wall time and peak memory.
    long_haul: ChildCost,
    fuds_child: Vec<ChildCost>,
    /// The same measured on the starting build, if one was given.
    start: Option<start::Start>,
    /// The glue per value [ns]: get through FMI, in process; set through FMI, in process.
    glue: [Spread; 4],
    /// The battery FMU's set-step-get loop through FMI and in process [ns].
    fmi_loop: Spread,
    local_loop: Spread,
    /// One DP solve, the same writing its policy [s], and its evaluations per second.
    dp: Spread,
    dp_with_policy: Spread,
    evaluations: Spread,
    /// `hevesim table1` [s].
    table1: Spread,
    /// One FUDS run against 16 in a batch, against a 10 × longer cycle, and alone against two
    /// at once [s].
    one: Spread,
    sixteen: Spread,
    one_cycle: Spread,
    ten_cycles: Spread,
    alone: Spread,
    pair: Spread,
    /// The DP's plan against route length and SOC points.
    scale: Vec<scale::Row>,
}

/// Runs every benchmark over the FMUs in `dir` and writes the tables to `output`.
pub fn bench(
    dir: &Path,
    runs: usize,
    fmpy_runs: usize,
    python: &Path,
    output: &Path,
    baseline: Option<&Path>,
    scale: Scale,
) -> Result<()> {
    let runs = runs.max(1);
    let baseline = baseline.map(Baseline::at).transpose()?;
    let tmp = tempfile::tempdir()?;
    let say = |what: &str| eprintln!("bench: {what}");

    say("the physics check: the hybrid's FUDS fuel and audit against the reference");
    let (fuel, residual) = hybrid_physics(dir)?;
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
    if fmpy_runs > 0 && python.is_file() {
        say("the fmpy-driven co-simulation script");
    }
    let fmpy = fmpy_script(dir, &ssd, fmpy_runs, python, tmp.path())?;
    say("each model's step inside a FUDS run, and the FMI glue per value");
    let (steps, glue) = micro(dir, runs)?;
    say("one FMU in a Reference-style loop");
    let (fmi_loop, local_loop) = battery_loop(dir, runs, tmp.path())?;
    say("the DP solve, with and without its policy table");
    let cycle = master::studies::comparison::fuds(dir)?;
    let (dp, dp_with_policy, evaluations) = dp_solves(dir, &cycle, runs, tmp.path())?;
    say("hevesim table1, as a user runs it");
    let exe = std::env::current_exe()?;
    let table1_out = tmp.path().join("table1");
    let now_table1 = || table1_wall(&exe, dir, &table1_out);
    let (table1, start_table1) = match &baseline {
        Some(b) => {
            let (before, now) = alternate(
                runs.min(3),
                || table1_wall(&b.exe(), &b.fmus(), &table1_out),
                now_table1,
            )?;
            (now, Some(before))
        }
        None => (repeat(runs.min(3), now_table1)?, None),
    };
    say("the long-haul route (83,042 s) and FUDS as a user runs them, with their peak memory");
    let (long_haul, fuds_child) = start::route_and_fuds(&exe, dir, runs.min(3), tmp.path())?;
    let start = match &baseline {
        Some(b) => {
            say(&format!(
                "the starting build ({}): its models, its DP, its long haul",
                b.commit
            ));
            Some(start::measure(b, dir, runs, start_table1, tmp.path())?)
        }
        None => None,
    };
    say("growth: a batch of 16 runs on one thread, a 10 × longer cycle, two runs at once");
    let [one, sixteen, one_cycle, ten_cycles, alone, pair] = growth(dir, &cycle, runs, tmp.path())?;
    let scale = scale::measure(&exe, dir, scale, tmp.path())?;
    let m = Measured {
        runs,
        fuel,
        residual,
        fuds,
        load,
        fmpy,
        steps,
        long_haul,
        fuds_child,
        start,
        glue,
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
        scale,
    };
    let mut md = String::new();
    figures_markdown(&mut md, &m, fmpy_runs, python)?;
    micro_markdown(&mut md, &m)?;
    start::markdown(&mut md, &m)?;
    scale::markdown(&mut md, &m.scale)?;
    writeln!(
        md,
        "\n## Targets (issue 20)\n\n| target | measured | verdict |\n|---|---|---|"
    )?;
    for v in &verdicts(&m) {
        writeln!(md, "| {} | {} | {} |", v.target, v.measured, v.cell())?;
    }
    cosim::output::write_atomically(output, md.as_bytes())?;
    print!("{md}");
    Ok(())
}

/// The fmpy-driven script over the hybrid `ssd`'s FUDS, `fmpy_runs` times (none with 0 runs
/// or without `python`).
fn fmpy_script(
    dir: &Path,
    ssd: &cosim::ssp::Ssd,
    fmpy_runs: usize,
    python: &Path,
    tmp: &Path,
) -> Result<Option<Spread>> {
    if fmpy_runs == 0 || !python.is_file() {
        return Ok(None);
    }
    let ssp = tmp.join("hybrid.ssp");
    ssd.write_ssp(&ssp, |c| dir.join(&c.source))?;
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/cosim_fmpy.py");
    Ok(Some(repeat(fmpy_runs, || {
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
    })?))
}

/// Each model's step inside a FUDS run, in process and through its FMU, and the glue per
/// value, `runs` times.
#[allow(clippy::type_complexity)]
fn micro(dir: &Path, runs: usize) -> Result<(Vec<(String, Vec<f64>, Vec<f64>)>, [Spread; 4])> {
    // Per model: (name, ns per step in process, ns per step through its FMU).
    let steps = paired_steps(runs, || model_steps(dir, false), || model_steps(dir, true))?;
    let mut glue = [const { Vec::new() }; 4];
    for _ in 0..runs {
        for (v, ns) in glue.iter_mut().zip(glue_per_value(dir, 100_000)?) {
            v.push(ns);
        }
    }
    let glue = glue.map(Spread::of);

    Ok((steps, glue))
}

/// The battery FMU in a Reference-style loop, through FMI and in process [ns per iteration].
fn battery_loop(dir: &Path, runs: usize, tmp: &Path) -> Result<(Spread, Spread)> {
    let iterations = 200_000;
    let battery = Arc::new(Fmu::load(&dir.join("battery.fmu"))?);
    let resources = tmp.join("battery-resources");
    master::truck::resources::unpack_resources(&dir.join("battery.fmu"), &resources)
        .map_err(anyhow::Error::msg)?;
    let def = ComponentDef {
        name: "battery".into(),
        source: "battery.fmu".into(),
        parameters: Vec::new(),
    };
    alternate(
        runs,
        || {
            let mut inst = Instance::new(battery.clone(), "battery", false)?;
            unit_loop(&mut inst, iterations)
        },
        || {
            let mut unit = in_process::truck_unit(&def, &resources)?;
            unit_loop(unit.as_mut(), iterations)
        },
    )
}

/// One DP solve of `cycle` at the comparison's grid, and the same writing its policy table [s],
/// with the solve's evaluations per second.
fn dp_solves(
    dir: &Path,
    cycle: &fmu_controller::DriveCycle,
    runs: usize,
    tmp: &Path,
) -> Result<(Spread, Spread, Spread)> {
    let model = HybridModel::load(dir).map_err(anyhow::Error::msg)?;
    let problem = HybridDp::for_cycle(&model, cycle, 1001, 41);
    let policy_file = tmp.join("policy.bin");
    let mut evaluations = Vec::new();
    let (dp, dp_with_policy) = alternate(
        runs,
        || {
            let start = Instant::now();
            let (r, _) = solve(&problem, 0.6, None).map_err(anyhow::Error::msg)?;
            evaluations.push(r.evaluations_per_second);
            Ok(start.elapsed().as_secs_f64())
        },
        || {
            let start = Instant::now();
            solve(&problem, 0.6, Some(&policy_file)).map_err(anyhow::Error::msg)?;
            Ok(start.elapsed().as_secs_f64())
        },
    )?;

    Ok((dp, dp_with_policy, Spread::of(evaluations)))
}

/// One FUDS run against 16 in a batch on one thread, against a 10 × longer `cycle`, and
/// alone against two at once [s].
fn growth(
    dir: &Path,
    cycle: &fmu_controller::DriveCycle,
    runs: usize,
    tmp: &Path,
) -> Result<[Spread; 6]> {
    let single = spec(dir, Truck::Hybrid, "udds", false);
    let batch: Vec<BatchRun> = (0..16)
        .map(|k| BatchRun {
            name: format!("fuds{k}"),
            truck: Truck::Hybrid,
            strategy: None,
            cycle: "udds".into(),
            soc0: 0.6,
            step: DEFAULT_STEP,
            set: Vec::new(),
            raw: true,
        })
        .collect();
    let (one, sixteen) = alternate(
        runs,
        || wall(&single),
        || {
            let start = Instant::now();
            master::studies::batch::run(&batch, dir, &tmp.join("batch"), 1)?;
            Ok(start.elapsed().as_secs_f64())
        },
    )?;
    let long = spec(
        dir,
        Truck::Hybrid,
        &repeated_fuds(cycle, 10, tmp)?.display().to_string(),
        false,
    );
    let (one_cycle, ten_cycles) = alternate(runs, || wall(&single), || wall(&long))?;
    let (alone, pair) = alternate(
        runs,
        || wall(&single),
        || {
            let start = Instant::now();
            std::thread::scope(|scope| {
                let a = scope.spawn(|| run::run(&single));
                let b = scope.spawn(|| run::run(&single));
                for h in [a, b] {
                    h.join()
                        .map_err(|_| anyhow::anyhow!("a parallel run panicked"))??;
                }
                Ok::<(), anyhow::Error>(())
            })?;
            Ok(start.elapsed().as_secs_f64())
        },
    )?;

    Ok([one, sixteen, one_cycle, ten_cycles, alone, pair])
}
