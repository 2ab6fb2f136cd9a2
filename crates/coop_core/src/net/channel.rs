//! The channel model applied to every directed edge.

use crate::check::{Checked, err, finite, non_negative, robot_id};
use crate::ids::RobotId;
use serde::{Deserialize, Serialize};

/// Edge {a, b} is down for t in [t0_s, t1_s]: in both directions, or in one (`direction`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LinkFailure {
    pub a: RobotId,
    pub b: RobotId,
    pub t0_s: f64,
    pub t1_s: f64,
    /// Which way messages are lost (default: both).
    #[serde(default, skip_serializing_if = "LinkDirection::is_both")]
    pub direction: LinkDirection,
}

/// The directions a [`LinkFailure`] silences.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum LinkDirection {
    #[default]
    Both,
    /// Only what a sends to b is lost (b no longer hears a; a still hears b).
    AToB,
    /// Only what b sends to a is lost.
    BToA,
}

impl LinkDirection {
    #[must_use]
    pub fn is_both(&self) -> bool {
        *self == LinkDirection::Both
    }

    /// Whether messages from `a` to `b` (`forward`) or from `b` to `a` are lost.
    #[must_use]
    pub fn silences(&self, forward: bool) -> bool {
        match self {
            LinkDirection::Both => true,
            LinkDirection::AToB => forward,
            LinkDirection::BToA => !forward,
        }
    }
}

/// Robot `robot` stops for good at `t_s`: it no longer senses, sends or acts (it applies no
/// force), and what is sent to it is lost. Messages it sent before are still delivered.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Crash {
    pub robot: RobotId,
    pub t_s: f64,
}

/// Latency, loss and capacity of every directed edge, plus scheduled faults. All randomness is
/// drawn from the sender's own channel stream, so results do not depend on thread count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
    /// The channel's own rules, for a team of `n` (fields named under `channel.`): the one
    /// place they are written.
    ///
    /// # Errors
    /// The first field that breaks one.
    pub fn validate(&self, n: u32) -> Checked {
        self.validate_delivery()?;
        if self.byte_budget_per_round == Some(0) {
            return err(
                "channel.byte_budget_per_round",
                "must be > 0 (omit it for no budget)",
            );
        }
        for (i, f) in self.link_failures.iter().enumerate() {
            let p = format!("channel.link_failures[{i}]");
            for x in [f.a, f.b] {
                robot_id(&p, x, n)?;
            }
            finite(&format!("{p}.t0_s"), f.t0_s)?;
            finite(&format!("{p}.t1_s"), f.t1_s)?;
            if f.t1_s < f.t0_s {
                return err(format!("{p}.t1_s"), "must be ≥ t0_s");
            }
        }
        for (i, cr) in self.crashes.iter().enumerate() {
            robot_id(&format!("channel.crashes[{i}].robot"), cr.robot, n)?;
            non_negative(&format!("channel.crashes[{i}].t_s"), cr.t_s)?;
        }
        Ok(())
    }

    /// The rules the router itself relies on, and refuses a model without (a scheduled fault
    /// on a robot it does not have is simply never met): latency ≥ 1, drop_prob in [0, 1].
    ///
    /// # Errors
    /// The field that breaks one.
    pub fn validate_delivery(&self) -> Checked {
        if self.latency_rounds < 1 {
            return err(
                "channel.latency_rounds",
                "must be ≥ 1 (rounds are synchronous)",
            );
        }
        finite("channel.drop_prob", self.drop_prob)?;
        if !(0.0..=1.0).contains(&self.drop_prob) {
            return err(
                "channel.drop_prob",
                format!("must be in [0, 1], got {}", self.drop_prob),
            );
        }
        Ok(())
    }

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
