//! The DP's decision table u*(stage, mode, SOC) as a policy holds it: run-length encoded along
//! its flattened index, in memory and in the file.
//!
//! Neighbouring SOC points mostly take the same decision, and so do neighbouring stages: the
//! FUDS table at the default grid (1369 stages × 13 modes × 1001 SOC points, 17.8 M cells) is
//! 114 485 runs. Held as runs it is 1.1 MB in memory instead of 36 MB, 0.38 MB as postcard and
//! 0.15 MB in the (deflated) file; a cell is found by a binary search over the runs' starts, once a stage in a replay.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A cell from which the DP found no control the stage allows (the battery cannot take what
/// any would ask of it).
pub const NO_DECISION: u16 = u16::MAX;

/// A flattened table of decisions, run-length encoded.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Decisions {
    /// Where each run starts in the table: the first at 0, strictly rising.
    starts: Vec<u64>,
    /// Each run's decision; no two neighbouring runs share one.
    values: Vec<u16>,
    /// Cells in the table.
    len: u64,
}

impl Decisions {
    /// Cells in the table.
    pub fn len(&self) -> usize {
        self.len as usize
    }

    /// Whether the table has no cell.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The decision in cell `i`; [`NO_DECISION`] past the table's end.
    pub fn get(&self, i: usize) -> u16 {
        if i as u64 >= self.len {
            return NO_DECISION;
        }
        let run = self.starts.partition_point(|&s| s <= i as u64) - 1;
        self.values[run]
    }

    /// The cell nearest to `at` in the row of `width` cells starting at cell `row` that holds a
    /// decision, as its place in the row; the lower of two as near; `None` if none does. A
    /// search over the runs, not the cells: the run holding `at`, if it has no decision, is
    /// flanked by runs that have one (neighbouring runs differ).
    pub fn nearest_decided(&self, row: usize, width: usize, at: usize) -> Option<usize> {
        let (row, width, at) = (row as u64, width as u64, at as u64);
        if at >= width || row + width > self.len {
            return None;
        }
        let run = self.starts.partition_point(|&s| s <= row + at) - 1;
        if self.values[run] != NO_DECISION {
            return Some(at as usize);
        }
        let start = self.starts[run];
        let end = self.starts.get(run + 1).copied().unwrap_or(self.len);
        let below = (start > row).then(|| start - 1 - row);
        let above = (end < row + width).then(|| end - row);
        let nearest = match (below, above) {
            (Some(b), Some(a)) => Some(if at - b <= a - at { b } else { a }),
            (b, a) => b.or(a),
        };
        nearest.map(|n| n as usize)
    }

    /// The decision of each run, in order: every decision the table holds.
    pub fn run_values(&self) -> &[u16] {
        &self.values
    }

    /// Appends `d` as the table's next cell.
    pub fn push(&mut self, d: u16) {
        self.start_run(d);
        self.len += 1;
    }

    /// Appends `cells` cells of `d`, as many [`Self::push`]es would.
    pub fn push_run(&mut self, d: u16, cells: usize) {
        if cells > 0 {
            self.start_run(d);
            self.len += cells as u64;
        }
    }

    /// Opens a run of `d` at the table's end, unless its last run already has `d`.
    fn start_run(&mut self, d: u16) {
        if self.values.last() != Some(&d) {
            self.starts.push(self.len);
            self.values.push(d);
        }
    }
}

impl FromIterator<u16> for Decisions {
    fn from_iter<I: IntoIterator<Item = u16>>(cells: I) -> Self {
        let mut table = Decisions::default();
        for d in cells {
            table.push(d);
        }
        table
    }
}

/// The file's form: the cell count, then each run as (decision, length).
#[derive(Serialize, Deserialize)]
struct Runs {
    len: u64,
    runs: Vec<(u16, u64)>,
}

impl Serialize for Decisions {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let ends = self.starts.iter().skip(1).copied().chain([self.len]);
        let runs = self
            .values
            .iter()
            .zip(self.starts.iter().zip(ends))
            .map(|(&d, (&start, end))| (d, end - start))
            .collect();
        Runs {
            len: self.len,
            runs,
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Decisions {
    /// Refuses runs of no cell and runs that do not add up to the table: a corrupt file never
    /// makes a table larger than its runs say.
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let file = Runs::deserialize(deserializer)?;
        let mut table = Decisions::default();
        for (d, length) in file.runs {
            if length == 0 {
                return Err(D::Error::custom("a run of decisions with no cell"));
            }
            table.start_run(d);
            table.len = table
                .len
                .checked_add(length)
                .ok_or_else(|| D::Error::custom("the runs of decisions overflow"))?;
        }
        if table.len != file.len {
            return Err(D::Error::custom(format!(
                "the runs of decisions cover {} cells, not the table's {}",
                table.len, file.len
            )));
        }
        Ok(table)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_cell_reads_back_through_the_runs_and_the_file() {
        let cells: Vec<u16> = (0..1000u16).map(|i| (i / 7) % 5).collect();
        let table: Decisions = cells.iter().copied().collect();
        assert_eq!(table.len(), 1000);
        assert!(
            table.run_values().len() < 150,
            "{} runs",
            table.run_values().len()
        );
        for (i, &d) in cells.iter().enumerate() {
            assert_eq!(table.get(i), d, "cell {i}");
        }
        assert_eq!(table.get(1000), NO_DECISION, "past the end");
        let bytes = postcard::to_allocvec(&table).unwrap();
        assert!(bytes.len() < 2 * 4 * 150, "{} bytes", bytes.len());
        assert_eq!(postcard::from_bytes::<Decisions>(&bytes).unwrap(), table);
    }

    #[test]
    fn runs_pushed_whole_make_the_table_cells_pushed_one_by_one_make() {
        let runs = [(3u16, 4usize), (3, 2), (0, 0), (NO_DECISION, 5), (1, 1)];
        let mut whole = Decisions::default();
        for &(d, cells) in &runs {
            whole.push_run(d, cells);
        }
        let one_by_one: Decisions = runs
            .iter()
            .flat_map(|&(d, cells)| std::iter::repeat_n(d, cells))
            .collect();
        assert_eq!(whole, one_by_one);
        assert_eq!(whole.len(), 12);
        assert_eq!(
            whole.run_values(),
            [3, NO_DECISION, 1],
            "merged, empty dropped"
        );
    }

    #[test]
    fn the_nearest_decision_is_the_one_a_walk_over_the_cells_finds() {
        // Rows of 7 cells, each cell without a decision one time in three (a fixed sequence).
        let mut seed = 7u32;
        let cells: Vec<u16> = (0..700)
            .map(|_| {
                seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                match (seed >> 16) % 3 {
                    0 => NO_DECISION,
                    _ => ((seed >> 20) % 2) as u16,
                }
            })
            .collect();
        let table: Decisions = cells.iter().copied().collect();
        let width = 7;
        for row in (0..700).step_by(width) {
            for at in 0..width {
                let walk = (0..width).find_map(|d| {
                    [at.checked_sub(d), Some(at + d).filter(|&x| x < width)]
                        .into_iter()
                        .flatten()
                        .find(|&j| cells[row + j] != NO_DECISION)
                });
                assert_eq!(
                    table.nearest_decided(row, width, at),
                    walk,
                    "row {row}, at {at}"
                );
            }
        }
        assert_eq!(table.nearest_decided(700, width, 0), None, "past the end");
    }

    #[test]
    fn runs_that_do_not_make_the_table_are_refused() {
        let bad = |len: u64, runs: Vec<(u16, u64)>| {
            let bytes = postcard::to_allocvec(&Runs { len, runs }).unwrap();
            postcard::from_bytes::<Decisions>(&bytes)
                .unwrap_err()
                .to_string()
        };
        assert!(!bad(5, vec![(1, 2), (2, 2)]).is_empty(), "4 cells for 5");
        assert!(!bad(2, vec![(1, 2), (2, 0)]).is_empty(), "an empty run");
        assert!(!bad(3, vec![(1, u64::MAX), (2, 4)]).is_empty(), "overflow");
        // Neighbouring runs of one decision are one run.
        let bytes = postcard::to_allocvec(&Runs {
            len: 4,
            runs: vec![(1, 2), (1, 2)],
        })
        .unwrap();
        let table: Decisions = postcard::from_bytes(&bytes).unwrap();
        assert_eq!(table, [1u16; 4].into_iter().collect());
    }
}
