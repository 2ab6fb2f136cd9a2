//! Estimator building blocks shared by the algorithms. Each is pure and small, and tested
//! against the property its paper proves.

pub mod consensus;
