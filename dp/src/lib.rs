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

mod backward;
mod solution;
mod stage;
mod storage;

pub use backward::{memory_estimate, solve, solve_within, DENSE_VALUES};
pub use solution::Solution;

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

    /// [`Self::for_each_control`] from the grid points `points` of `grid` at once, a control at
    /// a time: for each control in order, `each(control, next states, stage costs, feasible)`,
    /// one entry per point (entries where it is not feasible are never read). The backward
    /// pass sweeps the grid this way, so an override can step all the points of a control in
    /// one vectorized loop, and keep what depends on a grid point alone; its entries must be
    /// [`Self::for_each_control`]'s at [`Grid::value`], to the bit.
    fn for_each_control_over<F: FnMut(usize, &[f64], &[f64], &[bool])>(
        &self,
        k: usize,
        mode: usize,
        grid: &Grid,
        points: std::ops::Range<usize>,
        mut each: F,
    ) {
        let xs: Vec<f64> = points.map(|j| grid.value(j)).collect();
        let n = xs.len();
        let (mut next, mut cost, mut ok) = (vec![0.0; n], vec![0.0; n], vec![false; n]);
        for u in 0..self.controls() {
            for (i, &x) in xs.iter().enumerate() {
                ok[i] = match self.step(k, mode, u, x) {
                    Some((x_next, c)) => {
                        (next[i], cost[i]) = (x_next, c);
                        true
                    }
                    None => false,
                };
            }
            each(u, &next, &cost, &ok);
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
    pub(crate) fn to(mode: usize, control: usize, next: f64, cost: f64, level: f64) -> Decision {
        Decision {
            mode,
            control,
            next,
            cost,
            feasible: level <= 0.0,
        }
    }
}

#[cfg(test)]
mod tests;
