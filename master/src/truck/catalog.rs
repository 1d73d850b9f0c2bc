//! Every parameter of a truck, as `hevesim params` lists it (and the Python package's
//! `hevesim.params` will return it): read from the FMUs' own model descriptions, with the
//! value the truck gives it, its unit, range and description, and what it follows if it is
//! linked to another ([`crate::truck::linked`]).

use crate::truck::linked;
use crate::truck::{self, Truck};
use crate::units::number;
use cosim::importer::read_description;
use cosim::ssp::ParameterValue;
use model_description::{Causality, ScalarVariable};
use serde::Serialize;
use std::path::Path;

/// One parameter of one component.
#[derive(Debug, Clone, Serialize)]
pub struct Parameter {
    /// `component.parameter`, as `--set` takes it.
    pub name: String,
    /// The value this truck runs with: the truck's own setting, else the FMU's start value.
    pub value: String,
    /// The FMU's start value.
    pub default: String,
    /// The FMI type: Real, Integer, Boolean, String or Enumeration.
    pub kind: &'static str,
    /// SI unit, for Reals.
    pub unit: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub description: String,
    /// What this parameter follows when it is not set itself, or what it sets.
    pub linked: Option<String>,
}

/// The parameters of `truck`'s components (all of them, or only `component`), in the order the
/// truck lists its components, with the FMUs in `fmu_dir`.
pub fn parameters(
    truck: Truck,
    component: Option<&str>,
    fmu_dir: &Path,
) -> Result<Vec<Parameter>, String> {
    // As the truck is assembled: its own settings, and what follows them (the controller's
    // copies of the hybrid's V6 and ratios, the V6's inertia).
    let overrides = crate::truck::swap::fitted_overrides(truck, fmu_dir, &[])?;
    let (mut ssd, _) = truck::assemble(truck, truck.paper_strategy(), "udds", 0.6, &overrides)?;
    crate::truck::swap::fit(&mut ssd, fmu_dir)?;
    if let Some(c) = component {
        if !ssd.components.iter().any(|d| d.name == c) {
            let names: Vec<&str> = ssd.components.iter().map(|d| d.name.as_str()).collect();
            return Err(format!(
                "the {} truck has no component \"{c}\"{} (it has {})",
                truck.name(),
                cosim::names::did_you_mean(c, names.iter().copied()),
                names.join(", ")
            ));
        }
    }
    let mut out = Vec::new();
    for def in ssd
        .components
        .iter()
        .filter(|d| component.is_none_or(|c| d.name == c))
    {
        let md = read_description(&fmu_dir.join(&def.source)).map_err(|e| e.to_string())?;
        for v in md
            .model_variables
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
        {
            let name = format!("{}.{}", def.name, v.name);
            let default = start(v);
            let value = def
                .parameters
                .iter()
                .find(|(n, _)| *n == v.name)
                .map_or_else(|| default.clone(), |(_, p)| text(p));
            let (min, max) = range(v);
            out.push(Parameter {
                linked: linked::rule(&name),
                name,
                value,
                default,
                kind: kind(v),
                unit: v.unit().map(str::to_owned),
                min,
                max,
                description: v.description.clone().unwrap_or_default(),
            });
        }
        if def.name == "vehicle" {
            let total = fmu_vehicle::VehicleParams::default().mass();
            out.push(Parameter {
                name: linked::TOTAL_MASS.into(),
                value: number(total),
                default: number(total),
                kind: "Real",
                unit: Some("kg".into()),
                min: None,
                max: None,
                description:
                    "The truck's total mass (not an FMU variable: a rule of hevesim's) [kg]".into(),
                linked: linked::rule(linked::TOTAL_MASS),
            });
        }
    }
    Ok(out)
}

fn start(v: &ScalarVariable) -> String {
    if let Some(r) = &v.real {
        r.start.map_or_else(String::new, number)
    } else if let Some(i) = &v.integer {
        i.start.map_or_else(String::new, |x| x.to_string())
    } else if let Some(b) = &v.boolean {
        b.start.map_or_else(String::new, |x| x.to_string())
    } else if let Some(s) = &v.string {
        s.start.clone().unwrap_or_default()
    } else if let Some(e) = &v.enumeration {
        e.start.map_or_else(String::new, |x| x.to_string())
    } else {
        String::new()
    }
}

fn kind(v: &ScalarVariable) -> &'static str {
    if v.real.is_some() {
        "Real"
    } else if v.integer.is_some() {
        "Integer"
    } else if v.boolean.is_some() {
        "Boolean"
    } else if v.string.is_some() {
        "String"
    } else {
        "Enumeration"
    }
}

fn range(v: &ScalarVariable) -> (Option<f64>, Option<f64>) {
    if let Some(r) = &v.real {
        (r.min, r.max)
    } else if let Some(i) = &v.integer {
        (i.min.map(f64::from), i.max.map(f64::from))
    } else if let Some(e) = &v.enumeration {
        (e.min.map(f64::from), e.max.map(f64::from))
    } else {
        (None, None)
    }
}

fn text(p: &ParameterValue) -> String {
    match p {
        ParameterValue::Real(x) => number(*x),
        ParameterValue::Integer(x) => x.to_string(),
        ParameterValue::Boolean(x) => x.to_string(),
        ParameterValue::String(x) | ParameterValue::Enumeration(x) => x.clone(),
    }
}

/// The range as a person reads it: `[0, 1]`, `≥ 0`, `≤ 0`, or nothing.
pub fn range_text(p: &Parameter) -> String {
    match (p.min, p.max) {
        (Some(a), Some(b)) => format!("[{}, {}]", number(a), number(b)),
        (Some(a), None) => format!("≥ {}", number(a)),
        (None, Some(b)) => format!("≤ {}", number(b)),
        (None, None) => String::new(),
    }
}
