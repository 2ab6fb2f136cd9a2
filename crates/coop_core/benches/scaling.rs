//! Cost per robot-step as the team grows, on workloads that do their real work at every n.
//!
//! The workloads are [`coop_core::workloads`] (the same scenarios `python -m coop bench` runs
//! through the binding): n robots on the rim of a disc, nothing recorded between the ends, and
//! for franchi a graph whose neighbours are far enough apart to see the load turn.
//!
//! * `step/{workload}/physics_{on,off}` — ids `threads_{1,2}/n`: a [`Session`] is built and
//!   played [`warmup_steps`] outside the timing, [`check`]ed (the bench panics if the
//!   estimators are not running), then timed over whole steps (`Session::advance`), and checked
//!   again. Throughput is robot-steps (`Throughput::Elements(n · steps)`). The same session is
//!   timed serially and on two threads (results do not depend on it). n ∈ {10 … 10⁶}; the later
//!   franchi phases (`franchi_observe`, `franchi_track`) need the dynamics and a graph of small
//!   diameter, so they run with physics on at n ≤ 1000.
//! * `setup/{workload}` — ids n: `Plan::build` plus `Session::new` (validation, graph, world,
//!   router, agents), serial; throughput is robots set up.
//! * `manipulators/el_observer/physics_{on,off}`: the el_observer reproduction's interaction
//!   case (`tests/common.rs::manipulators`), n ∈ {2, 4, 8, 16} (physics off also 64, 256), 200
//!   steps per iteration, set-up included: each robot updates its estimate of every robot, so
//!   its work per step grows with n.
//!
//! Environment: `COOP_BENCH_SCALE` (a float, default 1) multiplies the steps per iteration;
//! `COOP_BENCH_MAX_N` (default 10⁶) skips larger teams.

use coop_core::scenario::{AlgorithmSpec, GraphSpec, Plan, RecordSpec};
use coop_core::sim::{Session, Silent, run_plan};
use coop_core::workloads::{Workload, check, scenario, warmup_steps};
use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use std::hint::black_box;
use std::time::{Duration, Instant};

const SIZES: [usize; 6] = [10, 100, 1_000, 10_000, 100_000, 1_000_000];

fn scale() -> f64 {
    std::env::var("COOP_BENCH_SCALE")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|s| *s > 0.0)
        .unwrap_or(1.0)
}

fn max_n() -> usize {
    std::env::var("COOP_BENCH_MAX_N")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .unwrap_or(1_000_000)
}

/// Steps per timed iteration: about 2·10⁶ robot-steps (2·10⁵ for franchi), at least one step.
fn steps_for(w: Workload, n: usize) -> u64 {
    let budget = match w {
        Workload::Consensus | Workload::TransportPi => 2.0e6,
        _ => 2.0e5,
    };
    ((budget * scale() / n as f64).round() as u64).clamp(1, 20_000)
}

fn session(w: Workload, n: usize, physics: bool) -> Session {
    let plan = Plan::build(scenario(w, n, physics, 1)).expect("workload scenario is valid");
    let mut s = Session::new(&plan).expect("session builds");
    s.advance(warmup_steps(w), &mut Silent)
        .expect("warm-up runs");
    if let Err(e) = check(w, &s) {
        panic!("{} n = {n}: not working after the warm-up: {e}", w.name());
    }
    s
}

fn step(c: &mut Criterion) {
    for w in Workload::ALL {
        for physics in [true, false] {
            if w.needs_physics() && !physics {
                continue;
            }
            let mut g = c.benchmark_group(format!(
                "step/{}/physics_{}",
                w.name(),
                if physics { "on" } else { "off" }
            ));
            g.sampling_mode(SamplingMode::Flat);
            for n in SIZES {
                if n > w.max_n() || n > max_n() {
                    continue;
                }
                let steps = steps_for(w, n);
                let mut s = session(w, n, physics);
                // Size the measurement so that ten samples fit without cutting one short.
                let t0 = Instant::now();
                s.advance(steps, &mut Silent).expect("runs");
                g.measurement_time(Duration::from_secs(2).max(t0.elapsed() * 12));
                g.throughput(Throughput::Elements(n as u64 * steps));
                for threads in [1u32, 2] {
                    s.set_threads(threads).expect("threads");
                    g.bench_function(BenchmarkId::new(format!("threads_{threads}"), n), |b| {
                        b.iter_custom(|iters| {
                            let t0 = Instant::now();
                            for _ in 0..iters {
                                s.advance(steps, &mut Silent).expect("runs");
                            }
                            t0.elapsed()
                        });
                    });
                }
                if let Err(e) = check(w, &s) {
                    panic!("{} n = {n}: stopped working while timed: {e}", w.name());
                }
            }
            g.finish();
        }
    }
}

fn setup(c: &mut Criterion) {
    for w in [
        Workload::Consensus,
        Workload::TransportPi,
        Workload::FranchiSpin,
    ] {
        let mut g = c.benchmark_group(format!("setup/{}", w.name()));
        g.sampling_mode(SamplingMode::Flat);
        for n in SIZES {
            if n > max_n() {
                continue;
            }
            let spec = scenario(w, n, true, 1);
            let t0 = Instant::now();
            black_box(Session::new(&Plan::build(spec.clone()).unwrap()).unwrap());
            g.measurement_time(Duration::from_secs(2).max(t0.elapsed() * 12));
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::from_parameter(n), &spec, |b, spec| {
                b.iter_batched(
                    || spec.clone(),
                    |spec| black_box(Session::new(&Plan::build(spec).unwrap()).unwrap()),
                    criterion::BatchSize::PerIteration,
                );
            });
        }
        g.finish();
    }
}

#[path = "../tests/common.rs"]
mod common;

const ARM_SIZES: [u64; 4] = [2, 4, 8, 16];
/// Physics off, the agents alone: large enough teams to see the O(n) part of each robot's work.
const ARM_SIZES_AGENTS: [u64; 6] = [2, 4, 8, 16, 64, 256];

fn el_observer_plan(n: u64, steps: u64, physics: bool) -> Plan {
    use coop_core::algorithms::el_observer::{ElObserverMode, ElObserverSpec, MoveSpec};
    let n_us = n as usize;
    let squeeze = (0..n_us)
        .map(|i| {
            if i == 0 {
                [2.5 * (n as f64 - 1.0), 0.0, 0.0]
            } else {
                [-2.5, 0.0, 0.0]
            }
        })
        .collect();
    let e = ElObserverSpec {
        mode: ElObserverMode::Interaction,
        reference: MoveSpec {
            from: [0.0; 3],
            to: [3.0, 0.0, 0.0],
            t0_s: 0.0,
            duration_s: 15.0,
        },
        leaders: vec![0],
        gains: Default::default(),
        kinematic_dtau: Default::default(),
        internal_wrench_desired: squeeze,
        model_error: 0.15,
        grasp_offset_error_m: vec![],
        object_mass_kg: None,
        object_inertia_kg_m2: None,
    };
    let mut s = common::manipulators(n_us, AlgorithmSpec::ElObserver(e), steps as f64 * 1e-3);
    s.graph = GraphSpec::Ring;
    s.execution.threads = 1;
    s.execution.physics = physics;
    if physics {
        // More wrists on one load stiffen its side of the springs (validation says how much).
        s.execution.physics_substeps = if n > 8 { 8 } else { 4 };
    } else {
        // The world is frozen: no spring acts, so none needs checking (the agents compute the
        // same law on a zero wrench).
        s.grasp = coop_core::plant::manipulator::GraspSpec::Released;
    }
    s.record = RecordSpec {
        every: u32::MAX,
        channels: vec![],
        ..RecordSpec::default()
    };
    let plan = Plan::build(s).expect("bench scenario is valid");
    assert_eq!(plan.steps, steps);
    plan
}

fn manipulators(c: &mut Criterion) {
    let steps = ((200.0 * scale()).round() as u64).max(1);
    for physics in [true, false] {
        let mut g = c.benchmark_group(format!(
            "manipulators/el_observer/physics_{}",
            if physics { "on" } else { "off" }
        ));
        g.sampling_mode(SamplingMode::Flat);
        let sizes: &[u64] = if physics {
            &ARM_SIZES
        } else {
            &ARM_SIZES_AGENTS
        };
        for &n in sizes {
            let plan = el_observer_plan(n, steps, physics);
            let t0 = Instant::now();
            black_box(run_plan(&plan, &mut Silent).expect("bench run succeeds"));
            g.measurement_time(Duration::from_secs(2).max(t0.elapsed() * 12));
            g.throughput(Throughput::Elements(n * steps));
            g.bench_with_input(BenchmarkId::from_parameter(n), &plan, |b, p| {
                b.iter(|| black_box(run_plan(black_box(p), &mut Silent).expect("runs")));
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    targets = step, setup, manipulators
}
criterion_main!(benches);
