//! How the DP's plan grows with the route and the grid (issue 42's scale rows): `hevesim dp
//! --plan-only --model-plan --policy` as a user runs it, a child process each, with its peak
//! resident memory; over FUDS at three SOC grids, and over the long haul's first 2 h and 8 h
//! and the whole route. One run a row: the long haul's alone takes minutes.

use super::baseline::{child, ChildCost};
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Which scale rows a bench run measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Scale {
    /// Every row: FUDS at 201, 1001 and 2001 SOC points; the long haul's first 2 h at the
    /// same three; its first 8 h and the whole route at 1001 (about 10 minutes).
    All,
    /// FUDS's three rows only (about 20 s).
    Fuds,
    /// None.
    None,
}

/// One measured row.
pub struct Row {
    route: &'static str,
    stages: usize,
    soc_points: usize,
    cost: ChildCost,
    /// The backward pass [s] and the cost-to-go's checkpoint spacing [stages], from the JSON.
    solve_seconds: f64,
    checkpoint_interval: usize,
}

/// The routes: name, the long haul's first seconds (`None`: the cycle itself), SOC points.
const ROWS: &[(&str, Option<usize>, usize)] = &[
    ("FUDS", None, 201),
    ("FUDS", None, 1001),
    ("FUDS", None, 2001),
    ("2 h", Some(7200), 201),
    ("2 h", Some(7200), 1001),
    ("2 h", Some(7200), 2001),
    ("8 h", Some(28_800), 1001),
    ("long haul", None, 1001),
];

/// Measures `scale`'s rows by `exe` over the FMUs in `dir`, saying each before it runs.
pub fn measure(exe: &Path, dir: &Path, scale: Scale, tmp: &Path) -> Result<Vec<Row>> {
    let rows = ROWS.iter().filter(|(route, ..)| match scale {
        Scale::All => true,
        Scale::Fuds => *route == "FUDS",
        Scale::None => false,
    });
    let (json, policy) = (tmp.join("scale.json"), tmp.join("scale-policy.bin"));
    let mut measured = Vec::new();
    for &(route, first, soc_points) in rows {
        eprintln!("bench: the DP's plan over {route} at {soc_points} SOC points");
        let cycle = match (route, first) {
            ("FUDS", _) => "udds".to_owned(),
            (_, None) => "long_haul".to_owned(),
            (_, Some(seconds)) => long_haul_start(seconds, tmp)?.display().to_string(),
        };
        let points = soc_points.to_string();
        let args = [
            "dp",
            "--plan-only",
            "--model-plan",
            "--cycle",
            &cycle,
            "--soc-points",
            &points,
            "--policy",
            &policy.display().to_string(),
            "--json",
            &json.display().to_string(),
        ];
        let cost = child(exe, dir, &args)?;
        let text = std::fs::read_to_string(&json)
            .with_context(|| format!("{}: not written", json.display()))?;
        let v: serde_json::Value = serde_json::from_str(&text)?;
        let read = |key: &str| {
            v["dp"][key]
                .as_f64()
                .with_context(|| format!("{}: no dp.{key}", json.display()))
        };
        measured.push(Row {
            route,
            stages: read("stages")? as usize,
            soc_points,
            cost,
            solve_seconds: read("solve_seconds")?,
            checkpoint_interval: read("values_checkpoint_interval")? as usize,
        });
    }
    Ok(measured)
}

/// The long haul's first `seconds` as a cycle file in `tmp` (its comment lines, header and
/// the rows up to that time).
fn long_haul_start(seconds: usize, tmp: &Path) -> Result<PathBuf> {
    let source =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/cycle_long_haul_grade_1hz.csv");
    let text = std::fs::read_to_string(&source)
        .with_context(|| format!("cannot read {}", source.display()))?;
    let mut out = String::new();
    for line in text.lines() {
        let time = line.split(',').next().and_then(|t| t.parse::<f64>().ok());
        if time.is_some_and(|t| t > seconds as f64) {
            break;
        }
        writeln!(out, "{line}")?;
    }
    let path = tmp.join(format!("long_haul_first_{seconds}s.csv"));
    std::fs::write(&path, out)?;
    Ok(path)
}

/// The scale section of BENCHMARKS.md.
pub fn markdown(md: &mut String, rows: &[Row]) -> Result<()> {
    writeln!(
        md,
        "\n## The DP against route length and grid (issue 42)\n\n\
         `hevesim dp --plan-only --model-plan --policy` as a user runs it, one run a row: wall time, \
         the backward pass (the forward pass, its recomputed segments where the values are \
         checkpointed, and the policy are the rest) and peak resident memory. The 2 h and 8 h \
         routes are the long haul's first hours.\n"
    )?;
    if rows.is_empty() {
        writeln!(
            md,
            "Not measured in this run (`--scale all` measures them)."
        )?;
        return Ok(());
    }
    writeln!(
        md,
        "| route (stages) | SOC points | wall time | backward pass | peak memory | cost-to-go |\n|---|---|---|---|---|---|"
    )?;
    for r in rows {
        let values = match r.checkpoint_interval {
            1 => "kept whole".to_owned(),
            k => format!("a checkpoint every {k} stages"),
        };
        writeln!(
            md,
            "| {} ({}) | {} | {:.1} s | {:.1} s | {:.2} GB | {values} |",
            r.route,
            r.stages,
            r.soc_points,
            r.cost.seconds,
            r.solve_seconds,
            r.cost.peak_bytes / 1e9
        )?;
    }
    Ok(())
}
