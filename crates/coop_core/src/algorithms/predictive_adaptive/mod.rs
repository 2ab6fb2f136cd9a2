//! `predictive_adaptive`: predictive adaptive control of robots rigidly grasping one load — the
//! filtered dynamics and prediction errors (22)–(31), the least-squares update laws (32)–(35)
//! and the control law (42)–(47) with internal-force tracking (the predictive-adaptive paper in
//! `../shared/papers`, planar: `docs/reproductions/predictive-adaptive-equations.md`).
//!
//! The paper is centralized; here it runs on a star graph through the message layer (variant
//! B of the equations page, §10): each robot keeps its own model and least squares and sends
//! object-space vectors to the coordinator, which estimates the load, splits the wrenches and
//! answers each robot with an acceleration and a wrench. The coordinator's traffic, memory and
//! computation grow with the team — measured, not hidden.
//!
//! - [`spec`]: the scenario section; [`build`]: configs, checks and warnings.
//! - [`filter`]: the sampled filtered dynamics and the least squares.
//! - [`load`]: the load's planar dynamics about O, its regressors and the grasp blocks T_i.
//! - [`robot`]: what every robot computes; [`coordinator`]: what the coordinator adds.
//! - [`agent`]: the one agent type and its messaging; [`msg`]: the messages; [`probes`].

pub mod agent;
pub mod build;
pub mod coordinator;
pub mod dense;
pub mod filter;
pub mod load;
pub mod msg;
pub mod probes;
pub mod robot;
pub mod spec;

pub use agent::{PredictiveAdaptiveAgent, PredictiveAdaptiveConfig};
pub use msg::{Downlink, PredictiveAdaptiveMsg, Uplink};
pub use spec::{LeastSquaresPrior, PredictiveAdaptiveGains, PredictiveAdaptiveSpec};
