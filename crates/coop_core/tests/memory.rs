//! A run that would not fit in memory is refused before anything is allocated, naming the
//! field; the estimate is close to what a run really holds.

use coop_core::error::CoreError;
use coop_core::scenario::{Channel, Plan};
use coop_core::sim::memory::{check_batch, estimate};
use coop_core::sim::{Session, Silent};
use coop_core::workloads::{Workload, scenario};

#[test]
fn a_run_above_the_limit_is_refused_naming_robots() {
    let mut s = scenario(Workload::FranchiSpin, 100_000, false, 1);
    s.execution.max_memory_bytes = Some(50 << 20);
    match Plan::build(s) {
        Err(CoreError::Scenario(e)) => {
            assert_eq!(e.field, "robots", "{e}");
            assert!(
                e.reason.contains("GiB") && e.reason.contains("max_memory_bytes"),
                "{e}"
            );
        }
        other => panic!("expected a ScenarioError, got {other:?}"),
    }
}

#[test]
fn a_recording_above_the_limit_is_refused_naming_record() {
    let mut s = scenario(Workload::Consensus, 10_000, false, 1);
    s.duration_s = 10.0;
    s.record.every = 1;
    s.record.channels = Channel::ALL.to_vec();
    s.execution.max_memory_bytes = Some(200 << 20);
    match Plan::build(s) {
        Err(CoreError::Scenario(e)) => assert_eq!(e.field, "record", "{e}"),
        other => panic!("expected a ScenarioError, got {other:?}"),
    }
}

/// The estimate is within 30 % of what the runtime reports holding (agents, edges, arenas,
/// counters, topology, I/O) for the three decentralized algorithms.
#[test]
fn the_estimate_matches_what_a_run_holds() {
    for w in [
        Workload::Consensus,
        Workload::TransportPi,
        Workload::FranchiSpin,
    ] {
        let plan = Plan::build(scenario(w, 50_000, false, 1)).unwrap();
        let est = estimate(&plan);
        let part = |name: &str| est.parts.iter().find(|(p, _)| *p == name).unwrap().1 as f64;
        let predicted = part("agents") + part("messages") + part("robot I/O");
        let mut s = Session::new(&plan).unwrap();
        s.advance(3, &mut Silent).unwrap();
        let runtime = s.runtime_bytes() as f64;
        let out = s.finish();
        let held = runtime + out.state_bytes.iter().sum::<usize>() as f64;
        let ratio = predicted / held;
        assert!(
            (0.7..1.3).contains(&ratio),
            "{}: predicted {predicted}, held {held}",
            w.name()
        );
    }
}

/// A step API's batch that records nothing is charged for its copies' agents, messages and
/// plants, not for a recording it never holds; one that records is charged for every copy's
/// (`memory::check_batch`, under `execution.max_memory_bytes`).
#[test]
fn a_batch_that_records_nothing_is_not_charged_for_a_recording() {
    let mut s = scenario(Workload::Consensus, 100, false, 1);
    s.duration_s = 100.0;
    s.record.every = 1;
    s.record.channels = Channel::ALL.to_vec();
    let est = estimate(&Plan::build(s.clone()).unwrap());
    let rec = est.parts.iter().find(|(p, _)| *p == "recording").unwrap().1;
    let total = est.total();
    let copies = 100u64;
    // Room for one run and a hundred copies without their recordings, not for a hundred with.
    let cap = 2 * (total + total / 10 + (64 << 20));
    assert!(copies * (total - rec + (64 << 10)) * 11 / 10 + (64 << 20) < cap);
    assert!(copies * total > cap);
    s.execution.max_memory_bytes = Some(cap);
    let plan = Plan::build(s).unwrap();
    check_batch(&plan, copies, false).unwrap();
    let e = check_batch(&plan, copies, true).unwrap_err();
    assert_eq!(e.field, "num_envs", "{e}");
    assert!(e.reason.contains("max_memory_bytes"), "{e}");
}
