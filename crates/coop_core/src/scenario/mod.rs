//! The scenario: one serde [`ScenarioSpec`] (from TOML, JSON or a Python dict), its validation,
//! and the [`Plan`] built from a valid one.
//!
//! Validation runs before anything is built and reports the first problem as a
//! [`ScenarioError`] naming the field (a dotted path) and the reason.

pub mod arms;
mod builder;
mod parse;
mod plan;
mod schema;
mod spec;
mod validate;

pub use parse::{from_json_str, from_toml_str, from_value};
pub use plan::Plan;
pub use schema::json_schema;
pub use spec::*;
pub use validate::{recording_size, validate};
