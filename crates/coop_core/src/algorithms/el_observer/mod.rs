//! `el_observer`: networked cooperative mobile manipulators with a finite-time distributed
//! estimate of the task reference, a distributed global-state observer, adaptive control, and
//! distributed internal-force estimation and interaction control (the distributed-observer
//! paper in `../shared/papers`, planar: `docs/reproductions/el-observer-equations.md`).
//!
//! - [`spec`]: the scenario section and the reference time law.
//! - [`task`]: the absolute and relative task functions (46)–(49) in closed form.
//! - [`agent`]: one robot; [`msg`]: what it sends; [`probes`]: what it reports.

pub mod agent;
pub mod build;
pub mod msg;
pub mod probes;
pub mod spec;
pub mod task;

pub use agent::{ElObserverAgent, ElObserverConfig};
pub use spec::{ElObserverGains, ElObserverMode, ElObserverSpec, KinematicDtau, MoveSpec};
