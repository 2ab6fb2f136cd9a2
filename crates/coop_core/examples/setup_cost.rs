//! Set-up cost of small scenarios, by stage: `cargo run --release --example setup_cost`.
use coop_core::scenario::Plan;
use coop_core::sim::{Session, Silent};
use coop_core::workloads::{Workload, scenario};
use std::time::Instant;

fn main() {
    for physics in [true, false] {
        let spec = scenario(Workload::TransportPi, 4, physics, 1);
        let reps = 2000;
        let (mut plan_ns, mut sess_ns, mut run_ns) = (0u128, 0u128, 0u128);
        for _ in 0..reps {
            let s = spec.clone();
            let t0 = Instant::now();
            let plan = Plan::build(s).unwrap();
            let t1 = Instant::now();
            let mut sess = Session::new(&plan).unwrap();
            let t2 = Instant::now();
            sess.advance(100, &mut Silent).unwrap();
            let t3 = Instant::now();
            std::hint::black_box(sess.finish());
            plan_ns += (t1 - t0).as_nanos();
            sess_ns += (t2 - t1).as_nanos();
            run_ns += (t3 - t2).as_nanos();
        }
        println!(
            "physics {physics}: plan {:.1} µs, session {:.1} µs, 100 steps {:.1} µs",
            plan_ns as f64 / reps as f64 / 1e3,
            sess_ns as f64 / reps as f64 / 1e3,
            run_ns as f64 / reps as f64 / 1e3
        );
    }
}
