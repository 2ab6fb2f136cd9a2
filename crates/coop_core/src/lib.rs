//! coop_core: decentralized cooperative manipulation in pure Rust.
//!
//! Robots are isolated actors ([`agent::Agent`]) that see only their own sensors and talk only
//! to one-hop neighbours through the message layer ([`net`]); the payload lives in a rapier2d
//! world ([`plant`]); a [`scenario::ScenarioSpec`] describes a run and [`sim::run`] executes it
//! into a columnar [`record::Recording`]. See DESIGN.md for the map.

pub mod agent;
pub mod algorithms;
pub mod blocks;
pub mod check;
pub mod error;
pub mod geom;
pub mod graph;
pub mod ids;
pub mod model;
pub mod net;
pub mod plant;
pub mod record;
pub mod scenario;
pub mod sim;
pub(crate) mod tagged;
pub mod verdict;
pub mod warning;
pub mod workloads;

pub use error::{CoreError, ScenarioError};
pub use scenario::ScenarioSpec;
pub use sim::{RunOutput, run};
