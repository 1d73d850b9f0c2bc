//! The backward pass: stage by stage from the end, the cost-to-go, the level set and the
//! decision at every mode and grid point, kept as [`crate::storage`] lays them out.

use crate::solution::Solution;
use crate::storage::{Choice, Layout, Runs, Stage, Values, RUN_BYTES};
use crate::{beats, Grid, Problem, Target};
use rayon::prelude::*;
use std::sync::Mutex;

/// Level set of states with no feasible control at all (finite, so it interpolates).
const NO_CONTROL: f32 = 1e3;

/// The values a solve keeps of every stage while they fit [bytes]; beyond, it keeps
/// checkpoints ([`crate::storage`]). FUDS at 1001 SOC points is 0.14 GB of them, kept whole;
/// the long haul's 83 042 stages would be 8.6 GB.
pub const DENSE_VALUES: usize = 1 << 28;

/// Decisions a solve is estimated to keep as one run [cells]: FUDS at 1001 SOC points has one
/// per 155 cells, this a margin of five over it.
const CELLS_PER_RUN: u64 = 32;

/// The memory a solve of `stages` stages, `modes` modes and `points` grid points is estimated
/// to keep at its peak [bytes]: the values its layout holds at once, and its decisions as runs.
pub fn memory_estimate(stages: usize, modes: usize, points: usize) -> u64 {
    let cells = modes.saturating_mul(points);
    let layout = Layout::of(stages, cells, DENSE_VALUES);
    let values = (layout.peak_stages(stages) as u64).saturating_mul(cells as u64 * 8);
    let runs = (stages as u64).saturating_mul(cells as u64 / CELLS_PER_RUN + 1);
    values.saturating_add(runs.saturating_mul(RUN_BYTES as u64))
}

/// The backward pass over all stages, keeping every stage's values while they fit in
/// [`DENSE_VALUES`]; see [`solve_within`].
pub fn solve<P: Problem>(problem: &P, grid: Grid, target: Target) -> Solution<'_, P> {
    solve_within(problem, grid, target, DENSE_VALUES)
}

/// The backward pass over all stages, in parallel over the grid, keeping every stage's values
/// if they fit in `bytes` and checkpoints if not ([`crate::storage`]): the same solution either
/// way, to the bit.
pub fn solve_within<P: Problem>(
    problem: &P,
    grid: Grid,
    target: Target,
    bytes: usize,
) -> Solution<'_, P> {
    let (n, modes, stages) = (grid.points, problem.modes(), problem.stages());
    assert!(
        modes < u16::MAX as usize && problem.controls() < u16::MAX as usize,
        "modes and controls are kept as 16-bit numbers"
    );
    assert!(
        modes * n < u32::MAX as usize,
        "a stage's cells are counted in 32 bits"
    );
    let layout = Layout::of(stages, modes * n, bytes);
    let end: Stage = (0..modes * n)
        .map(|i| [0.0, target.violation(grid.value(i % n)) as f32])
        .collect();
    let mut kept = vec![None; stages + 1];
    let mut choices = vec![Runs::default(); stages];
    kept[stages] = Some(end.clone());
    let mut next = end;
    for k in (0..stages).rev() {
        let (values, runs) = stage(problem, &grid, k, &next);
        choices[k] = runs;
        if layout.keeps(k, stages) {
            kept[k] = Some(values.clone());
        }
        next = values;
    }
    let values = Values {
        layout,
        kept,
        segment: Mutex::new((usize::MAX, Vec::new())),
    };
    Solution::new(problem, grid, values, choices)
}

/// Stage `k` of the backward pass from the next stage's values `next`: its values and its
/// decisions. For each next mode and grid point the best control is found once; the mode
/// switch is then a cheap second minimization, since the stage does not depend on the mode it
/// was entered from. Controls and modes are compared in the order [`Solution::decide`]
/// compares them, so the decisions kept are the ones it would take.
pub(crate) fn stage(
    problem: &impl Problem,
    grid: &Grid,
    k: usize,
    next: &[[f32; 2]],
) -> (Stage, Runs) {
    let (n, modes) = (grid.points, problem.modes());
    let by_next: Vec<Option<(f64, f64, usize)>> = (0..modes * n)
        .into_par_iter()
        .map(|i| {
            let (m_next, j) = (i / n, i % n);
            let row = &next[m_next * n..(m_next + 1) * n];
            best_control(problem, row, grid, k, m_next, grid.value(j))
        })
        .collect();
    let mut values = vec![[0.0f32, NO_CONTROL]; modes * n];
    let mut runs = Runs::default();
    for m in 0..modes {
        for j in 0..n {
            let mut best: Option<(f64, f64)> = None;
            let mut choice = Choice::NONE;
            for &(m_next, switch) in problem.successors(m) {
                let Some((c, l, u)) = by_next[m_next * n + j] else {
                    continue;
                };
                if beats((c + switch, l), best) {
                    best = Some((c + switch, l));
                    choice = Choice {
                        mode: m_next as u16,
                        control: u as u16,
                    };
                }
            }
            if let Some((c, l)) = best {
                values[m * n + j] = [c as f32, l as f32];
            }
            runs.push(m * n + j, choice);
        }
    }
    (values.into(), runs)
}

/// The best control in mode `m_next` from `x`: (cost incl. cost-to-go, level, control).
#[inline]
fn best_control(
    problem: &impl Problem,
    row: &[[f32; 2]],
    grid: &Grid,
    k: usize,
    m_next: usize,
    x: f64,
) -> Option<(f64, f64, usize)> {
    let mut best: Option<(f64, f64, usize)> = None;
    problem.for_each_control(k, m_next, x, |u, next, stage| {
        let Some((j, l)) = grid.interpolate_pair(row, next) else {
            return;
        };
        if beats((j + stage, l), best.map(|(c, l, _)| (c, l))) {
            best = Some((j + stage, l, u));
        }
    });
    best
}
