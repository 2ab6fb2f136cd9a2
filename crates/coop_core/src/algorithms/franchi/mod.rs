//! `franchi`: decentralized estimation of an unknown load from contact velocities only, and
//! the decentralized control law that uses the estimates (Franchi, Petitti & Rizzo, ICRA 2015;
//! Petitti, Franchi, Di Paola & Rizzo, ICRA 2016; the slides in `../shared/papers`).
//!
//! - [`spec`]: the scenario section (mode, phases, excitation, gains, task).
//! - [`phase`]: the identification schedule and its excitation signals.
//! - [`pair`]: z_ij from the relative contact velocity (d_ij by filtered least squares).
//! - [`agent`]: the estimated (fully decentralized) robot; [`ideal`]: the true-value baseline.
//! - [`control`]: the partially decentralized law and the spin-up law.
//! - [`membership`]: silent neighbours, membership changes, and the schedule they re-plan.

pub mod agent;
mod algorithm;
pub mod control;
pub mod ideal;
pub mod membership;
pub mod msg;
pub mod pair;
pub mod phase;
pub mod probes;
pub mod spec;
mod timing;
mod truth;

pub use agent::{FranchiAgent, FranchiShared};
pub use ideal::FranchiIdealAgent;
pub use spec::{
    FranchiControl, FranchiEstimator, FranchiExcitation, FranchiMode, FranchiPhases, FranchiSpec,
};
