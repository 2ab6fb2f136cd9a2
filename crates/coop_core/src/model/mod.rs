//! The controller-side model of a planar mobile manipulator: a holonomic base (fixed, or free to
//! translate without rotating) carrying a serial arm of 1..=3 revolute links, moving in the
//! horizontal plane (no gravity).
//!
//! This is deliberately separate code from the rapier plant: a controller knows its arm only
//! through this model, whose dynamic parameters may be wrong ([`ArmModel::perturbed`]), exactly
//! the situation the adaptive-control papers study.
//!
//! - [`arm`]: geometry and inertial parameters, the parameter vector π.
//! - [`kinematics`]: tool pose, analytic Jacobian J(q), and J̇ q̇.
//! - [`dynamics`]: M(q), the Christoffel C(q, q̇), and the Slotine–Li regressor
//!   Y(q, q̇, q̇_r, q̈_r) π = M q̈_r + C q̇_r + F_v q̇_r.
//!
//! Generalized coordinates: q = [x_b, y_b, θ_1, …, θ_k] for a free base and q = [θ_1, …, θ_k]
//! for a fixed one; θ_1 is measured from the base frame, θ_j from link j−1. All functions take
//! slices (`DVector::as_slice()`), so sensor buffers pass without copies; the `_into` variants
//! write into caller-owned matrices and do not allocate once those have the right shape.

pub mod arm;
pub mod dynamics;
pub mod kinematics;

pub use arm::{ArmModel, BaseKind, LinkParams, MAX_DOF, MAX_LINKS, MAX_PARAMS};
