//! A random team, graph, channel model and traffic through the router; see `coop_fuzz::router`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|case: coop_fuzz::router::Case| {
    coop_fuzz::router::run(&case);
});
