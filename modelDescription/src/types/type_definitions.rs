//! The declared types: `TypeDefinitions` and its `SimpleType`s, enumerations among them
//! (the XSD's fmi2Type.xsd).

use serde::{Deserialize, Serialize};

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
