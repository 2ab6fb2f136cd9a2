//! The benchmark workloads: one scenario per algorithm and team size that really exercises
//! the algorithm at every n, shared by `cargo bench` (`benches/scaling.rs`) and `python -m coop
//! bench` (through the binding), with the check that it worked.
//!
//! Every workload puts n robots evenly on the rim of a disc of radius 1 m whose mass grows with
//! the team (0.5 kg per robot, so that the per-robot gains keep the same closed loop at every
//! n), records nothing but t = 0 and the end, and runs for as long as it is stepped (its
//! duration is far beyond any benchmark). What differs:
//!
//! * [`Workload::Consensus`]: ring graph, one round per step, values from each robot's seed.
//! * [`Workload::TransportPi`]: no messages (0 rounds), PI velocity control.
//! * [`Workload::FranchiSpin`]: the franchi estimator in its spin phase (pair trackers with
//!   their least squares, ω̂, centroid iteration, push-sum averages; one round per step) on a
//!   load spinning at 0.3 rad/s, over a circulant graph whose offset ≈ n/3 puts neighbours
//!   ≈ 120° apart on the rim, so every pair sees the load turn (ring neighbours 2π/n apart
//!   would fall below `min_rel_speed_m_s` at large n and idle). With physics off the load
//!   keeps that spin exactly (see `execution.physics`).
//! * [`Workload::FranchiObserve`], [`Workload::FranchiTrack`]: the later phases (the z_C
//!   observer with its matrix exponential and the m⁻¹ fit; the tracking law), physics on,
//!   after a short identification. Team quantities (n̂, Σ‖z_i‖², ẑ_i) come from consensus, whose
//!   convergence time grows with the graph's diameter, so these run at n ≤ 1000 on a circulant
//!   graph with two offsets (≈ n/3 and ≈ n/4, diameter ≈ √n).
//!
//! A workload is played [`warmup_steps`] before timing, so that its estimators are running;
//! [`check`] then says whether they really are (valid bits of every robot, no "never" warning).

use crate::algorithms::consensus::ConsensusSpec;
use crate::algorithms::franchi::{FranchiSpec, probes::valid};
use crate::algorithms::transport_pi::TransportPiGains;
use crate::plant::Shape;
use crate::scenario::{
    AlgorithmSpec, ExecutionSpec, GraphSpec, InitialSpec, PayloadSpec, RecordSpec, RobotSpec,
    ScenarioSpec,
};
use crate::sim::Session;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Workload {
    Consensus,
    TransportPi,
    FranchiSpin,
    FranchiObserve,
    FranchiTrack,
}

impl Workload {
    pub const ALL: [Workload; 5] = [
        Workload::Consensus,
        Workload::TransportPi,
        Workload::FranchiSpin,
        Workload::FranchiObserve,
        Workload::FranchiTrack,
    ];

    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Workload::Consensus => "consensus",
            Workload::TransportPi => "transport_pi",
            Workload::FranchiSpin => "franchi",
            Workload::FranchiObserve => "franchi_observe",
            Workload::FranchiTrack => "franchi_track",
        }
    }

    /// The algorithm it runs (`algorithm.kind`).
    #[must_use]
    pub fn algorithm(self) -> &'static str {
        match self {
            Workload::Consensus => "consensus",
            Workload::TransportPi => "transport_pi",
            _ => "franchi",
        }
    }

    /// Whether the workload needs the dynamics (its estimators fit what the forces do).
    #[must_use]
    pub fn needs_physics(self) -> bool {
        matches!(self, Workload::FranchiObserve | Workload::FranchiTrack)
    }

    /// The largest team it is meant for (see the module doc).
    #[must_use]
    pub fn max_n(self) -> usize {
        if self.needs_physics() {
            1000
        } else {
            usize::MAX
        }
    }

    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|w| w.name() == name)
    }
}

/// Control period of every workload.
pub const DT_S: f64 = 0.01;
const RADIUS_M: f64 = 1.0;
const KG_PER_ROBOT: f64 = 0.5;

/// The smallest offset ≥ `target` (or the largest below it) that is coprime with n, so that
/// i → i + o visits every robot: the circulant graph of one offset is then a single cycle.
fn coprime_offset(n: u32, target: u32) -> u32 {
    let gcd = |mut a: u32, mut b: u32| {
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a
    };
    if n < 3 {
        return 1;
    }
    let target = target.clamp(1, n - 1);
    (target..n)
        .chain((1..target).rev())
        .find(|&o| gcd(o, n) == 1)
        .unwrap_or(1)
}

fn franchi_spec(w: Workload, n: usize) -> FranchiSpec {
    let mut f = FranchiSpec::default();
    // Fast filters, so the estimators are running within a couple of hundred steps.
    f.estimator.pair_k_f = 5.0;
    f.estimator.lls_k_f = 10.0;
    f.estimator.warmup_s = 0.5;
    let forever = 1e9;
    // Fixed phases: the warm-up is counted in steps, and a benchmark times a phase, not the
    // team's judgement of when to leave it.
    f.phases.max_extensions = 0;
    // The slides' fixed amplitudes: the warm-up's phases are short, and a scaled excitation
    // (one period to measure, one to take the level) would not certify z_C and m within them.
    f.excitation.max_speed_m_s = 0.0;
    match w {
        Workload::FranchiSpin => f.phases.spin_s = forever,
        Workload::FranchiObserve => {
            f.phases.spin_s = 12.0;
            f.phases.inertia_s = 3.0;
            f.phases.observe_s = forever;
        }
        _ => {
            f.phases.spin_s = 12.0;
            f.phases.inertia_s = 3.0;
            f.phases.observe_s = 12.0;
            f.phases.mass_s = 3.0;
        }
    }
    if w != Workload::FranchiSpin {
        // A short identification that still earns its valid bits: the rim's contacts bound the
        // centre of mass within the disc's 1 m (the certificate's prior); the team's force
        // grows with the load as the per-robot gains do (0.5 N per robot on 0.5 kg: f̄ = J⁻¹F
        // = 2/s² at every n), which excites the observer enough in 12 s; and 2 cm is what it
        // vouches for (a benchmark of cost, not of accuracy).
        f.excitation.force_n = 0.5 * n as f64;
        f.estimator.com_prior_m = RADIUS_M;
        f.estimator.accuracy_z_m = 0.02;
    }
    f
}

/// The scenario of workload `w` for `n` robots.
#[must_use]
pub fn scenario(w: Workload, n: usize, physics: bool, threads: u32) -> ScenarioSpec {
    let n32 = n as u32;
    let robots = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            RobotSpec {
                attach_m: [RADIUS_M * a.cos(), RADIUS_M * a.sin()],
                mass_kg: 0.0,
                arm: None,
            }
        })
        .collect();
    let (algorithm, rounds_per_step, graph, spin) = match w {
        Workload::Consensus => (
            AlgorithmSpec::Consensus(ConsensusSpec::default()),
            1,
            GraphSpec::Ring,
            0.0,
        ),
        Workload::TransportPi => (
            AlgorithmSpec::TransportPi(TransportPiGains {
                k: 0.08,
                k_i: 0.01,
                v_des_m_s: [0.1, 0.0],
            }),
            0,
            GraphSpec::Ring,
            0.0,
        ),
        Workload::FranchiSpin => (
            AlgorithmSpec::Franchi(franchi_spec(w, n)),
            1,
            GraphSpec::Circulant {
                offsets: vec![coprime_offset(n32, n32 / 3)],
            },
            0.3,
        ),
        Workload::FranchiObserve | Workload::FranchiTrack => {
            let (a, b) = (coprime_offset(n32, n32 / 3), coprime_offset(n32, n32 / 4));
            let offsets = if a == b || a + b == n32 {
                vec![a]
            } else {
                vec![a, b]
            };
            (
                AlgorithmSpec::Franchi(franchi_spec(w, n)),
                1,
                GraphSpec::Circulant { offsets },
                0.3,
            )
        }
    };
    let mass_kg = KG_PER_ROBOT * n as f64;
    let payload = PayloadSpec {
        shape: Shape::Disc { radius_m: RADIUS_M },
        mass_kg: Some(mass_kg),
        inertia_kg_m2: None,
        density_kg_m2: None,
        com_offset_m: [0.05, -0.03],
    };
    ScenarioSpec::new(payload, robots, algorithm, 1e6, DT_S)
        .with_name(format!("workload-{}-{n}", w.name()))
        .with_graph(graph)
        .with_rounds_per_step(rounds_per_step)
        .with_initial(InitialSpec {
            twist: [0.0, 0.0, spin],
            ..InitialSpec::default()
        })
        .with_seed(7)
        .with_record(RecordSpec {
            every: u32::MAX,
            channels: vec![],
            ..RecordSpec::default()
        })
        // The default threshold: small teams stay serial whatever `threads` says, as users'
        // runs do.
        .with_execution(ExecutionSpec {
            threads,
            physics,
            ..ExecutionSpec::default()
        })
}

/// Steps to play before timing: the estimators are running after them.
#[must_use]
pub fn warmup_steps(w: Workload) -> u64 {
    match w {
        Workload::Consensus | Workload::TransportPi => 5,
        // ACQUIRE samples, the 0.5 s warm-up, the fit's burn-in 5/(k_f dt), a margin.
        Workload::FranchiSpin => 250,
        // Identification, then 1 s into the observe phase.
        Workload::FranchiObserve => 1600,
        // Every phase, then 1 s of tracking.
        Workload::FranchiTrack => 3100,
    }
}

/// Whether `session` (a workload played past its warm-up) is doing the work it is meant to:
/// `Ok` with a one-line account, or `Err` saying what is not running.
pub fn check(w: Workload, session: &Session) -> Result<String, String> {
    let (specs, values) = session.probes_now();
    let width: usize = specs.iter().map(|p| p.width).sum();
    let column = |name: &str| -> Option<Vec<f64>> {
        let mut off = 0;
        for p in &specs {
            if p.name == name {
                return Some(values.chunks(width).map(|row| row[off]).collect());
            }
            off += p.width;
        }
        None
    };
    match w {
        Workload::Consensus => {
            let x = column("x").ok_or("no probe x")?;
            let (lo, hi) = x
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            if !(lo.is_finite() && hi.is_finite()) {
                return Err(format!("consensus values not finite: [{lo}, {hi}]"));
            }
            Ok(format!("values in [{lo:.4}, {hi:.4}]"))
        }
        Workload::TransportPi => {
            let i = column("integral").ok_or("no probe integral")?;
            if i.iter().all(|v| *v == 0.0) {
                return Err("no robot integrated any velocity error".into());
            }
            Ok("every robot controlling".into())
        }
        Workload::FranchiSpin => {
            // The spin phase never ends here, so nothing is vouched for (a robot decides that
            // as the phase ends): the estimators run when every robot has ω̂ and ẑ_i, which its
            // probes show only once ω̂ and every ẑ_ij exist.
            let z = column("z_i").ok_or("no probe z_i")?;
            let w = column("omega").ok_or("no probe omega")?;
            let bad = z
                .iter()
                .zip(&w)
                .filter(|(z, w)| !(z.is_finite() && w.is_finite()))
                .count();
            if bad > 0 {
                return Err(format!(
                    "{bad} of {} robots have no ω̂ and ẑ_i after {} steps",
                    w.len(),
                    session.step_index()
                ));
            }
            Ok("every robot estimates ω and z_i".into())
        }
        _ => {
            let v = column("valid").ok_or("no probe valid")?;
            let need = match w {
                Workload::FranchiSpin => valid::KINEMATICS,
                Workload::FranchiObserve => valid::KINEMATICS | valid::SUM_Z2 | valid::INERTIA,
                _ => valid::ALL,
            };
            let bad = v.iter().filter(|b| (**b as u32) & need != need).count();
            if bad > 0 {
                return Err(format!(
                    "{bad} of {} robots lack valid bits {need:#b} after {} steps",
                    v.len(),
                    session.step_index()
                ));
            }
            if w == Workload::FranchiObserve {
                let e = column("zc_excitation").ok_or("no probe zc_excitation")?;
                if e.iter().any(|x| x.is_nan() || *x <= 0.0) {
                    return Err("the z_C observer has not run at every robot".into());
                }
            }
            Ok(format!("every robot has valid bits {need:#b}"))
        }
    }
}
