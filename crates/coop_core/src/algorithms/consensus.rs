//! `consensus`: each robot holds one number and the team averages it over the message layer
//! with Metropolis weights ([`crate::blocks::consensus`]). It applies no force; it exists to
//! exercise and measure the message layer with a real block.

use crate::agent::{Agent, AgentContext, Command, Local, ProbeSpec};
use crate::algorithms::{Algorithm, Footprint, Launch, Launched, Robots, Setup, Team};
use crate::blocks::consensus::{ConsensusMsg, MetropolisAverager};
use crate::check::{Checked, err, finite_all};
use crate::error::CoreError;
use crate::ids::{Stream, rng_for};
use crate::net::{Inbox, Outbox};
use crate::warning::Warning;
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// The `consensus` section. `values` gives each robot's initial value; without it each robot
/// draws its own uniformly in [0, 1) from its seed.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ConsensusSpec {
    #[serde(default)]
    pub values: Option<Vec<f64>>,
}

impl Algorithm for ConsensusSpec {
    /// It applies no force, so any robot can run it.
    fn robots(&self) -> Robots {
        Robots::Any
    }

    fn validate(&self, team: &Team<'_>) -> Checked {
        if let Some(v) = &self.values {
            let n = team.n;
            if v.len() != n as usize {
                return err(
                    "algorithm.values",
                    format!("needs one value per robot ({n}), got {}", v.len()),
                );
            }
            finite_all("algorithm.values", v)?;
        }
        Ok(())
    }

    fn warnings(&self, setup: &Setup<'_>) -> Vec<Warning> {
        if setup.graph.is_connected() {
            Vec::new()
        } else {
            vec![Warning::new(
                "not_connected",
                "the communication graph is not connected: consensus agrees only within each component",
            )]
        }
    }

    fn probes(&self, n: usize) -> Vec<ProbeSpec> {
        ConsensusAgent::probe_specs(n)
    }

    fn footprint(&self, _setup: &Setup<'_>) -> Footprint {
        Footprint::of::<ConsensusAgent>()
    }

    /// Robot i starts from `values[i]`, or from its own draw of the scenario's seed.
    fn launch(&self, setup: &Setup<'_>, launch: Launch<'_>) -> Result<Launched, CoreError> {
        launch.agents(|i| {
            let x0 = match &self.values {
                Some(v) => v[i as usize],
                None => rng_for(setup.seed, Stream::AgentInit, u64::from(i)).random::<f64>(),
            };
            ConsensusAgent::new(&setup.context(i), x0)
        })
    }
}

#[derive(Debug, Clone)]
pub struct ConsensusAgent {
    avg: MetropolisAverager,
}

impl ConsensusAgent {
    /// Built from the robot's own context and its own initial value only.
    #[must_use]
    pub fn new(ctx: &AgentContext, initial_value: f64) -> Self {
        Self {
            avg: MetropolisAverager::new(initial_value, ctx.neighbors.len() as u32),
        }
    }

    #[must_use]
    pub fn value(&self) -> f64 {
        self.avg.value
    }
}

impl Agent for ConsensusAgent {
    type Msg = ConsensusMsg;
    type Edge = ();

    fn edge(&self, _neighbor: crate::ids::RobotId) {}
    const PROBES: &'static [ProbeSpec] = &[ProbeSpec {
        name: "x",
        width: 1,
    }];

    fn sense(&mut self, _edges: &mut [()], _local: &Local) {}

    fn exchange(
        &mut self,
        _edges: &mut [()],
        _round: u32,
        inbox: &Inbox<'_, ConsensusMsg>,
        out: &mut Outbox<'_, ConsensusMsg>,
    ) {
        // With latency > 1 several values of one neighbour may arrive at once; each is one
        // Metropolis term, as if its rounds had been merged.
        self.avg.update(inbox.iter().map(|(_, m)| *m));
        out.broadcast(&self.avg.message());
    }

    fn act(&mut self, _edges: &mut [()]) -> Command {
        Command::Idle
    }

    fn probe(&self, _edges: &[()], out: &mut [f64]) {
        out[0] = self.avg.value;
    }
}
