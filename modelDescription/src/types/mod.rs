//! The elements of an FMI 2.0 modelDescription.xml, in XSD order.
//!
//! Field order is element order on write. Attributes are `@`-renamed; every optional one is
//! skipped when absent so the output never carries empty attributes. Unknown attributes and
//! elements (vendor annotations, tool extensions) are ignored on read.
//!
//! One file per file of the XSD: the root and its capabilities here (fmi2ModelDescription.xsd),
//! [`units`], [`type_definitions`], [`variables`] and [`structure`] beside it.

mod structure;
mod type_definitions;
mod units;
mod variables;

pub use structure::*;
pub use type_definitions::*;
pub use units::*;
pub use variables::*;

use crate::format::write_f64;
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
