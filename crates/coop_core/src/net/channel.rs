//! The channel model applied to every directed edge.

use crate::ids::RobotId;
use serde::{Deserialize, Serialize};

/// Edge {a, b} is down (both directions) for t in [t0_s, t1_s].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkFailure {
    pub a: RobotId,
    pub b: RobotId,
    pub t0_s: f64,
    pub t1_s: f64,
}

/// Robot `robot` stops for good at `t_s`: it no longer senses, sends or acts (it applies no
/// force), and what is sent to it is lost. Messages it sent before are still delivered.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Crash {
    pub robot: RobotId,
    pub t_s: f64,
}

/// Latency, loss and capacity of every directed edge, plus scheduled faults. All randomness is
/// drawn from the sender's own channel stream, so results do not depend on thread count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChannelModel {
    /// A message sent in round g can be read in round g + latency_rounds (≥ 1: rounds are
    /// synchronous, nobody reads what is sent in the same round).
    pub latency_rounds: u32,
    /// Bernoulli probability that a message is lost, independently per message.
    pub drop_prob: f64,
    /// Wire bytes a directed edge carries per round; messages past the budget are dropped.
    pub byte_budget_per_round: Option<u64>,
    pub link_failures: Vec<LinkFailure>,
    pub crashes: Vec<Crash>,
}

impl Default for ChannelModel {
    fn default() -> Self {
        Self {
            latency_rounds: 1,
            drop_prob: 0.0,
            byte_budget_per_round: None,
            link_failures: Vec::new(),
            crashes: Vec::new(),
        }
    }
}

impl ChannelModel {
    /// The time at which `robot` crashes, if it does.
    #[must_use]
    pub fn crash_time(&self, robot: RobotId) -> Option<f64> {
        self.crashes
            .iter()
            .filter(|c| c.robot == robot)
            .map(|c| c.t_s)
            .reduce(f64::min)
    }
}
