//! A results CSV read back by column name, and the lines drawn from it.

use anyhow::{anyhow, Context, Result};
use plotters::prelude::*;
use std::collections::HashMap;
use std::ops::Range;
use std::path::Path;

/// The columns of a results CSV, by name.
pub(super) struct Columns(pub(super) HashMap<String, Vec<f64>>);

impl Columns {
    pub(super) fn read(path: &Path) -> Result<Columns> {
        let mut reader = csv::Reader::from_path(path)
            .with_context(|| format!("{}: run `hevesim table1` first", path.display()))?;
        // Headers are `name [unit]`; figures look columns up by name.
        let names: Vec<String> = reader
            .headers()?
            .iter()
            .map(|h| h.split_once(" [").map_or(h, |(n, _)| n).to_owned())
            .collect();
        let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
        for (line, row) in reader.records().enumerate() {
            for ((c, v), name) in cols.iter_mut().zip(row?.iter()).zip(&names) {
                c.push(v.parse().with_context(|| {
                    format!(
                        "{} row {}: {name} is \"{v}\", not a number",
                        path.display(),
                        line + 2
                    )
                })?);
            }
        }
        Ok(Columns(names.into_iter().zip(cols).collect()))
    }

    pub(super) fn get(&self, name: &str) -> Result<&[f64]> {
        self.0
            .get(name)
            .map(Vec::as_slice)
            .ok_or_else(|| anyhow!("the results have no column {name}"))
    }

    /// (time, f(column)) pairs with time in `window`.
    pub(super) fn series(
        &self,
        name: &str,
        window: &Range<f64>,
        f: impl Fn(f64) -> f64,
    ) -> Result<Vec<(f64, f64)>> {
        let t = self.get("time")?;
        Ok(t.iter()
            .zip(self.get(name)?)
            .filter(|(t, _)| window.contains(t))
            .map(|(&t, &v)| (t, f(v)))
            .collect())
    }
}

/// One line of a panel.
#[derive(Clone)]
pub(super) struct Line {
    pub(super) label: String,
    pub(super) color: RGBColor,
    pub(super) points: Vec<(f64, f64)>,
    /// Drawn dashed and thicker, so that where it lies on another line both stay visible.
    pub(super) dashed: bool,
}

pub(super) fn line(label: &str, color: RGBColor, points: Vec<(f64, f64)>) -> Line {
    Line {
        label: label.into(),
        color,
        points,
        dashed: false,
    }
}
