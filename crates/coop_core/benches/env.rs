//! The step API's throughput (`sim::env`): what a policy stepping `coop.Env` costs, without
//! Python (the `env` section of `python -m coop bench` times the same through the binding;
//! `docs/benchmarks.md`).
//!
//! * `env/batch_4/threads_{1,2}` — ids B ∈ {1, 64, 1024}: B copies of a 4-robot transport task
//!   (a 0.5 m square load of 1 kg, four 0.05 kg robots at its corners, VMAS `transport`'s
//!   shape), each robot pushing a constant 0.05 N along +x, no messages. One iteration is one
//!   `EnvBatch::step` of every copy (act, integrate, observe) into preallocated buffers.
//!   Throughput is robot-steps (4·B per iteration).
//! * `env/physics_floor_4/{lone,rapier}` — ids B ∈ {64, 1024}: the same B loads stepped by their
//!   plants alone (the force application and the integration, nothing of the loop): the floor
//!   under `env/batch_4`. `lone` is the plant the env uses (rapier's step replayed for a load
//!   with nothing to touch, `plant::lone_body`), `rapier` the same numbers through rapier's whole
//!   pipeline, one world per copy.
//! * `env/single_20` — one 20-robot copy, serially: the per-step overhead a lone policy sees.
//!
//! Each case checks its workload works: the load moves (its x grows), every robot is observed
//! alive, and the episodes are long enough that no copy resets inside the measurement.

use coop_core::algorithms::python::PythonSpec;
use coop_core::plant::PayloadPlant;
use coop_core::plant::Shape;
use coop_core::scenario::{AlgorithmSpec, PayloadSpec, Plan, RecordSpec, RobotSpec, ScenarioSpec};
use coop_core::sim::env::{Actions, Buffers, EnvBatch, Messages};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector2;

/// n robots evenly along the edge of a 0.5 m square load, from a corner (4: the corners).
pub fn transport(n: usize) -> ScenarioSpec {
    let payload = PayloadSpec {
        shape: Shape::Box {
            half_extents_m: [0.25, 0.25],
        },
        mass_kg: Some(1.0),
        inertia_kg_m2: None,
        density_kg_m2: None,
        com_offset_m: [0.0, 0.0],
    };
    let corners = [[0.25, 0.25], [-0.25, 0.25], [-0.25, -0.25], [0.25, -0.25]];
    let robots = (0..n)
        .map(|i| {
            let s = 4.0 * i as f64 / n as f64;
            let (side, t) = (s.floor() as usize, s.fract());
            let (a, b) = (corners[side], corners[(side + 1) % 4]);
            RobotSpec {
                attach_m: [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t],
                mass_kg: 0.05,
                arm: None,
            }
        })
        .collect();
    ScenarioSpec::new(
        payload,
        robots,
        AlgorithmSpec::Python(PythonSpec::default()),
        1.0e6,
        0.01,
    )
    .with_rounds_per_step(0)
    .with_record(RecordSpec {
        every: u32::MAX,
        channels: Vec::new(),
        ..RecordSpec::default()
    })
}

struct Bench {
    env: EnvBatch,
    command: Vec<f64>,
    bufs: Buffers,
    /// Steps played since the reset: every copy's step count while none has reset.
    played: u64,
}

impl Bench {
    fn new(copies: usize, n: usize, threads: u32) -> Self {
        let plan = Plan::build(transport(n)).expect("valid");
        let env = EnvBatch::new(plan, copies, false, true, threads).expect("env");
        let s = env.shape();
        let mut b = Self {
            command: (0..copies * n * 2)
                .map(|i| if i % 2 == 0 { 0.05 } else { 0.0 })
                .collect(),
            bufs: Buffers::new(copies, &s),
            env,
            played: 0,
        };
        let (o, i) = b.bufs.views();
        b.env.reset(None, o, i).expect("reset");
        b
    }

    fn step(&mut self) {
        let (o, i) = self.bufs.views();
        self.env
            .step(
                Actions {
                    command: &self.command,
                    messages: Messages::None,
                },
                o,
                i,
            )
            .expect("step");
        self.played += 1;
    }

    /// After a few more steps, the load of every copy has moved along +x since `x0`, and no
    /// robot is lost or copy reset (also when a filter skipped the timing).
    fn check(&mut self, x0: &[f64]) {
        for _ in 0..5 {
            self.step();
        }
        assert!(
            self.bufs.alive.iter().all(|&a| a),
            "every robot observed alive"
        );
        assert!(
            self.bufs.step.iter().all(|&k| k == self.played),
            "no copy reset inside the measurement (every copy has played every step since the reset)"
        );
        for (b, &x) in x0.iter().enumerate() {
            assert!(self.x(b) > x, "copy {b}: the load did not move");
        }
    }

    fn x(&self, b: usize) -> f64 {
        let n = self.env.shape().n;
        let (mut pose, mut twist) = ([0.0; 3], [0.0; 3]);
        let mut pts = vec![0.0; n * 2];
        let mut cmd = vec![0.0; n * 2];
        self.env
            .state(b, &mut pose, &mut twist, &mut pts, &mut cmd)
            .expect("state");
        pose[0]
    }
}

fn bench_env(c: &mut Criterion) {
    let mut g = c.benchmark_group("env/batch_4");
    for threads in [1u32, 2] {
        for copies in [1usize, 64, 1024] {
            let mut b = Bench::new(copies, 4, threads);
            for _ in 0..20 {
                b.step();
            }
            let x0: Vec<f64> = (0..copies).map(|c| b.x(c)).collect();
            g.throughput(Throughput::Elements(4 * copies as u64));
            g.bench_with_input(
                BenchmarkId::new(format!("threads_{threads}"), copies),
                &copies,
                |bch, _| bch.iter(|| b.step()),
            );
            b.check(&x0);
        }
    }
    g.finish();
    // The physics alone: the same loads stepped by their plants with the same forces, no
    // agents, router or observations — the floor under `env/batch_4/*/1024`. `lone` is the
    // plant the env uses (rapier's step replayed for a load with nothing to touch), `rapier`
    // the same numbers through rapier's whole pipeline, one world per copy.
    let mut g = c.benchmark_group("env/physics_floor_4");
    let plan = Plan::build(transport(4)).expect("valid");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    type Make = fn(&coop_core::plant::PlantConfig) -> PayloadPlant;
    let plants_of: [(&str, Make); 2] = [
        ("lone", PayloadPlant::new),
        ("rapier", PayloadPlant::with_rapier_pipeline),
    ];
    for (label, make) in plants_of {
        for copies in [64usize, 1024] {
            let mut plants: Vec<PayloadPlant> = (0..copies).map(|_| make(&plan.plant)).collect();
            assert_eq!(plants[0].is_lone_body(), label == "lone");
            let forces = vec![Vector2::new(0.05, 0.0); 4];
            g.throughput(Throughput::Elements(4 * copies as u64));
            g.bench_with_input(
                BenchmarkId::new(format!("{label}/threads_1"), copies),
                &copies,
                |bch, _| {
                    bch.iter(|| {
                        for p in &mut plants {
                            p.apply_and_step(&forces);
                        }
                    });
                },
            );
            g.bench_with_input(
                BenchmarkId::new(format!("{label}/threads_2"), copies),
                &copies,
                |bch, _| {
                    bch.iter(|| {
                        pool.install(|| {
                            use rayon::prelude::*;
                            plants
                                .par_iter_mut()
                                .for_each(|p| p.apply_and_step(&forces));
                        });
                    });
                },
            );
            for p in &mut plants {
                p.apply_and_step(&forces);
            }
            assert!(
                plants.iter().all(|p| p.snapshot().v_com_in_world.x > 0.0),
                "the loads move"
            );
        }
    }
    g.finish();
    let mut g = c.benchmark_group("env/single_20");
    let mut b = Bench::new(1, 20, 1);
    for _ in 0..20 {
        b.step();
    }
    let x0 = vec![b.x(0)];
    g.throughput(Throughput::Elements(20));
    g.bench_function("threads_1", |bch| bch.iter(|| b.step()));
    b.check(&x0);
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2));
    targets = bench_env
}
criterion_main!(benches);
