//! The checked, cached form of a model's declaration and the model description derived from it.

use crate::model::{FmuModel, ModelInfo};
use crate::units;
use crate::variables::{Access, Enumeration, Variable};
use model_description as md;
use std::any::{Any, TypeId};
use std::collections::{BTreeMap, HashMap, HashSet};
use std::sync::{Mutex, OnceLock};

/// The log categories every FMU offers, with their descriptions.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logEvents",
        "Model events: mode changes, limit activations, shifts",
    ),
    ("logStatusWarning", "Calls that return fmi2Warning"),
    (
        "logStatusDiscard",
        "Calls that return fmi2Discard (enabled even when logging is off)",
    ),
    (
        "logStatusError",
        "Calls that return fmi2Error (enabled even when logging is off)",
    ),
    (
        "logStatusFatal",
        "Calls that return fmi2Fatal (enabled even when logging is off)",
    ),
];

/// A model's variables, indexed by value reference, and its model description with GUID.
pub struct Catalog<M> {
    /// What the model says of itself.
    pub info: ModelInfo,
    /// Its variables; a variable's value reference is its index.
    pub variables: Vec<Variable<M>>,
    /// The model description made from them.
    pub description: md::ModelDescription,
    /// The GUID, a hash of the description.
    pub guid: String,
}

impl<M: FmuModel> Catalog<M> {
    /// The catalog of `M`, built and checked once per process. It is built without the lock
    /// held, because one model's declaration may read another's (the controller's copies of
    /// plant parameters read the plant's); two threads that race build it twice and keep the
    /// first.
    pub fn get() -> Result<&'static Catalog<M>, String> {
        type Catalogs = Mutex<HashMap<TypeId, &'static (dyn Any + Send + Sync)>>;
        static CATALOGS: OnceLock<Catalogs> = OnceLock::new();
        let catalogs = CATALOGS.get_or_init(Default::default);
        let lock = || catalogs.lock().unwrap_or_else(|p| p.into_inner());
        let known = lock().get(&TypeId::of::<M>()).copied();
        let entry = match known {
            Some(e) => e,
            None => {
                let built: &'static Result<Catalog<M>, String> = Box::leak(Box::new(Self::build()));
                *lock().entry(TypeId::of::<M>()).or_insert(built)
            }
        };
        let built = entry
            .downcast_ref::<Result<Catalog<M>, String>>()
            .expect("catalog type");
        built.as_ref().map_err(Clone::clone)
    }

    fn build() -> Result<Catalog<M>, String> {
        let info = M::info();
        let variables = M::variables();
        check(&variables)?;
        let mut description = describe(&info, &variables)?;
        let unsigned = description.to_xml().map_err(|e| e.to_string())?;
        let guid = format!(
            "{{{}}}",
            uuid::Uuid::new_v5(&NAMESPACE, unsigned.as_bytes())
        );
        description.guid = guid.clone();
        Ok(Catalog {
            info,
            variables,
            description,
            guid,
        })
    }

    /// The variable with value reference `vr`.
    #[inline]
    pub fn variable(&self, vr: u32) -> Option<&Variable<M>> {
        self.variables.get(vr as usize)
    }
}

/// Namespace of the name-based (v5) GUIDs: the GUID is a hash of the model description.
/// Who wrote the FMUs, under which terms: the model description's author, copyright and
/// license attributes; the texts are in each FMU's documentation/licenses/.
pub const AUTHOR: &str = "the hevesim developers";
pub const COPYRIGHT: &str = "Copyright (c) 2026 the hevesim developers; component data (c) 2002-2011 Alliance for Sustainable Energy, LLC (ADVISOR)";
pub const LICENSE: &str = "Model code: MIT OR Apache-2.0; component data: the ADVISOR licence (MIT-style, with a trademark clause). Texts in documentation/licenses/";

const NAMESPACE: uuid::Uuid = uuid::Uuid::from_u128(0x6865_7665_7369_6d00_8f0d_8016_368a_476e);

fn check<M>(vars: &[Variable<M>]) -> Result<(), String> {
    let mut names = HashSet::new();
    for v in vars {
        let fail = |why: &str| Err(format!("variable \"{}\": {why}", v.name));
        if !names.insert(v.name) {
            return fail("declared twice");
        }
        if v.description.is_empty() {
            return fail("has no description");
        }
        let settable = matches!(v.causality, md::Causality::Input | md::Causality::Parameter);
        let (has_start, has_set) = match &v.access {
            Access::Real { start, set, .. } => (start.is_some(), set.is_some()),
            Access::Integer { start, set, .. } => (start.is_some(), set.is_some()),
            Access::Boolean { start, set, .. } => (start.is_some(), set.is_some()),
            Access::String { start, set, .. } => (start.is_some(), set.is_some()),
        };
        if settable && !(has_start && has_set) {
            return fail("inputs and parameters need a start value and a setter");
        }
        if !settable && has_set {
            return fail("only inputs and parameters can be set");
        }
        if let Some(u) = v.unit {
            let def = units::definition(u)
                .ok_or_else(|| format!("variable \"{}\": unknown unit \"{u}\"", v.name))?;
            if let Some(d) = v.display_unit {
                if !def.display_units.iter().any(|x| x.name == d) {
                    return fail(&format!("unit \"{u}\" has no display unit \"{d}\""));
                }
            }
        }
        for dep in v.depends_on {
            let ok = vars
                .iter()
                .any(|w| w.name == *dep && w.causality == md::Causality::Input);
            if v.causality != md::Causality::Output || !ok {
                return fail(&format!(
                    "depends_on \"{dep}\" must name an input, from an output"
                ));
            }
        }
    }
    Ok(())
}

fn describe<M>(info: &ModelInfo, vars: &[Variable<M>]) -> Result<md::ModelDescription, String> {
    let mut units = BTreeMap::new();
    let mut enums = BTreeMap::new();
    let scalar: Vec<md::ScalarVariable> = vars
        .iter()
        .enumerate()
        .map(|(i, v)| scalar_variable(i as u32, v, &mut units, &mut enums))
        .collect();
    Ok(md::ModelDescription {
        fmi_version: "2.0".into(),
        model_name: info.model_name.into(),
        guid: String::new(),
        description: Some(info.description.into()),
        author: Some(AUTHOR.into()),
        copyright: Some(COPYRIGHT.into()),
        license: Some(LICENSE.into()),
        version: Some(info.version.into()),
        generation_tool: Some(concat!("hevesim fmi-export ", env!("CARGO_PKG_VERSION")).into()),
        variable_naming_convention: Some("flat".into()),
        number_of_event_indicators: Some(0),
        co_simulation: Some(co_simulation(info)),
        unit_definitions: (!units.is_empty()).then(|| md::UnitDefinitions {
            units: units.into_values().collect(),
        }),
        type_definitions: type_definitions(&enums),
        log_categories: Some(md::LogCategories {
            categories: LOG_CATEGORIES
                .iter()
                .map(|(n, d)| md::Category {
                    name: (*n).into(),
                    description: Some((*d).into()),
                })
                .collect(),
        }),
        default_experiment: info.default_experiment.map(|(start, stop, step)| {
            md::DefaultExperiment {
                start_time: Some(start),
                stop_time: Some(stop),
                tolerance: None,
                step_size: Some(step),
            }
        }),
        model_variables: md::ModelVariables { variables: scalar },
        model_structure: model_structure(vars),
        ..Default::default()
    })
}

/// Variable `v` at value reference `vr`, its unit and enumeration type collected into
/// `units` and `enums`.
fn scalar_variable<M>(
    vr: u32,
    v: &Variable<M>,
    units: &mut BTreeMap<&'static str, md::Unit>,
    enums: &mut BTreeMap<&'static str, Enumeration>,
) -> md::ScalarVariable {
    let mut sv = md::ScalarVariable {
        name: v.name.to_owned(),
        value_reference: vr,
        description: Some(v.description.to_owned()),
        causality: v.causality,
        variability: v.variability,
        initial: v.initial,
        ..Default::default()
    };
    match &v.access {
        Access::Real { start, .. } => {
            if let Some(u) = v.unit {
                units.insert(u, units::definition(u).expect("checked"));
            }
            sv.real = Some(md::RealAttributes {
                unit: v.unit.map(str::to_owned),
                display_unit: v.display_unit.map(str::to_owned),
                min: v.min,
                max: v.max,
                start: *start,
                ..Default::default()
            })
        }
        Access::Integer { start, .. } => match v.enumeration {
            Some(e) => {
                enums.insert(e.type_name, e);
                sv.enumeration = Some(md::EnumerationAttributes {
                    declared_type: e.type_name.to_owned(),
                    start: *start,
                    ..Default::default()
                })
            }
            None => {
                sv.integer = Some(md::IntegerAttributes {
                    min: v.min.map(|x| x as i32),
                    max: v.max.map(|x| x as i32),
                    start: *start,
                    ..Default::default()
                })
            }
        },
        Access::Boolean { start, .. } => {
            sv.boolean = Some(md::BooleanAttributes {
                start: *start,
                ..Default::default()
            })
        }
        Access::String { start, .. } => {
            sv.string = Some(md::StringAttributes {
                start: start.map(str::to_owned),
                ..Default::default()
            })
        }
    }
    sv
}

/// The outputs and what each depends on; at initialization an output may depend on every
/// input start value and parameter.
fn model_structure<M>(vars: &[Variable<M>]) -> md::ModelStructure {
    let index: HashMap<&str, u32> = vars
        .iter()
        .enumerate()
        .map(|(i, v)| (v.name, i as u32 + 1))
        .collect();
    let knowns: Vec<u32> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| matches!(v.causality, md::Causality::Input | md::Causality::Parameter))
        .map(|(i, _)| i as u32 + 1)
        .collect();
    let outputs: Vec<md::Unknown> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == md::Causality::Output)
        .map(|(i, v)| md::Unknown {
            index: i as u32 + 1,
            dependencies: Some(v.depends_on.iter().map(|d| index[d]).collect()),
            dependencies_kind: None,
        })
        .collect();
    let initial: Vec<md::Unknown> = outputs
        .iter()
        .map(|u| md::Unknown {
            index: u.index,
            dependencies: Some(knowns.clone()),
            dependencies_kind: None,
        })
        .collect();
    md::ModelStructure {
        outputs: (!outputs.is_empty()).then_some(md::UnknownList { unknowns: outputs }),
        derivatives: None,
        initial_unknowns: (!initial.is_empty()).then_some(md::UnknownList { unknowns: initial }),
    }
}

/// The enumeration types the variables declare, their items numbered from 1.
fn type_definitions(enums: &BTreeMap<&'static str, Enumeration>) -> Option<md::TypeDefinitions> {
    (!enums.is_empty()).then(|| md::TypeDefinitions {
        simple_types: enums
            .values()
            .map(|e| md::SimpleType {
                name: e.type_name.to_owned(),
                enumeration: Some(md::EnumerationType {
                    quantity: None,
                    items: e
                        .items
                        .iter()
                        .enumerate()
                        .map(|(k, (n, d))| md::EnumerationItem {
                            name: (*n).to_owned(),
                            value: k as i32 + 1,
                            description: Some((*d).to_owned()),
                        })
                        .collect(),
                }),
                ..Default::default()
            })
            .collect(),
    })
}

/// The co-simulation capabilities every exported unit has.
fn co_simulation(info: &ModelInfo) -> md::CoSimulation {
    md::CoSimulation {
        model_identifier: info.model_identifier.into(),
        needs_execution_tool: Some(false),
        can_handle_variable_communication_step_size: Some(true),
        can_interpolate_inputs: Some(false),
        max_output_derivative_order: Some(0),
        can_run_asynchronuously: Some(false),
        can_be_instantiated_only_once_per_process: Some(false),
        can_not_use_memory_management_functions: Some(true),
        can_get_and_set_fmu_state: Some(true),
        can_serialize_fmu_state: Some(true),
        provides_directional_derivative: Some(false),
    }
}
