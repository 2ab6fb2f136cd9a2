//! One module per paper (see DESIGN.md's algorithm table), plus the consensus demonstrator, and
//! the seam through which the runtime runs any of them ([`seam`]).
//!
//! The table below is the one place that lists them: the scenario's `algorithm` section
//! ([`AlgorithmSpec`], `kind` = the name in the table) and the one dispatch from a section to
//! its [`Algorithm`]. Adding an algorithm is a folder of its own and one line here
//! (`docs/adding-an-algorithm.md`).

pub mod consensus;
pub mod el_observer;
pub mod force_ants;
pub mod franchi;
mod manipulation;
pub mod predictive_adaptive;
pub mod python;
pub mod seam;
pub mod transport_pi;

pub use seam::{Algorithm, External, Footprint, Launch, Launched, LoadPrior, Robots, Setup, Team};
use serde::Serialize;

/// Declares [`AlgorithmSpec`] from the table: one variant per algorithm, its section type (which
/// implements [`Algorithm`]) and its `kind`.
macro_rules! algorithm_table {
    ($( $(#[$doc:meta])* $variant:ident($spec:ty) = $kind:literal ),* $(,)?) => {
        crate::tagged::tagged_enum! {
            /// Which controller/estimator every robot runs, with its parameters.
            #[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
            #[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
            pub enum AlgorithmSpec {
                $( $(#[$doc])* $variant($spec) ),*
            }
        }

        /// Every algorithm's `kind`, in the table's order.
        pub const KINDS: &[&str] = &[$($kind),*];

        impl AlgorithmSpec {
            /// The algorithm this section selects: the one dispatch.
            #[must_use]
            pub fn algorithm(&self) -> &dyn Algorithm {
                match self {
                    $( Self::$variant(a) => a ),*
                }
            }

            /// The section's `kind`.
            #[must_use]
            pub fn kind(&self) -> &'static str {
                match self {
                    $( Self::$variant(_) => $kind ),*
                }
            }
        }
    };
}

algorithm_table! {
    /// Farivarnejad & Berman, eqs. (3) and (39).
    TransportPi(transport_pi::TransportPiGains) = "transport_pi",
    /// Franchi et al.: estimate the unknown load from contact velocities, then track.
    Franchi(franchi::FranchiSpec) = "franchi",
    /// The distributed-observer paper: finite-time reference estimate, global state observer,
    /// adaptive control, internal-force estimation and interaction control (manipulators).
    ElObserver(el_observer::ElObserverSpec) = "el_observer",
    /// The predictive-adaptive paper: filtered-dynamics least squares of arm and load
    /// parameters and computed-torque control with internal forces, centralized on a star
    /// graph around a coordinating robot (manipulators).
    PredictiveAdaptive(predictive_adaptive::PredictiveAdaptiveSpec) = "predictive_adaptive",
    /// Metropolis average consensus of one value per robot.
    Consensus(consensus::ConsensusSpec) = "consensus",
    /// Wang & Schwager, Force-ANTS: followers align their forces with the leader's from the
    /// load's motion at their own attachment points; no messages.
    ForceAnts(force_ants::ForceAntsSpec) = "force_ants",
    /// Agents written in Python (`coop.Agent`) or driven step by step (`coop.Env`).
    Python(python::PythonSpec) = "python",
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each `kind` of the table is the one serde reads (the variant's name in snake_case): a
    /// table with that kind and an unknown key fails on the key, not on the kind.
    #[test]
    fn kinds_are_the_tags_serde_reads() {
        for kind in KINDS {
            let v = serde_json::json!({"kind": kind, "no_such_key": 1});
            let e = serde_json::from_value::<AlgorithmSpec>(v)
                .unwrap_err()
                .to_string();
            assert!(!e.contains("unknown variant"), "{kind}: {e}");
        }
        let v = serde_json::json!({"kind": "no_such_algorithm"});
        let e = serde_json::from_value::<AlgorithmSpec>(v)
            .unwrap_err()
            .to_string();
        for kind in KINDS {
            assert!(e.contains(kind), "{kind} missing from {e}");
        }
    }
}
