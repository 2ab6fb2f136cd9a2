//! The benchmark workloads do the work they are meant to, at small and large n: their
//! estimators are running once warmed up (the benches assert the same before timing).

use coop_core::scenario::Plan;
use coop_core::sim::{Session, Silent};
use coop_core::workloads::{Workload, check, scenario, warmup_steps};

fn played(w: Workload, n: usize, physics: bool) -> Session {
    let plan = Plan::build(scenario(w, n, physics, 1)).expect("workload scenario is valid");
    let mut s = Session::new(&plan).expect("session builds");
    s.advance(warmup_steps(w) + 20, &mut Silent).expect("runs");
    s
}

#[test]
fn every_workload_works_on_small_teams() {
    for w in Workload::ALL {
        for n in [10, 100] {
            for physics in [true, false] {
                if w.needs_physics() && !physics {
                    continue;
                }
                let s = played(w, n, physics);
                if let Err(e) = check(w, &s) {
                    panic!("{} n = {n} physics {physics}: {e}", w.name());
                }
            }
        }
    }
}

#[test]
fn franchi_spin_works_on_a_big_team_without_physics() {
    let s = played(Workload::FranchiSpin, 5_000, false);
    check(Workload::FranchiSpin, &s).unwrap();
}

/// The per-robot state of the decentralized agents, as the runtime reports it, does not
/// depend on n (printed for docs/benchmarks.md: `cargo test --test workloads -- --nocapture`).
#[test]
fn per_robot_state_is_the_same_at_every_n() {
    for w in [
        Workload::Consensus,
        Workload::TransportPi,
        Workload::FranchiSpin,
    ] {
        let mut seen = Vec::new();
        for n in [10, 1000, 5000] {
            let s = played(w, n, false);
            let runtime = s.runtime_bytes() as f64 / n as f64;
            let out = s.finish();
            let state = out.state_bytes.iter().sum::<usize>() as f64 / n as f64;
            eprintln!(
                "{} n = {n}: agent state {state:.0} B, runtime {runtime:.0} B per robot",
                w.name()
            );
            seen.push(out.state_bytes[0]);
        }
        assert!(
            seen.windows(2).all(|w| w[0] == w[1]),
            "{}: {seen:?}",
            w.name()
        );
    }
}
