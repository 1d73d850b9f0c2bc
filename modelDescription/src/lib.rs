//! FMI 2.0 model descriptions as Rust types.
//!
//! The same types serve both directions: [`ModelDescription::to_xml`] writes the children in the
//! order the FMI 2.0 XSD prescribes, and [`ModelDescription::from_xml`] reads any FMU's file,
//! ignoring vendor annotations and attributes this crate does not model.

mod format;
mod types;

pub use format::double;
pub use types::*;

/// Why a model description could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The XML is malformed or does not have the FMI 2.0 shape.
    #[error("modelDescription.xml is not valid FMI 2.0: {0}")]
    Parse(#[from] quick_xml::DeError),
    /// Serialization failed (only on values XML cannot carry).
    #[error("cannot write modelDescription.xml: {0}")]
    Write(#[from] quick_xml::SeError),
    /// The XML parsed but breaks a rule of the standard.
    #[error("modelDescription.xml: {0}")]
    Invalid(String),
}

impl ModelDescription {
    /// Parses a modelDescription.xml document and checks the rules the master relies on.
    pub fn from_xml(xml: &str) -> Result<Self, Error> {
        let md: ModelDescription = quick_xml::de::from_str(xml)?;
        md.check()?;
        Ok(md)
    }

    /// Writes the document with an XML declaration, two-space indentation and XSD element order.
    pub fn to_xml(&self) -> Result<String, Error> {
        use serde::Serialize;
        let mut body = String::new();
        let mut ser = quick_xml::se::Serializer::new(&mut body);
        ser.indent(' ', 2);
        self.serialize(ser)?;
        Ok(format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"
        ))
    }

    /// The rules a reader must enforce before trusting indices and types.
    fn check(&self) -> Result<(), Error> {
        if !self.fmi_version.starts_with("2.") {
            return Err(Error::Invalid(format!(
                "fmiVersion is \"{}\", expected 2.0",
                self.fmi_version
            )));
        }
        let n = self.model_variables.variables.len() as u32;
        for (i, v) in self.model_variables.variables.iter().enumerate() {
            v.value_kind().map_err(|e| {
                Error::Invalid(format!("ScalarVariable #{} \"{}\": {e}", i + 1, v.name))
            })?;
        }
        let lists = [
            ("Outputs", &self.model_structure.outputs),
            ("Derivatives", &self.model_structure.derivatives),
            ("InitialUnknowns", &self.model_structure.initial_unknowns),
        ];
        for (list_name, list) in lists {
            for u in list.iter().flat_map(|l| &l.unknowns) {
                let bad = |i: u32| i == 0 || i > n;
                if bad(u.index) || u.dependencies.iter().flatten().any(|&d| bad(d)) {
                    return Err(Error::Invalid(format!(
                        "ModelStructure/{list_name}: index {} or one of its dependencies is outside 1..={n}",
                        u.index
                    )));
                }
            }
        }
        Ok(())
    }

    /// The variable with this exact name.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.model_variables
            .variables
            .iter()
            .find(|v| v.name == name)
    }

    /// The value of `item` in the enumeration type of variable `variable` (an SSP or a user
    /// names enumeration values by item; FMI sets them as integers).
    pub fn enumeration_value(&self, variable: &ScalarVariable, item: &str) -> Result<i32, String> {
        let declared = variable
            .enumeration
            .as_ref()
            .map(|e| e.declared_type.as_str())
            .unwrap_or_default();
        let types = self.type_definitions.iter().flat_map(|t| &t.simple_types);
        let items = types
            .filter(|t| t.name == declared)
            .flat_map(|t| t.enumeration.iter().flat_map(|e| &e.items));
        let found = items.clone().find(|i| i.name == item).map(|i| i.value);
        let names: Vec<&str> = items.map(|i| i.name.as_str()).collect();
        found.ok_or_else(|| {
            format!(
                "\"{item}\" is not an item of {declared} ({})",
                names.join(", ")
            )
        })
    }

    /// The unit of a Real variable: its own `unit`, else its declared type's (FMI 2.0 section
    /// 2.2.7: a variable's attribute overrides the type's); `None` if neither names one.
    pub fn unit_of<'a>(&'a self, variable: &'a ScalarVariable) -> Option<&'a str> {
        let real = variable.real.as_ref()?;
        real.unit.as_deref().or_else(|| {
            let declared = real.declared_type.as_deref()?;
            self.type_definitions
                .as_ref()?
                .simple_types
                .iter()
                .find(|t| t.name == declared)?
                .real
                .as_ref()?
                .unit
                .as_deref()
        })
    }

    /// The 1-based ModelStructure index of a variable, as dependencies refer to it.
    pub fn index_of(&self, name: &str) -> Option<u32> {
        let i = self
            .model_variables
            .variables
            .iter()
            .position(|v| v.name == name)?;
        Some(i as u32 + 1)
    }

    /// The model identifier of the Co-Simulation interface, if the FMU has one.
    pub fn co_simulation_identifier(&self) -> Option<&str> {
        self.co_simulation
            .as_ref()
            .map(|cs| cs.model_identifier.as_str())
    }
}

#[cfg(test)]
mod tests;
