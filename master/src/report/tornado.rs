//! `hevesim sensitivity`'s report: the study ([`crate::studies::sensitivity`]) as JSON,
//! Markdown and its tornado figure.

use super::chart::{self, plot_err, Drawing, FONT};
use crate::studies::sensitivity::{Study, Swing};
use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Writes `sensitivity.json`, `report.md` and the tornado figure into `out`.
pub fn write(study: &Study, out: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    cosim::output::write_atomically(
        &out.join("sensitivity.json"),
        serde_json::to_string_pretty(study)?.as_bytes(),
    )?;
    let figures = tornado(&out.join("tornado"), study)?;
    let mut md =
        String::from("# Sensitivity of Table 1 to the numbers the paper does not give\n\n");
    writeln!(
        md,
        "Each parameter at the low and the high end of its range, one at a time; every point runs the conventional truck, the rules and the DP (re-solved), the hybrids charge-balanced per SAE J2711, at a {} s step.\n",
        study.step
    )?;
    let b = study.base;
    writeln!(
        md,
        "Base: conventional {:.2} MPG, rule-based {:.2} MPG ({:+.1} %), DP {:.2} MPG ({:+.1} %){}.\n",
        b.conventional_mpg,
        b.rule_based_mpg,
        b.rule_based_gain,
        b.dp_mpg,
        b.dp_gain,
        if study.base_parameters.is_empty() {
            String::new()
        } else {
            format!(" with {}", study.base_parameters.join(", "))
        }
    )?;
    writeln!(md, "![tornado](tornado.png)\n")?;
    writeln!(md, "| parameter | range (SI) | conventional MPG | rule-based MPG | DP MPG | rule-based gain | DP gain | ECMS MPG | learned rules MPG | why this range |\n|---|---|---|---|---|---|---|---|---|---|")?;
    let mut sorted: Vec<&Swing> = study.swings.iter().collect();
    sorted.sort_by(|a, b| {
        b.swing(0)
            .max(b.swing(1))
            .total_cmp(&a.swing(0).max(a.swing(1)))
    });
    for s in sorted {
        let cell = |k: usize| {
            let (l, h) = (s.low.figures()[k].1, s.high.figures()[k].1);
            format!("{l:.2} → {h:.2}")
        };
        writeln!(
            md,
            "| `{}` | {:.4} → {:.4} (base {:.4}) | {} | {} | {} | {} | {} | {} | {} | {}{} |",
            s.name,
            s.low_value,
            s.high_value,
            s.base_value,
            cell(0),
            cell(1),
            cell(2),
            cell(3),
            cell(4),
            cell(5),
            cell(6),
            s.why,
            if s.low.trusted && s.high.trusted {
                ""
            } else {
                " (a point failed its own checks)"
            }
        )?;
    }
    let report = out.join("report.md");
    cosim::output::write_atomically(&report, md.as_bytes())?;
    let mut files = vec![out.join("sensitivity.json"), report];
    files.extend(figures);
    Ok(files)
}

/// The largest swings shown per tornado panel.
const TORNADO_BARS: usize = 12;

/// The sensitivity study's tornado figure: one panel per Table 1 figure (the three MPGs and the
/// two gains), each with the parameters that move it most, low end blue, high end orange, about
/// the base value. Writes `<stem>.png` and `<stem>.svg`.
pub fn tornado(stem: &Path, study: &Study) -> Result<Vec<PathBuf>> {
    let panels = study.base.figures().len();
    let height = 90 + TORNADO_BARS as u32 * 30;
    chart::both(stem, (1500, height * panels as u32), &Tornado(study)).map_err(anyhow::Error::msg)
}

/// The tornado of a study, as [`chart::both`] draws it.
struct Tornado<'a>(&'a Study);

impl Drawing for Tornado<'_> {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        tornado_panels(root, self.0)
    }
}

fn tornado_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    study: &Study,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(plot_err)?;
    let base = study.base.figures();
    for (k, area) in root.split_evenly((base.len(), 1)).iter().enumerate() {
        let (title, centre) = base[k];
        let mut swings: Vec<&Swing> = study.swings.iter().collect();
        swings.sort_by(|a, b| b.swing(k).total_cmp(&a.swing(k)));
        swings.truncate(TORNADO_BARS);
        swings.reverse();
        let values: Vec<(f64, f64)> = swings
            .iter()
            .map(|s| (s.low.figures()[k].1, s.high.figures()[k].1))
            .collect();
        let reach = values
            .iter()
            .map(|&(l, h)| (l - centre).abs().max((h - centre).abs()))
            .fold(1e-3, f64::max)
            * 1.15;
        let names: Vec<String> = swings.iter().map(|s| s.name.clone()).collect();
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!(
                    "{title}: base {centre:.2}, low end of each range (blue), high end (orange)"
                ),
                (FONT, 18),
            )
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(330)
            .build_cartesian_2d(
                centre - reach..centre + reach,
                -0.5..names.len() as f64 - 0.5,
            )
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .y_labels(names.len().max(1))
            .y_label_formatter(&|y| {
                let i = y.round();
                if (y - i).abs() < 1e-6 && i >= 0.0 {
                    names.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .label_style((FONT, 14))
            .disable_y_mesh()
            .draw()
            .map_err(plot_err)?;
        let blue = RGBColor(52, 101, 164);
        let orange = RGBColor(230, 126, 34);
        for (i, &(low, high)) in values.iter().enumerate() {
            let y = i as f64;
            for (v, color) in [(low, blue), (high, orange)] {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(centre, y - 0.35), (v, y + 0.35)],
                        color.filled(),
                    )))
                    .map_err(plot_err)?;
            }
        }
        chart
            .draw_series(LineSeries::new(
                [(centre, -0.5), (centre, names.len() as f64 - 0.5)],
                BLACK.stroke_width(1),
            ))
            .map_err(plot_err)?;
    }
    root.present().map_err(plot_err)?;
    Ok(())
}
