//! Bad input to the master gets a clear error naming the culprit, never a panic.

use crate::common;
use common::fmu_dir;

use cosim::importer::Fmu;
use cosim::ssp::{ComponentDef, ConnectionDef, Ssd};
use cosim::system::{System, SystemError};
use std::io::{Read, Write};
use std::path::Path;

/// Copies an FMU, letting `edit` drop (None) or change each entry.
fn rewrite(src: &Path, dst: &Path, edit: impl Fn(&str, Vec<u8>) -> Option<Vec<u8>>) {
    let mut input = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
    let mut out = zip::ZipWriter::new(std::fs::File::create(dst).unwrap());
    for i in 0..input.len() {
        let mut entry = input.by_index(i).unwrap();
        let name = entry.name().to_owned();
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).unwrap();
        if let Some(b) = edit(&name, bytes) {
            out.start_file(name.as_str(), zip::write::SimpleFileOptions::default())
                .unwrap();
            out.write_all(&b).unwrap();
        }
    }
    out.finish().unwrap();
}

fn edit_xml(src: &Path, dst: &Path, f: impl Fn(String) -> String) {
    rewrite(src, dst, |name, bytes| {
        Some(if name == "modelDescription.xml" {
            f(String::from_utf8(bytes).unwrap()).into_bytes()
        } else {
            bytes
        })
    });
}

fn error_of(path: &Path) -> String {
    match Fmu::load(path) {
        Ok(_) => panic!("{} loaded", path.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_file_that_is_not_a_zip() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("text.fmu");
    std::fs::write(&p, "not an archive").unwrap();
    let e = error_of(&p);
    assert!(e.contains("text.fmu") && e.contains("not a zip"), "{e}");
}

#[test]
fn an_fmu_without_its_binary() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("nobinary.fmu");
    rewrite(&fmu_dir().join("battery.fmu"), &p, |name, b| {
        (!name.starts_with("binaries/")).then_some(b)
    });
    let e = error_of(&p);
    assert!(
        e.contains("nobinary.fmu") && e.contains("binaries/linux64/hevesim_battery.so"),
        "{e}"
    );
}

#[test]
fn broken_xml() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("badxml.fmu");
    edit_xml(&fmu_dir().join("battery.fmu"), &p, |x| {
        x.replace("</ModelVariables>", "")
    });
    let e = error_of(&p);
    assert!(
        e.contains("badxml.fmu") && e.contains("not valid FMI 2.0"),
        "{e}"
    );
}

fn ssd(components: &[(&str, &str)], connections: &[(&str, &str, &str, &str)]) -> Ssd {
    Ssd {
        name: "t".into(),
        system: "s".into(),
        components: components
            .iter()
            .map(|(n, s)| ComponentDef {
                name: (*n).into(),
                source: (*s).into(),
                parameters: vec![],
            })
            .collect(),
        connections: connections
            .iter()
            .map(|(a, b, c, d)| ConnectionDef {
                start_element: (*a).into(),
                start_connector: (*b).into(),
                end_element: (*c).into(),
                end_connector: (*d).into(),
            })
            .collect(),
        default_experiment: None,
        default_step: None,
    }
}

fn build_error(ssd: &Ssd, base: &Path) -> String {
    match System::build(ssd, base, false) {
        Ok(_) => panic!("the system built"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_guid_mismatch_names_the_component_and_quotes_the_fmu() {
    let dir = tempfile::tempdir().unwrap();
    edit_xml(
        &fmu_dir().join("battery.fmu"),
        &dir.path().join("battery.fmu"),
        |x| {
            let start = x.find("guid=\"").unwrap() + 6;
            let end = start + x[start..].find('"').unwrap();
            format!(
                "{}{{00000000-0000-0000-0000-000000000000}}{}",
                &x[..start],
                &x[end..]
            )
        },
    );
    let e = build_error(&ssd(&[("pack", "battery.fmu")], &[]), dir.path());
    assert!(
        e.contains("component \"pack\"")
            && e.contains("fmi2Instantiate")
            && e.contains("GUID mismatch"),
        "{e}"
    );
}

#[test]
fn an_unknown_variable_in_a_connection() {
    let e = build_error(
        &ssd(
            &[("battery", "battery.fmu"), ("motor", "motor.fmu")],
            &[("battery", "volts", "motor", "bus_voltage")],
        ),
        &fmu_dir(),
    );
    assert!(
        e.contains("battery.volts -> motor.bus_voltage") && e.contains("has no variable \"volts\""),
        "{e}"
    );
}

#[test]
fn an_output_wired_to_an_output() {
    let e = build_error(
        &ssd(
            &[("battery", "battery.fmu"), ("motor", "motor.fmu")],
            &[("battery", "soc", "motor", "torque")],
        ),
        &fmu_dir(),
    );
    assert!(
        e.contains("battery.soc -> motor.torque")
            && e.contains("motor.torque is a Output; a connection must end at an input"),
        "{e}"
    );
}

#[test]
fn units_must_agree() {
    let e = build_error(
        &ssd(
            &[("battery", "battery.fmu"), ("motor", "motor.fmu")],
            &[("battery", "terminal_voltage", "motor", "speed")],
        ),
        &fmu_dir(),
    );
    assert!(e.contains("units differ: V to rad/s"), "{e}");
}

#[test]
fn an_algebraic_loop_is_refused_by_name() {
    // Declare direct feedthrough current -> terminal_voltage and bus_voltage -> current: with the
    // connections motor.current -> battery.current -> battery.terminal_voltage -> motor.bus_voltage
    // this is an algebraic loop.
    let dir = tempfile::tempdir().unwrap();
    let feedthrough = |output: &'static str, input: &'static str| {
        move |x: String| {
            let md = model_description::ModelDescription::from_xml(&x).unwrap();
            let (o, i) = (md.index_of(output).unwrap(), md.index_of(input).unwrap());
            x.replacen(
                &format!("<Unknown index=\"{o}\" dependencies=\"\"/>"),
                &format!("<Unknown index=\"{o}\" dependencies=\"{i}\"/>"),
                1,
            )
        }
    };
    edit_xml(
        &fmu_dir().join("battery.fmu"),
        &dir.path().join("battery.fmu"),
        feedthrough("terminal_voltage", "current"),
    );
    edit_xml(
        &fmu_dir().join("motor.fmu"),
        &dir.path().join("motor.fmu"),
        feedthrough("current", "bus_voltage"),
    );
    let system = ssd(
        &[("motor", "motor.fmu"), ("battery", "battery.fmu")],
        &[
            ("motor", "current", "battery", "current"),
            ("battery", "terminal_voltage", "motor", "bus_voltage"),
        ],
    );
    match System::build(&system, dir.path(), false) {
        Err(SystemError::AlgebraicLoop(names)) => {
            for v in [
                "motor.current",
                "battery.current",
                "battery.terminal_voltage",
                "motor.bus_voltage",
            ] {
                assert!(names.contains(v), "{names}");
            }
        }
        other => panic!(
            "expected an algebraic loop, got {:?}",
            other.err().map(|e| e.to_string())
        ),
    }
}

#[test]
fn the_truck_order_follows_the_causal_chain() {
    let truck = master::truck::system(
        master::truck::Truck::Hybrid,
        master::truck::Strategy::RuleBased,
        "udds",
        0.6,
    );
    let system = System::build(&truck, &fmu_dir(), false).unwrap();
    let order: Vec<&str> = system
        .order
        .iter()
        .map(|&k| system.components[k].name.as_str())
        .collect();
    assert_eq!(
        order,
        [
            "controller",
            "engine",
            "motor",
            "driveline",
            "vehicle",
            "battery"
        ]
    );
}

#[test]
fn a_failing_run_keeps_its_rows() {
    use cosim::record::Recorder;
    use cosim::simulate::Simulation;
    // The FMU refuses a step past its stop time, so the run fails after t = 1 s.
    let dir = tempfile::tempdir().unwrap();
    let system =
        System::build(&ssd(&[("battery", "battery.fmu")], &[]), &fmu_dir(), false).unwrap();
    let mut sim = Simulation::new(system, 0.0, 0.1).unwrap();
    let csv = dir.path().join("r.csv");
    let mut rec = Recorder::create(&csv, &mut sim, &["battery.soc".to_string()]).unwrap();
    sim.initialize(Some(1.0)).unwrap();
    let mut error = None;
    for _ in 0..20 {
        if let Err(e) = sim.advance() {
            error = Some(e.to_string());
            break;
        }
        rec.record(&sim).unwrap();
    }
    rec.flush().unwrap();
    let e = error.expect("the step past stop time fails");
    assert!(
        e.contains("battery") && e.contains("fmi2DoStep") && e.contains("stopTime"),
        "{e}"
    );
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(rows, 1 + 10, "header and the ten rows up to t = 1 s");
}

#[test]
fn an_output_fanned_out_to_several_inputs_steps_without_probes() {
    use cosim::simulate::{Progress, Simulation};
    // One battery output drives two motor inputs: the motor sets more values than any
    // component gets, and no probe is made, so only the wiring sizes the exchange buffers.
    let system = ssd(
        &[("battery", "battery.fmu"), ("motor", "motor.fmu")],
        &[
            (
                "battery",
                "max_discharge_power",
                "motor",
                "max_discharge_power",
            ),
            (
                "battery",
                "max_discharge_power",
                "motor",
                "max_charge_power",
            ),
        ],
    );
    let mut sim =
        Simulation::new(System::build(&system, &fmu_dir(), false).unwrap(), 0.0, 0.1).unwrap();
    sim.initialize(None).unwrap();
    for _ in 0..10 {
        assert_eq!(sim.advance().unwrap(), Progress::Stepped);
    }
    assert!((sim.time - 1.0).abs() < 1e-9);
}
