//! Panels of lines over time, stacked into a figure, with shaded bands and vertical marks,
//! and the legend placed where it hides the least.

use super::columns::Line;
use crate::report::chart::{self, tick, Axes, FONT};
use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;

pub(super) fn plot_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

/// The legend every figure draws ([`chart::legend`]), at 14 pt.
pub(super) fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Axes>,
    position: SeriesLabelPosition,
) -> Result<()> {
    chart::legend(chart, position, 14).map_err(anyhow::Error::msg)
}

/// The corner (or edge middle) where the legend covers the fewest points of `lines`.
pub(super) fn emptiest_corner(
    lines: &[Line],
    x: &Range<f64>,
    y: &Range<f64>,
) -> SeriesLabelPosition {
    chart::emptiest_corner(lines.iter().flat_map(|l| &l.points), x, y)
}

/// A shaded stretch of time behind every panel (what the controller was doing), named in the
/// first panel's legend.
#[derive(Clone)]
pub(super) struct Band {
    pub(super) span: Range<f64>,
    pub(super) color: RGBColor,
    pub(super) label: &'static str,
}

/// A vertical marker across a panel: at `x`, in `color`, labelled in the first panel.
#[derive(Clone)]
pub(super) struct Mark {
    pub(super) x: f64,
    pub(super) color: RGBColor,
    pub(super) label: String,
}

/// Draws `lines` over `x` in `area`, with axis labels (units included), `marks`, and a legend
/// where it hides the least data.
pub(super) fn panel<DB: DrawingBackend>(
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
pub(super) fn stacked<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    x: (&str, Range<f64>),
    panels: &[(&str, Vec<Line>)],
) -> Result<()> {
    stacked_with(root, title, x, panels, &[], &[])
}

/// [`stacked`] with vertical `marks` and shaded `bands` across every panel, labelled in the
/// first.
pub(super) fn stacked_with<DB: DrawingBackend>(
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
