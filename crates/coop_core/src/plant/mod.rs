//! The physical world. This module is the only place that touches rapier types: rapier's maths
//! is glam-based, the rest of coop uses nalgebra, and [`convert`] is the boundary.

mod colliders;
pub mod convert;
mod friction;
mod lone_body;
pub mod manipulator;
mod payload;
mod shape;

pub use colliders::first_overlap;
pub use friction::{Friction, StepState};
pub use payload::{BodySnapshot, MAX_SPEED_M_S, PayloadPlant, PlantConfig, RobotMount};
pub use shape::{MassSpec, Obstacle, Shape};
