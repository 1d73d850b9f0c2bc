//! SAE J2711 charge balance on FUDS and on a highway-type cycle, and what the two cycles say
//! about the trucks.

use crate::common;
use common::run_spec;

use master::run;
use master::run::charge_balance::{charge_balanced, BalanceMethod, ChargeBalance, J2711_TOLERANCE};
use master::run::Summary;
use master::truck::Truck;
use master::units;
use std::path::Path;

/// A highway-type cycle: steady 80–95 km/h with three slow-downs (to 65 and 70 km/h and a stop
/// at the end), 1050 s, 1 Hz, linear between these (time [s], speed [km/h]) knots.
const HIGHWAY: [(f64, f64); 18] = [
    (0.0, 0.0),
    (10.0, 0.0),
    (50.0, 85.0),
    (200.0, 90.0),
    (260.0, 95.0),
    (380.0, 92.0),
    (420.0, 65.0),
    (470.0, 65.0),
    (510.0, 88.0),
    (650.0, 85.0),
    (700.0, 95.0),
    (760.0, 92.0),
    (790.0, 70.0),
    (830.0, 70.0),
    (860.0, 90.0),
    (1000.0, 88.0),
    (1040.0, 0.0),
    (1050.0, 0.0),
];

fn write_highway(path: &Path) {
    let mut text = String::from("# highway-type test cycle, hevesim tests\ntime_s,speed_m_s\n");
    for t in 0..=1050 {
        let t = t as f64;
        let k = HIGHWAY.windows(2).position(|w| t <= w[1].0).unwrap();
        let ((t0, v0), (t1, v1)) = (HIGHWAY[k], HIGHWAY[k + 1]);
        let kmh = v0 + (v1 - v0) * (t - t0) / (t1 - t0);
        text += &format!("{t},{:.6}\n", kmh / 3.6);
    }
    std::fs::write(path, text).unwrap();
}

/// The checks every charge-balanced result must pass, whatever the cycle.
fn assert_balanced(s: &Summary) -> &ChargeBalance {
    let b = s.charge_balance.as_ref().expect("a balanced result");
    assert_eq!(b.method, BalanceMethod::Regression, "{b:#?}");
    assert!(b.points.len() >= 3, "J2711 regresses at least three runs");
    let (charged, depleted) = (
        b.points.iter().any(|p| p.net_energy > 0.0),
        b.points.iter().any(|p| p.net_energy < 0.0),
    );
    assert!(charged && depleted, "the runs bracket zero: {b:#?}");
    assert!(b.nearest_net_energy_fraction.abs() <= J2711_TOLERANCE);
    // Interpolated, not extrapolated: the corrected fuel lies among the runs' fuels.
    let lo = b.points.iter().map(|p| p.fuel_kg).fold(f64::MAX, f64::min);
    let hi = b.points.iter().map(|p| p.fuel_kg).fold(f64::MIN, f64::max);
    assert!(lo <= b.fuel_kg && b.fuel_kg <= hi, "{b:#?}");
    // Fuel rises with the energy put into the pack, at a cost between a perfect path (1 MJ of
    // diesel per MJ stored) and a poor one (8 MJ).
    let diesel_per_stored = b.slope_kg_per_mj * units::FUEL_LHV / 1e6;
    assert!(
        (1.0..8.0).contains(&diesel_per_stored),
        "{diesel_per_stored}"
    );
    // The residual is stated and small against the fuel.
    assert!(
        b.fit_rms_kg.is_finite() && b.fit_rms_kg < 0.005 * b.fuel_kg,
        "{b:#?}"
    );
    // The reported line is the least-squares line of the runs (its residuals sum to zero and
    // are orthogonal to the NEC: the normal equations), its RMS is theirs, the balanced fuel
    // is its value at NEC = 0, and the correction is that less the raw run's fuel.
    let residual = |p: &master::run::charge_balance::BalancePoint| {
        p.fuel_kg - b.fuel_kg - b.slope_kg_per_mj * p.net_energy / 1e6
    };
    let n = b.points.len() as f64;
    let scale = b
        .points
        .iter()
        .map(|p| p.net_energy.abs())
        .fold(1.0, f64::max);
    let sum: f64 = b.points.iter().map(residual).sum();
    let moment: f64 = b
        .points
        .iter()
        .map(|p| residual(p) * p.net_energy / scale)
        .sum();
    assert!(
        sum.abs() < 1e-9 * b.fuel_kg && moment.abs() < 1e-9 * b.fuel_kg,
        "{sum} {moment} {b:#?}"
    );
    let rms = (b.points.iter().map(|p| residual(p).powi(2)).sum::<f64>() / n).sqrt();
    assert!(
        (rms - b.fit_rms_kg).abs() <= 1e-12 + 1e-9 * rms,
        "{rms} vs {}",
        b.fit_rms_kg
    );
    let raw = &b.points[0];
    assert!(
        (b.correction_kg - (b.fuel_kg - raw.fuel_kg)).abs() < 1e-15 * b.fuel_kg.max(1.0) + 1e-15
    );
    assert!(s.trusted, "{:?}", s.warnings);
    b
}

#[test]
fn hybrids_are_charge_balanced_on_fuds_and_the_highway_and_the_gains_differ_as_they_should() {
    let scratch = tempfile::tempdir().unwrap();
    let highway = scratch.path().join("highway.csv");
    write_highway(&highway);
    let highway = highway.to_str().unwrap();

    let conv_fuds = run::run(&run_spec(Truck::Conventional, "udds")).unwrap();
    let conv_highway = run::run(&run_spec(Truck::Conventional, highway)).unwrap();
    let hybrid_fuds = charge_balanced(&run_spec(Truck::Hybrid, "udds")).unwrap();
    let hybrid_highway = charge_balanced(&run_spec(Truck::Hybrid, highway)).unwrap();
    let (fuds, road) = (
        assert_balanced(&hybrid_fuds),
        assert_balanced(&hybrid_highway),
    );
    assert!(conv_fuds.trusted && conv_highway.trusted);

    // Steady speed with few stops: fewer braking losses, the engine nearer its best.
    assert!(
        conv_highway.mpg > conv_fuds.mpg,
        "{} vs {}",
        conv_highway.mpg,
        conv_fuds.mpg
    );
    // Less braking energy to recover and little low-load driving to displace: the hybrid
    // gains less on the highway.
    let gain_fuds = fuds.mpg / conv_fuds.mpg - 1.0;
    let gain_highway = road.mpg / conv_highway.mpg - 1.0;
    assert!(
        gain_highway < gain_fuds && gain_highway > 0.0,
        "{gain_highway} vs {gain_fuds}"
    );
    assert!(
        (13.0..16.0).contains(&hybrid_highway.cycle_miles),
        "{} mi",
        hybrid_highway.cycle_miles
    );
}

#[test]
fn a_balance_reports_the_raw_run_beside_the_corrected_figure() {
    let mut spec = run_spec(Truck::Hybrid, "udds");
    spec.soc_initial = 0.7;
    let s = charge_balanced(&spec).unwrap();
    let b = s.charge_balance.as_ref().unwrap();
    // From 0.7 the rules deplete the pack: the raw run looks better than it is.
    assert!(s.net_battery_energy < 0.0 && b.raw_net_energy_fraction < 0.0);
    assert!(b.mpg < s.mpg, "{} vs raw {}", b.mpg, s.mpg);
    assert_eq!(
        b.points[0].soc_start, 0.7,
        "the raw run is the one from the asked SOC"
    );
    assert!(
        b.points[1..].iter().all(|p| p.soc_start < 0.7),
        "the search moves down"
    );
    assert_eq!(s.reported_mpg(), b.mpg);
}
