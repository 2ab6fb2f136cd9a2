//! The loop of DESIGN.md: sense → R rounds → act → record → physics step.
//!
//! Agents are stepped in parallel with rayon when the team is large enough (see
//! [`ExecutionSpec`]); every per-robot random draw comes from that robot's own stream and every
//! sum over robots is taken serially in id order, so serial and parallel runs are bit-identical.

mod arm_world;
mod payload_world;

use crate::agent::{Agent, AgentContext, Command, Local, probe_width};
use crate::algorithms::consensus::ConsensusAgent;
use crate::algorithms::franchi::{FranchiAgent, FranchiIdealAgent, FranchiMode, FranchiSpec};
use crate::algorithms::transport_pi::TransportPiAgent;
use crate::error::CoreError;
use crate::ids::{Stream, rng_for};
use crate::net::{NetCounters, Router};
use crate::record::Recording;
use crate::scenario::{AlgorithmSpec, ExecutionSpec, NoiseSpec, Plan, ScenarioSpec};
use arm_world::ArmWorld;
use nalgebra::Vector2;
use payload_world::PayloadWorld;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;

/// Told how far a run has got; returning `false` cancels it.
pub trait Progress: Send {
    fn tick(&mut self, done_steps: u64, total_steps: u64) -> bool;
}

/// No progress reporting.
pub struct Silent;

impl Progress for Silent {
    fn tick(&mut self, _: u64, _: u64) -> bool {
        true
    }
}

/// What a run produces besides its recording.
#[derive(Debug, Clone)]
pub struct RunOutput {
    pub recording: Recording,
    /// Final per-robot traffic counters.
    pub net_totals: Vec<NetCounters>,
    /// Per-agent state size in bytes at the end of the run.
    pub state_bytes: Vec<usize>,
    /// Things the user should know about the result (never silent).
    pub warnings: Vec<String>,
    pub steps: u64,
    /// Mass and inertia (about the system's centre of mass) as the physics engine has them.
    pub total_mass_kg: f64,
    pub total_inertia_kg_m2: f64,
    pub cancelled: bool,
}

/// Validates, builds and runs a scenario.
pub fn run(spec: ScenarioSpec, progress: &mut dyn Progress) -> Result<RunOutput, CoreError> {
    let plan = Plan::build(spec)?;
    run_plan(&plan, progress)
}

/// The context of robot `i`: its id, its neighbours, dt. Nothing else.
#[must_use]
pub fn agent_context(plan: &Plan, i: u32) -> AgentContext {
    AgentContext {
        id: i,
        neighbors: plan.graph.neighbors(i).to_vec(),
        dt_s: plan.spec.dt_s,
    }
}

/// Runs an already built plan with the agents its algorithm names.
pub fn run_plan(plan: &Plan, progress: &mut dyn Progress) -> Result<RunOutput, CoreError> {
    let n = plan.n() as u32;
    match &plan.spec.algorithm {
        AlgorithmSpec::TransportPi(gains) => {
            let agents = (0..n)
                .map(|i| TransportPiAgent::new(&agent_context(plan, i), *gains))
                .collect();
            run_agents(plan, agents, progress)
        }
        AlgorithmSpec::Franchi(f) => {
            let mut out = match f.mode {
                FranchiMode::Estimated => {
                    let agents = (0..n)
                        .map(|i| FranchiAgent::new(&agent_context(plan, i), f))
                        .collect();
                    run_agents(plan, agents, progress)
                }
                FranchiMode::Ideal => {
                    let agents = (0..n)
                        .map(|i| FranchiIdealAgent::new(&agent_context(plan, i), f))
                        .collect();
                    run_agents(plan, agents, progress)
                }
            }?;
            out.warnings.extend(franchi_scenario_warnings(plan, f));
            Ok(out)
        }
        AlgorithmSpec::ElObserver(e) => {
            use crate::algorithms::el_observer::{ElObserverAgent, build};
            build::check(plan, e)?;
            let agents = (0..n)
                .map(|i| {
                    ElObserverAgent::new(
                        &agent_context(plan, i),
                        build::config(plan, e, i as usize),
                    )
                })
                .collect();
            let mut out = run_agents(plan, agents, progress)?;
            out.warnings.extend(build::warnings(plan, e));
            Ok(out)
        }
        AlgorithmSpec::PredictiveAdaptive(p) => {
            use crate::algorithms::predictive_adaptive::{PredictiveAdaptiveAgent, build};
            build::check(plan, p)?;
            let agents = (0..n)
                .map(|i| {
                    PredictiveAdaptiveAgent::new(
                        &agent_context(plan, i),
                        build::config(plan, p, i as usize),
                    )
                })
                .collect();
            let mut out = run_agents(plan, agents, progress)?;
            out.warnings.extend(build::warnings(plan, p));
            Ok(out)
        }
        AlgorithmSpec::Consensus { values } => {
            let agents = (0..n)
                .map(|i| {
                    let ctx = agent_context(plan, i);
                    let x0 = match values {
                        Some(v) => v[i as usize],
                        None => {
                            rng_for(plan.spec.seed, Stream::AgentInit, u64::from(i)).random::<f64>()
                        }
                    };
                    ConsensusAgent::new(&ctx, x0)
                })
                .collect();
            let mut out = run_agents(plan, agents, progress)?;
            if !plan.graph.is_connected() {
                out.warnings.push(
                    "the communication graph is not connected: consensus agrees only within each component".into(),
                );
            }
            Ok(out)
        }
    }
}

/// What the scenario (not the robots) can tell about a `franchi` run before looking at it.
fn franchi_scenario_warnings(plan: &Plan, f: &FranchiSpec) -> Vec<String> {
    let mut w = Vec::new();
    let id = f.phases.identification_s();
    if plan.spec.duration_s <= id {
        w.push(format!(
            "the run ends (duration_s = {}) before identification does ({id} s): there is no tracking phase",
            plan.spec.duration_s
        ));
    }
    let w0 = plan.spec.initial.twist[2];
    if w0 * f.excitation.spin_sign < 0.0 {
        w.push(format!(
            "the load starts spinning at ω = {w0} rad/s against excitation.spin_sign = {}: velocity data \
             cannot tell this from the load turned by π, so every z estimate is mirrored (z → −z, ω → −ω)",
            f.excitation.spin_sign
        ));
    }
    if !plan.graph.is_connected() {
        w.push("the communication graph is not connected: n, Σ‖z_i‖² and z_i are estimated per component, and are wrong".into());
    }
    w
}

/// Each robot's private I/O: its sensor noise stream and what it commanded last step.
pub(crate) struct RobotIo {
    rng: ChaCha8Rng,
    cmd: Command,
    /// The velocity this robot measured (force robots; recorded as `robot_vel`).
    v_meas: Vector2<f64>,
    alive: bool,
}

/// What the loop needs from a physical world: the payload with force robots
/// ([`PayloadWorld`]) or the load with manipulators ([`ArmWorld`]).
pub(crate) trait World: Sync {
    /// Reads the state once per step, before sensing; `oracle` asks for the truth that
    /// baseline agents are given ([`Agent::ORACLE`]).
    fn begin_step(&mut self, alive: &[bool], oracle: bool);
    /// Robot `i`'s own sensor reading, noise drawn from its own stream.
    fn sense(&self, i: usize, t_s: f64, io: &mut RobotIo, noise: &NoiseSpec) -> Local;
    /// Appends this world's channels of one sample (the state read by `begin_step`).
    fn record(&mut self, rec: &mut Recording, io: &[RobotIo]);
    /// Applies every robot's command over the control step and advances the world.
    fn step(&mut self, io: &[RobotIo]);
    /// Mass and inertia (about its centre of mass) of what the robots move, as the physics
    /// engine has them.
    fn mass_properties(&self) -> (f64, f64);
}

fn use_parallel(exec: &ExecutionSpec, n: usize) -> bool {
    exec.threads != 1 && n >= exec.parallel_min_robots as usize
}

/// Runs `f` on every (agent, io, probe row) triple, in parallel when asked. Each call touches
/// only its own robot's data, so the order of calls cannot change the result.
fn for_each_robot<A: Agent>(
    parallel: bool,
    agents: &mut [A],
    io: &mut [RobotIo],
    f: impl Fn(usize, &mut A, &mut RobotIo) + Sync + Send,
) {
    if parallel {
        agents
            .par_iter_mut()
            .zip(io.par_iter_mut())
            .enumerate()
            .for_each(|(i, (a, r))| f(i, a, r));
    } else {
        agents
            .iter_mut()
            .zip(io.iter_mut())
            .enumerate()
            .for_each(|(i, (a, r))| f(i, a, r));
    }
}

/// The generic loop, for any agent type. Agents come fully built from their own configs.
pub fn run_agents<A: Agent>(
    plan: &Plan,
    agents: Vec<A>,
    progress: &mut dyn Progress,
) -> Result<RunOutput, CoreError> {
    let exec = plan.spec.execution;
    let parallel = use_parallel(&exec, plan.n());
    let go = |agents: Vec<A>, progress: &mut dyn Progress| match &plan.arms {
        Some(arms) => run_loop(
            plan,
            ArmWorld::new(arms, exec.physics),
            agents,
            parallel,
            progress,
        ),
        None => run_loop(
            plan,
            PayloadWorld::new(&plan.plant),
            agents,
            parallel,
            progress,
        ),
    };
    if parallel {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(exec.threads as usize)
            .build()
            .map_err(|e| CoreError::Io(format!("cannot start worker threads: {e}")))?;
        pool.install(|| go(agents, progress))
    } else {
        go(agents, progress)
    }
}

fn run_loop<A: Agent, W: World>(
    plan: &Plan,
    mut world: W,
    mut agents: Vec<A>,
    parallel: bool,
    progress: &mut dyn Progress,
) -> Result<RunOutput, CoreError> {
    let spec = &plan.spec;
    let n = plan.n();
    let dt = spec.dt_s;
    let rounds = spec.rounds_per_step;
    let noise = spec.noise;
    let mut router: Router<A::Msg> = Router::new(plan.graph.clone(), &spec.channel, spec.seed)?
        .parallel(parallel)
        .wire_roundtrip(spec.execution.wire_roundtrip);
    let mut io: Vec<RobotIo> = (0..n)
        .map(|i| RobotIo {
            rng: rng_for(spec.seed, Stream::SensorNoise, i as u64),
            cmd: Command::Idle,
            v_meas: Vector2::zeros(),
            alive: true,
        })
        .collect();
    let width = probe_width::<A>(n);
    let mut rec = Recording::new(n, &spec.record, &A::probe_specs(n));
    let mut probe_row = vec![0.0; n * width];
    let mut alive = vec![true; n];
    let every = u64::from(spec.record.every);
    let tick_every = (plan.steps / 200).max(1);
    let mut cancelled = false;

    for k in 0..=plan.steps {
        let t_s = k as f64 * dt;
        for (i, a) in alive.iter_mut().enumerate() {
            *a = router.alive(i as u32, t_s);
        }
        world.begin_step(&alive, A::ORACLE);
        // Sense: each robot reads its own sensors, with noise from its own stream.
        let w = &world;
        for_each_robot(parallel, &mut agents, &mut io, |i, agent, r| {
            r.alive = alive[i];
            if !r.alive {
                r.v_meas = Vector2::repeat(f64::NAN);
                return;
            }
            agent.sense(&w.sense(i, t_s, r, &noise));
        });
        // Communicate: R synchronous rounds (the router skips crashed robots).
        for r in 0..rounds {
            let g = k * u64::from(rounds) + u64::from(r);
            router.exchange(g, t_s, &mut agents, |_, agent, inbox, out| {
                agent.exchange(r, inbox, out)
            })?;
            router.deliver_and_send(g, t_s)?;
        }
        // Act.
        for_each_robot(parallel, &mut agents, &mut io, |_, agent, r| {
            r.cmd = if r.alive { agent.act() } else { Command::Idle };
        });
        // Record.
        if k % every == 0 || k == plan.steps {
            if width > 0 {
                for (i, a) in agents.iter().enumerate() {
                    let row = &mut probe_row[i * width..(i + 1) * width];
                    if alive[i] {
                        a.probe(row)
                    } else {
                        row.fill(f64::NAN)
                    }
                }
            }
            rec.push(t_s, &alive, &probe_row, |i| router.counters(i as u32));
            world.record(&mut rec, &io);
        }
        if k == plan.steps {
            break;
        }
        // Step the world (inputs summed serially in robot order).
        world.step(&io);
        if k % tick_every == 0 && !progress.tick(k, plan.steps) {
            cancelled = true;
            break;
        }
    }
    if !cancelled {
        progress.tick(plan.steps, plan.steps);
    }
    let mut warnings = collect_reports(&agents);
    if cancelled {
        warnings
            .push("the run was cancelled before its end: the recording stops early".to_string());
    }
    let (total_mass_kg, total_inertia_kg_m2) = world.mass_properties();
    Ok(RunOutput {
        recording: rec,
        net_totals: (0..n).map(|i| router.counters(i as u32)).collect(),
        state_bytes: agents.iter().map(Agent::state_bytes).collect(),
        warnings,
        steps: plan.steps,
        total_mass_kg,
        total_inertia_kg_m2,
        cancelled,
    })
}

/// The agents' reports, each distinct message once with the robots that gave it.
fn collect_reports<A: Agent>(agents: &[A]) -> Vec<String> {
    let mut by_msg: Vec<(String, Vec<usize>)> = Vec::new();
    let mut buf = Vec::new();
    for (i, a) in agents.iter().enumerate() {
        buf.clear();
        a.report(&mut buf);
        for m in buf.drain(..) {
            match by_msg.iter_mut().find(|(k, _)| *k == m) {
                Some((_, ids)) => ids.push(i),
                None => by_msg.push((m, vec![i])),
            }
        }
    }
    by_msg
        .into_iter()
        .map(|(m, ids)| {
            let who = if ids.len() == agents.len() {
                "every robot".to_string()
            } else if ids.len() <= 8 {
                let list: Vec<String> = ids.iter().map(ToString::to_string).collect();
                format!(
                    "robot{} {}",
                    if ids.len() > 1 { "s" } else { "" },
                    list.join(", ")
                )
            } else {
                format!(
                    "{} of {} robots (first: {})",
                    ids.len(),
                    agents.len(),
                    ids[0]
                )
            };
            format!("{who}: {m}")
        })
        .collect()
}

pub(crate) fn gaussian2(rng: &mut ChaCha8Rng) -> Vector2<f64> {
    Vector2::new(rng.sample(StandardNormal), rng.sample(StandardNormal))
}
