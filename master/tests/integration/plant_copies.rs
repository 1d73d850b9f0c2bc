//! Every number the controller knows of the plant is the plant's (issue 27, item 1): each copy
//! of a plant parameter in the controller's model description, and each number its code
//! computes from them, equals what the plant's own models have, for both trucks, a changed
//! plant parameter of every copy, the shipped calibration, every sensitivity end and every
//! design of the sizing study.

use crate::common;

use cosim::ssp::{ComponentDef, Ssd};
use fmi_export::variables::Access;
use fmi_export::{Catalog, FmuModel};
use fmu_controller::{ControllerFmu, ControllerParams, DriverParams, PlantModel, PLANT_COPIES};
use master::run::in_process::initialized_model;
use master::studies::sensitivity::{self, UNCERTAIN};
use master::truck::{self, Truck};
use std::path::Path;

/// The controller parameters that are its own, not copies of the plant's, each with why.
const OWN: &[(&str, &str)] = &[
    ("strategy", "which power manager"),
    ("driver", "who drives"),
    ("cycle", "the drive cycle"),
    ("end_at_cycle_end", "how the run ends"),
    ("dp_policy_file", "the DP's plan"),
    ("dp_soc_gain", "the replay's tracking gain"),
    ("dp_open_loop", "the replay fed open loop"),
    ("dp_plan_band", "how far the replay follows its plan"),
    ("dp_command", "a supervisor's decision"),
    ("ecms_s0", "ECMS's equivalence factor"),
    ("ecms_kp", "ECMS's adaptation"),
    ("ecms_ki", "ECMS's adaptation"),
    ("ecms_soc_target", "ECMS's SOC target"),
    ("ecms_start_penalty", "ECMS's price of a start"),
    ("ecms_charge_efficiency", "ECMS's price of charging"),
    ("learned_p_on", "the learned rules' fit"),
    ("learned_p_on_soc", "the learned rules' fit"),
    ("learned_v_on", "the learned rules' fit"),
    ("learned_gain", "the learned rules' fit"),
    ("learned_offset", "the learned rules' fit"),
    ("learned_soc_gain", "the learned rules' fit"),
    (
        "p_e_on",
        "the rules' engine-on line, chosen on the V6's map",
    ),
    (
        "p_m_a",
        "the rules' motor-assist line, chosen on the V6's map",
    ),
    ("p_ch", "the rules' recharge power"),
    ("soc_min", "the rules' SOC window"),
    ("soc_max", "the rules' SOC window"),
    ("engine_min_on_time", "a drivability rule"),
    ("driver_kp", "the driver's gain"),
    ("driver_ki", "the driver's gain"),
    ("driver_preview", "the driver's look-ahead"),
    (
        "driver_driveline_efficiency",
        "the driver's estimate of what reaches the wheels",
    ),
    ("driver_max_brake_deceleration", "the brake pedal's gain"),
    ("upshift_full_load_speed", "the shift schedule"),
    ("shift_min_interval", "the shift schedule"),
];

#[test]
fn every_controller_parameter_is_a_copy_of_the_plants_or_its_own() {
    let catalog = Catalog::<ControllerFmu>::get().unwrap();
    for v in catalog
        .variables
        .iter()
        .filter(|v| v.causality == model_description::Causality::Parameter)
    {
        let copy = PLANT_COPIES.iter().any(|c| c.name == v.name);
        let own = OWN.iter().any(|(n, _)| *n == v.name);
        assert!(
            copy != own,
            "controller.{} must be either a copy of a plant parameter or the controller's own",
            v.name
        );
    }
    // The controller's own settings hold nothing of the plant: every field named here.
    let ControllerParams {
        strategy: _,
        thresholds: _,
        engine_min_on_time: _,
        min_conversion_speed: _,
        external_driver: _,
        dp_policy: _,
        dp_soc_gain: _,
        dp_open_loop: _,
        dp_plan_band: _,
        ecms: _,
        learned: _,
    } = ControllerParams::default();
    let DriverParams {
        kp: _,
        ki: _,
        preview: _,
        standstill_brake: _,
        driveline_efficiency: _,
        max_brake_deceleration: _,
    } = DriverParams::default();
}

/// A value of a declared variable of `M`, as text to compare across types.
fn read<M: FmuModel>(model: &M, name: &str) -> String {
    let v = Catalog::<M>::get()
        .unwrap()
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"));
    match &v.access {
        Access::Real { get, .. } => format!("{:?}", get(model)),
        Access::Integer { get, .. } => get(model).to_string(),
        Access::Boolean { get, .. } => get(model).to_string(),
        Access::String { get, .. } => get(model).to_owned(),
    }
}

/// The initialized model of component `name` of `ssd`.
fn model<M: FmuModel>(ssd: &Ssd, name: &str, fmu_dir: &Path) -> M {
    let def: &ComponentDef = ssd.components.iter().find(|c| c.name == name).unwrap();
    initialized_model::<M>(def, fmu_dir).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Asserts that the controller of `truck` with `overrides` knows the plant it drives.
fn check(truck: Truck, overrides: &[String], case: &str, fmu_dir: &Path) {
    let (ssd, warnings) =
        truck::assemble(truck, truck.paper_strategy(), "udds", 0.6, overrides).unwrap();
    assert!(warnings.is_empty(), "{case}: {warnings:?}");
    let controller: ControllerFmu = model(&ssd, "controller", fmu_dir);
    let engine: fmu_engine::EngineFmu = model(&ssd, "engine", fmu_dir);
    let driveline: fmu_driveline::DrivelineFmu = model(&ssd, "driveline", fmu_dir);
    let vehicle: fmu_vehicle::VehicleFmu = model(&ssd, "vehicle", fmu_dir);
    let hybrid = truck == Truck::Hybrid;
    let motor: Option<fmu_motor::MotorFmu> = hybrid.then(|| model(&ssd, "motor", fmu_dir));
    for c in PLANT_COPIES {
        let plant = match c.component {
            "engine" => read(&engine, c.parameter),
            "driveline" => read(&driveline, c.parameter),
            "vehicle" => read(&vehicle, c.parameter),
            "motor" => match &motor {
                Some(m) => read(m, c.parameter),
                None => continue,
            },
            other => panic!("a copy of the unknown component {other}"),
        };
        assert_eq!(
            read(&controller, c.name),
            plant,
            "{case}: controller.{} against {}.{}",
            c.name,
            c.component,
            c.parameter
        );
    }
    // What the controller computes from its copies is what the plant's models have.
    let PlantModel {
        wheel_radius,
        mass,
        effective_mass,
        aero_coefficient,
        rolling_resistance,
        traction_limit,
        idle_speed,
        engine_max_power,
        engine_map_speeds,
        motor_max_power,
        motor_min_power,
        ratios,
        maps,
    } = controller.plant().unwrap().clone();
    let v = vehicle.vehicle().unwrap().params();
    assert_eq!(
        (wheel_radius, mass, effective_mass),
        (v.wheel_radius, v.mass(), v.effective_mass()),
        "{case}"
    );
    assert_eq!(
        (aero_coefficient, rolling_resistance, traction_limit),
        (
            v.aero_coefficient,
            v.rolling_resistance,
            v.static_traction_limit()
        ),
        "{case}"
    );
    let e = engine.engine().unwrap();
    assert_eq!(idle_speed, e.params().governor.idle_speed, "{case}");
    assert_eq!(engine_max_power, e.peak_power(), "{case}");
    assert_eq!(engine_map_speeds, e.map_speeds(), "{case}");
    let d = driveline.driveline().unwrap();
    assert_eq!(ratios, d.params().gearbox.ratios, "{case}");
    let rpm = std::f64::consts::PI / 30.0;
    for n in [800.0, 1200.0, 1700.0, 2300.0, 2650.0] {
        let w = n * rpm;
        assert_eq!(
            maps.engine.max_torque(w),
            e.max_torque(w),
            "{case} at {n} rpm"
        );
        for share in [0.1, 0.5, 0.9] {
            let t = share * e.max_torque(w);
            assert_eq!(
                maps.engine.steady_fuel_rate(w, t),
                e.steady_fuel_rate(w, t),
                "{case}: fuel at {n} rpm, {t} N·m"
            );
        }
        for turbine in [0.0, 0.5 * w, 0.95 * w] {
            assert_eq!(
                maps.converter.torques(w, turbine),
                d.torque_converter().torques(w, turbine),
                "{case}: converter at {n} rpm"
            );
        }
    }
    // The charging pump the engine drives besides the converter, which ECMS prices too.
    assert_eq!(
        maps.charging_pump_torque,
        d.params().charging_pump_torque,
        "{case}: the charging pump"
    );
    if let Some(m) = &motor {
        let m = m.motor().unwrap();
        assert_eq!(
            (motor_min_power, motor_max_power),
            m.peak_powers(),
            "{case}"
        );
        for w in [50.0, 300.0, 700.0] {
            let (lo, hi) = m.envelope(w);
            assert_eq!(maps.motor.envelope(w), (lo, hi), "{case}");
            for t in [lo, 0.5 * lo, 0.5 * hi, hi] {
                assert_eq!(
                    maps.motor.electrical_power(t, w),
                    m.electrical_power(t, w),
                    "{case}: motor at {w} rad/s, {t} N·m"
                );
            }
        }
    }
}

/// `file` of `data` written to `out` with its column `column` times `factor`: a table unlike
/// the default that the plant still takes; its path.
fn scaled_table(data: &Path, out: &Path, file: &str, column: &str, factor: f64) -> String {
    let text = std::fs::read_to_string(data.join(file)).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().unwrap();
    let k = header.split(',').position(|c| c == column).unwrap();
    let mut csv = format!("{header}\n");
    for line in lines {
        let mut cells: Vec<String> = line.split(',').map(str::to_owned).collect();
        let v: f64 = cells[k].parse().unwrap();
        cells[k] = format!("{:?}", v * factor);
        csv.push_str(&cells.join(","));
        csv.push('\n');
    }
    let path = out.join(format!("changed_{file}"));
    std::fs::write(&path, csv).unwrap();
    assert_ne!(
        std::fs::read(&path).unwrap(),
        text.as_bytes(),
        "{file} unchanged"
    );
    path.display().to_string()
}

/// A value of plant parameter `name` unlike its default, that the plant still takes (tables
/// made unlike the default ones in `tmp`).
fn changed(component: &str, parameter: &str, data: &Path, tmp: &Path) -> String {
    let file = |f: &str| data.join(f).display().to_string();
    let scaled = |f: &str, column: &str, factor: f64| scaled_table(data, tmp, f, column, factor);
    match (component, parameter) {
        ("engine", "cylinders") => "7".into(),
        ("engine", "map_cylinders") => "6".into(),
        ("engine", "fuel_map_table") => scaled("engine_7p3L_fuel_map.csv", "fuel_g_s", 1.1),
        ("engine", "torque_curve_table") => {
            scaled("engine_7p3L_max_torque.csv", "max_torque_Nm", 0.9)
        }
        ("engine", "fuel_map_scale") => "0.81".into(),
        ("engine", "idle_speed") => "73.3".into(),
        ("engine", "governed_speed") => "270.0".into(),
        ("engine", "high_idle_speed") => "330.0".into(),
        ("driveline", "ratio_set") => "2".into(),
        ("driveline", "converter_k_scale") => "1.1".into(),
        ("driveline", "charging_pump_torque") => "9.5".into(),
        ("driveline", "converter_drive_table") => file("torque_converter_jdm_auto4.csv"),
        ("driveline", "converter_coast_table") => file("torque_converter_jdm_coast.csv"),
        ("vehicle", "cg_from_front") => "0.55".into(),
        ("vehicle", "friction_coefficient") => "0.5".into(),
        ("motor", "scale") => "1.4".into(),
        ("motor", "max_speed") => "700.0".into(),
        ("motor", "efficiency_table") => {
            scaled("motor_pm49_efficiency_map.csv", "efficiency", 0.97)
        }
        ("motor", "limits_table") => scaled(
            "motor_pm49_torque_limits.csv",
            "max_motoring_torque_Nm",
            0.9,
        ),
        // The vehicle's masses, inertia, radius, drag and rolling resistance: 10 % more.
        ("vehicle", p) => {
            let v =
                truck::real_value(&format!("vehicle.{p}"), Truck::Hybrid, &[], &fmu_dir()).unwrap();
            format!("{:?}", 1.1 * v)
        }
        other => panic!("no changed value for {other:?}: add one"),
    }
}

fn fmu_dir() -> std::path::PathBuf {
    common::fmu_dir()
}

#[test]
fn the_controller_knows_the_truck_it_drives_both_trucks_and_every_changed_plant_parameter() {
    let dir = fmu_dir();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
    let tmp = tempfile::tempdir().unwrap();
    for truck in [Truck::Conventional, Truck::Hybrid] {
        check(truck, &[], &format!("{} truck", truck.name()), &dir);
    }
    for c in PLANT_COPIES {
        let set = format!(
            "{}.{}={}",
            c.component,
            c.parameter,
            changed(c.component, c.parameter, &data, tmp.path())
        );
        for truck in [Truck::Conventional, Truck::Hybrid] {
            if c.component == "motor" && truck == Truck::Conventional {
                continue;
            }
            check(truck, std::slice::from_ref(&set), &set, &dir);
        }
    }
    // The paper's total mass, as the truck application takes it.
    check(
        Truck::Hybrid,
        &["vehicle.total_mass=9000".into()],
        "total mass",
        &dir,
    );
}

#[test]
fn the_controller_knows_the_calibrated_truck_and_every_sensitivity_end() {
    let dir = fmu_dir();
    let calibration = master::studies::comparison::shipped_calibration()
        .unwrap()
        .overrides();
    for base in [Vec::new(), calibration] {
        for truck in [Truck::Conventional, Truck::Hybrid] {
            check(truck, &base, &format!("{base:?}"), &dir);
        }
        for u in UNCERTAIN {
            let (_, low, high) = sensitivity::ends(u, &base, &dir).unwrap();
            for end in [low, high] {
                let mut o = base.clone();
                o.push(format!("{}={end}", u.name));
                for truck in [Truck::Conventional, Truck::Hybrid] {
                    let applicable = truck::applicable(&o, truck);
                    check(truck, &applicable, &format!("{o:?}"), &dir);
                }
            }
        }
    }
}

#[test]
fn the_controller_knows_every_design_of_the_sizing_study() {
    let dir = fmu_dir();
    let study = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/studies/sizing.toml");
    let plan =
        master::studies::sweep::plan(&master::studies::sweep::Study::read(&study).unwrap(), &dir)
            .unwrap();
    for design in &plan.designs {
        let o = plan.settings.overrides(&design.values);
        check(Truck::Hybrid, &o, &format!("{o:?}"), &dir);
    }
}

#[test]
fn a_copy_set_by_hand_to_another_truck_is_kept_and_named() {
    let (ssd, warnings) = truck::assemble(
        Truck::Hybrid,
        truck::Strategy::RuleBased,
        "udds",
        0.6,
        &[
            "vehicle.wheel_radius=0.45".into(),
            "controller.vehicle_wheel_radius=0.40".into(),
        ],
    )
    .unwrap();
    let controller = ssd
        .components
        .iter()
        .find(|c| c.name == "controller")
        .unwrap();
    let radius = controller
        .parameters
        .iter()
        .find(|(n, _)| n == "vehicle_wheel_radius")
        .unwrap();
    assert_eq!(radius.1, cosim::ssp::ParameterValue::Real(0.40));
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("controller.vehicle_wheel_radius is set to 0.4")
            && warnings[0].contains("vehicle.wheel_radius is 0.45"),
        "{}",
        warnings[0]
    );
}
