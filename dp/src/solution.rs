//! A solved problem: its cost-to-go and decisions at every stage, the decision at any state
//! (the forward pass re-optimizes off the grid), and the optimal trajectory.

use crate::storage::{Choice, Runs, Stage, Values};
use crate::{beats, Decision, Grid, Problem};
use std::sync::PoisonError;

/// The backward pass of `problem`: the cost-to-go and the level set of every stage, mode and
/// grid point (some recomputed when read: the module `storage`), and the decision taken at each.
pub struct Solution<'p, P: Problem> {
    problem: &'p P,
    pub grid: Grid,
    values: Values,
    /// `choices[k]`: stage `k`'s decisions, stages 0..N; kept so a policy table costs no
    /// second pass.
    choices: Vec<Runs>,
}

impl<'p, P: Problem> Solution<'p, P> {
    pub(crate) fn new(problem: &'p P, grid: Grid, values: Values, choices: Vec<Runs>) -> Self {
        Solution {
            problem,
            grid,
            values,
            choices,
        }
    }

    /// The values of stage `k`: kept, or recomputed with the rest of its segment from the
    /// segment's later end. The forward pass reads stages in order, so each segment is
    /// recomputed once.
    fn stage(&self, k: usize) -> Stage {
        if let Some(s) = &self.values.kept[k] {
            return s.clone();
        }
        let interval = self.values.layout.interval;
        let first = k - k % interval;
        let mut segment = self
            .values
            .segment
            .lock()
            .unwrap_or_else(PoisonError::into_inner);
        if segment.0 != first {
            let last = (first + interval).min(self.choices.len());
            let mut next = self.values.kept[last]
                .clone()
                .expect("a segment ends at a kept stage");
            let mut rows = Vec::with_capacity(last - first - 1);
            for s in (first + 1..last).rev() {
                next = crate::stage::stage(self.problem, &self.grid, s, &next).0;
                rows.push(next.clone());
            }
            rows.reverse();
            *segment = (first, rows);
        }
        segment.1[k - first - 1].clone()
    }

    fn row<'s>(&self, stage: &'s Stage, m: usize) -> &'s [[f32; 2]] {
        let n = self.grid.points;
        &stage[m * n..(m + 1) * n]
    }

    /// The cost-to-go and the level set at stage `k`, mode `m`, state `x` (interpolated);
    /// `None` outside the grid.
    pub fn value(&self, k: usize, m: usize, x: f64) -> Option<(f64, f64)> {
        let stage = self.stage(k);
        self.grid.interpolate_pair(self.row(&stage, m), x)
    }

    /// Cost-to-go from stage `k` in mode `m` at `x` (interpolated), `None` outside the grid.
    pub fn cost_to_go(&self, k: usize, m: usize, x: f64) -> Option<f64> {
        self.value(k, m, x).map(|(c, _)| c)
    }

    /// The level set at stage `k`, mode `m`, state `x`.
    pub fn level(&self, k: usize, m: usize, x: f64) -> Option<f64> {
        self.value(k, m, x).map(|(_, l)| l)
    }

    /// The decision the backward pass took at stage `k`, mode `m`, grid point `j`: (mode
    /// switched to, control), exactly what [`Self::decide`] returns at that grid point.
    pub fn grid_decision(&self, k: usize, m: usize, j: usize) -> Option<(usize, usize)> {
        self.choices[k].get(m * self.grid.points + j).decision()
    }

    /// Stage `k`'s decisions as runs along its cells (mode by mode, grid point by point):
    /// (the decision of [`Self::grid_decision`], cells it holds for).
    pub fn decision_runs(
        &self,
        k: usize,
    ) -> impl Iterator<Item = (Option<(usize, usize)>, usize)> + '_ {
        let cells = self.problem.modes() * self.grid.points;
        self.choices[k]
            .iter(cells)
            .map(|(c, len): (Choice, usize)| (c.decision(), len))
    }

    /// The runs the decisions of all stages are kept as.
    pub fn decision_run_count(&self) -> usize {
        self.choices.iter().map(Runs::len).sum()
    }

    /// Stages of values kept, and stages recomputed from the nearest later one when read.
    pub fn checkpoint_interval(&self) -> usize {
        self.values.layout.interval
    }

    /// The best decision at stage `k` from mode `m` and state `x` (any `x`, on the grid or not).
    pub fn decide(&self, k: usize, m: usize, x: f64) -> Option<Decision> {
        let stage = self.stage(k + 1);
        let mut best: Option<(Decision, f64, f64)> = None; // decision, level, total cost
        for &(m_next, switch) in self.problem.successors(m) {
            let row = self.row(&stage, m_next);
            self.problem
                .for_each_control(k, m_next, x, |u, next, cost| {
                    let Some((j, l)) = self.grid.interpolate_pair(row, next) else {
                        return;
                    };
                    let total = j + cost + switch;
                    if beats((total, l), best.map(|(_, bl, bc)| (bc, bl))) {
                        best = Some((Decision::to(m_next, u, next, cost + switch, l), l, total));
                    }
                });
        }
        best.map(|(d, _, _)| d)
    }

    /// The `count` best decisions at stage `k` from mode `m` and state `x`, best first as
    /// [`Self::decide`] ranks them: those that can still meet the final constraint by their
    /// cost to the end, then the others by how close they come. A search that tries decisions
    /// on another model (the DP's rollout on a full simulation) takes its candidates from here.
    pub fn ranked(&self, k: usize, m: usize, x: f64, count: usize) -> Vec<Decision> {
        let stage = self.stage(k + 1);
        let mut all: Vec<(Decision, (u8, f64))> = Vec::new();
        for &(m_next, switch) in self.problem.successors(m) {
            let row = self.row(&stage, m_next);
            self.problem
                .for_each_control(k, m_next, x, |u, next, cost| {
                    if let Some((j, l)) = self.grid.interpolate_pair(row, next) {
                        let d = Decision::to(m_next, u, next, cost + switch, l);
                        let key = if l <= 0.0 {
                            (0, j + cost + switch)
                        } else {
                            (1, l)
                        };
                        all.push((d, key));
                    }
                });
        }
        all.sort_by(|(_, a), (_, b)| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
        all.into_iter().take(count).map(|(d, _)| d).collect()
    }

    /// The optimal trajectory from (`m0`, `x0`): one decision per stage.
    pub fn trajectory(&self, m0: usize, x0: f64) -> Vec<Decision> {
        let mut out = Vec::with_capacity(self.problem.stages());
        let (mut m, mut x) = (m0, x0);
        for k in 0..self.problem.stages() {
            let Some(d) = self.decide(k, m, x) else {
                break;
            };
            out.push(d);
            m = d.mode;
            x = d.next;
        }
        out
    }
}
