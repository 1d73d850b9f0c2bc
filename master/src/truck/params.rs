//! Parameter files: a named set of `component.parameter` values that `fuds`, `table1`, `batch`,
//! `sensitivity` and `calibrate` take with `--params FILE`, and that `calibrate` and `learn`
//! write.
//!
//! ```json
//! { "description": "calibrated on the conventional truck over FUDS",
//!   "parameters": { "engine.fuel_map_scale": 0.87 } }
//! ```
//!
//! Anything else in the file (a calibration's targets and residuals) is kept for the reader and
//! ignored here.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// A parameter set.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ParamFile {
    /// What the set is and where it came from.
    #[serde(default)]
    pub description: String,
    /// `component.parameter` → value (a number, a boolean or a string).
    pub parameters: BTreeMap<String, serde_json::Value>,
}

impl ParamFile {
    /// Reads a parameter file, naming it in any error.
    pub fn read(path: &Path) -> Result<ParamFile, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("parameter file {}: {e}", path.display()))?;
        let file: ParamFile = serde_json::from_str(&text).map_err(|e| {
            format!(
                "parameter file {}: {e} (expected {{\"parameters\": {{\"component.parameter\": value}}}})",
                path.display()
            )
        })?;
        if let Some(bad) = file.parameters.keys().find(|k| !k.contains('.')) {
            return Err(format!(
                "parameter file {}: \"{bad}\" is not component.parameter",
                path.display()
            ));
        }
        Ok(file)
    }

    /// Writes the set to `path` (atomically), with `made_by` — what made it, a calibration's
    /// targets and residuals or a fit's quality — under its key, kept for the reader.
    pub fn write(&self, path: &Path, made_by: (&str, serde_json::Value)) -> Result<(), String> {
        let mut json = serde_json::json!({
            "description": self.description,
            "parameters": self.parameters,
        });
        json[made_by.0] = made_by.1;
        let text = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?;
        cosim::output::write_atomically(path, text.as_bytes())
            .map_err(|e| format!("parameter file {}: {e}", path.display()))
    }

    /// The set as `component.parameter=value` overrides, as `--set` takes them.
    pub fn overrides(&self) -> Vec<String> {
        overrides_of(&self.parameters)
    }
}

/// `component.parameter` → value as `component.parameter=value` overrides (a string as it is,
/// any other value as JSON writes it).
pub fn overrides_of(parameters: &BTreeMap<String, serde_json::Value>) -> Vec<String> {
    parameters
        .iter()
        .map(|(k, v)| match v {
            serde_json::Value::String(s) => format!("{k}={s}"),
            other => format!("{k}={other}"),
        })
        .collect()
}

/// The overrides of an optional parameter file (none without one).
pub fn file_overrides(file: Option<&Path>) -> Result<Vec<String>, String> {
    file.map_or(Ok(Vec::new()), |p| Ok(ParamFile::read(p)?.overrides()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_becomes_overrides_in_name_order() {
        let f: ParamFile = serde_json::from_str(
            r#"{"parameters": {"vehicle.rolling_resistance": 0.0095, "controller.cycle": "udds",
                "engine.cylinders": 6}, "fit": {"ignored": true}}"#,
        )
        .unwrap();
        assert_eq!(
            f.overrides(),
            [
                "controller.cycle=udds",
                "engine.cylinders=6",
                "vehicle.rolling_resistance=0.0095"
            ]
        );
    }
}
