//! Runs FMUs of any exporter wired output to input, with nothing but the cosim library:
//! load → connect → step → record.
//!
//! ```text
//! cargo run -p cosim --example chain -- source=sine.fmu filter=lag.fmu \
//!     --connect source.y=filter.u --record filter.y --stop 5 --step 0.01 --output chain.csv
//! ```

use clap::Parser;
use cosim::record::Recorder;
use cosim::simulate::Simulation;
use cosim::ssp::{ComponentDef, ConnectionDef, Ssd};
use cosim::system::System;
use std::path::{Path, PathBuf};

/// Co-simulate FMUs wired output to input.
#[derive(Parser)]
struct Args {
    /// Components as name=path/to/model.fmu, in any order (the master finds the stepping order).
    #[arg(required = true)]
    components: Vec<String>,
    /// A connection from an output to an input: component.output=component.input (repeatable).
    #[arg(long = "connect")]
    connections: Vec<String>,
    /// A parameter value: component.parameter=value (repeatable).
    #[arg(long = "set")]
    parameters: Vec<String>,
    /// Variables to record, component.variable (repeatable).
    #[arg(long = "record")]
    record: Vec<String>,
    /// Stop time [s].
    #[arg(long)]
    stop: f64,
    /// Communication step [s].
    #[arg(long, default_value_t = 0.01)]
    step: f64,
    /// Results CSV.
    #[arg(long, default_value = "chain.csv")]
    output: PathBuf,
}

fn split<'a>(text: &'a str, what: &str) -> Result<(&'a str, &'a str), String> {
    text.split_once('=')
        .ok_or_else(|| format!("{what} \"{text}\" has no '='"))
}

fn main() -> std::process::ExitCode {
    match run(Args::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    // Load: describe the system; System::build unpacks, reads and loads each FMU.
    let mut components = Vec::new();
    for c in &args.components {
        let (name, source) = split(c, "component")?;
        components.push(ComponentDef {
            name: name.into(),
            source: source.into(),
            parameters: vec![],
        });
    }
    let mut connections = Vec::new();
    for c in &args.connections {
        let (from, to) = split(c, "connection")?;
        let (start_element, start_connector) = from
            .split_once('.')
            .ok_or_else(|| format!("\"{from}\" is not component.output"))?;
        let (end_element, end_connector) = to
            .split_once('.')
            .ok_or_else(|| format!("\"{to}\" is not component.input"))?;
        connections.push(ConnectionDef {
            start_element: start_element.into(),
            start_connector: start_connector.into(),
            end_element: end_element.into(),
            end_connector: end_connector.into(),
        });
    }
    let mut ssd = Ssd {
        name: "chain".into(),
        system: "chain".into(),
        components,
        connections,
        default_experiment: Some((0.0, args.stop)),
        default_step: Some(args.step),
    };
    ssd.set_parameters(&args.parameters)?;

    // Connect: instantiate, bind parameters, check every connection, order the components.
    let system = System::build(&ssd, Path::new("."), false)?;

    // Step and record: the recorder streams the chosen variables after every step.
    let mut sim = Simulation::new(system, 0.0, args.step)?;
    let mut recorder = Recorder::create(&args.output, &mut sim, &args.record)?;
    let probes = args
        .record
        .iter()
        .map(|name| sim.probe(name))
        .collect::<Result<Vec<_>, _>>()?;
    let finished = cosim::run::run(&mut sim, args.stop, args.step, &mut recorder)?;
    if let Some(component) = &finished.ended_by {
        println!("{component} ended the simulation (fmi2Terminated)");
    }
    println!("{} steps to t = {} s", finished.steps, finished.time);
    for (name, probe) in args.record.iter().zip(probes) {
        println!("{name} = {}", sim.value(probe));
    }
    Ok(())
}
