//! The scenario format as a JSON Schema, derived from the serde types themselves (schemars
//! reads the same `#[serde]` attributes the parser obeys: defaults, `kind` tags, unknown keys
//! refused), so it cannot drift from what `parse` accepts. `python -m coop schema` prints it;
//! `docs/scenario.schema.json` is this text, checked by the tests to be current.
//!
//! The schema states the shape of a scenario (keys, types, tags); the rules that need more
//! than one field (a robot id below n, a positive mass, a connected graph) are validation's.

use super::ScenarioSpec;

/// The schema of a scenario file, pretty-printed JSON.
#[must_use]
pub fn json_schema() -> String {
    let schema = schemars::schema_for!(ScenarioSpec);
    serde_json::to_string_pretty(&schema).expect("a schema is JSON") + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schema_names_every_algorithm_and_refuses_unknown_keys() {
        let text = json_schema();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["title"], "ScenarioSpec");
        assert_eq!(v["additionalProperties"], false);
        for kind in crate::algorithms::KINDS {
            assert!(text.contains(&format!("\"{kind}\"")), "{kind}");
        }
        let required = v["required"].as_array().unwrap();
        for key in ["payload", "robots", "algorithm", "duration_s", "dt_s"] {
            assert!(required.iter().any(|r| r == key), "{key}");
        }
    }
}
