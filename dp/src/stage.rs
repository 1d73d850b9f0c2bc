//! One stage of the backward pass: from the next stage's values, this stage's values and
//! decisions at every mode and grid point. The solve runs it once a stage; a solution that keeps
//! checkpoints runs it again to recompute a segment.

use crate::storage::{Choice, Runs, Stage};
use crate::{beats, Grid, Problem};
use rayon::prelude::*;

/// Level set of states with no feasible control at all (finite, so it interpolates).
const NO_CONTROL: f32 = 1e3;

/// Stage `k` of the backward pass from the next stage's values `next`: its values and its
/// decisions. For each next mode and grid point the best control is found once; the mode
/// switch is then a cheap second minimization, since the stage does not depend on the mode it
/// was entered from. Controls and modes are compared in the order [`crate::Solution::decide`]
/// compares them, so the decisions kept are the ones it would take.
pub(crate) fn stage(
    problem: &impl Problem,
    grid: &Grid,
    k: usize,
    next: &[[f32; 2]],
) -> (Stage, Runs) {
    let (n, modes) = (grid.points, problem.modes());
    // Each next mode's grid in chunks (work for both threads even where the modes' costs
    // differ), each chunk's controls swept over all its points at once.
    let chunks = n.div_ceil(CHUNK);
    let by_next: Vec<Option<(f64, f64, usize)>> = (0..modes * chunks)
        .into_par_iter()
        .flat_map_iter(|i| {
            let (m_next, c) = (i / chunks, i % chunks);
            let row = &next[m_next * n..(m_next + 1) * n];
            best_controls(
                problem,
                row,
                grid,
                k,
                m_next,
                c * CHUNK..((c + 1) * CHUNK).min(n),
            )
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

/// Grid points whose controls are swept together: a chunk's states and candidates stay in the
/// first-level cache.
const CHUNK: usize = 128;

/// The best control in mode `m_next` from each grid point of `points`: (cost incl.
/// cost-to-go, level, control). The controls are compared in their order at every point, as
/// [`crate::Solution::decide`] compares them, by [`beats`] written without branches: "none
/// yet" is an infinite cost and level, which every candidate beats (levels are finite).
fn best_controls(
    problem: &impl Problem,
    row: &[[f32; 2]],
    grid: &Grid,
    k: usize,
    m_next: usize,
    points: std::ops::Range<usize>,
) -> Vec<Option<(f64, f64, usize)>> {
    let n = points.len();
    let (mut cost, mut level, mut control) = (
        vec![f64::INFINITY; n],
        vec![f64::INFINITY; n],
        vec![0usize; n],
    );
    problem.for_each_control_over(k, m_next, grid, points, |u, next, stage, ok| {
        for i in 0..n {
            let Some((j, l)) = grid.interpolate_pair(row, next[i]) else {
                continue;
            };
            let c = j + stage[i];
            let (feasible, was) = (l <= 0.0, level[i] <= 0.0);
            let wins = ok[i]
                & ((feasible & !was)
                    | (feasible & was & (c < cost[i]))
                    | (!feasible & !was & (l < level[i])));
            if wins {
                (cost[i], level[i], control[i]) = (c, l, u);
            }
        }
    });
    (0..n)
        .map(|i| (level[i] != f64::INFINITY).then_some((cost[i], level[i], control[i])))
        .collect()
}
