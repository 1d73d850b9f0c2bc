//! Deterministic dynamic programming over a discrete mode (a gear, a graph node) and one gridded
//! continuous state (a state of charge), with a final-state constraint.
//!
//! The backward pass stores, for every stage, mode and grid point, the cost-to-go `J` and a
//! level set `L`: the least final-constraint violation still reachable (`L ≤ 0` means the final
//! constraint can be met). `L` is continuous and finite, so it interpolates without the leak of a
//! plain penalty: an infinite terminal cost spreads infeasibility to every neighbour of the
//! boundary, and a large finite one drags the optimum off the constraint through interpolation.
//! At each state the controls whose successor has `L ≤ 0` compete on cost; only when none has,
//! the control that comes closest to feasibility wins (DynaProg's level-set option, after
//! Sundström & Guzzella's DPM). The forward pass re-optimizes at the actual, off-grid state.

use rayon::prelude::*;

/// A uniform grid of the continuous state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    pub min: f64,
    pub max: f64,
    pub points: usize,
}

impl Grid {
    /// Spacing between grid points.
    pub fn spacing(&self) -> f64 {
        (self.max - self.min) / (self.points - 1) as i64 as f64
    }

    /// The value of grid point `j`.
    pub fn value(&self, j: usize) -> f64 {
        self.min + j as i64 as f64 * self.spacing()
    }

    /// Linear interpolation of a row of value pairs (one pair per grid point, both values of a
    /// point side by side, so one look-up reads one place) at `x`; `None` outside the grid.
    #[inline]
    pub fn interpolate_pair(&self, values: &[[f32; 2]], x: f64) -> Option<(f64, f64)> {
        let (j, f) = self.locate(x)?;
        let (a, b) = (values[j], values[j + 1]);
        let at = |i: usize| a[i] as f64 + f * (b[i] as f64 - a[i] as f64);
        Some((at(0), at(1)))
    }

    /// The grid segment holding `x` and the fraction along it; `None` outside the grid.
    #[inline]
    fn locate(&self, x: f64) -> Option<(usize, f64)> {
        // A multiplication by the points per unit, not a division by the spacing: this runs
        // twice per control in the backward pass.
        // Counts converted through i64, which SSE2 does in one instruction where usize ↔ f64
        // takes six: this is the solve's innermost arithmetic (the same values either way).
        let last = (self.points - 1) as i64 as f64;
        let s = (x - self.min) * (last / (self.max - self.min));
        if !(0.0..=last).contains(&s) {
            return None;
        }
        let j = (s as i64).min(self.points as i64 - 2);
        Some((j as usize, s - j as f64))
    }
}

/// A problem: `stages` steps, `modes` discrete modes, `controls` continuous control levels.
pub trait Problem: Sync {
    fn stages(&self) -> usize;
    fn modes(&self) -> usize;
    fn controls(&self) -> usize;
    /// Modes reachable from `mode` at the start of a stage, with the cost of switching.
    fn successors(&self, mode: usize) -> &[(usize, f64)];
    /// With mode `mode` during stage `k` and control `u`, the next continuous state and the
    /// stage cost from `x`; `None` if infeasible.
    fn step(&self, k: usize, mode: usize, u: usize, x: f64) -> Option<(f64, f64)>;

    /// [`Self::step`] for every feasible control of `mode` at stage `k` from `x`, in control
    /// order, handed to `each` as (control, next state, stage cost). Override it to do once
    /// what depends on `x` alone (the battery at one SOC) instead of once per control.
    #[inline]
    fn for_each_control<F: FnMut(usize, f64, f64)>(
        &self,
        k: usize,
        mode: usize,
        x: f64,
        mut each: F,
    ) {
        for u in 0..self.controls() {
            if let Some((next, cost)) = self.step(k, mode, u, x) {
                each(u, next, cost);
            }
        }
    }
}

/// The final constraint: the continuous state must end in `[lo, hi]`; `hi = ∞` makes it
/// one-sided.
///
/// Prefer one-sided targets where the other bound never binds (a final SOC "at least the
/// initial"): their level set `lo − x` is linear and interpolates exactly. A two-sided band
/// only a few grid points wide has a V-shaped level set whose kink, interpolated at off-grid
/// states stage after stage, creeps upwards until feasible starts look infeasible (measured on
/// FUDS at 1001 points: a 0.001-wide band gave 30 % more fuel than the one-sided target).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    pub lo: f64,
    pub hi: f64,
}

impl Target {
    /// Violation of the constraint (≤ 0 when met).
    pub fn violation(&self, x: f64) -> f64 {
        (self.lo - x).max(x - self.hi)
    }
}

/// True if a candidate (total cost, level) beats the incumbent: feasible beats infeasible,
/// among feasible the cheaper wins, among infeasible the one closer to feasibility. The order
/// every decision here is taken in, for a search that compares decisions itself.
#[inline]
pub fn beats(candidate: (f64, f64), incumbent: Option<(f64, f64)>) -> bool {
    let Some((bc, bl)) = incumbent else {
        return true;
    };
    let (c, l) = candidate;
    match (l <= 0.0, bl <= 0.0) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => c < bc,
        (false, false) => l < bl,
    }
}

/// Level set of states with no feasible control at all (finite, so it interpolates).
const NO_CONTROL: f32 = 1e3;

/// Cost-to-go and level set of every stage, mode and grid point, and the decision the
/// backward pass took there.
pub struct Solution {
    pub grid: Grid,
    /// `values[k][m * points + j]`: the cost-to-go and the level set, stages 0..=N.
    values: Vec<Vec<[f32; 2]>>,
    /// `choice[k][m * points + j]`: the mode switched to and the control, stages 0..N; kept so
    /// a policy table costs no second pass.
    choice: Vec<Vec<Choice>>,
}

/// A decision at a grid point: next mode and control (`NONE` where no control exists).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Choice {
    mode: u16,
    control: u16,
}

impl Choice {
    const NONE: Choice = Choice {
        mode: u16::MAX,
        control: u16::MAX,
    };
}

/// One decision: the mode switched to, the control, the next state and the stage cost
/// (switching cost included).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    pub mode: usize,
    pub control: usize,
    pub next: f64,
    pub cost: f64,
    /// The successor can still meet the final constraint.
    pub feasible: bool,
}

impl Decision {
    /// Switching to `mode` with `control`, reaching `next` at stage cost `cost` (the switch
    /// included), where the next stage's level set is `level`.
    fn to(mode: usize, control: usize, next: f64, cost: f64, level: f64) -> Decision {
        Decision {
            mode,
            control,
            next,
            cost,
            feasible: level <= 0.0,
        }
    }
}

impl Solution {
    fn row(&self, k: usize, m: usize) -> &[[f32; 2]] {
        let n = self.grid.points;
        &self.values[k][m * n..(m + 1) * n]
    }

    /// Cost-to-go from stage `k` in mode `m` at `x` (interpolated), `None` outside the grid.
    pub fn cost_to_go(&self, k: usize, m: usize, x: f64) -> Option<f64> {
        self.grid
            .interpolate_pair(self.row(k, m), x)
            .map(|(c, _)| c)
    }

    /// The level set at stage `k`, mode `m`, state `x`.
    pub fn level(&self, k: usize, m: usize, x: f64) -> Option<f64> {
        self.grid
            .interpolate_pair(self.row(k, m), x)
            .map(|(_, l)| l)
    }

    /// The decision the backward pass took at stage `k`, mode `m`, grid point `j`: (mode
    /// switched to, control), exactly what [`Self::decide`] returns at that grid point.
    pub fn grid_decision(&self, k: usize, m: usize, j: usize) -> Option<(usize, usize)> {
        let c = self.choice[k][m * self.grid.points + j];
        (c != Choice::NONE).then_some((c.mode as usize, c.control as usize))
    }

    /// The best decision at stage `k` from mode `m` and state `x` (any `x`, on the grid or not).
    pub fn decide(&self, problem: &impl Problem, k: usize, m: usize, x: f64) -> Option<Decision> {
        best_decision(problem, self, k, m, x).map(|(d, _)| d)
    }

    /// The cost-to-go and the level set at stage `k`, mode `m`, state `x` (interpolated);
    /// `None` outside the grid.
    pub fn value(&self, k: usize, m: usize, x: f64) -> Option<(f64, f64)> {
        self.grid.interpolate_pair(self.row(k, m), x)
    }

    /// The `count` best decisions at stage `k` from mode `m` and state `x`, best first as
    /// [`Self::decide`] ranks them: those that can still meet the final constraint by their
    /// cost to the end, then the others by how close they come. A search that tries decisions
    /// on another model (the DP's rollout on a full simulation) takes its candidates from here.
    pub fn ranked(
        &self,
        problem: &impl Problem,
        k: usize,
        m: usize,
        x: f64,
        count: usize,
    ) -> Vec<Decision> {
        let mut all: Vec<(Decision, (u8, f64))> = Vec::new();
        for &(m_next, switch) in problem.successors(m) {
            let row = self.row(k + 1, m_next);
            problem.for_each_control(k, m_next, x, |u, next, stage| {
                if let Some((j, l)) = self.grid.interpolate_pair(row, next) {
                    let d = Decision::to(m_next, u, next, stage + switch, l);
                    let key = if l <= 0.0 {
                        (0, j + stage + switch)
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
    pub fn trajectory(&self, problem: &impl Problem, m0: usize, x0: f64) -> Vec<Decision> {
        let mut out = Vec::with_capacity(problem.stages());
        let (mut m, mut x) = (m0, x0);
        for k in 0..problem.stages() {
            let Some(d) = self.decide(problem, k, m, x) else {
                break;
            };
            out.push(d);
            m = d.mode;
            x = d.next;
        }
        out
    }
}

/// The best decision and its level set value, given stage `k + 1` of `solution`.
fn best_decision(
    problem: &impl Problem,
    solution: &Solution,
    k: usize,
    m: usize,
    x: f64,
) -> Option<(Decision, f64)> {
    let mut best: Option<(Decision, f64, f64)> = None; // decision, level, total cost
    for &(m_next, switch) in problem.successors(m) {
        let row = solution.row(k + 1, m_next);
        problem.for_each_control(k, m_next, x, |u, next, stage| {
            let Some((j, l)) = solution.grid.interpolate_pair(row, next) else {
                return;
            };
            let total = j + stage + switch;
            if beats((total, l), best.map(|(_, bl, bc)| (bc, bl))) {
                let d = Decision::to(m_next, u, next, stage + switch, l);
                best = Some((d, l, total));
            }
        });
    }
    best.map(|(d, l, _)| (d, l))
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

/// The backward pass over all stages, in parallel over the grid. For each stage the best
/// control is found once per next mode and grid point; the mode switch is then a cheap second
/// minimization, since the stage does not depend on the mode it was entered from. Controls and
/// modes are compared in the order [`Solution::decide`] compares them, so the decisions kept
/// are the ones it would take.
pub fn solve(problem: &impl Problem, grid: Grid, target: Target) -> Solution {
    let (n, modes, stages) = (grid.points, problem.modes(), problem.stages());
    assert!(
        modes < u16::MAX as usize && problem.controls() < u16::MAX as usize,
        "modes and controls are kept as 16-bit numbers"
    );
    let mut solution = Solution {
        grid,
        values: vec![Vec::new(); stages + 1],
        choice: vec![Vec::new(); stages],
    };
    solution.values[stages] = (0..modes * n)
        .map(|i| [0.0, target.violation(grid.value(i % n)) as f32])
        .collect();
    for k in (0..stages).rev() {
        let by_next: Vec<Option<(f64, f64, usize)>> = (0..modes * n)
            .into_par_iter()
            .map(|i| {
                let (m_next, j) = (i / n, i % n);
                best_control(
                    problem,
                    solution.row(k + 1, m_next),
                    &grid,
                    k,
                    m_next,
                    grid.value(j),
                )
            })
            .collect();
        let mut values = vec![[0.0f32, NO_CONTROL]; modes * n];
        let mut choice = vec![Choice::NONE; modes * n];
        for m in 0..modes {
            for j in 0..n {
                let mut best: Option<(f64, f64)> = None;
                for &(m_next, switch) in problem.successors(m) {
                    let Some((c, l, u)) = by_next[m_next * n + j] else {
                        continue;
                    };
                    if beats((c + switch, l), best) {
                        best = Some((c + switch, l));
                        choice[m * n + j] = Choice {
                            mode: m_next as u16,
                            control: u as u16,
                        };
                    }
                }
                if let Some((c, l)) = best {
                    values[m * n + j] = [c as f32, l as f32];
                }
            }
        }
        solution.values[k] = values;
        solution.choice[k] = choice;
    }
    solution
}

#[cfg(test)]
mod tests;
