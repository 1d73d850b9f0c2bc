//! Parameters that follow others when a truck is assembled: the controller's copies of plant
//! numbers (the mass its driver expects, the motor and engine power its rules budget with, the
//! gear ratios its shift schedule reads speeds with), and `vehicle.total_mass`, which is not a
//! variable of any FMU but a rule for the vehicle's three masses.
//!
//! A copy follows its plant number only when that number is set (by `--set` or a parameter
//! file) and the copy is not: set both, and both are taken as given. The FMUs stay independent
//! units; this is the truck application's wiring of their parameters, as a tool that assembles
//! a system from components would do it.

use fmu_controller::{ControllerParams, Thresholds};
use fmu_vehicle::VehicleParams;

/// The alias for the truck's total mass [kg].
pub const TOTAL_MASS: &str = "vehicle.total_mass";

/// Mass of one PB25 module [kg] (ADVISOR ESS_PB25, data/battery_modules.json).
pub const MODULE_MASS: f64 = 11.0;

/// Mass of the 49 kW motor with its inverter [kg] (data/motor_pm49.json: 45 + 15 kg); a scaled
/// motor's mass is taken in proportion to its torque (docs/assumptions.md).
pub const MOTOR_MASS: f64 = 60.0;

/// What `hevesim params` says about each linked parameter: (parameter, what it follows).
pub const RULES: &[(&str, &str)] = &[
    (
        TOTAL_MASS,
        "sets vehicle.sprung_mass to the total less the two unsprung masses (the payload rides on the springs; wheels and axles keep their mass)",
    ),
    (
        "vehicle.sprung_mass",
        "follows the hybrid's pack and motor: + 11 kg per module beyond the paper's 25 and + 60 kg × (motor.scale − 1), unless it or vehicle.total_mass is set",
    ),
    (
        "controller.driver_mass",
        "follows the vehicle: sprung + unsprung masses + wheel_inertia / wheel_radius²",
    ),
    (
        "controller.p_m_max",
        "follows motor.scale: 49 kW × scale",
    ),
    (
        "controller.p_m_min",
        "follows motor.scale: −45 kW × scale",
    ),
    (
        "controller.ecms_motor_scale",
        "follows motor.scale",
    ),
    (
        "controller.ecms_engine_cylinders",
        "follows engine.cylinders",
    ),
    (
        "controller.p_e_max",
        "follows engine.cylinders: 157 hp × cylinders / 6 (the V6's rating per cylinder)",
    ),
    (
        "controller.engine_rated_power",
        "follows engine.cylinders: 210 hp × cylinders / 8 (the V8's rating per cylinder)",
    ),
    (
        "controller.ratio_set",
        "follows driveline.ratio_set",
    ),
];

/// An unknown parameter's error with the truck's own names for what it may have meant: a
/// "mass" of the vehicle is [`TOTAL_MASS`]; see [`RULES`] for what follows what.
pub fn hint(e: cosim::system::SystemError) -> cosim::system::SystemError {
    match e {
        cosim::system::SystemError::Parameter {
            component,
            parameter,
            why,
        } if component == "vehicle" && parameter.contains("mass") && why.contains("no such") => {
            cosim::system::SystemError::Parameter {
                why: format!("{why} Or the truck's total: {TOTAL_MASS} (`hevesim params vehicle`)"),
                component,
                parameter,
            }
        }
        other => other,
    }
}

/// `overrides` with `vehicle.total_mass` replaced by the sprung mass it implies, the sprung mass
/// following a resized pack or motor (the paper's 7258 kg holds 25 modules and the 49 kW
/// motor), and every controller copy of a set plant number appended, unless the copy is set
/// too.
pub fn expand(overrides: &[String]) -> Result<Vec<String>, String> {
    let mut out: Vec<String> = Vec::with_capacity(overrides.len());
    let mut total_mass = None;
    for o in overrides {
        let (key, value) = o
            .split_once('=')
            .ok_or_else(|| format!("\"{o}\" is not component.parameter=value"))?;
        if key == TOTAL_MASS {
            total_mass = Some(number(key, value)?);
        } else {
            out.push(o.clone());
        }
    }
    let set = |out: &[String], key: &str| -> Option<String> {
        out.iter()
            .rev()
            .find_map(|o| o.split_once('=').filter(|(k, _)| *k == key))
            .map(|(_, v)| v.to_owned())
    };
    let real = |out: &[String], key: &str, default: f64| -> Result<f64, String> {
        set(out, key).map_or(Ok(default), |v| number(key, &v))
    };
    let v = VehicleParams::default();
    if let Some(total) = total_mass {
        let unsprung = real(&out, "vehicle.unsprung_mass_rear", v.unsprung_mass_rear)?
            + real(&out, "vehicle.unsprung_mass_front", v.unsprung_mass_front)?;
        if total <= unsprung {
            return Err(format!(
                "{TOTAL_MASS}={total}: the truck's unsprung masses alone are {unsprung} kg"
            ));
        }
        out.retain(|o| !o.starts_with("vehicle.sprung_mass="));
        out.push(format!("vehicle.sprung_mass={:?}", total - unsprung));
    }
    let sized = ["battery.module_count", "motor.scale"];
    if total_mass.is_none()
        && set(&out, "vehicle.sprung_mass").is_none()
        && sized.iter().any(|k| set(&out, k).is_some())
    {
        let paper_modules = f64::from(fmu_battery::BatteryParams::default().modules);
        let modules = real(&out, "battery.module_count", paper_modules)?;
        let scale = real(&out, "motor.scale", 1.0)?;
        let added = (modules - paper_modules) * MODULE_MASS + (scale - 1.0) * MOTOR_MASS;
        out.push(format!("vehicle.sprung_mass={:?}", v.sprung_mass + added));
    }
    let mut derived = Vec::new();
    let follows = |out: &[String], sources: &[&str], copy: &str| {
        sources.iter().any(|s| set(out, s).is_some()) && set(out, copy).is_none()
    };
    let vehicle_keys = [
        "vehicle.sprung_mass",
        "vehicle.unsprung_mass_rear",
        "vehicle.unsprung_mass_front",
        "vehicle.wheel_inertia",
        "vehicle.wheel_radius",
    ];
    if follows(&out, &vehicle_keys, "controller.driver_mass") {
        let mass = real(&out, "vehicle.sprung_mass", v.sprung_mass)?
            + real(&out, "vehicle.unsprung_mass_rear", v.unsprung_mass_rear)?
            + real(&out, "vehicle.unsprung_mass_front", v.unsprung_mass_front)?;
        let r = real(&out, "vehicle.wheel_radius", v.wheel_radius)?;
        let j = real(&out, "vehicle.wheel_inertia", v.wheel_inertia)?;
        derived.push(format!("controller.driver_mass={:?}", mass + j / (r * r)));
    }
    let t = Thresholds::default();
    if let Some(scale) = set(&out, "motor.scale") {
        let scale = number("motor.scale", &scale)?;
        for (copy, base) in [
            ("controller.p_m_max", t.p_m_max),
            ("controller.p_m_min", t.p_m_min),
        ] {
            if set(&out, copy).is_none() {
                derived.push(format!("{copy}={:?}", base * scale));
            }
        }
    }
    if let Some(cylinders) = set(&out, "engine.cylinders") {
        let cylinders = number("engine.cylinders", &cylinders)?;
        let rated = ControllerParams::default().engine_rated_power;
        for (copy, value) in [
            ("controller.p_e_max", t.p_e_max * cylinders / 6.0),
            ("controller.engine_rated_power", rated * cylinders / 8.0),
        ] {
            if set(&out, copy).is_none() {
                derived.push(format!("{copy}={value:?}"));
            }
        }
    }
    for (plant, copy) in [
        ("motor.scale", "controller.ecms_motor_scale"),
        ("engine.cylinders", "controller.ecms_engine_cylinders"),
    ] {
        if follows(&out, &[plant], copy) {
            derived.push(format!("{copy}={}", set(&out, plant).unwrap_or_default()));
        }
    }
    if follows(&out, &["driveline.ratio_set"], "controller.ratio_set") {
        let ratio_set = set(&out, "driveline.ratio_set").unwrap_or_default();
        derived.push(format!("controller.ratio_set={ratio_set}"));
    }
    out.extend(derived);
    Ok(out)
}

fn number(key: &str, value: &str) -> Result<f64, String> {
    value
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("{key}={value}: \"{value}\" is not a number"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value(out: &[String], key: &str) -> Option<f64> {
        out.iter()
            .find_map(|o| o.split_once('=').filter(|(k, _)| *k == key))
            .map(|(_, v)| v.parse().unwrap())
    }

    #[test]
    fn nothing_set_nothing_derived() {
        assert!(expand(&[]).unwrap().is_empty());
        let out = expand(&["controller.p_m_max=30000".into()]).unwrap();
        assert_eq!(out, ["controller.p_m_max=30000"]);
    }

    #[test]
    fn the_total_mass_goes_to_the_springs_and_the_driver_follows() {
        let v = VehicleParams::default();
        let out = expand(&["vehicle.total_mass=9000".into()]).unwrap();
        let sprung = value(&out, "vehicle.sprung_mass").unwrap();
        assert!((sprung + v.unsprung_mass_rear + v.unsprung_mass_front - 9000.0).abs() < 1e-9);
        let driver = value(&out, "controller.driver_mass").unwrap();
        let rotating = v.wheel_inertia / (v.wheel_radius * v.wheel_radius);
        assert!((driver - 9000.0 - rotating).abs() < 1e-9, "{driver}");
        assert!(
            value(&out, TOTAL_MASS).is_none(),
            "the alias is not an FMU variable"
        );
        // Set by hand, the driver's mass is kept.
        let out = expand(&[
            "vehicle.total_mass=9000".into(),
            "controller.driver_mass=8000".into(),
        ])
        .unwrap();
        assert_eq!(value(&out, "controller.driver_mass"), Some(8000.0));
        assert!(expand(&["vehicle.total_mass=500".into()]).is_err());
        assert!(expand(&["vehicle.total_mass=heavy".into()])
            .unwrap_err()
            .contains("not a number"));
    }

    #[test]
    fn a_resized_pack_or_motor_moves_the_mass_and_the_driver_follows() {
        let v = VehicleParams::default();
        let out = expand(&["battery.module_count=35".into(), "motor.scale=1.5".into()]).unwrap();
        let sprung = value(&out, "vehicle.sprung_mass").unwrap();
        assert!((sprung - v.sprung_mass - 10.0 * MODULE_MASS - 0.5 * MOTOR_MASS).abs() < 1e-9);
        let driver = value(&out, "controller.driver_mass").unwrap();
        assert!(
            (driver - v.mass() - 140.0 - v.wheel_inertia / v.wheel_radius.powi(2)).abs() < 1e-9
        );
        // The paper's sizes weigh what the paper's truck weighs.
        let out = expand(&["battery.module_count=25".into(), "motor.scale=1".into()]).unwrap();
        assert_eq!(value(&out, "vehicle.sprung_mass"), Some(v.sprung_mass));
        // A mass given by hand wins.
        let out = expand(&[
            "battery.module_count=35".into(),
            "vehicle.total_mass=9000".into(),
        ])
        .unwrap();
        let sprung = value(&out, "vehicle.sprung_mass").unwrap();
        assert!((sprung + v.unsprung_mass_rear + v.unsprung_mass_front - 9000.0).abs() < 1e-9);
        assert_eq!(
            out.iter()
                .filter(|o| o.starts_with("vehicle.sprung_mass="))
                .count(),
            1
        );
    }

    #[test]
    fn power_limits_follow_motor_size_and_cylinders() {
        let out = expand(&["motor.scale=2".into(), "engine.cylinders=4".into()]).unwrap();
        assert_eq!(value(&out, "controller.p_m_max"), Some(98_000.0));
        assert_eq!(value(&out, "controller.p_m_min"), Some(-90_000.0));
        let p_e_max = value(&out, "controller.p_e_max").unwrap();
        assert!((p_e_max - Thresholds::default().p_e_max * 4.0 / 6.0).abs() < 1e-6);
        assert_eq!(value(&out, "controller.ecms_motor_scale"), Some(2.0));
        assert_eq!(value(&out, "controller.ecms_engine_cylinders"), Some(4.0));
        let out = expand(&["driveline.ratio_set=1".into()]).unwrap();
        assert_eq!(value(&out, "controller.ratio_set"), Some(1.0));
    }
}
