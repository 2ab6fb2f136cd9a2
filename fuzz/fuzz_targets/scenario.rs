//! Arbitrary bytes as a TOML and a JSON scenario: parse, validate, `Plan::build`, round trip;
//! never a panic, never an allocation above the caps of `coop_fuzz::alloc` (see there).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[global_allocator]
static ALLOC: coop_fuzz::alloc::Capped = coop_fuzz::alloc::Capped;

fuzz_target!(|data: &[u8]| {
    coop_fuzz::scenario::run(data);
});
