//! Units a user brings: the built-in FMU files meet the truck's contract as they are shipped,
//! and a file that cannot be a unit is refused before anything runs, with the reason.

use crate::common;

use master::truck::contract::{self, Contract, COMPONENTS};
use master::truck::swap;
use master::truck::Truck;
use std::io::Write;
use std::path::Path;

/// An FMU-shaped zip at `path` holding `entries` (name, contents).
fn zip_file(path: &Path, entries: &[(&str, &str)]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    for (name, text) in entries {
        zip.start_file(*name, zip::write::SimpleFileOptions::default())
            .unwrap();
        zip.write_all(text.as_bytes()).unwrap();
    }
    zip.finish().unwrap();
}

/// The built-in battery's model description, edited by `edit`.
fn battery_xml(edit: impl FnOnce(String) -> String) -> String {
    let xml = contract::builtin("battery").unwrap().to_xml().unwrap();
    edit(xml)
}

#[test]
fn the_shipped_units_meet_the_contract() {
    let dir = common::fmu_dir();
    let c = Contract::of_trucks().unwrap();
    let both = [Truck::Conventional, Truck::Hybrid];
    for component in COMPONENTS {
        let path = dir.join(format!("{component}.fmu"));
        let md = cosim::importer::inspect(&path).unwrap();
        let v = contract::check(&c, component, component, &md, &both);
        assert!(
            v.refused.is_empty() && v.warnings.is_empty(),
            "{component}: {v:?}"
        );
    }
    // A built-in FMU swapped in for itself stages a folder that names it and runs as the truck.
    let staged = swap::stage(
        &dir,
        &[format!("battery={}", dir.join("battery.fmu").display())],
        &[Truck::Hybrid],
    )
    .unwrap();
    assert!(staged.warnings.is_empty(), "{:?}", staged.warnings);
    let swapped = swap::swapped(&staged.dir).unwrap();
    assert_eq!(swapped.len(), 1);
    assert_eq!(swapped[0].guid, contract::builtin("battery").unwrap().guid);
    assert_eq!(swap::label(&staged.dir, "battery"), "battery (battery.fmu)");
    let again = swap::stage(
        &dir,
        &[format!("battery={}", dir.join("battery.fmu").display())],
        &[Truck::Hybrid],
    )
    .unwrap();
    assert_eq!(again.dir, staged.dir, "the same swap reuses its folder");
    // The DP and the in-process run have no model of a swapped unit, and say so.
    let e = master::optimal::HybridModel::load(&staged.dir)
        .err()
        .unwrap();
    assert!(e.contains("battery (battery.fmu) is swapped"), "{e}");
}

#[test]
fn what_cannot_be_a_unit_is_refused_before_anything_runs() {
    let dir = common::fmu_dir();
    let tmp = tempfile::tempdir().unwrap();
    let refused = |file: &Path, component: &str, trucks: &[Truck]| {
        swap::stage(&dir, &[format!("{component}={}", file.display())], trucks).unwrap_err()
    };
    let text = tmp.path().join("notes.fmu");
    std::fs::write(&text, "not a zip").unwrap();
    let e = refused(&text, "battery", &[Truck::Hybrid]);
    assert!(e.contains("not an FMU (not a zip archive)"), "{e}");

    let windows_only = tmp.path().join("windows_only.fmu");
    let xml = battery_xml(|x| x);
    zip_file(
        &windows_only,
        &[
            ("modelDescription.xml", &xml),
            ("binaries/win64/hevesim_battery.dll", ""),
        ],
    );
    let e = refused(&windows_only, "battery", &[Truck::Hybrid]);
    assert!(e.contains("no binary binaries/linux64/hevesim_battery.so for this machine (it has binaries for win64)"), "{e}");

    let fmi3 = tmp.path().join("fmi3.fmu");
    let xml = battery_xml(|x| x.replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\""));
    zip_file(&fmi3, &[("modelDescription.xml", &xml)]);
    let e = refused(&fmi3, "battery", &[Truck::Hybrid]);
    assert!(e.contains("fmiVersion is \"3.0\", expected 2.0"), "{e}");

    let model_exchange = tmp.path().join("me.fmu");
    let xml = battery_xml(|x| {
        let start = x.find("<CoSimulation").unwrap();
        let end = start + x[start..].find("/>").unwrap() + 2;
        format!(
            "{}<ModelExchange modelIdentifier=\"me\"/>{}",
            &x[..start],
            &x[end..]
        )
    });
    zip_file(&model_exchange, &[("modelDescription.xml", &xml)]);
    let e = refused(&model_exchange, "battery", &[Truck::Hybrid]);
    assert!(e.contains("for Model Exchange only"), "{e}");

    let e = refused(&dir.join("battery.fmu"), "battery", &[Truck::Conventional]);
    assert!(e.contains("the conventional truck has no battery"), "{e}");
    let e = refused(&dir.join("motor.fmu"), "battery", &[Truck::Hybrid]);
    // The motor's own file as a battery: its current is the motor's output.
    assert!(
        e.contains(
            "battery (motor.fmu): \"current\" is an output here; the truck drives it as an input"
        ),
        "{e}"
    );
    assert!(e.contains("has no output \"terminal_voltage\" [V]"), "{e}");
    let e = refused(&tmp.path().join("missing.fmu"), "battery", &[Truck::Hybrid]);
    assert!(e.contains("cannot read the file"), "{e}");
}

#[test]
fn the_li_ion_unit_is_a_battery_the_dp_plans_on_and_the_truck_carries() {
    use master::optimal::{HybridModel, PlannedPack};
    use master::truck::{self, Strategy};
    let dir = common::fmu_dir();
    let staged = swap::stage(&dir, &["battery=li_ion".into()], &[Truck::Hybrid]).unwrap();
    assert!(staged.warnings.is_empty(), "{:?}", staged.warnings);
    assert!(swap::li_ion_battery(&staged.dir).unwrap());
    let model = HybridModel::load(&staged.dir).unwrap();
    let PlannedPack::LiIon(pack) = &model.battery else {
        panic!("the DP plans on the lead-acid pack while the truck drives the Li-ion one")
    };
    assert_eq!(pack.params().modules, 31);
    // The truck weighs the Li-ion pack instead of the paper's 25 lead-acid modules, unless its
    // mass is set by hand.
    // The vehicle, the controller's copy of its mass and the DP's model carry the one truck.
    let sprung = |overrides: &[String]| {
        let fitted = swap::fitted_overrides(Truck::Hybrid, &staged.dir, overrides).unwrap();
        let (mut ssd, _) =
            truck::assemble(Truck::Hybrid, Strategy::RuleBased, "udds", 0.6, &fitted).unwrap();
        swap::fit(&mut ssd, &staged.dir).unwrap();
        let real = |component: &str, name: &str| {
            let def = ssd.components.iter().find(|c| c.name == component).unwrap();
            def.parameters
                .iter()
                .rev()
                .find_map(|(n, v)| match v {
                    cosim::ssp::ParameterValue::Real(x) if n == name => Some(*x),
                    _ => None,
                })
                .unwrap()
        };
        let (vehicle, copy) = (
            real("vehicle", "sprung_mass"),
            real("controller", "vehicle_sprung_mass"),
        );
        assert_eq!(vehicle, copy, "the controller's copy of the mass");
        let planned = HybridModel::with_overrides(&staged.dir, overrides).unwrap();
        assert_eq!(planned.vehicle.sprung_mass, vehicle, "the DP's truck");
        vehicle
    };
    let paper = fmu_vehicle::VehicleParams::default().sprung_mass;
    let li_ion = sprung(&[]);
    assert!(
        (li_ion - (paper - 275.0 + 31.0 * 1.13472)).abs() < 1e-9,
        "{li_ion}"
    );
    let by_hand = sprung(&["vehicle.total_mass=9000".to_owned()]);
    assert!(
        (by_hand - (9000.0 - 430.9 - 244.9)).abs() < 0.2,
        "{by_hand}"
    );
}
