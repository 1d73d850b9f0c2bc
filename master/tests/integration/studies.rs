//! The studies judge the truck they claim to (issue 27, items 4 and 5): the sensitivity study
//! swings every parameter around the studied truck's own value, the calibrated truck's with the
//! calibration; ECMS's chosen numbers come from a study on other cycles than FUDS, which Table 1
//! reports.

use crate::common;

use master::studies::sensitivity::{ends, UNCERTAIN};

#[test]
fn every_swing_is_taken_around_the_studied_trucks_value() {
    let dir = common::fmu_dir();
    let calibration = master::studies::comparison::shipped_calibration()
        .unwrap()
        .overrides();
    let calibrated_scale: f64 = calibration
        .iter()
        .find_map(|o| o.strip_prefix("engine.fuel_map_scale="))
        .unwrap()
        .parse()
        .unwrap();
    for u in UNCERTAIN {
        let (value, low, high) = ends(u, &[], &dir).unwrap();
        assert!(
            low < value && value < high,
            "{}: {low} {value} {high}",
            u.name
        );
        let (at, lo, hi) = ends(u, &calibration, &dir).unwrap();
        if u.name == "engine.fuel_map_scale" {
            assert_eq!(at, calibrated_scale);
            assert!(
                lo < at && at < hi && hi < 1.0,
                "around 0.81, not 1: {lo} {hi}"
            );
            assert!((hi / at - 1.1).abs() < 1e-12 && (lo / at - 0.9).abs() < 1e-12);
        } else {
            assert_eq!((at, lo, hi), (value, low, high), "{}", u.name);
        }
    }
}

#[test]
fn ecms_is_tuned_on_other_cycles_than_the_one_table_1_reports() {
    let file =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/studies/ecms_tuning.toml");
    let study = master::studies::sweep::Study::read(&file).unwrap();
    assert!(
        !study.cycles.iter().any(|c| c == "udds" || c == "fuds"),
        "FUDS is held out: {:?}",
        study.cycles
    );
    let chosen = fmu_controller::ecms::EcmsParams::default();
    for (name, value) in [
        ("controller.ecms_start_penalty", chosen.start_penalty),
        ("controller.ecms_kp", chosen.kp),
        ("controller.ecms_ki", chosen.ki),
    ] {
        let levels = match &study.design.factors[name] {
            master::studies::sweep::study::Factor::Levels(l) => l.clone(),
            other => panic!("{name}: {other:?}"),
        };
        assert!(
            levels.contains(&value),
            "the default {name} = {value} is one of the study's designs ({levels:?})"
        );
    }
}
