//! Same scenario and seed ⇒ bit-identical results; 1 thread vs 2 threads ⇒ bit-identical.

mod common;

use coop_core::scenario::{Channel, GraphSpec};
use coop_core::sim::{Silent, run};

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Every recorded column, estimate and truth column, bit for bit.
fn fingerprint(out: &coop_core::RunOutput) -> Vec<Vec<u64>> {
    let r = &out.recording;
    let mut f = vec![bits(&r.t_s)];
    f.extend(r.columns().map(|(_, c)| c.bits()));
    f.extend(r.estimates.iter().map(|e| bits(&e.data)));
    f.extend(r.truth.iter().map(|e| bits(&e.data)));
    f
}

fn noisy_consensus(threads: u32, seed: u64) -> coop_core::ScenarioSpec {
    let mut s = common::consensus(
        300,
        GraphSpec::RandomGeometric {
            radius: 0.12,
            seed: 3,
        },
        None,
        60,
    );
    s.channel.drop_prob = 0.3;
    s.channel.latency_rounds = 2;
    s.rounds_per_step = 3;
    s.seed = seed;
    s.record.channels = Channel::ALL.to_vec();
    s.execution.threads = threads;
    s.execution.parallel_min_robots = 0;
    s
}

fn noisy_transport(threads: u32, seed: u64) -> coop_core::ScenarioSpec {
    let angles: Vec<f64> = (0..300).map(|i| 0.3 * i as f64).collect();
    let mut s = common::berman(&angles, 0.08, 0.005, 2.0);
    s.noise.velocity_std_m_s = 0.01;
    s.seed = seed;
    s.execution.threads = threads;
    s.execution.parallel_min_robots = 0;
    s
}

#[test]
fn same_seed_same_bits_and_other_seed_other_bits() {
    let a = run(noisy_consensus(1, 5), &mut Silent).unwrap();
    let b = run(noisy_consensus(1, 5), &mut Silent).unwrap();
    let c = run(noisy_consensus(1, 6), &mut Silent).unwrap();
    assert_eq!(fingerprint(&a), fingerprint(&b));
    assert_ne!(fingerprint(&a), fingerprint(&c));
}

#[test]
fn one_thread_and_two_threads_are_bit_identical() {
    for (one, two) in [
        (noisy_consensus(1, 9), noisy_consensus(2, 9)),
        (noisy_transport(1, 9), noisy_transport(2, 9)),
        (noisy_arms(1), noisy_arms(2)),
    ] {
        let a = run(one, &mut Silent).unwrap();
        let b = run(two, &mut Silent).unwrap();
        assert_eq!(fingerprint(&a), fingerprint(&b));
    }
}

/// Four manipulators running el_observer under joint and wrist noise, split across threads.
fn noisy_arms(threads: u32) -> coop_core::ScenarioSpec {
    use coop_core::algorithms::el_observer::{ElObserverSpec, MoveSpec};
    let e = ElObserverSpec {
        mode: Default::default(),
        reference: MoveSpec {
            from: [0.0; 3],
            to: [1.0, 0.0, 0.0],
            t0_s: 0.0,
            duration_s: 5.0,
        },
        leaders: vec![0],
        gains: Default::default(),
        kinematic_dtau: Default::default(),
        internal_wrench_desired: vec![
            [3.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
        ],
        model_error: 0.15,
        grasp_offset_error_m: vec![],
        object_mass_kg: None,
        object_inertia_kg_m2: None,
    };
    let mut s = common::manipulators(4, coop_core::scenario::AlgorithmSpec::ElObserver(e), 0.2);
    s.noise.joint_pos_std = 0.002;
    s.noise.joint_vel_std = 0.002;
    s.noise.wrench_std = 0.2;
    s.seed = 9;
    s.execution.threads = threads;
    s.execution.parallel_min_robots = 0;
    s
}

/// Messages that really go through their wire encoding arrive unchanged, and the counted
/// sizes are the encoded ones.
#[test]
fn wire_roundtrip_changes_nothing() {
    let plain = run(noisy_consensus(1, 4), &mut Silent).unwrap();
    let mut s = noisy_consensus(1, 4);
    s.execution.wire_roundtrip = true;
    let wired = run(s, &mut Silent).unwrap();
    assert_eq!(fingerprint(&plain), fingerprint(&wired));
}

/// Where the runtime stores robots (in id order, or in the graph's order) changes nothing: not
/// for franchi under noise, loss, latency, a crash and a link failure, nor for consensus on a
/// graph whose ids scatter neighbours, serial or parallel.
#[test]
fn memory_order_changes_nothing() {
    use coop_core::net::{Crash, LinkDirection, LinkFailure};
    use coop_core::scenario::{Locality, Plan};
    let mut franchi = common::franchi(20, 0.01, 3);
    franchi.duration_s = 30.0;
    franchi.channel.drop_prob = 0.05;
    franchi.channel.crashes = vec![Crash {
        robot: 7,
        t_s: 25.0,
    }];
    let (a, b) = (
        0,
        Plan::build(franchi.clone()).unwrap().graph.neighbors(0)[0],
    );
    franchi.channel.link_failures = vec![LinkFailure {
        a,
        b,
        t0_s: 3.0,
        t1_s: 4.0,
        direction: LinkDirection::Both,
    }];
    let mut scattered = noisy_consensus(2, 3);
    scattered.graph = GraphSpec::Circulant { offsets: vec![97] };
    for base in [franchi, noisy_consensus(1, 2), scattered] {
        let mut off = base.clone();
        off.execution.locality = Locality::Off;
        let mut graph = base;
        graph.execution.locality = Locality::Graph;
        assert!(!Plan::build(graph.clone()).unwrap().layout.is_identity());
        let a = run(off, &mut Silent).unwrap();
        let b = run(graph, &mut Silent).unwrap();
        assert_eq!(fingerprint(&a), fingerprint(&b));
        assert_eq!(a.net_totals, b.net_totals);
        assert_eq!(a.state_bytes, b.state_bytes);
        assert_eq!(a.warnings, b.warnings);
    }
}
