//! The paper's two trucks as six-FMU systems (an SSD whose sources are `<name>.fmu` in the FMU
//! folder), assembled with overrides and the linked parameters.
//!
//! Conventional: 7.3 L V8, conventional ratios, no motor or battery. Hybrid: the V8 with 6 of 8
//! cylinders (5.475 L), hybrid ratios, the 49 kW motor and the lead-acid pack. Both share the
//! vehicle, the driver and the shift schedule (paper).

use super::trucks::{Strategy, Truck};
use cosim::ssp::{ComponentDef, ConnectionDef, ParameterValue, Ssd};
use std::path::Path;

/// The overrides of `overrides` meant for `truck`: a parameter set meant for both trucks (a
/// calibration, a sensitivity point) names the hybrid's motor and battery, which the
/// conventional truck leaves alone. Only the other truck's components are dropped, by name: any
/// other name stays, so the run refuses it with its did-you-mean as it refuses `--set`.
pub fn applicable(overrides: &[String], truck: Truck) -> Vec<String> {
    let names = |t: Truck| -> Vec<String> {
        system(t, t.paper_strategy(), "udds", 0.6)
            .components
            .into_iter()
            .map(|c| c.name)
            .collect()
    };
    let other_truck = match truck {
        Truck::Hybrid => Truck::Conventional,
        Truck::Conventional => Truck::Hybrid,
    };
    let (own, other) = (names(truck), names(other_truck));
    overrides
        .iter()
        .filter(|o| {
            let component = o.split_once('.').map_or(o.as_str(), |(c, _)| c);
            let others_only =
                other.iter().any(|c| c == component) && !own.iter().any(|c| c == component);
            !others_only
        })
        .cloned()
        .collect()
}

/// The truck as an SSD whose FMU sources are `<name>.fmu` in the FMU folder.
pub fn system(truck: Truck, strategy: Strategy, cycle: &str, soc_initial: f64) -> Ssd {
    use ParameterValue::*;
    let hybrid = truck == Truck::Hybrid;
    let ratio_set = Integer(if hybrid { 2 } else { 1 });
    // The controller's copies of these follow them (crate::truck::linked); so does the engine's inertia.
    let c = |name: &str, parameters: Vec<(&str, ParameterValue)>| ComponentDef {
        name: name.into(),
        source: format!("{name}.fmu"),
        parameters: parameters
            .into_iter()
            .map(|(k, v)| (k.to_owned(), v))
            .collect(),
    };
    let mut components = vec![
        c(
            "controller",
            vec![
                ("strategy", Integer(strategy.controller() as i32)),
                ("cycle", String(cycle.into())),
            ],
        ),
        c(
            "engine",
            if hybrid {
                vec![("cylinders", Integer(6))]
            } else {
                vec![]
            },
        ),
    ];
    if hybrid {
        components.push(c("motor", vec![]));
    }
    components.push(c(
        "driveline",
        if hybrid {
            vec![("ratio_set", ratio_set)]
        } else {
            vec![("motor_inertia", Real(0.0))]
        },
    ));
    components.push(c("vehicle", vec![]));
    if hybrid {
        components.push(c("battery", vec![("soc_initial", Real(soc_initial))]));
    }
    let wire = |from: &str, out: &str, to: &str, input: &str| ConnectionDef {
        start_element: from.into(),
        start_connector: out.into(),
        end_element: to.into(),
        end_connector: input.into(),
    };
    let mut connections = vec![
        wire(
            "controller",
            "engine_torque_demand",
            "engine",
            "torque_demand",
        ),
        wire("controller", "engine_on", "engine", "engine_on"),
        wire("controller", "gear_command", "driveline", "gear_command"),
        wire("controller", "brake_torque", "vehicle", "brake_torque"),
        wire("engine", "speed", "driveline", "engine_speed"),
        wire("engine", "speed", "controller", "engine_speed"),
        wire("engine", "max_torque", "controller", "engine_max_torque"),
        wire(
            "engine",
            "closed_throttle_torque",
            "controller",
            "engine_closed_throttle_torque",
        ),
        wire("driveline", "pump_torque", "engine", "load_torque"),
        wire(
            "driveline",
            "pump_torque_slope",
            "engine",
            "load_torque_slope",
        ),
        wire("driveline", "axle_torque", "vehicle", "axle_torque"),
        wire("driveline", "output_speed", "controller", "output_speed"),
        wire("driveline", "gear", "controller", "gear"),
        wire("vehicle", "wheel_speed", "driveline", "wheel_speed"),
        wire("vehicle", "speed", "controller", "vehicle_speed"),
        wire("vehicle", "distance", "controller", "vehicle_distance"),
        wire("controller", "road_grade", "vehicle", "grade"),
    ];
    if hybrid {
        connections.extend([
            wire(
                "controller",
                "motor_torque_request",
                "motor",
                "torque_request",
            ),
            wire("driveline", "motor_speed", "motor", "speed"),
            wire("driveline", "motor_speed", "controller", "motor_speed"),
            wire("motor", "torque", "driveline", "motor_torque"),
            wire("motor", "current", "battery", "current"),
            wire("motor", "max_torque", "controller", "motor_max_torque"),
            wire("motor", "min_torque", "controller", "motor_min_torque"),
            wire("battery", "terminal_voltage", "motor", "bus_voltage"),
            wire(
                "battery",
                "max_discharge_power",
                "motor",
                "max_discharge_power",
            ),
            wire("battery", "max_charge_power", "motor", "max_charge_power"),
            wire("battery", "soc", "controller", "soc"),
        ]);
    }
    let name = format!("hevesim_{}", if hybrid { "hybrid" } else { "conventional" });
    Ssd {
        name,
        system: "truck".into(),
        components,
        connections,
        default_experiment: None,
        default_step: None,
    }
}

/// [`system`] with `component.parameter=value` overrides applied and the linked parameters
/// ([`crate::truck::linked`]) following the truck's settings and the overrides; with the warnings of
/// the linking (a controller copy set by hand to another value than the plant's).
pub fn assemble(
    truck: Truck,
    strategy: Strategy,
    cycle: &str,
    soc_initial: f64,
    overrides: &[String],
) -> Result<(Ssd, Vec<String>), String> {
    if truck == Truck::Conventional && strategy != Strategy::Conventional {
        return Err(format!(
            "the conventional truck has no motor or battery to manage: strategy {} needs the hybrid truck",
            strategy.name()
        ));
    }
    let mut ssd = system(truck, strategy, cycle, soc_initial);
    let overrides = crate::truck::linked::expand(overrides)?;
    ssd.set_parameters(&overrides)?;
    let warnings = crate::truck::linked::link(&mut ssd, &overrides)?;
    Ok((ssd, warnings))
}

/// The value of the Real parameter `name` (`component.parameter`) in `truck` assembled with
/// `overrides`: its binding there (the truck's own setting, an override, or what it follows),
/// else its FMU's start value in `fmu_dir`.
pub fn real_value(
    name: &str,
    truck: Truck,
    overrides: &[String],
    fmu_dir: &Path,
) -> Result<f64, String> {
    let (component, parameter) = name
        .split_once('.')
        .ok_or_else(|| format!("\"{name}\" is not component.parameter"))?;
    let (ssd, _) = assemble(truck, truck.paper_strategy(), "udds", 0.6, overrides)?;
    let def = ssd
        .components
        .iter()
        .find(|c| c.name == component)
        .ok_or_else(|| {
            format!(
                "the {} truck has no component \"{component}\"",
                truck.name()
            )
        })?;
    match def.parameters.iter().rev().find(|(n, _)| n == parameter) {
        Some((_, ParameterValue::Real(x))) => return Ok(*x),
        Some((_, ParameterValue::Integer(x))) => return Ok(f64::from(*x)),
        Some((_, other)) => return Err(format!("{name} is {}, not a number", other.describe())),
        None => {}
    }
    let md =
        cosim::importer::read_description(&fmu_dir.join(&def.source)).map_err(|e| e.to_string())?;
    md.model_variables
        .variables
        .iter()
        .find(|v| v.name == parameter)
        .ok_or_else(|| format!("{component} has no parameter \"{parameter}\""))?
        .real
        .as_ref()
        .and_then(|r| r.start)
        .ok_or_else(|| format!("{name} is not a Real parameter with a start value"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_other_trucks_components_are_dropped_and_a_typo_stays_to_be_refused() {
        let set = |s: &[&str]| s.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let all = set(&[
            "engin.fuel_map_scale=0.5",
            "motor.efficiency_scale=0.9",
            "battery.capacity_scale=1.1",
            "engine.fuel_map_scale=0.98",
        ]);
        assert_eq!(
            applicable(&all, Truck::Conventional),
            set(&["engin.fuel_map_scale=0.5", "engine.fuel_map_scale=0.98"])
        );
        assert_eq!(applicable(&all, Truck::Hybrid), all);
    }
}
