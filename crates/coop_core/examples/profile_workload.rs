//! Plays one benchmark workload for profiling: `cargo run --release --example profile_workload
//! -- franchi 100000 200 [off|on] [threads]` (workload, n, timed steps, physics, threads), and
//! prints ns per robot-step of the timed steps (after the warm-up).

use coop_core::scenario::Plan;
use coop_core::sim::{Session, Silent};
use coop_core::workloads::{Workload, check, scenario, warmup_steps};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let w = Workload::from_name(args.get(1).map_or("franchi", String::as_str)).expect("workload");
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let steps: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(200);
    let physics = args.get(4).is_some_and(|s| s == "on");
    let threads: u32 = args.get(5).and_then(|s| s.parse().ok()).unwrap_or(1);
    let t0 = Instant::now();
    let plan = Plan::build(scenario(w, n, physics, threads)).expect("valid");
    let mut s = Session::new(&plan).expect("builds");
    let setup = t0.elapsed();
    s.set_threads(threads).unwrap();
    s.advance(warmup_steps(w), &mut Silent).unwrap();
    check(w, &s).expect("working");
    let t0 = Instant::now();
    s.advance(steps, &mut Silent).unwrap();
    let dt = t0.elapsed();
    println!(
        "{} n={n} physics={physics} threads={threads}: {:.1} ns per robot-step, set-up {:.0} ns per robot, check: {}",
        w.name(),
        dt.as_nanos() as f64 / (n as f64 * steps as f64),
        setup.as_nanos() as f64 / n as f64,
        check(w, &s).unwrap()
    );
}
