//! The model structure: the outputs and the initial unknowns with what each depends on
//! (the XSD's fmi2VariableDependency.xsd).

use crate::format::{read_indices, read_words, write_indices, write_words};
use serde::{Deserialize, Serialize};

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
