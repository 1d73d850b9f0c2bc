//! What a solution keeps of its backward pass: every stage's decisions run-length encoded, and
//! the cost-to-go of every stage where it fits, of checkpoint stages only where it does not.
//!
//! A stage's decisions are mostly runs (neighbouring SOC points and modes take the same one):
//! FUDS at 1001 SOC points has about 84 runs a stage of 13 013 cells, 0.7 kB instead of 52 kB.
//! The cost-to-go cannot be encoded so, and the forward pass needs it at every stage: where
//! all stages do not fit in [`crate::DENSE_VALUES`], one stage in every √(stages + 1) is kept
//! and a segment between two is recomputed backward from its later end when the forward pass
//! first reads it. That is one more backward pass over the route, for a peak of about
//! 2√(stages + 1) stages of values instead of all of them.

use std::sync::{Arc, Mutex};

/// One stage's cost-to-go and level set, `[m * points + j]`.
pub(crate) type Stage = Arc<[[f32; 2]]>;

/// A decision at a grid point: next mode and control (`NONE` where no control exists).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Choice {
    pub(crate) mode: u16,
    pub(crate) control: u16,
}

impl Choice {
    pub(crate) const NONE: Choice = Choice {
        mode: u16::MAX,
        control: u16::MAX,
    };

    /// (mode switched to, control), `None` where no control exists.
    pub(crate) fn decision(self) -> Option<(usize, usize)> {
        (self != Choice::NONE).then_some((self.mode as usize, self.control as usize))
    }
}

/// A stage's decisions, run-length encoded along its cells (mode by mode, grid point by point).
#[derive(Debug, Clone, Default)]
pub(crate) struct Runs {
    /// Where each run starts: the first at 0, strictly rising.
    starts: Vec<u32>,
    /// Each run's decision; no two neighbouring runs share one.
    choices: Vec<Choice>,
}

impl Runs {
    /// Appends cell `at` (the next cell) with decision `c`.
    pub(crate) fn push(&mut self, at: usize, c: Choice) {
        if self.choices.last() != Some(&c) {
            self.starts.push(at as u32);
            self.choices.push(c);
        }
    }

    /// The decision of cell `i`.
    pub(crate) fn get(&self, i: usize) -> Choice {
        let run = self.starts.partition_point(|&s| s as usize <= i) - 1;
        self.choices[run]
    }

    /// Each run as (decision, cells) over a stage of `cells` cells.
    pub(crate) fn iter(&self, cells: usize) -> impl Iterator<Item = (Choice, usize)> + '_ {
        let ends = self.starts.iter().skip(1).map(|&s| s as usize);
        self.starts
            .iter()
            .zip(ends.chain(std::iter::once(cells)))
            .zip(&self.choices)
            .map(|((&start, end), &c)| (c, end - start as usize))
    }

    /// The runs held.
    pub(crate) fn len(&self) -> usize {
        self.choices.len()
    }
}

/// Bytes a run takes: its start and its decision.
pub(crate) const RUN_BYTES: usize = 4 + 4;

/// Which stages keep their values: every `interval`-th, and the last.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Layout {
    pub(crate) interval: usize,
}

impl Layout {
    /// Every stage when `stages + 1` stages of `cells` cells fit in `bytes`, else one in
    /// every ⌈√(stages + 1)⌉, which keeps the fewest stages a forward pass needs at once.
    pub(crate) fn of(stages: usize, cells: usize, bytes: usize) -> Layout {
        let all = (stages + 1).saturating_mul(cells).saturating_mul(8);
        let interval = if all <= bytes {
            1
        } else {
            ((stages + 1) as f64).sqrt().ceil() as usize
        };
        Layout { interval }
    }

    /// Whether stage `k` of `stages` keeps its values.
    pub(crate) fn keeps(&self, k: usize, stages: usize) -> bool {
        k.is_multiple_of(self.interval) || k == stages
    }

    /// The stages whose values are held at once at most: the kept ones and one segment.
    pub(crate) fn peak_stages(&self, stages: usize) -> usize {
        if self.interval == 1 {
            stages + 1
        } else {
            stages / self.interval + 2 + self.interval - 1
        }
    }
}

/// The values of a solve: the kept stages, and the segment the forward pass last read.
pub(crate) struct Values {
    pub(crate) layout: Layout,
    /// `kept[k]`, stages 0..=N: `Some` where the layout keeps stage `k`.
    pub(crate) kept: Vec<Option<Stage>>,
    /// The stages of one recomputed segment, from its first: (first stage, its stages).
    pub(crate) segment: Mutex<(usize, Vec<Stage>)>,
}
