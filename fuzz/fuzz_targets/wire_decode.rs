//! Arbitrary bytes into the wire decoder: never a panic; what decodes re-encodes to the same.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| coop_fuzz::wire::run(data));
