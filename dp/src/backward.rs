//! The backward pass: stage by stage from the end, the cost-to-go, the level set and the
//! decision at every mode and grid point, kept as [`crate::storage`] lays them out.

use crate::solution::Solution;
use crate::stage::stage;
use crate::storage::{Layout, Runs, Stage, Values, RUN_BYTES};
use crate::{Grid, Problem, Target};
use std::sync::Mutex;

/// The values a solve keeps of every stage while they fit [bytes]; beyond, it keeps
/// checkpoints (the module `storage`). FUDS at 1001 SOC points is 0.14 GB of them, kept whole;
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
/// if they fit in `bytes` and checkpoints if not (the module `storage`): the same solution either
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
