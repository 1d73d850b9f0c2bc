//! The sweep's Pareto figure: for each cycle, fuel economy against the 0–60 mph time (top) and
//! against the pack's energy (bottom), a colour per strategy, each strategy's front joined by a
//! line, results that failed their own checks drawn hollow and kept off the fronts.

use super::chart::{plot_err, tick, Drawing, FONT};
use crate::studies::sweep::table::Row;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;

const COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
];

/// The figure of `rows` (one column of panels per cycle).
pub struct Pareto<'a> {
    pub rows: &'a [Row],
    pub title: String,
}

/// One panel's axis: its label, how a row gives x, and whether the row is on its front.
struct Axis {
    label: &'static str,
    x: fn(&Row) -> Option<f64>,
    front: fn(&Row) -> bool,
}

const AXES: [Axis; 2] = [
    Axis {
        label: "0-60 mph time [s]",
        x: |r| r.zero_to_sixty_s,
        front: |r| r.pareto_launch,
    },
    Axis {
        label: "pack energy [kWh]",
        x: |r| r.sizes.map(|s| s.pack_kwh),
        front: |r| r.pareto_pack,
    },
];

impl Pareto<'_> {
    /// The cycles in the order the rows first name them.
    pub fn cycles(&self) -> Vec<String> {
        let mut c: Vec<String> = Vec::new();
        for r in self.rows {
            if !c.contains(&r.cycle) {
                c.push(r.cycle.clone());
            }
        }
        c
    }

    fn strategies(&self) -> Vec<String> {
        let mut s: Vec<String> = Vec::new();
        for r in self.rows {
            if !s.contains(&r.strategy.name()) {
                s.push(r.strategy.name());
            }
        }
        s
    }

    /// Pixels for the figure.
    pub fn size(&self) -> (u32, u32) {
        (40 + 560 * self.cycles().len().max(1) as u32, 60 + 2 * 420)
    }
}

fn span(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.08).max(1e-3 * hi.abs().max(1.0));
    (lo - pad)..(hi + pad)
}

impl Drawing for Pareto<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root.titled(&self.title, (FONT, 20)).map_err(plot_err)?;
        let cycles = self.cycles();
        let strategies = self.strategies();
        let panels = root.split_evenly((2, cycles.len().max(1)));
        for (i, area) in panels.iter().enumerate() {
            let (axis, cycle) = (
                &AXES[i / cycles.len().max(1)],
                cycles.get(i % cycles.len().max(1)),
            );
            let Some(cycle) = cycle else { continue };
            let rows: Vec<&Row> = self.rows.iter().filter(|r| &r.cycle == cycle).collect();
            let point = |r: &Row| Some(((axis.x)(r)?, r.mpg()?));
            let points: Vec<(f64, f64)> = rows.iter().filter_map(|r| point(r)).collect();
            let xs = span(points.iter().map(|p| p.0));
            let ys = span(points.iter().map(|p| p.1));
            let corner = crate::report::chart::emptiest_corner(points.iter(), &xs, &ys);
            let (x_span, y_span) = (xs.end - xs.start, ys.end - ys.start);
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("{cycle}: fuel economy vs {}", axis.label),
                    (FONT, 16),
                )
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(xs, ys)
                .map_err(plot_err)?;
            chart
                .configure_mesh()
                .x_desc(axis.label)
                .y_desc("fuel economy [mi/gal], charge-balanced")
                .x_label_formatter(&|v| tick(*v, x_span))
                .y_label_formatter(&|v| tick(*v, y_span))
                .label_style((FONT, 13))
                .axis_desc_style((FONT, 14))
                .draw()
                .map_err(plot_err)?;
            for (s, name) in strategies.iter().enumerate() {
                let color = COLORS[s % COLORS.len()];
                let mine: Vec<&Row> = rows
                    .iter()
                    .copied()
                    .filter(|r| &r.strategy.name() == name)
                    .collect();
                let mut front: Vec<(f64, f64)> = mine
                    .iter()
                    .filter(|r| (axis.front)(r))
                    .filter_map(|r| point(r))
                    .collect();
                front.sort_by(|a, b| a.0.total_cmp(&b.0));
                chart
                    .draw_series(LineSeries::new(front, color.stroke_width(2)))
                    .map_err(plot_err)?
                    .label(format!("{name} (front ringed, joined)"))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
                    });
                let ringed = mine
                    .iter()
                    .filter(|r| (axis.front)(r))
                    .filter_map(|r| point(r));
                chart
                    .draw_series(ringed.map(|p| Circle::new(p, 8, color.stroke_width(2))))
                    .map_err(plot_err)?;
                let trusted = mine.iter().filter(|r| r.trusted()).filter_map(|r| point(r));
                chart
                    .draw_series(trusted.map(|p| Circle::new(p, 4, color.filled())))
                    .map_err(plot_err)?;
                let untrusted = mine
                    .iter()
                    .filter(|r| !r.trusted())
                    .filter_map(|r| point(r));
                chart
                    .draw_series(untrusted.map(|p| Circle::new(p, 4, color.stroke_width(1))))
                    .map_err(plot_err)?;
            }
            crate::report::chart::legend(&mut chart, corner, 13)?;
        }
        root.present().map_err(plot_err)
    }
}
