//! `hevesim report`: the paper's figures (PNG and SVG) from the Table 1 runs and the launches,
//! and `report.md` with Table 1, the launch times, the energy audits and the figures.
//!
//! Plots are drawn with plotters; text uses the DejaVu Sans font embedded in the binary, so no
//! system font library is needed.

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

mod bsfc;
mod columns;
mod flows;
mod markdown;
mod panels;

use crate::optimal::wheel_torque;
use crate::studies::launch::Launch;
use crate::truck::resources::unpack_resources;
use crate::units::MPH;
use anyhow::{Context, Result};
use bsfc::fig15;
use columns::{line, Columns, Line};
use flows::flow_bands;
use fmu_engine::Engine;
use markdown::write_markdown;
use panels::{stacked, stacked_with, Mark};
use plotters::prelude::*;
use std::ops::Range;
use std::path::{Path, PathBuf};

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

/// Registers the embedded font under the family name the figures use.
fn register_font() -> Result<()> {
    crate::report::chart::register_font().map_err(anyhow::Error::msg)
}

#[cfg(test)]
mod tests {
    use super::bsfc::{BsfcMap, BSFC_CONTOURS};
    use super::flows::flow;
    use super::markdown::number;
    use super::panels::emptiest_corner;
    use super::*;
    use crate::report::chart::tick;
    use crate::units::RPM;
    use std::collections::HashMap;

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
