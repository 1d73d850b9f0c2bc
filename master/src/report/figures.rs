//! `hevesim report`: the paper's figures (PNG and SVG) from the Table 1 runs and the launches,
//! and `report.md` with Table 1, the launch times, the energy audits and the figures.
//!
//! Plots are drawn with plotters; text uses the DejaVu Sans font embedded in the binary, so no
//! system font library is needed.

use crate::optimal::wheel_torque;
use crate::report::chart::{self, tick, Axes, FONT};
use crate::studies::launch::Launch;
use crate::truck::resources::unpack_resources;
use crate::truck::swap::Swapped;
use crate::units::{MPH, RPM};
use anyhow::{anyhow, bail, Context, Result};
use fmu_engine::Engine;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The columns of a results CSV, by name.
struct Columns(HashMap<String, Vec<f64>>);

impl Columns {
    fn read(path: &Path) -> Result<Columns> {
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

    fn get(&self, name: &str) -> Result<&[f64]> {
        self.0
            .get(name)
            .map(Vec::as_slice)
            .ok_or_else(|| anyhow!("the results have no column {name}"))
    }

    /// (time, f(column)) pairs with time in `window`.
    fn series(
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
struct Line {
    label: String,
    color: RGBColor,
    points: Vec<(f64, f64)>,
    /// Drawn dashed and thicker, so that where it lies on another line both stay visible.
    dashed: bool,
}

fn line(label: &str, color: RGBColor, points: Vec<(f64, f64)>) -> Line {
    Line {
        label: label.into(),
        color,
        points,
        dashed: false,
    }
}

fn plot_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

/// The legend every figure draws ([`chart::legend`]), at 14 pt.
fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Axes>,
    position: SeriesLabelPosition,
) -> Result<()> {
    chart::legend(chart, position, 14).map_err(anyhow::Error::msg)
}

/// The corner (or edge middle) where the legend covers the fewest points of `lines`.
fn emptiest_corner(lines: &[Line], x: &Range<f64>, y: &Range<f64>) -> SeriesLabelPosition {
    chart::emptiest_corner(lines.iter().flat_map(|l| &l.points), x, y)
}

/// A shaded stretch of time behind every panel (what the controller was doing), named in the
/// first panel's legend.
#[derive(Clone)]
struct Band {
    span: Range<f64>,
    color: RGBColor,
    label: &'static str,
}

/// Shaft power above which the engine or the motor counts as delivering, or as absorbing [W]:
/// below it the flow is the idle's and the converter's drag, not a choice of the strategy.
const FLOW_THRESHOLD: f64 = 1e3;

/// Where the power flows at one instant: from the engine's shaft power and the motor's
/// electrical power (positive driving, negative charging) [W], and the speed [m/s].
fn flow(engine: f64, motor: f64, speed: f64) -> (&'static str, RGBColor) {
    let delivers = |p: f64| p > FLOW_THRESHOLD;
    match (delivers(engine), delivers(motor), delivers(-motor)) {
        (true, true, _) => ("both driving", RGBColor(215, 190, 230)),
        (true, _, true) => (
            "engine driving and charging the pack",
            RGBColor(200, 230, 201),
        ),
        (true, _, _) => ("engine alone", RGBColor(224, 224, 224)),
        (false, true, _) => ("motor alone", RGBColor(187, 222, 251)),
        (false, _, true) => ("regenerating", RGBColor(255, 214, 153)),
        _ if speed < 0.1 => ("stopped", RGBColor(255, 248, 205)),
        _ => ("coasting or friction braking", RGBColor(250, 218, 221)),
    }
}

/// The energy flows over `window` of `run` as bands, one per stretch of the same [`flow`],
/// each reaching the next so that every instant is shaded.
fn flow_bands(run: &Columns, window: &Range<f64>) -> Result<Vec<Band>> {
    let engine = run.series("driveline.engine_power", window, |v| v)?;
    let motor = run.series("motor.electrical_power", window, |v| v)?;
    let speed = run.series("vehicle.speed", window, |v| v)?;
    let mut bands: Vec<Band> = Vec::new();
    for ((&(t, e), &(_, m)), &(_, v)) in engine.iter().zip(&motor).zip(&speed) {
        let (label, color) = flow(e, m, v);
        match bands.last_mut() {
            Some(b) if b.label == label => b.span.end = t,
            last => {
                let start = last.map_or(t, |b| b.span.end);
                bands.push(Band {
                    span: start..t,
                    color,
                    label,
                });
            }
        }
    }
    Ok(bands)
}

/// A vertical marker across a panel: at `x`, in `color`, labelled in the first panel.
#[derive(Clone)]
struct Mark {
    x: f64,
    color: RGBColor,
    label: String,
}

/// Draws `lines` over `x` in `area`, with axis labels (units included), `marks`, and a legend
/// where it hides the least data.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x: (&str, Range<f64>),
    y_label: &str,
    lines: &[Line],
    marks: &[Mark],
    bands: &[Band],
    first: bool,
) -> Result<()> {
    let ys = lines
        .iter()
        .flat_map(|l| l.points.iter().filter(|p| x.1.contains(&p.0)).map(|p| p.1));
    let (lo, hi) = ys
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let pad = ((hi - lo) * 0.08).max(1e-6 * hi.abs().max(1.0));
    let y = (lo - pad)..(hi + pad);
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .margin_right(24)
        .x_label_area_size(36)
        .y_label_area_size(72)
        .build_cartesian_2d(x.1.clone(), y.clone())
        .map_err(plot_err)?;
    let (x_span, y_span) = (x.1.end - x.1.start, y.end - y.start);
    chart
        .configure_mesh()
        .x_desc(x.0)
        .y_desc(y_label)
        .x_label_formatter(&|v| tick(*v, x_span))
        .y_label_formatter(&|v| tick(*v, y_span))
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .draw()
        .map_err(plot_err)?;
    let mut named: Vec<&str> = Vec::new();
    for b in bands {
        let color = b.color;
        let series = chart
            .draw_series(std::iter::once(Rectangle::new(
                [(b.span.start, y.start), (b.span.end, y.end)],
                color.filled(),
            )))
            .map_err(plot_err)?;
        if first && !named.contains(&b.label) {
            named.push(b.label);
            series.label(b.label).legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 18, y + 5)], color.filled())
            });
        }
    }
    let label_marks = first;
    for (k, m) in marks.iter().enumerate() {
        let color = m.color;
        chart
            .draw_series(DashedLineSeries::new(
                [(m.x, y.start), (m.x, y.end)],
                6,
                4,
                color.stroke_width(1),
            ))
            .map_err(plot_err)?;
        if label_marks {
            // Left of its line, one above the other.
            let style = (FONT, 14)
                .into_font()
                .color(&color)
                .pos(Pos::new(HPos::Right, VPos::Center));
            chart
                .draw_series(std::iter::once(Text::new(
                    m.label.clone(),
                    (m.x, y.start + (0.1 + 0.12 * k as f64) * (y.end - y.start)),
                    style,
                )))
                .map_err(plot_err)?;
        }
    }
    for l in lines {
        let color = l.color;
        let points = l.points.iter().copied().filter(|p| x.1.contains(&p.0));
        let series = if l.dashed {
            chart.draw_series(DashedLineSeries::new(points, 7, 5, color.stroke_width(3)))
        } else {
            chart.draw_series(LineSeries::new(points, color.stroke_width(2)))
        };
        series
            .map_err(plot_err)?
            .label(l.label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
    }
    // One line needs no legend, the axis says what it is; bands are named in the first panel.
    if lines.len() > 1 || (first && !bands.is_empty()) {
        legend(&mut chart, emptiest_corner(lines, &x.1, &y))?;
    }
    Ok(())
}

/// A figure of panels stacked vertically, with a title.
fn stacked<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    x: (&str, Range<f64>),
    panels: &[(&str, Vec<Line>)],
) -> Result<()> {
    stacked_with(root, title, x, panels, &[], &[])
}

/// [`stacked`] with vertical `marks` and shaded `bands` across every panel, labelled in the
/// first.
fn stacked_with<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    x: (&str, Range<f64>),
    panels: &[(&str, Vec<Line>)],
    marks: &[Mark],
    bands: &[Band],
) -> Result<()> {
    root.fill(&WHITE).map_err(plot_err)?;
    let root = root.titled(title, (FONT, 20)).map_err(plot_err)?;
    for (k, (area, (y_label, lines))) in root
        .split_evenly((panels.len(), 1))
        .iter()
        .zip(panels)
        .enumerate()
    {
        panel(
            area,
            (x.0, x.1.clone()),
            y_label,
            lines,
            marks,
            bands,
            k == 0,
        )?;
    }
    root.present().map_err(plot_err)?;
    Ok(())
}

/// Renders `draw` to `<stem>.png` and `<stem>.svg`.
macro_rules! both {
    ($stem:expr, $size:expr, |$root:ident| $body:expr) => {{
        let stem: &Path = $stem;
        let png = stem.with_extension("png");
        let svg = stem.with_extension("svg");
        {
            let $root = BitMapBackend::new(&png, $size).into_drawing_area();
            $body?;
        }
        {
            let $root = SVGBackend::new(&svg, $size).into_drawing_area();
            $body?;
        }
        vec![png, svg]
    }};
}

/// Engine operating points (one a second while it delivers) on its BSFC map.
fn bsfc_panel<DB: DrawingBackend>(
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
const BSFC_CONTOURS: [f64; 7] = [200.0, 210.0, 220.0, 240.0, 260.0, 300.0, 400.0];

/// One iso-BSFC value [g/kWh] and its lines, each as points (rpm, N·m).
type Contour = (f64, Vec<Vec<(f64, f64)>>);

/// An engine's steady BSFC over speed and torque, below its full-load line, on a grid.
struct BsfcMap {
    /// Grid points per speed and per torque.
    size: (usize, usize),
    /// Speeds [rpm] and torques [N·m] of the grid's first point and its steps.
    origin: (f64, f64),
    step: (f64, f64),
    /// BSFC [g/kWh], speed fastest; above full load the value at full load, so that no line
    /// follows the full-load line itself.
    values: Vec<f64>,
    /// Full-load torque at each grid speed [N·m].
    full_load: Vec<f64>,
}

impl BsfcMap {
    /// `engine`'s map over `speeds` [rad/s] and torques from 0 to `max_torque` [N·m].
    fn of(engine: &Engine, speeds: Range<f64>, max_torque: f64) -> BsfcMap {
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
    fn contours(&self) -> Result<Vec<Contour>> {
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
    fn below_full_load(&self, points: impl Iterator<Item = (f64, f64)>) -> Vec<Vec<(f64, f64)>> {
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
    fn best(&self) -> (f64, f64, f64) {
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

/// Cumulative fuel [g] from the fuel_used column.
fn grams(kg: f64) -> f64 {
    1e3 * kg
}

/// The colours of the conventional truck, the rule-based hybrid and the DP hybrid.
const RED: RGBColor = RGBColor(214, 39, 40);
const BLUE: RGBColor = RGBColor(31, 119, 180);
const GREEN: RGBColor = RGBColor(44, 160, 44);

/// Draws every figure into `out` from the Table 1 results there and the `launches`, writes
/// `report.md`; returns the figure files. Nothing is simulated here.
pub fn report(dir: &Path, out: &Path, launches: &[Launch]) -> Result<Vec<PathBuf>> {
    register_font()?;
    let conv = Columns::read(&out.join("fuds_conventional.csv"))?;
    let rb = Columns::read(&out.join("fuds_rule_based.csv"))?;
    let dp = Columns::read(&out.join("fuds_dp.csv"))?;
    let table: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("table1.json"))
            .with_context(|| format!("{}: run `hevesim table1` first", out.display()))?,
    )?;
    let figures = out.join("figures");
    std::fs::create_dir_all(&figures)?;
    let mut files = fig10_11(&figures, launches)?;
    files.extend(fig12(&figures, dir, &conv)?);
    files.extend(fig13_14(&figures, &rb, &dp)?);
    files.extend(fig15_files(&figures, dir, [&conv, &rb, &dp])?);
    write_markdown(out, &table, launches, &files)?;
    Ok(files)
}

/// Fig. 10/11: the 0-60 mph launch, up to where the slower truck reaches 60 mph (both coast
/// after it), the 0-60 times marked.
fn fig10_11(figures: &Path, launches: &[Launch]) -> Result<Vec<PathBuf>> {
    let runs = launches
        .iter()
        .map(|l| Ok((l.truck, &l.zero_to_sixty, Columns::read(&l.csv)?)))
        .collect::<Result<Vec<_>>>()?;
    let (c, h) = (&runs[0].2, &runs[1].2);
    let start = fmu_controller::Launch::builtin("accel_0_60").map_or(0.0, |l| l.start);
    let times: Vec<f64> = runs
        .iter()
        .map(|(_, s, _)| start + s.launch_time.unwrap_or(f64::NAN))
        .collect();
    let end = times
        .iter()
        .copied()
        .filter(|t| t.is_finite())
        .fold(0.0, f64::max);
    let all = 0.0..if end > 0.0 { (end + 2.0).ceil() } else { 60.0 };
    let marks: Vec<Mark> = runs
        .iter()
        .zip(&times)
        .zip([RED, BLUE])
        .filter(|((_, t), _)| t.is_finite())
        .map(|(((truck, _, _), &t), color)| Mark {
            x: t,
            color,
            label: format!("{} 0–60 mph: {:.1} s ", truck.name(), t - start),
        })
        .collect();
    let pair = |name: &str, f: fn(f64) -> f64| -> Result<Vec<Line>> {
        Ok(vec![
            line("conventional (7.3 L V8)", RED, c.series(name, &all, f)?),
            line(
                "hybrid (5.5 L V6 + 49 kW motor)",
                BLUE,
                h.series(name, &all, f)?,
            ),
        ])
    };
    let speed = pair("vehicle.speed", |v| v / MPH)?;
    let fuel = pair("engine.fuel_used", grams)?;
    let engine_torque = pair("engine.brake_torque", |v| v)?;
    let motor_torque = vec![line("hybrid", BLUE, h.series("motor.torque", &all, |v| v)?)];
    Ok(both!(
        &figures.join("fig10_11_launch"),
        (1000, 1100),
        |root| stacked_with(
            root,
            "Fig. 10/11 — 0–60 mph launch",
            ("time [s]", all.clone()),
            &[
                ("speed [mph]", speed.clone()),
                ("cumulative fuel [g]", fuel.clone()),
                ("motor torque [N·m]", motor_torque.clone()),
                ("engine brake torque [N·m]", engine_torque.clone()),
            ],
            &marks,
            &[],
        )
    ))
}

/// Fig. 12: FUDS and the wheel torque it demands.
fn fig12(figures: &Path, dir: &Path, conv: &Columns) -> Result<Vec<PathBuf>> {
    let fuds = 0.0..1370.0;
    let vehicle = fmu_vehicle::VehicleParams::default();
    let cycle_speed = conv.series("controller.cycle_speed", &fuds, |v| v)?;
    // The demand from the 1 Hz trace itself, second by second (mean speed and acceleration of
    // each second), as the DP sees it: one continuous line.
    let trace = crate::studies::comparison::fuds(dir)?;
    let demand: Vec<(f64, f64)> = (0..trace.duration.round() as usize)
        .map(|k| {
            let (v0, v1) = (trace.speed(k as f64), trace.speed(k as f64 + 1.0));
            (
                k as f64 + 0.5,
                wheel_torque(&vehicle, 0.5 * (v0 + v1), v1 - v0, 0.0),
            )
        })
        .collect();
    let fig12 = [
        (
            "speed [mph]",
            vec![line(
                "FUDS (EPA UDDS)",
                BLUE,
                cycle_speed.iter().map(|&(t, v)| (t, v / MPH)).collect(),
            )],
        ),
        (
            "wheel torque [N·m]",
            vec![line("demanded by the cycle", RED, demand)],
        ),
    ];
    Ok(both!(&figures.join("fig12_fuds"), (1200, 700), |root| {
        stacked(
            root,
            "Fig. 12 — FUDS and the wheel torque it demands (level road)",
            ("time [s]", fuds.clone()),
            &fig12.clone(),
        )
    }))
}

/// Fig. 13 and 14: close-ups of the rule-based hybrid `rb`, and of it against the DP `dp`.
fn fig13_14(figures: &Path, rb: &Columns, dp: &Columns) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let closeup = |runs: &[(&str, RGBColor, &Columns)],
                   window: &Range<f64>|
     -> Result<Vec<(&'static str, Vec<Line>)>> {
        let mut speed = vec![line(
            "cycle",
            BLACK,
            runs[0]
                .2
                .series("controller.cycle_speed", window, |v| v / MPH)?,
        )];
        let (mut soc, mut pe, mut pm) = (Vec::new(), Vec::new(), Vec::new());
        for (k, &(label, color, r)) in runs.iter().enumerate() {
            // The second run dashed over the first: where they agree, both show.
            let styled = |points| Line {
                dashed: k > 0,
                ..line(label, color, points)
            };
            speed.push(styled(r.series("vehicle.speed", window, |v| v / MPH)?));
            soc.push(styled(r.series("battery.soc", window, |v| v)?));
            pe.push(styled(
                r.series("driveline.engine_power", window, |v| v / 1e3)?,
            ));
            pm.push(styled(
                r.series("motor.electrical_power", window, |v| v / 1e3)?,
            ));
        }
        Ok(vec![
            ("speed [mph]", speed),
            ("battery SOC [1]", soc),
            ("engine power [kW]", pe),
            ("motor electrical power [kW]", pm),
        ])
    };
    let w13 = 430.0..540.0;
    let fig13 = closeup(&[("rule-based", BLUE, rb)], &w13)?;
    let bands13 = flow_bands(rb, &w13)?;
    files.extend(both!(
        &figures.join("fig13_rule_based_430_540"),
        (1000, 1100),
        |root| stacked_with(
            root,
            "Fig. 13 — rule-based hybrid, FUDS 430–540 s (shaded: where the power flows)",
            ("time [s]", w13.clone()),
            &fig13.clone(),
            &[],
            &bands13,
        )
    ));
    let w14 = 690.0..765.0;
    let fig14 = closeup(&[("rule-based", BLUE, rb), ("DP", GREEN, dp)], &w14)?;
    files.extend(both!(
        &figures.join("fig14_dp_vs_rules_690_765"),
        (1000, 1100),
        |root| stacked(
            root,
            "Fig. 14 — DP vs rule-based, FUDS 690–765 s",
            ("time [s]", w14.clone()),
            &fig14.clone(),
        )
    ));
    Ok(files)
}

/// Fig. 15: the engines' operating points of the conventional, rule-based and DP runs on
/// their BSFC maps.
fn fig15_files(figures: &Path, dir: &Path, runs: [&Columns; 3]) -> Result<Vec<PathBuf>> {
    let [conv, rb, dp] = runs;
    let resources = tempfile::tempdir()?;
    unpack_resources(&dir.join("engine.fmu"), resources.path()).map_err(anyhow::Error::msg)?;
    let engine = |n| Engine::from_default_tables(resources.path(), n).map_err(anyhow::Error::msg);
    let (v8, v6) = (engine(8)?, engine(6)?);
    let runs15 = [
        ("conventional, 7.3 L V8", &v8, conv, RED),
        ("rule-based hybrid, 5.5 L V6", &v6, rb, BLUE),
        ("DP hybrid, 5.5 L V6", &v6, dp, GREEN),
    ];
    Ok(both!(
        &figures.join("fig15_bsfc_operating_points"),
        (1800, 650),
        |root| { fig15(root, &runs15) }
    ))
}

/// Fig. 15: one BSFC panel per run, side by side.
fn fig15<DB: DrawingBackend>(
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

/// The number at `path` (keys joined by dots) of table1.json, or an error naming the key: a
/// report must not print NaN for a figure it could not find.
fn number(table: &serde_json::Value, path: &str) -> Result<f64> {
    path.split('.')
        .try_fold(table, |v, key| v.get(key))
        .and_then(serde_json::Value::as_f64)
        .ok_or_else(|| anyhow!("table1.json has no number at {path}: run `hevesim table1` again"))
}

/// The columns of table1.json that Table 1 and the audits show.
const COLUMNS: [&str; 3] = ["conventional", "rule_based", "dp"];

/// `report.md`: Table 1 beside the paper, the launch times, the energy audits, the figures.
fn write_markdown(
    out: &Path,
    table: &serde_json::Value,
    launches: &[Launch],
    files: &[PathBuf],
) -> Result<()> {
    let mut md = String::from("# hevesim report\n\n");
    settings_markdown(&mut md, table)?;
    table1_markdown(&mut md, table)?;
    launches_markdown(&mut md, launches)?;
    audits_markdown(&mut md, table)?;
    figures_markdown(&mut md, out, files)?;
    Ok(cosim::output::write_atomically(
        &out.join("report.md"),
        md.as_bytes(),
    )?)
}

/// The run settings, and the units the hybrid runs that are not the built-in ones.
fn settings_markdown(md: &mut String, table: &serde_json::Value) -> Result<()> {
    let n = |path: &str| number(table, path);
    writeln!(
        md,
        "Run settings: FUDS (EPA UDDS, {:.0} s, {:.3} mi) at a {} ms communication step; hybrids from SOC {}; \
         the calibrated column with {} ({}).\n",
        n("conventional.duration")?,
        n("conventional.cycle_miles")?,
        1e3 * n("conventional.step")?,
        n("rule_based.soc_start")?,
        table["calibrated"]["parameters"]["parameters"]
            .as_object()
            .map_or(String::new(), |p| p
                .iter()
                .map(|(k, v)| format!("{k} = {v}"))
                .collect::<Vec<_>>()
                .join(", ")),
        table["calibrated"]["parameters"]["description"]
            .as_str()
            .unwrap_or("")
    )?;
    let swapped: Vec<Swapped> =
        serde_json::from_value(table["rule_based"]["swapped"].clone()).unwrap_or_default();
    super::swapped_units(md, "The hybrid's ", &swapped);
    Ok(())
}

/// Table 1 beside the paper, the gain's factors, the raw runs, the charge balance, and the
/// strategies beyond the paper.
fn table1_markdown(md: &mut String, table: &serde_json::Value) -> Result<()> {
    let n = |path: &str| number(table, path);
    let cols = COLUMNS;
    md.push_str("## Table 1 — FUDS (paper in brackets)\n\nHybrids charge-balanced per SAE J2711: fuel regressed on the net battery energy change over\nruns from several start SOCs, read at zero change.\n\n");
    writeln!(
        md,
        "| | conventional | rule-based | DP |\n|---|---|---|---|"
    )?;
    let row = |k: &str, d: usize| -> Result<String> {
        let cells = cols
            .iter()
            .map(|c| {
                let (model, paper) = (
                    n(&format!("reported.{c}.{k}"))?,
                    n(&format!("paper.{c}.{k}"))?,
                );
                Ok(format!("{model:.d$} ({paper:.d$})", d = d))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(cells.join(" | "))
    };
    writeln!(md, "| MPG | {} |", row("mpg", 2)?)?;
    writeln!(md, "| fuel [gal] | {} |", row("gal", 4)?)?;
    writeln!(
        md,
        "| gain over conventional | — | {:+.1} % (+21.8 %) | {:+.1} % (+33.3 %) |",
        n("gain_percent")?,
        n("dp_gain_percent")?
    )?;
    let factors = |c: &str| -> Result<String> {
        Ok(format!(
            "{:+.1} % × {:+.1} %",
            n(&format!("reported.gain_factors_percent.{c}.downsizing"))?,
            n(&format!("reported.gain_factors_percent.{c}.hybridisation"))?
        ))
    };
    writeln!(
        md,
        "| the gain as the smaller engine × the hybrid system, over the conventional truck with the hybrid's V6 ({:.2} MPG) | — | {} | {} |",
        n("reported.conventional_v6.mpg")?,
        factors("rule_based")?,
        factors("dp")?
    )?;
    writeln!(
        md,
        "| raw run from SOC 0.6: MPG (net battery energy / fuel energy) | — | {:.2} ({:+.2} %) | {:.2} ({:+.2} %) |",
        n("rule_based.mpg")?,
        100.0 * n("rule_based.charge_balance.raw_net_energy_fraction")?,
        n("dp.mpg")?,
        100.0 * n("dp.charge_balance.raw_net_energy_fraction")?,
    )?;
    let method = |c: &str| -> Result<String> {
        let b = &table[c]["charge_balance"];
        Ok(format!(
            "{}, {} runs, fit RMS {:.2} g",
            b["method"]
                .as_str()
                .ok_or_else(|| anyhow!("table1.json has no {c}.charge_balance.method"))?,
            b["points"].as_array().map_or(0, Vec::len),
            1e3 * n(&format!("{c}.charge_balance.fit_rms_kg"))?
        ))
    };
    writeln!(
        md,
        "| charge balance | — | {} | {} |",
        method("rule_based")?,
        method("dp")?
    )?;
    writeln!(
        md,
        "\nBeyond the paper, adaptive ECMS (causal: the split of least fuel + equivalence factor × electrical power, the factor adapted on the SOC error) gets {:.2} MPG ({:+.1} % over the conventional truck), charge-balanced.\n",
        n("reported.ecms.mpg")?,
        n("reported.gain_percent.ecms")?
    )?;
    let l = fmu_controller::LearnedRules::default();
    writeln!(
        md,
        "The rules learned from the DP (`hevesim learn`, fitted to the DP's plans over FUDS and HWFET: the engine on above {:.1} kW of request plus {:.0} kW per unit SOC above 0.6, from {:.1} m/s, delivering {:.3} × the request + {:.1} kW + {:.0} kW × (0.6 − SOC)) get {:.2} MPG ({:+.1} %); their raw run from SOC 0.6 ends at {:.3}.\n",
        l.p_on / 1e3,
        l.p_on_soc / 1e3,
        l.v_on,
        l.gain,
        l.offset / 1e3,
        l.soc_gain / 1e3,
        n("reported.learned.mpg")?,
        n("reported.gain_percent.learned")?,
        n("learned.soc_end")?
    )?;
    Ok(())
}

/// The launch times.
fn launches_markdown(md: &mut String, launches: &[Launch]) -> Result<()> {
    writeln!(
        md,
        "\n## Launches (full pedal)\n\n| truck | 0–60 mph [s] | 30–50 mph [s] |\n|---|---|---|"
    )?;
    for l in launches {
        let time = l.zero_to_sixty.launch_time.ok_or_else(|| {
            anyhow!(
                "the {} truck's 0–60 mph run has no launch time",
                l.truck.name()
            )
        })?;
        let p = l.thirty_to_fifty;
        writeln!(md, "| {} | {time:.2} | {p:.2} |", l.truck.name())?;
    }
    Ok(())
}

/// The energy audits of the three FUDS runs.
fn audits_markdown(md: &mut String, table: &serde_json::Value) -> Result<()> {
    let n = |path: &str| number(table, path);
    let cols = COLUMNS;
    writeln!(md, "\n## Energy audits over FUDS [MJ]\n\n| | conventional | rule-based | DP |\n|---|---|---|---|")?;
    let audit = |k: &str, scale: f64, d: usize| -> Result<String> {
        let cells = cols
            .iter()
            .map(|c| {
                Ok(format!(
                    "{:.d$}",
                    scale * n(&format!("{c}.audit.{k}"))?,
                    d = d
                ))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(cells.join(" | "))
    };
    for (label, key) in [
        ("fuel energy", "fuel_energy"),
        ("battery energy out", "battery_energy_out"),
        ("engine losses", "engine_losses"),
        ("driveline losses", "driveline_losses"),
        ("shift clutch losses", "shift_losses"),
        ("motor losses", "motor_losses"),
        ("battery losses", "battery_losses"),
        ("wheel work", "wheel_work"),
        ("aero", "aero"),
        ("rolling", "rolling"),
        ("brakes", "brakes"),
        ("wheel and tyre losses", "wheel_losses"),
    ] {
        writeln!(md, "| {label} | {} |", audit(key, 1e-6, 3)?)?;
    }
    writeln!(
        md,
        "| residual [% of fuel] | {} |",
        audit("residual_fraction", 100.0, 3)?
    )?;
    Ok(())
}

/// Every figure with its caption, the PNG shown and the SVG linked.
fn figures_markdown(md: &mut String, out: &Path, files: &[PathBuf]) -> Result<()> {
    md.push_str("\n## Figures\n\n");
    for png in files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
    {
        let rel = png.strip_prefix(out).unwrap_or(png);
        let stem = png
            .file_stem()
            .map_or(String::new(), |s| s.to_string_lossy().into_owned());
        let caption = caption(&stem);
        writeln!(
            md,
            "![{caption}]({})\n\n*{caption}* ([SVG]({}))\n",
            rel.display(),
            rel.with_extension("svg").display()
        )?;
    }
    if files.is_empty() {
        bail!("no figures were drawn");
    }
    Ok(())
}

/// What each figure shows, for its caption in report.md.
fn caption(stem: &str) -> &'static str {
    match stem {
        "fig10_11_launch" => "Fig. 10/11 — the 0–60 mph launch at full pedal: speed, cumulative fuel, the hybrid's motor torque and both engines' torque, up to where the slower truck reaches 60 mph; dashed lines mark each truck's 0–60 time.",
        "fig12_fuds" => "Fig. 12 — the FUDS speed trace and the wheel torque it demands of the truck on a level road, second by second.",
        "fig13_rule_based_430_540" => "Fig. 13 — the rule-based hybrid over FUDS 430–540 s, shaded by where the power flows (the engine's shaft power and the motor's electrical power beyond 1 kW): both driving, the engine driving and charging the pack, the engine alone, the motor alone, regenerating, stopped, coasting or friction braking.",
        "fig14_dp_vs_rules_690_765" => "Fig. 14 — the DP policy (dashed) against the rules (solid) over FUDS 690–765 s; both runs start from SOC 0.6 at t = 0, so by 690 s their SOCs differ by what each strategy did before.",
        "fig15_bsfc_operating_points" => "Fig. 15 — the engines' operating points, one a second, on their iso-BSFC maps (200, 210, 220, 240, 260, 300 and 400 g/kWh, the best point marked) below the full-load line.",
        "tornado" => "The largest sensitivities of the hybrids' gains.",
        _ => "",
    }
}

/// Registers the embedded font under the family name the figures use.
fn register_font() -> Result<()> {
    crate::report::chart::register_font().map_err(anyhow::Error::msg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_instant_of_fig13_is_shaded_by_its_energy_flow() {
        let kw = 1e3;
        assert_eq!(flow(40.0 * kw, 20.0 * kw, 10.0).0, "both driving");
        assert_eq!(
            flow(40.0 * kw, -9.0 * kw, 10.0).0,
            "engine driving and charging the pack"
        );
        assert_eq!(flow(40.0 * kw, 0.0, 10.0).0, "engine alone");
        assert_eq!(flow(0.0, 30.0 * kw, 10.0).0, "motor alone");
        assert_eq!(flow(0.0, -40.0 * kw, 10.0).0, "regenerating");
        assert_eq!(flow(0.5 * kw, 0.0, 0.0).0, "stopped");
        assert_eq!(flow(0.0, 0.0, 10.0).0, "coasting or friction braking");
        // Bands follow each other with no gap, and each names its flow.
        let rows = [
            (0.0, 0.0, 0.0, 0.0),
            (0.1, 0.0, 0.0, 0.0),
            (0.2, 30.0 * kw, 20.0 * kw, 1.0),
            (0.3, 30.0 * kw, 20.0 * kw, 1.2),
            (0.4, 30.0 * kw, -5.0 * kw, 1.4),
        ];
        let column = |k: usize| rows.iter().map(|r| [r.0, r.1, r.2, r.3][k]).collect();
        let run = Columns(HashMap::from([
            ("time".to_owned(), column(0)),
            ("driveline.engine_power".to_owned(), column(1)),
            ("motor.electrical_power".to_owned(), column(2)),
            ("vehicle.speed".to_owned(), column(3)),
        ]));
        let bands = flow_bands(&run, &(0.0..1.0)).unwrap();
        let labels: Vec<&str> = bands.iter().map(|b| b.label).collect();
        assert_eq!(
            labels,
            [
                "stopped",
                "both driving",
                "engine driving and charging the pack"
            ]
        );
        for pair in bands.windows(2) {
            assert_eq!(pair[0].span.end, pair[1].span.start);
        }
        assert_eq!((bands[0].span.start, bands[2].span.end), (0.0, 0.4));
    }

    #[test]
    fn the_iso_bsfc_lines_stay_below_full_load_around_the_best_point() {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
        let engine = Engine::from_default_tables(&data, 6).unwrap();
        let map = BsfcMap::of(&engine, 700.0 * RPM..2700.0 * RPM, 560.0);
        let (rpm, torque, best) = map.best();
        let at = engine.steady_fuel_rate(rpm * RPM, torque).unwrap() / (torque * rpm * RPM) * 3.6e9;
        assert!(
            (at - best).abs() < 1e-9 && (185.0..200.0).contains(&best),
            "{best} g/kWh"
        );
        let contours = map.contours().unwrap();
        assert_eq!(contours.len(), BSFC_CONTOURS.len());
        for (threshold, pieces) in &contours {
            assert!(!pieces.is_empty(), "no {threshold} g/kWh line");
            for &(r, t) in pieces.iter().flatten() {
                assert!(
                    t < engine.max_torque(r * RPM),
                    "{threshold} line above full load"
                );
                let here = engine.steady_fuel_rate(r * RPM, t).unwrap() / (t * r * RPM) * 3.6e9;
                assert!(
                    here > best,
                    "{threshold} line at {r} rpm, {t} N·m is below the best"
                );
            }
        }
    }

    #[test]
    fn a_figure_table1_json_does_not_have_is_an_error_naming_it_never_nan() {
        let table = serde_json::json!({"reported": {"dp": {"mpg": 12.0}}});
        assert_eq!(number(&table, "reported.dp.mpg").unwrap(), 12.0);
        let e = number(&table, "reported.ecms.mpg").unwrap_err().to_string();
        assert!(e.contains("no number at reported.ecms.mpg"), "{e}");
    }

    #[test]
    fn ticks_carry_the_decimals_their_axis_needs() {
        assert_eq!(tick(1200.0, 1370.0), "1200");
        assert_eq!(tick(12.5, 5.0), "12.5");
        assert_eq!(tick(0.595, 0.02), "0.595");
        assert_eq!(tick(-4000.0, 10_000.0), "-4000");
    }

    #[test]
    fn the_legend_goes_where_the_data_is_not() {
        // A line rising from lower left to upper right leaves the upper left and lower right
        // empty; a flat line along the top leaves the lower edge.
        let rising = line(
            "r",
            BLACK,
            (0..=100).map(|k| (k as f64, k as f64)).collect(),
        );
        let corner = emptiest_corner(&[rising], &(0.0..100.0), &(0.0..100.0));
        assert!(matches!(
            corner,
            SeriesLabelPosition::UpperLeft | SeriesLabelPosition::LowerRight
        ));
        let top = line("t", BLACK, (0..=100).map(|k| (k as f64, 95.0)).collect());
        let corner = emptiest_corner(&[top], &(0.0..100.0), &(0.0..100.0));
        assert!(matches!(
            corner,
            SeriesLabelPosition::LowerLeft
                | SeriesLabelPosition::LowerRight
                | SeriesLabelPosition::LowerMiddle
        ));
    }
}
