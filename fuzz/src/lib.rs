//! The checks behind coop's fuzz targets, as plain functions.
//!
//! `fuzz_targets/*.rs` wrap them for libFuzzer; `tests/smoke.rs` drives them on stable with
//! pseudo-random inputs (and on any saved corpus or crash files), so they can be exercised
//! without cargo-fuzz.

pub mod alloc;
pub mod router;
pub mod scenario;
pub mod wire;
