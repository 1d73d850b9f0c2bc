//! `hevesim report`: the paper's figures (PNG and SVG) from the Table 1 runs and the launches,
//! and `report.md` with Table 1, the launch times, the energy audits and the figures.
//!
//! Plots are drawn with plotters; text uses the DejaVu Sans font embedded in the binary, so no
//! system font library is needed.

use anyhow::{anyhow, bail, Context, Result};
use fmu_engine::{CylinderMap, Engine, EngineParams, MapData};
use master::in_process::unpack_resources;
use master::optimal::wheel_torque;
use master::truck::{self, RunSpec, Strategy, Summary, Truck};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::ops::Range;
use std::path::{Path, PathBuf};

const MPH: f64 = 0.44704;
const RPM: f64 = std::f64::consts::PI / 30.0;
const FONT: &str = "sans-serif";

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
        for row in reader.records() {
            for (c, v) in cols.iter_mut().zip(row?.iter()) {
                c.push(v.parse().unwrap_or(f64::NAN));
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
}

fn line(label: &str, color: RGBColor, points: Vec<(f64, f64)>) -> Line {
    Line {
        label: label.into(),
        color,
        points,
    }
}

fn plot_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

/// The axes of every chart here: f64 against f64.
type Axes = Cartesian2d<RangedCoordf64, RangedCoordf64>;

/// The legend every figure draws: white, framed, at `position`.
fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Axes>,
    position: SeriesLabelPosition,
) -> Result<()> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .position(position)
        .draw()
        .map_err(plot_err)?;
    Ok(())
}

/// Draws `lines` over `x` in `area`, with axis labels (units included) and a legend.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x: (&str, Range<f64>),
    y_label: &str,
    lines: &[Line],
) -> Result<()> {
    let ys = lines.iter().flat_map(|l| l.points.iter().map(|p| p.1));
    let (lo, hi) = ys
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let pad = ((hi - lo) * 0.08).max(1e-6 * hi.abs().max(1.0));
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(62)
        .build_cartesian_2d(x.1.clone(), (lo - pad)..(hi + pad))
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc(x.0)
        .y_desc(y_label)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .draw()
        .map_err(plot_err)?;
    for l in lines {
        let color = l.color;
        chart
            .draw_series(LineSeries::new(
                l.points.iter().copied(),
                color.stroke_width(2),
            ))
            .map_err(plot_err)?
            .label(l.label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)
}

/// A figure of panels stacked vertically, with a title.
fn stacked<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    x: (&str, Range<f64>),
    panels: &[(&str, Vec<Line>)],
) -> Result<()> {
    root.fill(&WHITE).map_err(plot_err)?;
    let root = root.titled(title, (FONT, 20)).map_err(plot_err)?;
    for (area, (y_label, lines)) in root.split_evenly((panels.len(), 1)).iter().zip(panels) {
        panel(area, (x.0, x.1.clone()), y_label, lines)?;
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

/// The V8 (8 cylinders) or V6 (6) engine model with the engine FMU's maps.
fn engine(resources: &Path, cylinders: u32) -> Result<Engine> {
    let data = MapData::read(
        &resources.join("engine_7p3L_fuel_map.csv"),
        &resources.join("engine_7p3L_max_torque.csv"),
        8,
    )?;
    let map = CylinderMap::from_data(&data).map_err(anyhow::Error::msg)?;
    Engine::new(EngineParams::with_cylinders(cylinders), map, 100.0).map_err(anyhow::Error::msg)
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
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .draw()
        .map_err(plot_err)?;
    // BSFC shading: 190 g/kWh (dark) to 400 g/kWh and more (light), below full load.
    let (nw, nt) = (50, 40);
    let mut cells = Vec::new();
    for i in 0..nw {
        for j in 0..nt {
            let w = w_lo + (i as f64 + 0.5) / nw as f64 * (w_hi - w_lo);
            let t = (j as f64 + 0.5) / nt as f64 * t_hi;
            let Some(rate) = engine.steady_fuel_rate(w, t) else {
                continue;
            };
            let bsfc = rate / (t * w) * 3.6e9;
            let shade = ((bsfc - 190.0) / 210.0).clamp(0.0, 1.0);
            let g = (90.0 + 160.0 * shade) as u8;
            let rpm = |w: f64| w / RPM;
            cells.push(Rectangle::new(
                [
                    (
                        rpm(w_lo + i as f64 / nw as f64 * (w_hi - w_lo)),
                        j as f64 / nt as f64 * t_hi,
                    ),
                    (
                        rpm(w_lo + (i + 1) as f64 / nw as f64 * (w_hi - w_lo)),
                        (j + 1) as f64 / nt as f64 * t_hi,
                    ),
                ],
                RGBColor(g, g, 255).filled(),
            ));
        }
    }
    chart.draw_series(cells).map_err(plot_err)?;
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
    let points = t
        .iter()
        .zip(w.iter().zip(tq))
        .filter(|(t, (_, &tq))| (*t % 1.0).abs() < 1e-6 && tq > 1.0)
        .map(|(_, (&w, &tq))| Circle::new((w / RPM, tq), 2, color.filled()));
    chart
        .draw_series(points)
        .map_err(plot_err)?
        .label("operating points (1 s)")
        .legend(move |(x, y)| Circle::new((x + 9, y), 3, color.filled()));
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// Cumulative fuel [g] from the fuel_used column.
fn grams(kg: f64) -> f64 {
    1e3 * kg
}

/// Draws every figure into `out` from the Table 1 results there and fresh launch runs, writes
/// `report.md`; returns the figure files.
pub fn report(dir: &Path, out: &Path, step: f64) -> Result<Vec<PathBuf>> {
    register_font()?;
    let conv = Columns::read(&out.join("fuds_conventional.csv"))?;
    let rb = Columns::read(&out.join("fuds_rule_based.csv"))?;
    let dp = Columns::read(&out.join("fuds_dp.csv"))?;
    let table: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("table1.json"))
            .with_context(|| format!("{}: run `hevesim table1` first", out.display()))?,
    )?;
    let mut launches: Vec<(Truck, Summary, Columns)> = Vec::new();
    for (truck, strategy) in [
        (Truck::Conventional, Strategy::Conventional),
        (Truck::Hybrid, Strategy::RuleBased),
    ] {
        let csv = out.join(format!(
            "accel_0_60_{}.csv",
            format!("{truck:?}").to_lowercase()
        ));
        let s = truck::run(&RunSpec {
            strategy,
            step,
            output: Some((csv.clone(), 0.1)),
            ..RunSpec::new(truck, "accel_0_60", dir)
        })?;
        launches.push((truck, s, Columns::read(&csv)?));
    }
    let figures = out.join("figures");
    std::fs::create_dir_all(&figures)?;
    let mut files = Vec::new();
    let (blue, red, green) = (
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
    );

    // Fig. 10/11: the 0-60 mph launch.
    let all = 0.0..60.0;
    let (c, h) = (&launches[0].2, &launches[1].2);
    let pair = |name: &str, f: fn(f64) -> f64| -> Result<Vec<Line>> {
        Ok(vec![
            line("conventional (7.3 L V8)", red, c.series(name, &all, f)?),
            line(
                "hybrid (5.5 L V6 + 49 kW motor)",
                blue,
                h.series(name, &all, f)?,
            ),
        ])
    };
    let speed = pair("vehicle.speed", |v| v / MPH)?;
    let fuel = pair("engine.fuel_used", grams)?;
    let engine_torque = pair("engine.brake_torque", |v| v)?;
    let motor_torque = vec![line("hybrid", blue, h.series("motor.torque", &all, |v| v)?)];
    files.extend(both!(
        &figures.join("fig10_11_launch"),
        (1000, 1100),
        |root| stacked(
            root,
            "Fig. 10/11 — 0–60 mph launch",
            ("time [s]", all.clone()),
            &[
                ("speed [mph]", speed.clone()),
                ("cumulative fuel [g]", fuel.clone()),
                ("motor torque [N·m]", motor_torque.clone()),
                ("engine brake torque [N·m]", engine_torque.clone()),
            ],
        )
    ));

    // Fig. 12: FUDS and the wheel torque it demands.
    let fuds = 0.0..1370.0;
    let vehicle = fmu_vehicle::VehicleParams::default();
    let cycle_speed = conv.series("controller.cycle_speed", &fuds, |v| v)?;
    let demand: Vec<(f64, f64)> = cycle_speed
        .windows(2)
        .map(|p| {
            let (t, v) = (0.5 * (p[0].0 + p[1].0), 0.5 * (p[0].1 + p[1].1));
            (
                t,
                wheel_torque(&vehicle, v, (p[1].1 - p[0].1) / (p[1].0 - p[0].0)),
            )
        })
        .collect();
    let fig12 = [
        (
            "speed [mph]",
            vec![line(
                "FUDS (EPA UDDS)",
                blue,
                cycle_speed.iter().map(|&(t, v)| (t, v / MPH)).collect(),
            )],
        ),
        (
            "wheel torque [N·m]",
            vec![line("demanded by the cycle", red, demand)],
        ),
    ];
    files.extend(both!(&figures.join("fig12_fuds"), (1200, 700), |root| {
        stacked(
            root,
            "Fig. 12 — FUDS and the wheel torque it demands (level road)",
            ("time [s]", fuds.clone()),
            &fig12.clone(),
        )
    }));

    // Fig. 13 and 14: close-ups.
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
        for &(label, color, r) in runs {
            speed.push(line(
                label,
                color,
                r.series("vehicle.speed", window, |v| v / MPH)?,
            ));
            soc.push(line(label, color, r.series("battery.soc", window, |v| v)?));
            pe.push(line(
                label,
                color,
                r.series("driveline.engine_power", window, |v| v / 1e3)?,
            ));
            pm.push(line(
                label,
                color,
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
    let fig13 = closeup(&[("rule-based", blue, &rb)], &w13)?;
    files.extend(both!(
        &figures.join("fig13_rule_based_430_540"),
        (1000, 1100),
        |root| stacked(
            root,
            "Fig. 13 — rule-based hybrid, FUDS 430–540 s",
            ("time [s]", w13.clone()),
            &fig13.clone(),
        )
    ));
    let w14 = 690.0..765.0;
    let fig14 = closeup(&[("rule-based", blue, &rb), ("DP", green, &dp)], &w14)?;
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

    // Fig. 15: engine operating points on the BSFC maps.
    let resources = tempfile::tempdir()?;
    unpack_resources(&dir.join("engine.fmu"), resources.path()).map_err(anyhow::Error::msg)?;
    let (v8, v6) = (engine(resources.path(), 8)?, engine(resources.path(), 6)?);
    let runs15 = [
        ("conventional, 7.3 L V8", &v8, &conv, red),
        ("rule-based hybrid, 5.5 L V6", &v6, &rb, blue),
        ("DP hybrid, 5.5 L V6", &v6, &dp, green),
    ];
    files.extend(both!(
        &figures.join("fig15_bsfc_operating_points"),
        (1800, 650),
        |root| { fig15(root, &runs15) }
    ));

    write_markdown(out, &table, &launches, &files)?;
    Ok(files)
}

/// Fig. 15: one BSFC panel per run, side by side.
fn fig15<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    runs: &[(&str, &Engine, &Columns, RGBColor)],
) -> Result<()> {
    root.fill(&WHITE).map_err(plot_err)?;
    let root = root
        .titled(
            "Fig. 15 — engine operating points on the BSFC map (shading 190 → ≥ 400 g/kWh)",
            (FONT, 20),
        )
        .map_err(plot_err)?;
    for (area, (title, engine, run, color)) in root.split_evenly((1, runs.len())).iter().zip(runs) {
        bsfc_panel(area, title, engine, run, *color)?;
    }
    root.present().map_err(plot_err)?;
    Ok(())
}

/// `report.md`: Table 1 beside the paper, the launch times, the energy audits, the figures.
fn write_markdown(
    out: &Path,
    table: &serde_json::Value,
    launches: &[(Truck, Summary, Columns)],
    files: &[PathBuf],
) -> Result<()> {
    let mut md = String::from("# hevesim report\n\n## Table 1 — FUDS (paper in brackets)\n\nHybrids charge-balanced per SAE J2711: fuel regressed on the net battery energy change over\nruns from several start SOCs, read at zero change.\n\n");
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    let paper = &table["paper"];
    writeln!(
        md,
        "| | conventional | rule-based | DP |\n|---|---|---|---|"
    )?;
    let cols = ["conventional", "rule_based", "dp"];
    let reported = &table["reported"];
    let cell = |c: &str, k: &str, d: usize| {
        format!(
            "{:.d$} ({:.d$})",
            f(&reported[c], k),
            f(&paper[c], k),
            d = d
        )
    };
    writeln!(
        md,
        "| MPG | {} |",
        cols.map(|c| cell(c, "mpg", 2)).join(" | ")
    )?;
    writeln!(
        md,
        "| fuel [gal] | {} |",
        cols.map(|c| cell(c, "gal", 4)).join(" | ")
    )?;
    writeln!(
        md,
        "| gain over conventional | — | {:+.1} % (+21.8 %) | {:+.1} % (+33.3 %) |",
        f(table, "gain_percent"),
        f(table, "dp_gain_percent")
    )?;
    let balance = |c: &str, k: &str| f(&table[c]["charge_balance"], k);
    writeln!(
        md,
        "| raw run from SOC 0.6: MPG (net battery energy / fuel energy) | — | {:.2} ({:+.2} %) | {:.2} ({:+.2} %) |",
        f(&table["rule_based"], "mpg"),
        100.0 * balance("rule_based", "raw_net_energy_fraction"),
        f(&table["dp"], "mpg"),
        100.0 * balance("dp", "raw_net_energy_fraction"),
    )?;
    let method = |c: &str| {
        let b = &table[c]["charge_balance"];
        format!(
            "{}, {} runs, fit RMS {:.2} g",
            b["method"].as_str().unwrap_or("?"),
            b["points"].as_array().map_or(0, Vec::len),
            1e3 * b["fit_rms_kg"].as_f64().unwrap_or(f64::NAN)
        )
    };
    writeln!(
        md,
        "| charge balance | — | {} | {} |",
        method("rule_based"),
        method("dp")
    )?;
    writeln!(
        md,
        "\n## 0–60 mph launch\n\n| truck | time [s] |\n|---|---|"
    )?;
    for (truck, s, _) in launches {
        writeln!(
            md,
            "| {truck:?} | {:.2} |",
            s.launch_time.unwrap_or(f64::NAN)
        )?;
    }
    writeln!(md, "\n## Energy audits over FUDS [MJ]\n\n| | conventional | rule-based | DP |\n|---|---|---|---|")?;
    let audit = |k: &str| {
        cols.map(|c| {
            format!(
                "{:.3}",
                table[c]["audit"][k].as_f64().unwrap_or(f64::NAN) / 1e6
            )
        })
        .join(" | ")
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
        writeln!(md, "| {label} | {} |", audit(key))?;
    }
    writeln!(
        md,
        "| residual [% of fuel] | {} |",
        cols.map(|c| format!(
            "{:.3}",
            100.0
                * table[c]["audit"]["residual_fraction"]
                    .as_f64()
                    .unwrap_or(f64::NAN)
        ))
        .join(" | ")
    )?;
    md.push_str("\n## Figures\n\n");
    for png in files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
    {
        let rel = png.strip_prefix(out).unwrap_or(png);
        writeln!(md, "![{}]({})\n", rel.display(), rel.display())?;
    }
    if files.is_empty() {
        bail!("no figures were drawn");
    }
    Ok(cosim::output::write_atomically(
        &out.join("report.md"),
        md.as_bytes(),
    )?)
}

/// Registers the embedded font under the family name the figures use.
fn register_font() -> Result<()> {
    static DEJAVU: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
    plotters::style::register_font(FONT, FontStyle::Normal, DEJAVU)
        .map_err(|_| anyhow!("the embedded font is not a valid TrueType font"))
}

/// The largest swings shown per tornado panel.
const TORNADO_BARS: usize = 12;

/// The sensitivity study's tornado figure: one panel per Table 1 figure (the three MPGs and the
/// two gains), each with the parameters that move it most, low end blue, high end orange, about
/// the base value. Writes `<stem>.png` and `<stem>.svg`.
pub fn tornado(stem: &Path, study: &crate::sensitivity::Study) -> Result<Vec<PathBuf>> {
    register_font()?;
    let panels = study.base.figures().len();
    let height = 90 + TORNADO_BARS as u32 * 30;
    Ok(both!(stem, (1500, height * panels as u32), |root| {
        tornado_panels(root, study)
    }))
}

fn tornado_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    study: &crate::sensitivity::Study,
) -> Result<()> {
    root.fill(&WHITE).map_err(plot_err)?;
    let base = study.base.figures();
    for (k, area) in root.split_evenly((base.len(), 1)).iter().enumerate() {
        let (title, centre) = base[k];
        let mut swings: Vec<&crate::sensitivity::Swing> = study.swings.iter().collect();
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
