//! One module per paper (see DESIGN.md's algorithm table), plus the consensus demonstrator.

pub mod consensus;
pub mod el_observer;
pub mod franchi;
pub mod predictive_adaptive;
pub mod transport_pi;

use crate::agent::probe_width as width_of;
use crate::scenario::AlgorithmSpec;

/// Total probe width of the agent an algorithm spec selects, in a team of `n`.
#[must_use]
pub fn probe_width(spec: &AlgorithmSpec, n: usize) -> usize {
    match spec {
        AlgorithmSpec::TransportPi(_) => width_of::<transport_pi::TransportPiAgent>(n),
        AlgorithmSpec::Consensus { .. } => width_of::<consensus::ConsensusAgent>(n),
        AlgorithmSpec::Franchi(_) => width_of::<franchi::FranchiAgent>(n),
        AlgorithmSpec::ElObserver(_) => width_of::<el_observer::ElObserverAgent>(n),
        AlgorithmSpec::PredictiveAdaptive(_) => {
            width_of::<predictive_adaptive::PredictiveAdaptiveAgent>(n)
        }
    }
}
