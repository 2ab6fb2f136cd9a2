//! `python`: robots whose agents are not built in Rust. Their decisions come from outside the
//! loop — from `coop.Agent` objects written in Python, or from a policy stepping a `coop.Env` —
//! through [`crate::sim::env`], under the same rules as the built-in agents: each robot sees its
//! own sensors and its inbox only, and its messages go to its neighbours through the same
//! channel model (latency, drops, budgets, crashes, byte accounting).
//!
//! The section declares what the outside must know before anything runs: how wide a message is.
//! It may also name the agent class that `coop.run` should build (`agent = "module:Class"`) and
//! its parameters; the core only keeps them for the Python side.

use crate::agent::ProbeSpec;
use crate::algorithms::{Algorithm, External, Footprint, Launch, Launched, Robots, Setup, Team};
use crate::check::{Checked, err};
use crate::error::{CoreError, ScenarioError};
use crate::sim::env::{MAX_MESSAGE_WIDTH, Puppet};
use serde::{Deserialize, Serialize};

/// The `python` section.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PythonSpec {
    /// Numbers (f64) per message; 0: the robots send nothing. At most 16.
    #[serde(default)]
    pub message_width: u32,
    /// The agent class `coop.run` builds for each robot, as `"module:Class"` (optional: agents
    /// can be passed to `coop.run` directly, or a policy can step a `coop.Env`).
    #[serde(default)]
    pub agent: Option<String>,
    /// Keyword arguments for the agent class (besides its robot's own context).
    #[serde(default)]
    pub params: serde_json::Map<String, serde_json::Value>,
}

impl Algorithm for PythonSpec {
    /// The outside decides what each robot commands: a force or joint torques.
    fn robots(&self) -> Robots {
        Robots::Any
    }

    fn communicates(&self) -> bool {
        self.message_width > 0
    }

    /// One communication round a step at most: an outside agent reads its inbox, then sends
    /// and acts once per step ([`crate::sim::env`]).
    fn validate(&self, team: &Team<'_>) -> Checked {
        if team.rounds_per_step > 1 {
            return err(
                "rounds_per_step",
                format!(
                    "agents driven from outside play one communication round per step (0 or 1), got {}",
                    team.rounds_per_step
                ),
            );
        }
        if self.message_width > 0 && team.rounds_per_step == 0 {
            return err(
                "algorithm.message_width",
                "messages need a communication round: set rounds_per_step = 1",
            );
        }
        if self.message_width as usize > MAX_MESSAGE_WIDTH {
            return err(
                "algorithm.message_width",
                format!(
                    "a message carries at most {MAX_MESSAGE_WIDTH} numbers, got {}",
                    self.message_width
                ),
            );
        }
        if let Some(a) = &self.agent {
            let ok = a
                .split_once(':')
                .is_some_and(|(m, c)| !m.trim().is_empty() && !c.trim().is_empty());
            if !ok {
                return err(
                    "algorithm.agent",
                    format!("must be \"module:Class\" (e.g. \"my_agents:Mine\"), got {a:?}"),
                );
            }
        }
        Ok(())
    }

    fn probes(&self, _n: usize) -> Vec<ProbeSpec> {
        Vec::new()
    }

    fn external(&self) -> Option<External> {
        Some(External {
            message_width: self.message_width as usize,
        })
    }

    fn footprint(&self, _setup: &Setup<'_>) -> Footprint {
        Footprint::of::<Puppet>()
    }

    /// The runtime cannot build these agents itself: the scenario is valid, but it runs only
    /// with agents from outside (a Rust caller uses [`crate::sim::env::EnvBatch`]).
    fn launch(&self, _setup: &Setup<'_>, _launch: Launch<'_>) -> Result<Launched, CoreError> {
        Err(ScenarioError::new(
            "algorithm.kind",
            "the agents of a \"python\" algorithm come from outside the core: pass agents to \
             coop.run(scenario, agents=...), name them with algorithm.agent, or step the \
             scenario with coop.Env",
        )
        .into())
    }
}
