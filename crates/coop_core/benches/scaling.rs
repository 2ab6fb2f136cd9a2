//! Cost per robot-step as the team grows.
//!
//! Every benchmark runs [`run_plan`] on a [`Plan`] built once per configuration, outside the
//! timed loop (criterion's warm-up runs are not timed either): n robots evenly on the rim of a
//! disc payload (unique attachment points), ring graph, seeded, nothing recorded but the first
//! and last sample. Throughput is robot-steps: `Throughput::Elements(n * steps)`. The number of
//! steps shrinks as n grows so that one iteration takes roughly the same time at every n.
//!
//! An iteration is a whole run: besides the steps it builds the rapier world, the router and
//! the agents. The `setup` group measures that fixed part alone (a one-step run), so the
//! per-step cost can be told apart from it.
//!
//! Groups:
//! * `scaling/{consensus,transport_pi,franchi}/physics_{on,off}`: serial (`threads = 1`),
//!   n ∈ {10 … 10⁵}; franchi in its spin phase (the kinematic estimation), from a spinning start;
//! * `threads/{consensus,transport_pi}`: `threads` 1 vs 2 with `parallel_min_robots = 0`,
//!   physics on, n ∈ {10⁴, 10⁵};
//! * `setup/{consensus,transport_pi}`: a one-step run, serial, physics on (throughput there is
//!   robots set up per second).
//!
//! * `manipulators/el_observer/physics_{on,off}`: the el_observer reproduction's interaction
//!   case (`tests/common.rs::manipulators`), n ∈ {2, 4, 8, 16} (physics off also 64, 256), 200
//!   steps: each robot updates its estimate of every robot, so its work per step grows with n.
//!
//! `COOP_BENCH_SCALE` (a float, default 1) multiplies every step count, for a quick look
//! (`0.1`) or steadier numbers (`4`).

use coop_core::plant::Shape;
use coop_core::scenario::{
    AlgorithmSpec, ExecutionSpec, GraphSpec, InitialSpec, PayloadSpec, Plan, RecordSpec, RobotSpec,
    ScenarioSpec,
};
use coop_core::sim::{Silent, run_plan};
use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use std::hint::black_box;
use std::time::{Duration, Instant};

const SIZES: [u64; 5] = [10, 100, 1_000, 10_000, 100_000];
const PARALLEL_SIZES: [u64; 2] = [10_000, 100_000];
const DT_S: f64 = 0.01;
const RADIUS_M: f64 = 1.0;
const MIN_STEPS: u64 = 50;
const MAX_STEPS: u64 = 20_000;
const MEASUREMENT: Duration = Duration::from_secs(2);

#[derive(Debug, Clone, Copy)]
enum Algo {
    Consensus,
    TransportPi,
    Franchi,
}

impl Algo {
    fn name(self) -> &'static str {
        match self {
            Algo::Consensus => "consensus",
            Algo::TransportPi => "transport_pi",
            Algo::Franchi => "franchi",
        }
    }

    /// Robot-steps per iteration: the per-robot cost differs, so does the budget.
    fn robot_steps(self) -> f64 {
        match self {
            Algo::Consensus => 1.0e6,
            Algo::TransportPi => 3.0e6,
            Algo::Franchi => 2.0e5,
        }
    }
}

fn scale() -> f64 {
    std::env::var("COOP_BENCH_SCALE")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|s| *s > 0.0)
        .unwrap_or(1.0)
}

/// Control steps per iteration at team size `n`: a fixed robot-step budget, clamped to
/// [`MIN_STEPS`, `MAX_STEPS`]. The floor keeps the per-run setup (building the rapier world,
/// the router and the agents, about 2 µs per robot) a small part of an iteration at large n.
fn steps_for(algo: Algo, n: u64) -> u64 {
    let s = (algo.robot_steps() * scale() / n as f64).round() as u64;
    s.clamp(
        ((MIN_STEPS as f64 * scale()).round() as u64).max(1),
        MAX_STEPS,
    )
}

/// Times one run outside criterion (it also warms the caches) and gives the group enough
/// measurement time for its 10 samples, so criterion never has to cut a sample short.
fn fit_measurement_time<M: criterion::measurement::Measurement>(
    g: &mut criterion::BenchmarkGroup<'_, M>,
    plan: &Plan,
) {
    let t0 = Instant::now();
    run(plan);
    let once = t0.elapsed();
    g.measurement_time(MEASUREMENT.max(once * 12));
}

fn spec(algo: Algo, n: u64, steps: u64, physics: bool, threads: u32) -> ScenarioSpec {
    let robots = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            RobotSpec {
                attach_m: [RADIUS_M * a.cos(), RADIUS_M * a.sin()],
                mass_kg: 0.05,
                arm: None,
            }
        })
        .collect();
    let (algorithm, rounds_per_step) = match algo {
        // Each robot draws its initial value from its own seeded stream.
        Algo::Consensus => (AlgorithmSpec::Consensus { values: None }, 1),
        // transport_pi sends nothing: no communication rounds.
        Algo::TransportPi => (
            AlgorithmSpec::TransportPi(coop_core::algorithms::transport_pi::TransportPiGains {
                k: 0.08,
                k_i: 0.01,
                v_des_m_s: [0.1, 0.0],
            }),
            0,
        ),
        // Its spin phase, from a spinning start: the kinematic estimation (pair trackers,
        // centroid iteration, push-sum averages) with one round per step.
        Algo::Franchi => (
            AlgorithmSpec::Franchi(coop_core::algorithms::franchi::FranchiSpec::default()),
            1,
        ),
    };
    ScenarioSpec {
        name: format!("bench-{}-{n}", algo.name()),
        payload: PayloadSpec {
            shape: Shape::Disc { radius_m: RADIUS_M },
            mass_kg: Some(1.0),
            inertia_kg_m2: None,
            density_kg_m2: None,
            com_offset_m: [0.0, 0.0],
        },
        robots,
        graph: GraphSpec::Ring,
        algorithm,
        noise: Default::default(),
        channel: Default::default(),
        rounds_per_step,
        initial: InitialSpec {
            twist: [
                0.0,
                0.0,
                if matches!(algo, Algo::Franchi) {
                    0.3
                } else {
                    0.0
                },
            ],
            ..InitialSpec::default()
        },
        friction: Default::default(),
        obstacles: vec![],
        grasp: Default::default(),
        duration_s: steps as f64 * DT_S,
        dt_s: DT_S,
        seed: 7,
        record: RecordSpec {
            every: u32::MAX,
            channels: vec![],
            ..RecordSpec::default()
        },
        execution: ExecutionSpec {
            threads,
            parallel_min_robots: 0,
            physics,
            ..ExecutionSpec::default()
        },
    }
}

fn plan(algo: Algo, n: u64, steps: u64, physics: bool, threads: u32) -> Plan {
    let plan =
        Plan::build(spec(algo, n, steps, physics, threads)).expect("bench scenario is valid");
    assert_eq!(plan.steps, steps);
    plan
}

fn run(plan: &Plan) {
    let out = run_plan(black_box(plan), &mut Silent).expect("bench run succeeds");
    black_box(out);
}

fn scaling(c: &mut Criterion) {
    for algo in [Algo::Consensus, Algo::TransportPi, Algo::Franchi] {
        for physics in [true, false] {
            let mut g = c.benchmark_group(format!(
                "scaling/{}/physics_{}",
                algo.name(),
                if physics { "on" } else { "off" }
            ));
            g.sampling_mode(SamplingMode::Flat);
            for n in SIZES {
                let steps = steps_for(algo, n);
                let plan = plan(algo, n, steps, physics, 1);
                fit_measurement_time(&mut g, &plan);
                g.throughput(Throughput::Elements(n * steps));
                g.bench_with_input(BenchmarkId::from_parameter(n), &plan, |b, p| {
                    b.iter(|| run(p));
                });
            }
            g.finish();
        }
    }
}

fn threads(c: &mut Criterion) {
    for algo in [Algo::Consensus, Algo::TransportPi] {
        let mut g = c.benchmark_group(format!("threads/{}", algo.name()));
        g.sampling_mode(SamplingMode::Flat);
        for n in PARALLEL_SIZES {
            let steps = steps_for(algo, n);
            g.throughput(Throughput::Elements(n * steps));
            for threads in [1u32, 2] {
                let plan = plan(algo, n, steps, true, threads);
                fit_measurement_time(&mut g, &plan);
                g.bench_with_input(
                    BenchmarkId::new(format!("threads_{threads}"), n),
                    &plan,
                    |b, p| b.iter(|| run(p)),
                );
            }
        }
        g.finish();
    }
}

fn setup(c: &mut Criterion) {
    for algo in [Algo::Consensus, Algo::TransportPi] {
        let mut g = c.benchmark_group(format!("setup/{}", algo.name()));
        g.sampling_mode(SamplingMode::Flat);
        for n in SIZES {
            let plan = plan(algo, n, 1, true, 1);
            fit_measurement_time(&mut g, &plan);
            g.throughput(Throughput::Elements(n));
            g.bench_with_input(BenchmarkId::from_parameter(n), &plan, |b, p| {
                b.iter(|| run(p));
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
            fit_measurement_time(&mut g, &plan);
            g.throughput(Throughput::Elements(n * steps));
            g.bench_with_input(BenchmarkId::from_parameter(n), &plan, |b, p| {
                b.iter(|| run(p));
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(MEASUREMENT);
    targets = scaling, threads, setup, manipulators
}
criterion_main!(benches);
