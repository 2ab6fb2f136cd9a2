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
    // serde would read a struct from an array too, field by position: refuse anything but an
    // object up front, or `[1, 2]` gets a message about "[0]".
    let first = s.trim_start_matches(|c: char| c.is_whitespace() || c == '\u{feff}');
    if !first.starts_with('{') {
        let what = match first.chars().next() {
            None => "nothing".to_string(),
            Some('[') => "an array".to_string(),
            Some(c) => format!("text starting with {c:?}"),
        };
        return Err(ScenarioError::new(
            "scenario",
            format!("a JSON scenario is one object {{…}} of the scenario's keys, got {what}"),
        ));
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_json_scenario_must_be_an_object() {
        for (text, what) in [("[1, 2]", "an array"), ("  ", "nothing"), ("3", "'3'")] {
            let e = from_json_str(text).expect_err("not an object");
            assert_eq!(e.field, "scenario");
            assert!(e.reason.contains(what), "{e}");
        }
        assert_eq!(
            from_json_str("{}").expect_err("incomplete").field,
            "scenario"
        );
    }
}
