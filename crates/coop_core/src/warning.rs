//! What a run tells its user besides its arrays: a [`Warning`] has a stable `code` to filter
//! on, the robots it concerns, and its sentence. Agents report [`Report`]s; the runtime groups
//! equal ones into one warning naming the robots that gave it.

use serde::Serialize;

/// One thing the user must know about a result (legal input that does not do what it seems,
/// an estimate that never became valid, a sufficient condition that fails).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Warning {
    /// What kind of warning it is, `snake_case`, stable across versions (the text may change).
    pub code: &'static str,
    /// The robots it concerns, in id order; empty for the scenario as a whole.
    pub robots: Vec<u32>,
    /// The sentence, naming the robots when there are any.
    pub text: String,
}

impl Warning {
    /// A warning about the scenario or the run as a whole.
    #[must_use]
    pub fn new(code: &'static str, text: impl Into<String>) -> Self {
        Self {
            code,
            robots: Vec::new(),
            text: text.into(),
        }
    }
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

/// What one agent reports at the end of a run ([`crate::agent::Agent::report`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Report {
    pub code: &'static str,
    pub text: String,
}

impl Report {
    #[must_use]
    pub fn new(code: &'static str, text: impl Into<String>) -> Self {
        Self {
            code,
            text: text.into(),
        }
    }
}

/// "every robot", "robot 3", "robots 1, 4" or "12 of 50 robots (first: 2)": the robots a warning
/// names, `ids` in id order out of a team of `n`.
#[must_use]
pub fn robots_phrase(ids: &[u32], n: usize) -> String {
    if ids.len() == n {
        "every robot".to_string()
    } else if ids.len() <= 8 {
        let list: Vec<String> = ids.iter().map(ToString::to_string).collect();
        format!(
            "robot{} {}",
            if ids.len() > 1 { "s" } else { "" },
            list.join(", ")
        )
    } else {
        format!("{} of {} robots (first: {})", ids.len(), n, ids[0])
    }
}
