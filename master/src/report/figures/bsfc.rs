//! An engine's iso-BSFC map with its best point, and the operating points of a run on it
//! (Fig. 15).

use super::columns::{line, Columns};
use super::panels::{emptiest_corner, legend, plot_err};
use crate::report::chart::{tick, FONT};
use crate::units::RPM;
use anyhow::{anyhow, Result};
use fmu_engine::Engine;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;

/// Engine operating points (one a second while it delivers) on its BSFC map.
pub(super) fn bsfc_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    engine: &Engine,
    run: &Columns,
    color: RGBColor,
) -> Result<()> {
    let (w_lo, w_hi) = (700.0 * RPM, 2700.0 * RPM);
    let t_hi = (70..=270)
        .map(|r| engine.max_torque(r as f64 * 10.0 * RPM))
        .fold(0.0, f64::max)
        * 1.1;
    let area = area.titled(title, (FONT, 16)).map_err(plot_err)?;
    let mut chart = ChartBuilder::on(&area)
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(62)
        .build_cartesian_2d(700.0..2700.0, 0.0..t_hi)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc("engine speed [rpm]")
        .y_desc("brake torque [N·m]")
        .light_line_style(WHITE)
        .x_label_formatter(&|v| tick(*v, 2000.0))
        .y_label_formatter(&|v| tick(*v, t_hi))
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .draw()
        .map_err(plot_err)?;
    let map = BsfcMap::of(engine, w_lo..w_hi, t_hi);
    for (k, (threshold, pieces)) in map.contours()?.iter().enumerate() {
        let grey = RGBColor(110, 110, 110);
        for piece in pieces {
            let series = chart
                .draw_series(LineSeries::new(piece.iter().copied(), grey.stroke_width(1)))
                .map_err(plot_err)?;
            if k == 0 && std::ptr::eq(piece, &pieces[0]) {
                series
                    .label("iso-BSFC [g/kWh]")
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], grey));
            }
        }
        // Each value once, at the right end of its longest piece, where the lines open out.
        if let Some(piece) = pieces.iter().max_by_key(|p| p.len()) {
            let at = piece
                .iter()
                .copied()
                .max_by(|a, b| a.0.total_cmp(&b.0))
                .expect("a piece has points");
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{threshold:.0}"),
                    at,
                    (FONT, 13)
                        .into_font()
                        .color(&BLACK)
                        .pos(Pos::new(HPos::Right, VPos::Bottom)),
                )))
                .map_err(plot_err)?;
        }
    }
    let (best_rpm, best_torque, best_bsfc) = map.best();
    chart
        .draw_series(std::iter::once(Cross::new(
            (best_rpm, best_torque),
            7,
            BLACK.stroke_width(3),
        )))
        .map_err(plot_err)?
        .label(format!(
            "best {best_bsfc:.0} g/kWh at {best_rpm:.0} rpm, {best_torque:.0} N·m"
        ))
        .legend(|(x, y)| Cross::new((x + 9, y), 5, BLACK.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            (70..=270).map(|r| (r as f64 * 10.0, engine.max_torque(r as f64 * 10.0 * RPM))),
            BLACK.stroke_width(2),
        ))
        .map_err(plot_err)?
        .label("full load")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2)));
    let (t, w, tq) = (
        run.get("time")?,
        run.get("engine.speed")?,
        run.get("engine.brake_torque")?,
    );
    let points: Vec<(f64, f64)> = t
        .iter()
        .zip(w.iter().zip(tq))
        .filter(|(t, (_, &tq))| (*t % 1.0).abs() < 1e-6 && tq > 1.0)
        .map(|(_, (&w, &tq))| (w / RPM, tq))
        .collect();
    chart
        .draw_series(points.iter().map(|&p| Circle::new(p, 2, color.filled())))
        .map_err(plot_err)?
        .label("operating points (1 s)")
        .legend(move |(x, y)| Circle::new((x + 9, y), 3, color.filled()));
    // The legend where neither the points nor the full-load line are.
    let full_load: Vec<(f64, f64)> = (70..=270)
        .map(|r| (r as f64 * 10.0, engine.max_torque(r as f64 * 10.0 * RPM)))
        .collect();
    let occupied = [line("", color, points), line("", BLACK, full_load)];
    legend(
        &mut chart,
        emptiest_corner(&occupied, &(700.0..2700.0), &(0.0..t_hi)),
    )
}

/// The iso-BSFC lines an engine engineer reads a map by [g/kWh].
pub(super) const BSFC_CONTOURS: [f64; 7] = [200.0, 210.0, 220.0, 240.0, 260.0, 300.0, 400.0];

/// One iso-BSFC value [g/kWh] and its lines, each as points (rpm, N·m).
pub(super) type Contour = (f64, Vec<Vec<(f64, f64)>>);

/// An engine's steady BSFC over speed and torque, below its full-load line, on a grid.
pub(super) struct BsfcMap {
    /// Grid points per speed and per torque.
    pub(super) size: (usize, usize),
    /// Speeds [rpm] and torques [N·m] of the grid's first point and its steps.
    pub(super) origin: (f64, f64),
    pub(super) step: (f64, f64),
    /// BSFC [g/kWh], speed fastest; above full load the value at full load, so that no line
    /// follows the full-load line itself.
    pub(super) values: Vec<f64>,
    /// Full-load torque at each grid speed [N·m].
    pub(super) full_load: Vec<f64>,
}

impl BsfcMap {
    /// `engine`'s map over `speeds` [rad/s] and torques from 0 to `max_torque` [N·m].
    pub(super) fn of(engine: &Engine, speeds: Range<f64>, max_torque: f64) -> BsfcMap {
        let (nw, nt) = (201, 161);
        let step = (
            (speeds.end - speeds.start) / RPM / (nw - 1) as f64,
            max_torque / (nt - 1) as f64,
        );
        let origin = (speeds.start / RPM, 0.0);
        let full_load: Vec<f64> = (0..nw)
            .map(|i| engine.max_torque((origin.0 + i as f64 * step.0) * RPM))
            .collect();
        let mut values = Vec::with_capacity(nw * nt);
        for j in 0..nt {
            for (i, &top) in full_load.iter().enumerate() {
                let w = (origin.0 + i as f64 * step.0) * RPM;
                let t = (j as f64 * step.1).min(top).max(1.0);
                let bsfc = engine
                    .steady_fuel_rate(w, t)
                    .map_or(f64::INFINITY, |rate| rate / (t * w) * 3.6e9);
                values.push(bsfc.min(1e4));
            }
        }
        BsfcMap {
            size: (nw, nt),
            origin,
            step,
            values,
            full_load,
        }
    }

    /// Each of [`BSFC_CONTOURS`] with its lines as points (rpm, N·m), cut where they would run
    /// above full load.
    pub(super) fn contours(&self) -> Result<Vec<Contour>> {
        let builder = contour::ContourBuilder::new(self.size.0, self.size.1, true)
            .x_origin(self.origin.0)
            .y_origin(self.origin.1)
            .x_step(self.step.0)
            .y_step(self.step.1);
        let lines = builder
            .lines(&self.values, &BSFC_CONTOURS)
            .map_err(|e| anyhow!("iso-BSFC lines: {e}"))?;
        Ok(lines
            .iter()
            .map(|line| {
                let pieces = line
                    .geometry()
                    .0
                    .iter()
                    .flat_map(|l| self.below_full_load(l.0.iter().map(|c| (c.x, c.y))))
                    .filter(|p| p.len() > 1)
                    .collect();
                (line.threshold(), pieces)
            })
            .collect())
    }

    /// The runs of `points` inside the map: below full load (with a little margin: the line
    /// there is the full-load value held upwards) and off the grid's edges (where the lines
    /// close their rings along the grid, not along a BSFC).
    pub(super) fn below_full_load(
        &self,
        points: impl Iterator<Item = (f64, f64)>,
    ) -> Vec<Vec<(f64, f64)>> {
        let last_rpm = self.origin.0 + (self.size.0 - 1) as f64 * self.step.0;
        let mut runs = vec![Vec::new()];
        for (rpm, torque) in points {
            let i = ((rpm - self.origin.0) / self.step.0).round() as usize;
            let top = self.full_load[i.min(self.full_load.len() - 1)];
            let inside = rpm > self.origin.0 + self.step.0
                && rpm < last_rpm - self.step.0
                && torque > self.origin.1 + self.step.1;
            if inside && torque < top - 2.0 * self.step.1 {
                runs.last_mut()
                    .expect("one run at least")
                    .push((rpm, torque));
            } else if !runs.last().expect("one run at least").is_empty() {
                runs.push(Vec::new());
            }
        }
        runs
    }

    /// The grid's least BSFC below full load: (rpm, N·m, g/kWh).
    pub(super) fn best(&self) -> (f64, f64, f64) {
        let mut best = (0.0, 0.0, f64::INFINITY);
        for (k, &v) in self.values.iter().enumerate() {
            let (i, j) = (k % self.size.0, k / self.size.0);
            let torque = j as f64 * self.step.1;
            if torque <= self.full_load[i] && v < best.2 {
                best = (self.origin.0 + i as f64 * self.step.0, torque, v);
            }
        }
        best
    }
}

/// Fig. 15: one BSFC panel per run, side by side.
pub(super) fn fig15<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    runs: &[(&str, &Engine, &Columns, RGBColor)],
) -> Result<()> {
    root.fill(&WHITE).map_err(plot_err)?;
    let root = root
        .titled(
            "Fig. 15 — engine operating points on the iso-BSFC map",
            (FONT, 20),
        )
        .map_err(plot_err)?;
    for (area, (title, engine, run, color)) in root.split_evenly((1, runs.len())).iter().zip(runs) {
        bsfc_panel(area, title, engine, run, *color)?;
    }
    root.present().map_err(plot_err)?;
    Ok(())
}
