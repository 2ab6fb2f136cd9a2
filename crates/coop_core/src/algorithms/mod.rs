//! One module per paper (see DESIGN.md's algorithm table), plus the consensus demonstrator.

pub mod consensus;
pub mod franchi;
pub mod transport_pi;

use crate::agent::probe_width as width_of;
use crate::scenario::AlgorithmSpec;

/// Total probe width of the agent an algorithm spec selects.
#[must_use]
pub fn probe_width(spec: &AlgorithmSpec) -> usize {
    match spec {
        AlgorithmSpec::TransportPi(_) => width_of::<transport_pi::TransportPiAgent>(),
        AlgorithmSpec::Consensus { .. } => width_of::<consensus::ConsensusAgent>(),
        AlgorithmSpec::Franchi(_) => width_of::<franchi::FranchiAgent>(),
    }
}
