//! The elements of an FMI 2.0 modelDescription.xml, in XSD order.
//!
//! Field order is element order on write. Attributes are `@`-renamed; every optional one is
//! skipped when absent so the output never carries empty attributes. Unknown attributes and
//! elements (vendor annotations, tool extensions) are ignored on read.

use crate::format::{read_indices, read_words, write_f64, write_indices, write_words};
use serde::{Deserialize, Serialize};

/// The root element `fmiModelDescription`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename = "fmiModelDescription")]
pub struct ModelDescription {
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    #[serde(rename = "@modelName")]
    pub model_name: String,
    #[serde(rename = "@guid")]
    pub guid: String,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    #[serde(rename = "@author", default, skip_serializing_if = "Option::is_none")]
    pub author: Option<String>,
    #[serde(rename = "@version", default, skip_serializing_if = "Option::is_none")]
    pub version: Option<String>,
    #[serde(
        rename = "@copyright",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub copyright: Option<String>,
    #[serde(rename = "@license", default, skip_serializing_if = "Option::is_none")]
    pub license: Option<String>,
    #[serde(
        rename = "@generationTool",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub generation_tool: Option<String>,
    #[serde(
        rename = "@variableNamingConvention",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub variable_naming_convention: Option<String>,
    #[serde(
        rename = "@numberOfEventIndicators",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub number_of_event_indicators: Option<u32>,
    #[serde(
        rename = "ModelExchange",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub model_exchange: Option<ModelExchange>,
    #[serde(
        rename = "CoSimulation",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub co_simulation: Option<CoSimulation>,
    #[serde(
        rename = "UnitDefinitions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub unit_definitions: Option<UnitDefinitions>,
    #[serde(
        rename = "TypeDefinitions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub type_definitions: Option<TypeDefinitions>,
    #[serde(
        rename = "LogCategories",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub log_categories: Option<LogCategories>,
    #[serde(
        rename = "DefaultExperiment",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub default_experiment: Option<DefaultExperiment>,
    #[serde(rename = "ModelVariables", default)]
    pub model_variables: ModelVariables,
    #[serde(rename = "ModelStructure", default)]
    pub model_structure: ModelStructure,
}

/// The Model Exchange interface; read so that ME-only FMUs are recognised and refused by name.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelExchange {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
}

/// The Co-Simulation interface and its capability flags.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    #[serde(
        rename = "@needsExecutionTool",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub needs_execution_tool: Option<bool>,
    #[serde(
        rename = "@canHandleVariableCommunicationStepSize",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_handle_variable_communication_step_size: Option<bool>,
    #[serde(
        rename = "@canInterpolateInputs",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_interpolate_inputs: Option<bool>,
    #[serde(
        rename = "@maxOutputDerivativeOrder",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub max_output_derivative_order: Option<u32>,
    #[serde(
        rename = "@canRunAsynchronuously",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_run_asynchronuously: Option<bool>,
    #[serde(
        rename = "@canBeInstantiatedOnlyOncePerProcess",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_be_instantiated_only_once_per_process: Option<bool>,
    #[serde(
        rename = "@canNotUseMemoryManagementFunctions",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_not_use_memory_management_functions: Option<bool>,
    #[serde(
        rename = "@canGetAndSetFMUstate",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_get_and_set_fmu_state: Option<bool>,
    #[serde(
        rename = "@canSerializeFMUstate",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub can_serialize_fmu_state: Option<bool>,
    #[serde(
        rename = "@providesDirectionalDerivative",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub provides_directional_derivative: Option<bool>,
}

/// `UnitDefinitions`: the units variables refer to.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct UnitDefinitions {
    #[serde(rename = "Unit", default)]
    pub units: Vec<Unit>,
}

/// One unit, its SI base-unit exponents and its display units.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Unit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "BaseUnit", default, skip_serializing_if = "Option::is_none")]
    pub base_unit: Option<BaseUnit>,
    #[serde(rename = "DisplayUnit", default, skip_serializing_if = "Vec::is_empty")]
    pub display_units: Vec<DisplayUnit>,
}

/// SI exponents of a unit, with `value_SI = factor * value + offset`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BaseUnit {
    #[serde(rename = "@kg", default, skip_serializing_if = "Option::is_none")]
    pub kg: Option<i32>,
    #[serde(rename = "@m", default, skip_serializing_if = "Option::is_none")]
    pub m: Option<i32>,
    #[serde(rename = "@s", default, skip_serializing_if = "Option::is_none")]
    pub s: Option<i32>,
    #[serde(rename = "@A", default, skip_serializing_if = "Option::is_none")]
    pub a: Option<i32>,
    #[serde(rename = "@K", default, skip_serializing_if = "Option::is_none")]
    pub k: Option<i32>,
    #[serde(rename = "@mol", default, skip_serializing_if = "Option::is_none")]
    pub mol: Option<i32>,
    #[serde(rename = "@cd", default, skip_serializing_if = "Option::is_none")]
    pub cd: Option<i32>,
    #[serde(rename = "@rad", default, skip_serializing_if = "Option::is_none")]
    pub rad: Option<i32>,
    #[serde(
        rename = "@factor",
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "write_f64"
    )]
    pub factor: Option<f64>,
    #[serde(
        rename = "@offset",
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "write_f64"
    )]
    pub offset: Option<f64>,
}

/// A unit for display: `value_display = factor * value + offset`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DisplayUnit {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(
        rename = "@factor",
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "write_f64"
    )]
    pub factor: Option<f64>,
    #[serde(
        rename = "@offset",
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "write_f64"
    )]
    pub offset: Option<f64>,
}

/// `TypeDefinitions`: named simple types, notably enumerations.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TypeDefinitions {
    #[serde(rename = "SimpleType", default)]
    pub simple_types: Vec<SimpleType>,
}

/// A named type; only enumerations are modelled in detail, other kinds are kept by name.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SimpleType {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    #[serde(rename = "Real", default, skip_serializing_if = "Option::is_none")]
    pub real: Option<RealType>,
    #[serde(rename = "Integer", default, skip_serializing_if = "Option::is_none")]
    pub integer: Option<IntegerType>,
    #[serde(
        rename = "Enumeration",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub enumeration: Option<EnumerationType>,
}

/// Attributes of a Real type definition.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RealType {
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
}

/// Attributes of an Integer type definition.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct IntegerType {
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
}

/// The items of an enumeration type.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EnumerationType {
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "Item", default)]
    pub items: Vec<EnumerationItem>,
}

/// One enumeration item: its name and integer value.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EnumerationItem {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@value")]
    pub value: i32,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
}

/// `LogCategories`: the categories `fmi2SetDebugLogging` accepts.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LogCategories {
    #[serde(rename = "Category", default)]
    pub categories: Vec<Category>,
}

/// One log category.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Category {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
}

/// `DefaultExperiment`: start/stop time, tolerance and step a tool should use by default.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DefaultExperiment {
    #[serde(
        rename = "@startTime",
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "write_f64"
    )]
    pub start_time: Option<f64>,
    #[serde(
        rename = "@stopTime",
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "write_f64"
    )]
    pub stop_time: Option<f64>,
    #[serde(
        rename = "@tolerance",
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "write_f64"
    )]
    pub tolerance: Option<f64>,
    #[serde(
        rename = "@stepSize",
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "write_f64"
    )]
    pub step_size: Option<f64>,
}

/// `ModelVariables`: every scalar variable, in index order (index = position + 1).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelVariables {
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

/// How a variable is visible from outside the FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    #[default]
    Local,
    Independent,
}

/// When a variable's value may change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    #[default]
    Continuous,
}

/// How a variable gets its initial value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// One `ScalarVariable`. Exactly one of the type elements is present ([`Self::value_kind`]).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ScalarVariable {
    #[serde(rename = "@name")]
    pub name: String,
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    #[serde(
        rename = "@description",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub description: Option<String>,
    #[serde(rename = "@causality", default)]
    pub causality: Causality,
    #[serde(rename = "@variability", default)]
    pub variability: Variability,
    #[serde(rename = "@initial", default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<Initial>,
    #[serde(rename = "Real", default, skip_serializing_if = "Option::is_none")]
    pub real: Option<RealAttributes>,
    #[serde(rename = "Integer", default, skip_serializing_if = "Option::is_none")]
    pub integer: Option<IntegerAttributes>,
    #[serde(rename = "Boolean", default, skip_serializing_if = "Option::is_none")]
    pub boolean: Option<BooleanAttributes>,
    #[serde(rename = "String", default, skip_serializing_if = "Option::is_none")]
    pub string: Option<StringAttributes>,
    #[serde(
        rename = "Enumeration",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub enumeration: Option<EnumerationAttributes>,
}

/// The FMI base type of a variable, which decides the Get/Set function family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ValueKind {
    Real,
    Integer,
    Boolean,
    String,
    /// Accessed with fmi2GetInteger / fmi2SetInteger.
    Enumeration,
}

impl ValueKind {
    /// The Get/Set function family this kind travels through: Enumeration uses Integer's.
    pub fn access(self) -> ValueKind {
        match self {
            ValueKind::Enumeration => ValueKind::Integer,
            k => k,
        }
    }
}

impl ScalarVariable {
    /// The variable's base type; an error unless exactly one type element is present.
    pub fn value_kind(&self) -> Result<ValueKind, String> {
        let present = [
            (self.real.is_some(), ValueKind::Real),
            (self.integer.is_some(), ValueKind::Integer),
            (self.boolean.is_some(), ValueKind::Boolean),
            (self.string.is_some(), ValueKind::String),
            (self.enumeration.is_some(), ValueKind::Enumeration),
        ];
        let mut kinds = present.iter().filter(|(p, _)| *p).map(|(_, k)| *k);
        match (kinds.next(), kinds.next()) {
            (Some(k), None) => Ok(k),
            (None, _) => {
                Err("has no type element (Real, Integer, Boolean, String, Enumeration)".into())
            }
            (Some(_), Some(_)) => Err("has more than one type element".into()),
        }
    }

    /// The unit of a Real variable, if declared on the variable itself.
    pub fn unit(&self) -> Option<&str> {
        self.real.as_ref().and_then(|r| r.unit.as_deref())
    }

    /// The `initial` attribute, or its default from the standard's causality × variability table.
    pub fn effective_initial(&self) -> Option<Initial> {
        use Causality as C;
        use Variability as V;
        self.initial.or(match (self.causality, self.variability) {
            (_, V::Constant) => Some(Initial::Exact),
            (C::Parameter, _) => Some(Initial::Exact),
            (C::CalculatedParameter, _) => Some(Initial::Calculated),
            (C::Output | C::Local, _) => Some(Initial::Calculated),
            (C::Input | C::Independent, _) => None,
        })
    }
}

/// Attributes of a Real variable.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RealAttributes {
    #[serde(
        rename = "@declaredType",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub declared_type: Option<String>,
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "@unit", default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    #[serde(
        rename = "@displayUnit",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub display_unit: Option<String>,
    #[serde(
        rename = "@min",
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "write_f64"
    )]
    pub min: Option<f64>,
    #[serde(
        rename = "@max",
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "write_f64"
    )]
    pub max: Option<f64>,
    #[serde(
        rename = "@nominal",
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "write_f64"
    )]
    pub nominal: Option<f64>,
    #[serde(
        rename = "@start",
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "write_f64"
    )]
    pub start: Option<f64>,
    #[serde(
        rename = "@derivative",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub derivative: Option<u32>,
}

/// Attributes of an Integer variable.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct IntegerAttributes {
    #[serde(
        rename = "@declaredType",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub declared_type: Option<String>,
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// Attributes of a Boolean variable.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BooleanAttributes {
    #[serde(
        rename = "@declaredType",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub declared_type: Option<String>,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<bool>,
}

/// Attributes of a String variable.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StringAttributes {
    #[serde(
        rename = "@declaredType",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub declared_type: Option<String>,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
}

/// Attributes of an Enumeration variable; `declaredType` names its `SimpleType`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct EnumerationAttributes {
    #[serde(rename = "@declaredType")]
    pub declared_type: String,
    #[serde(rename = "@quantity", default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
    #[serde(rename = "@min", default, skip_serializing_if = "Option::is_none")]
    pub min: Option<i32>,
    #[serde(rename = "@max", default, skip_serializing_if = "Option::is_none")]
    pub max: Option<i32>,
    #[serde(rename = "@start", default, skip_serializing_if = "Option::is_none")]
    pub start: Option<i32>,
}

/// `ModelStructure`: outputs, derivatives and initial unknowns with their dependencies.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ModelStructure {
    #[serde(rename = "Outputs", default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<UnknownList>,
    #[serde(
        rename = "Derivatives",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub derivatives: Option<UnknownList>,
    #[serde(
        rename = "InitialUnknowns",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub initial_unknowns: Option<UnknownList>,
}

/// A list of `Unknown` elements.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct UnknownList {
    #[serde(rename = "Unknown", default)]
    pub unknowns: Vec<Unknown>,
}

/// An unknown and the knowns it depends on. `dependencies: None` means "may depend on all";
/// `Some(vec![])` means "depends on none" (no direct feedthrough).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Unknown {
    #[serde(rename = "@index")]
    pub index: u32,
    #[serde(
        rename = "@dependencies",
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "write_indices",
        deserialize_with = "read_indices"
    )]
    pub dependencies: Option<Vec<u32>>,
    #[serde(
        rename = "@dependenciesKind",
        default,
        skip_serializing_if = "Option::is_none",
        serialize_with = "write_words",
        deserialize_with = "read_words"
    )]
    pub dependencies_kind: Option<Vec<String>>,
}
