//! The variables: `ModelVariables`, each `ScalarVariable` with its causality, variability,
//! initial and typed attributes (the XSD's fmi2ScalarVariable.xsd).

use crate::format::write_f64;
use serde::{Deserialize, Serialize};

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
