//! Parameters that follow others when a truck is assembled.
//!
//! Two kinds. The plant's own rules: `vehicle.total_mass` (not a variable of any FMU) sets the
//! vehicle's sprung mass; the sprung mass follows a resized pack or motor; the engine's inertia
//! follows its cylinders. And the controller's copies of plant parameters
//! ([`fmu_controller::PLANT_COPIES`]): each is set to the plant's value, whatever set that value
//! (the truck itself, `--set`, a parameter file, a sensitivity end, a sweep design), so the
//! controller computes with the truck it drives. The FMUs stay independent units; this is the
//! truck application's wiring of their parameters, as a tool that assembles a system from
//! components would do it, and the packed `.ssp` carries the result.
//!
//! A parameter a rule would set is left as given when it is set itself; a copy set by hand to
//! another value than the plant's is kept, and named in a warning (a controller that believes
//! another truck is a study one may want, never an accident one should not hear of).

use cosim::ssp::{ParameterValue, Ssd};
use fmi_export::variables::Access;
use fmi_export::{Catalog, Family};
use fmu_controller::{ControllerFmu, PLANT_COPIES};
use fmu_vehicle::VehicleParams;

/// The alias for the truck's total mass [kg].
pub const TOTAL_MASS: &str = "vehicle.total_mass";

/// Mass of the 49 kW motor with its inverter [kg] (data/motor_pm49.json: 45 + 15 kg); a scaled
/// motor's mass is taken in proportion to its torque (docs/assumptions.md).
pub const MOTOR_MASS: f64 = 60.0;

/// The plant's own rules, as `hevesim params` states them: (parameter, what it follows).
pub const RULES: &[(&str, &str)] = &[
    (
        TOTAL_MASS,
        "sets vehicle.sprung_mass to the total less the two unsprung masses (the payload rides on the springs; wheels and axles keep their mass)",
    ),
    (
        "vehicle.sprung_mass",
        "follows the hybrid's pack and motor: the pack's battery.module_count × battery.module_mass in place of the paper's 25 × 11 kg, + 60 kg × (motor.scale − 1); another battery unit's reported mass in place of the paper pack's 275 kg; unless it or vehicle.total_mass is set",
    ),
    (
        "engine.inertia",
        "follows engine.cylinders: the V8's crank and flywheel × cylinders / 8, plus the converter pump's",
    ),
];

/// What `name` (`component.parameter`) follows, if anything: a plant rule, or the plant
/// parameter a controller copy copies.
pub fn rule(name: &str) -> Option<String> {
    if let Some((_, why)) = RULES.iter().find(|(n, _)| *n == name) {
        return Some((*why).to_owned());
    }
    let copy = name.strip_prefix("controller.")?;
    PLANT_COPIES
        .iter()
        .find(|c| c.name == copy)
        .map(|c| format!("copies {}.{}", c.component, c.parameter))
}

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

/// `overrides` with `vehicle.total_mass` replaced by the sprung mass it implies, and the
/// sprung mass following a resized pack or motor (the paper's 7258 kg holds 25 modules and the
/// 49 kW motor) unless it is set.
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
    let sized = ["battery.module_count", "battery.module_mass", "motor.scale"];
    if total_mass.is_none()
        && set(&out, "vehicle.sprung_mass").is_none()
        && sized.iter().any(|k| set(&out, k).is_some())
    {
        let paper = fmu_battery::BatteryParams::default();
        let paper_modules = f64::from(paper.modules);
        let modules = real(&out, "battery.module_count", paper_modules)?;
        let scale = real(&out, "motor.scale", 1.0)?;
        let module_mass = real(&out, "battery.module_mass", paper.module_mass)?;
        let added =
            modules * module_mass - paper_modules * paper.module_mass + (scale - 1.0) * MOTOR_MASS;
        out.push(format!("vehicle.sprung_mass={:?}", v.sprung_mass + added));
    }
    Ok(out)
}

/// The sprung mass of the paper's truck with a pack of `pack_mass` [kg] in place of its 25 PB25
/// modules and the motor at `motor_scale` [kg]: how the truck's mass follows a battery unit
/// that is not the built-in one (it reports its `mass`).
pub fn sprung_mass_with_pack(pack_mass: f64, motor_scale: f64) -> f64 {
    let paper = fmu_battery::BatteryParams::default();
    VehicleParams::default().sprung_mass - f64::from(paper.modules) * paper.module_mass
        + pack_mass
        + (motor_scale - 1.0) * MOTOR_MASS
}

/// Whether `overrides` set the truck's mass by hand (then no rule moves it).
pub fn mass_set(overrides: &[String]) -> bool {
    set(overrides, TOTAL_MASS).is_some() || set(overrides, "vehicle.sprung_mass").is_some()
}

/// The value the last of `overrides` gives `key`.
fn set(overrides: &[String], key: &str) -> Option<String> {
    overrides
        .iter()
        .rev()
        .find_map(|o| o.split_once('=').filter(|(k, _)| *k == key))
        .map(|(_, v)| v.to_owned())
}

/// Applies the rules that run on the assembled truck, whose parameters are the truck's own
/// settings and the `overrides` (already set in `ssd`): the engine's inertia follows its
/// cylinders, and every controller copy follows its plant parameter. The warnings name every
/// copy that was set by hand to another value than the plant's.
pub fn link(ssd: &mut Ssd, overrides: &[String]) -> Result<Vec<String>, String> {
    let by_hand = |key: &str| set(overrides, key).is_some();
    let value = |ssd: &Ssd, component: &str, parameter: &str| {
        ssd.components
            .iter()
            .find(|c| c.name == component)
            .and_then(|c| c.parameters.iter().rev().find(|(n, _)| n == parameter))
            .map(|(_, v)| v.clone())
    };
    if let Some(cylinders) = value(ssd, "engine", "cylinders") {
        if !by_hand("engine.inertia") {
            if let ParameterValue::Integer(n) = cylinders {
                let n = u32::try_from(n).map_err(|_| format!("engine.cylinders={n}"))?;
                let inertia = fmu_engine::EngineParams::with_cylinders(n).inertia;
                put(ssd, "engine", "inertia", ParameterValue::Real(inertia));
            }
        }
    }
    let catalog = Catalog::<ControllerFmu>::get()?;
    let mut warnings = Vec::new();
    for copy in PLANT_COPIES {
        if !ssd.components.iter().any(|c| c.name == copy.component) {
            continue;
        }
        let declared = catalog
            .variables
            .iter()
            .find(|v| v.name == copy.name)
            .ok_or_else(|| format!("the controller declares no copy \"{}\"", copy.name))?;
        let plant = value(ssd, copy.component, copy.parameter)
            .and_then(|v| canonical(&v, declared.family()));
        let own = format!("controller.{}", copy.name);
        if by_hand(&own) {
            let given =
                value(ssd, "controller", copy.name).and_then(|v| canonical(&v, declared.family()));
            let plant = plant.clone().or_else(|| start(&declared.access));
            if given != plant {
                warnings.push(format!(
                    "{own} is set to {} but {}.{} is {}: the controller computes with another truck than the one it drives",
                    shown(given.as_ref()),
                    copy.component,
                    copy.parameter,
                    shown(plant.as_ref())
                ));
            }
        } else if let Some(plant) = plant {
            put(ssd, "controller", copy.name, plant);
        }
    }
    Ok(warnings)
}

/// Sets `component.parameter` in `ssd`, replacing any value it had.
fn put(ssd: &mut Ssd, component: &str, parameter: &str, value: ParameterValue) {
    if let Some(c) = ssd.components.iter_mut().find(|c| c.name == component) {
        c.parameters.retain(|(n, _)| n != parameter);
        c.parameters.push((parameter.to_owned(), value));
    }
}

/// `value` as a variable of `family` takes it (an integer for a Real is its number), or
/// `None` if it cannot: the plant's own binding then names the error in the plant's words.
fn canonical(value: &ParameterValue, family: Family) -> Option<ParameterValue> {
    use ParameterValue::*;
    match (family, value) {
        (Family::Real, Real(x)) => Some(Real(*x)),
        (Family::Real, Integer(x)) => Some(Real(f64::from(*x))),
        (Family::Integer, Integer(x)) => Some(Integer(*x)),
        (Family::Boolean, Boolean(x)) => Some(Boolean(*x)),
        (Family::String, String(x)) => Some(String(x.clone())),
        (Family::String, Integer(x)) => Some(String(x.to_string())),
        (Family::String, Real(x)) => Some(String(x.to_string())),
        _ => None,
    }
}

/// A declared start value as a parameter value.
fn start<M>(access: &Access<M>) -> Option<ParameterValue> {
    match access {
        Access::Real { start, .. } => start.map(ParameterValue::Real),
        Access::Integer { start, .. } => start.map(ParameterValue::Integer),
        Access::Boolean { start, .. } => start.map(ParameterValue::Boolean),
        Access::String { start, .. } => start.map(|s| ParameterValue::String(s.to_owned())),
    }
}

/// A value as a person reads it.
fn shown(value: Option<&ParameterValue>) -> String {
    match value {
        Some(ParameterValue::Real(x)) => crate::units::number(*x),
        Some(ParameterValue::Integer(x)) => x.to_string(),
        Some(ParameterValue::Boolean(x)) => x.to_string(),
        Some(ParameterValue::String(x) | ParameterValue::Enumeration(x)) => format!("\"{x}\""),
        None => "not a value it takes".into(),
    }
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
        let out = expand(&["controller.p_ch=3000".into()]).unwrap();
        assert_eq!(out, ["controller.p_ch=3000"]);
    }

    #[test]
    fn the_total_mass_goes_to_the_springs() {
        let v = VehicleParams::default();
        let out = expand(&["vehicle.total_mass=9000".into()]).unwrap();
        let sprung = value(&out, "vehicle.sprung_mass").unwrap();
        assert!((sprung + v.unsprung_mass_rear + v.unsprung_mass_front - 9000.0).abs() < 1e-9);
        assert!(
            value(&out, TOTAL_MASS).is_none(),
            "the alias is not an FMU variable"
        );
        assert!(expand(&["vehicle.total_mass=500".into()]).is_err());
        assert!(expand(&["vehicle.total_mass=heavy".into()])
            .unwrap_err()
            .contains("not a number"));
    }

    #[test]
    fn a_resized_pack_or_motor_moves_the_mass() {
        let v = VehicleParams::default();
        let out = expand(&["battery.module_count=35".into(), "motor.scale=1.5".into()]).unwrap();
        let sprung = value(&out, "vehicle.sprung_mass").unwrap();
        let module = fmu_battery::BatteryParams::default().module_mass;
        assert!((sprung - v.sprung_mass - 10.0 * module - 0.5 * MOTOR_MASS).abs() < 1e-9);
        // Heavier modules weigh in too, with or without a new count.
        let out = expand(&["battery.module_mass=13".into()]).unwrap();
        let sprung = value(&out, "vehicle.sprung_mass").unwrap();
        assert!((sprung - v.sprung_mass - 25.0 * (13.0 - module)).abs() < 1e-9);
        let out = expand(&[
            "battery.module_count=30".into(),
            "battery.module_mass=13".into(),
        ])
        .unwrap();
        let sprung = value(&out, "vehicle.sprung_mass").unwrap();
        assert!((sprung - v.sprung_mass - (30.0 * 13.0 - 25.0 * module)).abs() < 1e-9);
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
    fn every_copy_names_what_it_copies() {
        for c in PLANT_COPIES {
            let why = rule(&format!("controller.{}", c.name)).unwrap();
            assert_eq!(why, format!("copies {}.{}", c.component, c.parameter));
        }
        assert!(rule("controller.p_ch").is_none());
        assert!(rule("engine.inertia").unwrap().contains("cylinders"));
    }
}
