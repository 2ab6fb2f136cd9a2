//! `consensus`: each robot holds one number and the team averages it over the message layer
//! with Metropolis weights ([`crate::blocks::consensus`]). It applies no force; it exists to
//! exercise and measure the message layer with a real block.

use crate::agent::{Agent, AgentContext, Command, Local, ProbeSpec};
use crate::blocks::consensus::{ConsensusMsg, MetropolisAverager};
use crate::net::{Inbox, Outbox};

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
