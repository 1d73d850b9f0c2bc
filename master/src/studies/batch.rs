//! `hevesim batch`: independent truck runs from a JSON list, in parallel on every core, each
//! summary written atomically as it finishes and all of them gathered in `batch.json`.

use crate::run::charge_balance;
use crate::run::{RunSpec, Summary};
use crate::truck::{Strategy, Truck};
use anyhow::{Context, Result};
use cosim::output::write_atomically;
use cosim::simulate::RunError;
use rayon::prelude::*;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// One run of the batch file; what is left out takes the `hevesim fuds` defaults.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatchRun {
    /// Names the summary file (`<name>.json`).
    pub name: String,
    pub truck: Truck,
    #[serde(default)]
    pub strategy: Option<Strategy>,
    #[serde(default = "udds")]
    pub cycle: String,
    #[serde(default = "soc0")]
    pub soc0: f64,
    #[serde(default = "step")]
    pub step: f64,
    /// `component.parameter=value` overrides: a list, or one string.
    #[serde(default, deserialize_with = "one_or_many")]
    pub set: Vec<String>,
    /// The single run from `soc0`, not the hybrid's charge-balanced result.
    #[serde(default)]
    pub raw: bool,
}

/// A list of strings, or a single string as a list of one.
fn one_or_many<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<String>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum OneOrMany {
        One(String),
        Many(Vec<String>),
    }
    Ok(match OneOrMany::deserialize(d)? {
        OneOrMany::One(s) => vec![s],
        OneOrMany::Many(v) => v,
    })
}

fn udds() -> String {
    "udds".into()
}
fn soc0() -> f64 {
    0.6
}
fn step() -> f64 {
    crate::run::DEFAULT_STEP
}

/// Reads and checks the batch file: a JSON list of runs with distinct names.
pub fn read(path: &Path) -> Result<Vec<BatchRun>> {
    let text = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
    let runs: Vec<BatchRun> = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a list of runs", path.display()))?;
    let mut names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
    names.sort_unstable();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        anyhow::bail!("{}: two runs are named \"{}\"", path.display(), w[0]);
    }
    if let Some(r) = runs
        .iter()
        .find(|r| r.name.is_empty() || r.name.contains('/'))
    {
        anyhow::bail!("{}: \"{}\" cannot name a file", path.display(), r.name);
    }
    Ok(runs)
}

/// Runs `runs` on `jobs` threads (0 = one per core) over the FMUs in `dir`; writes
/// `<out>/<name>.json` per run and `<out>/batch.json`. Every run is tried; the error names
/// the runs that failed.
pub fn run(runs: &[BatchRun], dir: &Path, out: &Path, jobs: usize) -> Result<Vec<Summary>> {
    std::fs::create_dir_all(out).with_context(|| out.display().to_string())?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    // A bar on stderr over the runs (hidden when stderr is not a terminal).
    let bar = indicatif::ProgressBar::new(runs.len() as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("batch [{bar:40}] {pos}/{len} runs, eta {eta}")
    {
        bar.set_style(style);
    }
    let results: Vec<(String, Result<Summary>)> = pool.install(|| {
        runs.par_iter()
            .map(|r| {
                let spec = RunSpec {
                    strategy: r.strategy.unwrap_or(r.truck.paper_strategy()),
                    soc_initial: r.soc0,
                    step: r.step,
                    overrides: r.set.clone(),
                    ..RunSpec::new(r.truck, &r.cycle, dir)
                };
                let summary = charge_balance::reported(&spec, r.raw)
                    .map_err(anyhow::Error::from)
                    .and_then(|s| {
                        let file: PathBuf = out.join(format!("{}.json", r.name));
                        write_atomically(&file, serde_json::to_string_pretty(&s)?.as_bytes())?;
                        Ok(s)
                    });
                bar.inc(1);
                (r.name.clone(), summary)
            })
            .collect()
    });
    bar.finish_and_clear();
    let failed: Vec<String> = results
        .iter()
        .filter_map(|(n, r)| r.as_ref().err().map(|e| format!("{n}: {e:#}")))
        .collect();
    let done: Vec<(&String, &Summary)> = results
        .iter()
        .filter_map(|(n, r)| r.as_ref().ok().map(|s| (n, s)))
        .collect();
    let all: serde_json::Map<String, serde_json::Value> = done
        .iter()
        .map(|(n, s)| Ok(((*n).clone(), serde_json::to_value(s)?)))
        .collect::<Result<_>>()?;
    write_atomically(
        &out.join("batch.json"),
        serde_json::to_string_pretty(&all)?.as_bytes(),
    )?;
    if !failed.is_empty() {
        let summary = format!(
            "{} of {} runs failed (the others are in {}): {}",
            failed.len(),
            runs.len(),
            out.display(),
            failed.join("; ")
        );
        // An interrupted batch ends as an interrupted run does: its signal sets the exit code.
        let interrupted = results.into_iter().find_map(|(_, r)| {
            r.err()
                .and_then(|e| e.downcast::<RunError>().ok())
                .filter(|e| e.signal().is_some())
        });
        return Err(match interrupted {
            Some(e) => anyhow::Error::new(e).context(summary),
            None => anyhow::anyhow!(summary),
        });
    }
    Ok(results.into_iter().filter_map(|(_, r)| r.ok()).collect())
}
