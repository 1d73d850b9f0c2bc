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
