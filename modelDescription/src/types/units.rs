//! The units: `UnitDefinitions` and its `Unit`s with their SI base exponents and display
//! units (the XSD's fmi2Unit.xsd).

use crate::format::write_f64;
use serde::{Deserialize, Serialize};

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
