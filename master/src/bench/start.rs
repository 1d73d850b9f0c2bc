//! The targets of the third speed issue (42), each a ratio against the build the issue started
//! from, measured in the same bench run: the six models' step, the DP solve on one thread and
//! on two, `hevesim table1` and whole `hevesim fuds` runs (both builds alternately); and issue
//! 32's long-haul route against FUDS as a user runs them, with their peak memory.

use super::baseline::{child, dp_solve, Baseline, ChildCost};
use super::models::{model_steps, paired_steps};
use super::verdict::Verdict;
use super::{alternate, Measured, Spread};
use anyhow::Result;
use master::run::reference::{is_reference, REFERENCE_FUEL_KG, REFERENCE_RESIDUAL};
use std::fmt::Write as _;
use std::path::Path;

/// What the starting build measured, beside this build's figures taken alternately with it.
pub struct Start {
    pub commit: String,
    /// Per model: ns per 10 ms step through its FMU, the starting build's and this one's.
    steps: Vec<(String, Vec<f64>, Vec<f64>)>,
    /// `hevesim dp`'s solve back to the start SOC [s] and its plan's fuel [kg], on one thread
    /// and on two: before, now.
    dp: [DpSolves; 2],
    /// `hevesim table1` [s].
    pub table1: Option<Spread>,
    /// The long-haul route and FUDS, one run each.
    long_haul: ChildCost,
    fuds: ChildCost,
    /// FUDS run as a user runs it (`hevesim fuds --raw`), per truck (hybrid, conventional):
    /// through the FMUs and `--in-process` [s], the starting build's and this one's.
    children: [[Spread; 4]; 2],
}

/// One DP solve by both builds, alternately: its time [s] and its plan's fuel [kg].
struct DpSolves {
    threads: usize,
    before: (Spread, f64),
    now: (Spread, f64),
}

/// The arguments of a user's run of `truck` over `cycle` with its CSV at `csv`, through the
/// FMUs or `in_process`.
fn fuds_args<'a>(truck: &'a str, cycle: &'a str, csv: &'a str, in_process: bool) -> Vec<&'a str> {
    let mut args = vec![
        "fuds", "--truck", truck, "--raw", "--cycle", cycle, "--output", csv,
    ];
    if in_process {
        args.push("--in-process");
    }
    args
}

/// The long-haul route once and FUDS `n` times by `exe` over the FMUs in `dir`.
pub fn route_and_fuds(
    exe: &Path,
    dir: &Path,
    n: usize,
    tmp: &Path,
) -> Result<(ChildCost, Vec<ChildCost>)> {
    let csv = tmp.join("route.csv").display().to_string();
    let fuds = (0..n)
        .map(|_| child(exe, dir, &fuds_args("hybrid", "udds", &csv, false)))
        .collect::<Result<Vec<_>>>()?;
    let route = child(exe, dir, &fuds_args("hybrid", "long_haul", &csv, false))?;
    Ok((route, fuds))
}

/// Measures the starting build `b` beside this one (its FMUs in `dir`), `runs` times where a
/// figure is quick; `table1` is its `hevesim table1`, already taken.
pub fn measure(
    b: &Baseline,
    dir: &Path,
    runs: usize,
    table1: Option<Spread>,
    tmp: &Path,
) -> Result<Start> {
    let steps = paired_steps(
        runs,
        || model_steps(&b.fmus(), true),
        || model_steps(dir, true),
    )?;
    let exe = std::env::current_exe()?;
    let dp = [1, 2].map(|threads| dp_solves(b, (&exe, dir), threads, runs.min(3), tmp));
    let [one, two] = dp;
    let csv = tmp.join("start-route.csv").display().to_string();
    let children = [
        boundary(b, (&exe, dir), "hybrid", runs.min(3), &csv)?,
        boundary(b, (&exe, dir), "conventional", runs.min(3), &csv)?,
    ];
    let (long_haul, fuds) = route_and_fuds(&b.exe(), &b.fmus(), 1, tmp)?;
    let fuds = fuds[0];
    Ok(Start {
        commit: b.commit.clone(),
        steps,
        dp: [one?, two?],
        table1,
        long_haul,
        fuds,
        children,
    })
}

/// `hevesim dp` by the starting build and by this one (`exe`, its FMUs in `dir`) on `threads`
/// threads, `n` times in turn.
fn dp_solves(
    b: &Baseline,
    (exe, dir): (&Path, &Path),
    threads: usize,
    n: usize,
    tmp: &Path,
) -> Result<DpSolves> {
    let (mut fuel_before, mut fuel_now) = (0.0, 0.0);
    let (before, now) = alternate(
        n,
        || {
            let (s, f) = dp_solve(&b.exe(), &b.fmus(), tmp, threads)?;
            fuel_before = f;
            Ok(s)
        },
        || {
            let (s, f) = dp_solve(exe, dir, tmp, threads)?;
            fuel_now = f;
            Ok(s)
        },
    )?;
    Ok(DpSolves {
        threads,
        before: (before, fuel_before),
        now: (now, fuel_now),
    })
}

/// `truck`'s FUDS as a user runs it, through the FMUs and in process, by the starting build
/// and by this one (`exe`, its FMUs in `dir`), each `n` times in turn [s].
fn boundary(
    b: &Baseline,
    (exe, dir): (&Path, &Path),
    truck: &str,
    n: usize,
    csv: &str,
) -> Result<[Spread; 4]> {
    let runs: [(&Path, &Path, bool); 4] = [
        (&b.exe(), &b.fmus(), false),
        (&b.exe(), &b.fmus(), true),
        (exe, dir, false),
        (exe, dir, true),
    ];
    let mut seconds: [Vec<f64>; 4] = Default::default();
    for _ in 0..n {
        for (k, (exe, fmus, in_process)) in runs.iter().enumerate() {
            let args = fuds_args(truck, "udds", csv, *in_process);
            seconds[k].push(child(exe, fmus, &args)?.seconds);
        }
    }
    Ok(seconds.map(Spread::of))
}

/// The median of what each child cost.
fn median(runs: &[ChildCost]) -> ChildCost {
    let of = |f: fn(&ChildCost) -> f64| Spread::of(runs.iter().map(f).collect()).median;
    ChildCost {
        seconds: of(|c| c.seconds),
        peak_bytes: of(|c| c.peak_bytes),
    }
}

/// A row: the target, its figure at the start and now, and the verdict on now.
struct Row {
    before: String,
    verdict: Verdict,
}

/// The issue-42 section of BENCHMARKS.md: each target at the start and now, with its verdict.
pub fn markdown(md: &mut String, m: &Measured) -> Result<()> {
    let Some(s) = &m.start else {
        writeln!(
            md,
            "\n## Targets (issue 42)\n\nNot measured: they compare against the issue's starting build (`cargo xtask bench --baseline 8640a02`)."
        )?;
        return Ok(());
    };
    writeln!(
        md,
        "\n## Targets (issue 42)\n\nEach against the build of the issue's starting commit {} measured in this run (its `hevesim` and its FMUs; the compared figures alternately).\n\n\
         | target | at the start ({}) | now | verdict |\n|---|---|---|---|",
        s.commit, s.commit
    )?;
    for r in rows(m, s) {
        writeln!(
            md,
            "| {} | {} | {} | {} |",
            r.verdict.target,
            r.before,
            r.verdict.measured,
            r.verdict.cell()
        )?;
    }
    writeln!(
        md,
        "\n| model step through its FMU, per 10 ms | at the start | now | × faster |\n|---|---|---|---|"
    )?;
    for (name, before, now) in &s.steps {
        let (a, b) = (Spread::of(before.clone()), Spread::of(now.clone()));
        writeln!(
            md,
            "| {name} | {} | {} | {:.2} |",
            a.cell("ns", 0),
            b.cell("ns", 0),
            a.median / b.median
        )?;
    }
    Ok(())
}

/// Sum over the models of their median step [ns]: the starting build's and this one's.
fn model_totals(s: &Start) -> (f64, f64) {
    s.steps.iter().fold((0.0, 0.0), |(a, b), (_, v, w)| {
        (
            a + Spread::of(v.clone()).median,
            b + Spread::of(w.clone()).median,
        )
    })
}

/// Every issue-42 target (and issue 32's route rows) with its figure at the start and now.
fn rows(m: &Measured, s: &Start) -> Vec<Row> {
    let (before_ns, now_ns) = model_totals(s);
    let faster = before_ns / now_ns;
    let mut rows = vec![Row {
        before: format!("{before_ns:.0} ns"),
        verdict: Verdict::bound(
            "1. the six models' step ≥ 1.5 × faster (through their FMUs, both builds in this harness: the start's models are here only as its FMUs)",
            format!("{now_ns:.0} ns = {faster:.2} × faster"),
            faster,
            1.5,
            true,
        ),
    }];
    rows.extend(boundary_rows(m, s));
    rows.extend(work_rows(m, s));
    rows.extend(process_rows(s));
    rows.extend(route_rows(m, s));
    rows
}

/// Targets 2 and 3: the FMI boundary against the models in process, and fmpy.
fn boundary_rows(m: &Measured, s: &Start) -> Vec<Row> {
    let ratio = |k: usize| m.fuds[k].1.median / m.fuds[k].2.median;
    let as_children = |k: usize, build: usize| {
        let c = &s.children[k];
        c[2 * build].median / c[2 * build + 1].median
    };
    let mut rows = Vec::new();
    for (k, truck) in [(0, "hybrid"), (1, "conventional")] {
        rows.push(Row {
            before: format!("as `hevesim fuds` runs it: {:.3}", as_children(k, 0)),
            verdict: Verdict::bound(
                &format!("2. FMU run / in-process run ≤ 1.10, {truck}"),
                format!(
                    "{:.3} (as `hevesim fuds` runs it: {:.3})",
                    ratio(k),
                    as_children(k, 1)
                ),
                ratio(k),
                1.10,
                false,
            ),
        });
    }
    let target = "3. fmpy script / master ≥ 100 ×";
    rows.push(match m.fmpy {
        Some(f) => {
            let x = f.median / m.fuds[0].1.median;
            Row {
                before: format!(
                    "{:.1} × (this run's fmpy script over the start's `hevesim fuds`, {:.3} s, against the same of this build, {:.3} s)",
                    f.median / s.children[0][0].median,
                    s.children[0][0].median,
                    s.children[0][2].median
                ),
                verdict: Verdict::bound(target, format!("{x:.1} ×"), x, 100.0, true),
            }
        }
        None => Row {
            before: "not run".into(),
            verdict: not_run(target),
        },
    });
    rows
}

/// A target whose figure this run did not take.
fn not_run(target: &str) -> Verdict {
    Verdict {
        target: target.into(),
        measured: "not run".into(),
        met: None,
        short_by: String::new(),
    }
}

/// Target 4: the DP solve on one thread and on two, and `hevesim table1`.
fn work_rows(m: &Measured, s: &Start) -> Vec<Row> {
    let mut rows: Vec<Row> = s.dp.iter().map(dp_row).collect();
    let table1 = "4. `hevesim table1` ≥ 2 × faster, wall-clock";
    rows.push(match s.table1 {
        Some(t) => Row {
            before: format!("{:.2} s", t.median),
            verdict: Verdict::bound(
                table1,
                format!(
                    "{:.2} s = {:.2} × faster",
                    m.table1.median,
                    t.median / m.table1.median
                ),
                t.median / m.table1.median,
                2.0,
                true,
            ),
        },
        None => Row {
            before: "not run".into(),
            verdict: not_run(table1),
        },
    });
    rows
}

/// The DP solve's row on its threads: ≥ 2 × faster, its plan's fuel within 0.05 %.
fn dp_row(d: &DpSolves) -> Row {
    let (before, now) = (d.before.0.median, d.now.0.median);
    let fuel_change = d.now.1 / d.before.1 - 1.0;
    let threads = match d.threads {
        1 => "one thread".to_owned(),
        n => format!("{n} threads"),
    };
    Row {
        before: format!("{before:.2} s, plan {:.6} kg", d.before.1),
        verdict: Verdict {
            target: format!("4. one 13-mode DP solve (1001 × 13 × 41, FUDS, `hevesim dp`) on {threads} ≥ 2 × faster, its plan's fuel within 0.05 %"),
            measured: format!(
                "{now:.2} s = {:.2} × faster, plan {:.6} kg ({:+.4} %)",
                before / now,
                d.now.1,
                100.0 * fuel_change
            ),
            met: Some(before / now >= 2.0 && fuel_change.abs() <= 5e-4),
            short_by: format!("{:.2} × the target", 2.0 / (before / now)),
        },
    }
}

/// Target 5: a whole `hevesim fuds` run as a process, start-up and loading included, ≥ 1.5 ×
/// faster for both trucks, through the FMUs and in process.
fn process_rows(s: &Start) -> Vec<Row> {
    let mut rows = Vec::new();
    for (k, truck) in [(0, "hybrid"), (1, "conventional")] {
        for (way, before, now) in [("through the FMUs", 0, 2), ("in process", 1, 3)] {
            let (a, b) = (s.children[k][before].median, s.children[k][now].median);
            rows.push(Row {
                before: format!("{a:.3} s"),
                verdict: Verdict::bound(
                    &format!("5. a whole `hevesim fuds --raw` run as a process ≥ 1.5 × faster, {truck}, {way}"),
                    format!("{b:.3} s = {:.2} × faster", a / b),
                    a / b,
                    1.5,
                    true,
                ),
            });
        }
    }
    rows
}

/// Issue 32's long-haul route against FUDS (kept: it must not regress), and the physics.
fn route_rows(m: &Measured, s: &Start) -> Vec<Row> {
    let route = m.long_haul;
    let fuds = median(&m.fuds_child);
    let route_ratio = route.seconds / fuds.seconds;
    let memory_ratio = route.peak_bytes / fuds.peak_bytes;
    let mb = |c: &ChildCost| format!("{:.1} MB", c.peak_bytes / 1e6);
    let fuel_change = m.fuel / REFERENCE_FUEL_KG - 1.0;
    vec![
        Row {
            before: format!(
                "{:.1} s = {:.1} × FUDS ({:.2} s)",
                s.long_haul.seconds,
                s.long_haul.seconds / s.fuds.seconds,
                s.fuds.seconds
            ),
            verdict: Verdict::bound(
                "issue 32: the long-haul route (83,042 s, its 0.1 s CSV written) ≤ 62 × a FUDS run (`hevesim fuds --truck hybrid --raw`)",
                format!(
                    "{:.1} s = {route_ratio:.1} × FUDS ({:.2} s)",
                    route.seconds, fuds.seconds
                ),
                route_ratio,
                62.0,
                false,
            ),
        },
        Row {
            before: format!("{} against FUDS's {}", mb(&s.long_haul), mb(&s.fuds)),
            verdict: Verdict::bound(
                "issue 32: … its peak memory within 10 % of a FUDS run's",
                format!("{} against {} = {memory_ratio:.2} ×", mb(&route), mb(&fuds)),
                memory_ratio,
                1.10,
                false,
            ),
        },
        Row {
            before: format!(
                "{REFERENCE_FUEL_KG:.6} kg, residual {:+.4} %",
                100.0 * REFERENCE_RESIDUAL
            ),
            verdict: Verdict {
                target: "6. the physics: hybrid FUDS fuel and audit residual the reference's, to the bit"
                    .into(),
                measured: format!(
                    "{:.6} kg ({fuel_change:+.2e}), residual {:+.4} %",
                    m.fuel,
                    100.0 * m.residual
                ),
                met: Some(is_reference(m.fuel, m.residual)),
                short_by: "the physics moved: move the reference in its own commit, with the reason"
                    .into(),
            },
        },
    ]
}
