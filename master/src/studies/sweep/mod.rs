//! Design-space sweeps: a full-factorial or Latin-hypercube design over named parameters, every
//! design run over the study's cycles under its strategies (hybrids charge-balanced per SAE
//! J2711, the DP solved for each design and cycle before it is replayed) and, if asked, its 0–60
//! mph launch; one table of every input and output, the Pareto fronts of fuel against launch
//! time and pack size, and a report.
//!
//! The work is a list of independent [`Task`]s. Each result is stored atomically under a key
//! made of the task's inputs ([`Store`]), so a sweep resumes where it stopped, and the same
//! tasks run here on every core ([`run_local`]) or on a Dask cluster from the Python package,
//! which only ships tasks out and stores what comes back; [`collect`] then gathers the table's
//! rows from the stored results alone (and [`crate::report::sweep::write`] writes them out).

pub mod design;
pub mod store;
pub mod study;
pub mod table;
pub mod task;
pub mod units;

pub use store::Store;
pub use study::Study;
pub use task::{Record, Task, TaskError};

use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::Path;

/// A checked study and its tasks.
#[derive(Debug, Clone)]
pub struct Plan {
    pub study: Study,
    pub designs: Vec<design::Point>,
    /// What every task shares.
    pub settings: task::Settings,
    pub tasks: Vec<Task>,
    /// The factors with their parameters' units, in the table's order.
    pub factors: Vec<(String, Option<String>)>,
}

/// Checks `study` against the FMUs in `fmu_dir` and lists its tasks.
pub fn plan(study: &Study, fmu_dir: &Path) -> Result<Plan, String> {
    let checked = study.check(fmu_dir)?;
    let kinds: BTreeMap<String, study::FactorKind> =
        checked.iter().map(|(n, (k, _))| (n.clone(), *k)).collect();
    let designs = design::with_units(design::designs(study, &kinds)?, &study.design.units);
    let mut settings =
        task::Settings::of(study, &kinds, &task::fmu_identity(fmu_dir, study.truck)?)?;
    if !study.design.units.is_empty() {
        for set in study.unit_sets() {
            let dir = units::dir(fmu_dir, &set, study.truck)?;
            settings
                .units
                .insert(units::label(&set), task::fmu_identity(&dir, study.truck)?);
        }
    }
    let tasks = Task::all(study, &designs, &settings);
    for t in &tasks {
        t.key()?;
    }
    Ok(Plan {
        tasks,
        designs,
        settings,
        study: study.clone(),
        factors: checked
            .into_iter()
            .map(|(n, (_, unit))| (n, unit))
            .collect(),
    })
}

impl Plan {
    /// The tasks with no stored result yet, the heaviest (DP) first so that the last ones to
    /// finish are short.
    pub fn pending(&self, store: &Store) -> Vec<Task> {
        let mut pending: Vec<Task> = self
            .tasks
            .iter()
            .filter(|t| store.done(t).is_none())
            .cloned()
            .collect();
        pending.sort_by_key(|t| {
            !matches!(
                t.run,
                task::Run::Cycle {
                    strategy: crate::truck::Strategy::Dp,
                    ..
                }
            )
        });
        pending
    }
}

/// Runs the pending tasks of `plan` on `jobs` threads (0: one per core), storing each result as
/// it finishes; a progress bar with the time left on stderr when `progress`. A signal stops
/// the sweep after the runs under way (their tasks are not stored): the error says how far it
/// got, and a rerun resumes.
pub fn run_local(
    plan: &Plan,
    fmu_dir: &Path,
    out: &Path,
    jobs: usize,
    progress: bool,
) -> Result<usize, String> {
    let store = Store::open(out)?;
    let pending = plan.pending(&store);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| e.to_string())?;
    let bar = if progress {
        indicatif::ProgressBar::new(pending.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "sweep [{bar:40}] {pos}/{len} tasks, {elapsed} elapsed, eta {eta}",
    ) {
        bar.set_style(style);
    }
    let errors: Vec<String> = pool.install(|| {
        pending
            .par_iter()
            .filter_map(|t| {
                if let Some(signal) = cosim::interrupt::requested() {
                    return Some(format!("stopped by {}", cosim::interrupt::name(signal)));
                }
                let saved = t
                    .run(fmu_dir)
                    .map_err(|e| e.to_string())
                    .and_then(|r| store.save(&r));
                bar.inc(1);
                saved.err().map(|e| format!("{}: {e}", t.label()))
            })
            .collect()
    });
    bar.finish_and_clear();
    if let Some(first) = errors.first() {
        let stored = plan.tasks.len() - plan.pending(&store).len();
        return Err(format!(
            "{first} ({} of {} tasks stored in {}; run the sweep again to resume)",
            stored,
            plan.tasks.len(),
            out.join("points").display()
        ));
    }
    Ok(pending.len())
}

/// What [`collect`] made.
#[derive(Debug, Clone)]
pub struct Collected {
    pub rows: Vec<table::Row>,
    /// Tasks without a stored result (a sweep not yet finished).
    pub missing: usize,
}

/// The sweep's table rows from the results of `plan` stored in `out`, and how many tasks have
/// none yet.
pub fn collect(plan: &Plan, fmu_dir: &Path, out: &Path) -> Result<Collected, String> {
    let store = Store::open(out)?;
    let records: Vec<Record> = plan.tasks.iter().filter_map(|t| store.done(t)).collect();
    let missing = plan.tasks.len() - records.len();
    // A design its models refuse has no sizes; its tasks carry the models' own words.
    let sizes: BTreeMap<usize, table::Sizes> = if plan.study.truck == crate::truck::Truck::Hybrid {
        plan.designs
            .par_iter()
            .enumerate()
            .filter_map(|(i, point)| {
                let dir = units::dir(fmu_dir, &point.units, plan.study.truck).ok()?;
                table::Sizes::of(&dir, &plan.settings.overrides(&point.values))
                    .ok()
                    .map(|s| (i, s))
            })
            .collect()
    } else {
        BTreeMap::new()
    };
    let rows = table::rows(&plan.study, &records, &sizes);
    Ok(Collected { rows, missing })
}
