//! The checks behind coop's fuzz targets, as plain functions.
//!
//! `fuzz_targets/*.rs` wrap them for libFuzzer; `tests/smoke.rs` drives them on stable with
//! pseudo-random inputs (and on any saved corpus or crash files), so they can be exercised
//! without cargo-fuzz.
//!
//! Two checks fail on the core as it stands and can be turned off to let the fuzzer look past
//! them (see README.md):
//! * `COOP_FUZZ_ALLOW_NONCANONICAL=1`: accept a payload whose bytes differ from the canonical
//!   re-encoding of the message it decodes to.
//! * `COOP_FUZZ_ALLOW_DEAD_RECEIVED=1`: accept a crashed robot counting as received messages
//!   that its sender counts as dropped.

pub mod router;
pub mod wire;

use std::sync::OnceLock;

/// Whether the environment variable `name` is set to a non-empty value other than `0`.
pub(crate) fn flag(name: &'static str, cell: &'static OnceLock<bool>) -> bool {
    *cell.get_or_init(|| std::env::var(name).is_ok_and(|v| !v.is_empty() && v != "0"))
}
