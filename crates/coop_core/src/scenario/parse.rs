//! Reading a scenario from TOML, JSON or any serde deserializer (the binding uses a Python
//! dict). Parse errors carry the dotted path of the offending field.

use super::spec::ScenarioSpec;
use crate::error::ScenarioError;
use serde::Deserializer;

fn path_error<E: std::fmt::Display>(e: serde_path_to_error::Error<E>) -> ScenarioError {
    let path = e.path().to_string();
    let field = if path == "." || path.is_empty() {
        "scenario".to_string()
    } else {
        path
    };
    ScenarioError::new(field, e.into_inner().to_string())
}

/// Any self-describing deserializer, e.g. pythonize's for a Python dict.
pub fn from_value<'de, D>(d: D) -> Result<ScenarioSpec, ScenarioError>
where
    D: Deserializer<'de>,
    D::Error: std::fmt::Display,
{
    serde_path_to_error::deserialize(d).map_err(path_error)
}

pub fn from_json_str(s: &str) -> Result<ScenarioSpec, ScenarioError> {
    let mut de = serde_json::Deserializer::from_str(s);
    let spec = from_value(&mut de)?;
    de.end()
        .map_err(|e| ScenarioError::new("scenario", e.to_string()))?;
    Ok(spec)
}

pub fn from_toml_str(s: &str) -> Result<ScenarioSpec, ScenarioError> {
    let de =
        toml::Deserializer::parse(s).map_err(|e| ScenarioError::new("scenario", e.to_string()))?;
    from_value(de)
}
