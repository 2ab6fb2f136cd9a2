//! The loop of DESIGN.md: sense → R rounds → act → record → physics step, as a [`Session`]
//! that is built once and stepped (`run_plan` plays it to the end).
//!
//! Agents are stepped in parallel with rayon when the team is large enough (see
//! [`ExecutionSpec`]); every per-robot random draw comes from that robot's own stream and every
//! sum over robots is taken serially in id order, so serial and parallel runs are bit-identical.
//! How one step is played is in [`engine`].

mod arm_world;
mod engine;
pub mod env;
mod io;
pub mod memory;
mod payload_world;
mod reports;

use crate::agent::{Agent, AgentContext, Local};
use crate::error::CoreError;
use crate::net::NetCounters;
use crate::plant::BodySnapshot;
use crate::record::{Recording, TruthColumn, TruthSource};
use crate::scenario::{ExecutionSpec, NoiseSpec, Plan, ScenarioSpec};
use crate::warning::Warning;
use arm_world::ArmWorld;
use nalgebra::Vector2;
use payload_world::PayloadWorld;
use std::sync::{Arc, Mutex, OnceLock};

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
    /// Bytes the runtime held for the whole team besides the agents (message arenas, counters,
    /// topology, I/O, noise streams).
    pub runtime_bytes: usize,
    /// Things the user should know about the result (never silent).
    pub warnings: Vec<Warning>,
    pub steps: u64,
    /// Mass and inertia (about the system's centre of mass) as the physics engine has them.
    pub total_mass_kg: f64,
    pub total_inertia_kg_m2: f64,
    pub cancelled: bool,
    /// Every valid estimate against its truth and the task against its goals
    /// ([`crate::verdict`]); `None` for agents built outside the algorithm table.
    pub verdict: Option<crate::verdict::Verdict>,
}

/// Validates, builds and runs a scenario.
pub fn run(spec: ScenarioSpec, progress: &mut dyn Progress) -> Result<RunOutput, CoreError> {
    let plan = Plan::build(spec)?;
    run_plan(&plan, progress)
}

/// The context of robot `i`: its id, its neighbours, dt. Nothing else.
#[must_use]
pub fn agent_context(plan: &Plan, i: u32) -> AgentContext {
    plan.setup().context(i)
}

/// Runs an already built plan with the agents its algorithm names.
pub fn run_plan(plan: &Plan, progress: &mut dyn Progress) -> Result<RunOutput, CoreError> {
    Session::new(plan)?.run(progress)
}

/// Hands an algorithm's agents to the runtime: the one way an [`crate::algorithms::Algorithm`]
/// starts a run ([`Launch::agents`], once; the [`Launched`] it returns is the proof).
pub struct Launch<'a> {
    plan: &'a Plan,
}

/// A run an algorithm has launched (what [`crate::algorithms::Algorithm::launch`] returns).
pub struct Launched(Session);

impl Launch<'_> {
    /// Builds the team, `make(i)` for robot i in id order (each from its own context and its
    /// algorithm's configuration only), and the session around it. The agents' vector is
    /// reserved fallibly: for a large team it is one of the set-up's biggest allocations.
    ///
    /// # Errors
    /// When the agents cannot be allocated, or the session cannot be built.
    pub fn agents<A: Agent + 'static>(
        self,
        mut make: impl FnMut(u32) -> A,
    ) -> Result<Launched, CoreError> {
        let agents = crate::error::try_vec("agents", self.plan.n(), |i| make(i as u32))?;
        Ok(Launched(Session::with_agents(self.plan, agents)?))
    }
}

/// The session of a plan's algorithm, with the warnings its algorithm and the scenario give.
fn build_session(plan: &Plan) -> Result<Session, CoreError> {
    let algorithm = plan.spec.algorithm.algorithm();
    let setup = plan.setup();
    let Launched(mut session) = algorithm.launch(&setup, Launch { plan })?;
    if plan.spec.record.has(crate::record::Channel::Truth) {
        if let Some(source) = algorithm.truth(&setup) {
            session.inner.set_truth(algorithm.truth_columns(), source);
        }
    }
    session.warnings.extend(algorithm.warnings(&setup));
    session.warnings.extend(reports::scenario_warnings(plan));
    session.judging = Some(plan.judging());
    Ok(session)
}

/// What the loop needs from a physical world: the payload with force robots
/// ([`PayloadWorld`]) or the load with manipulators ([`ArmWorld`]). Robots are addressed by
/// position (see [`crate::net::Layout`]); sums over robots run in id order.
pub(crate) trait World: Sync {
    /// Reads the state once per step, before sensing; `oracle` asks for the truth that
    /// baseline agents are given ([`Agent::ORACLE`]). `alive` is by position.
    fn begin_step(&mut self, alive: &[bool], oracle: bool);
    /// The own sensor reading of the robot at position `p`, noise drawn from its own stream.
    fn sense(&self, p: usize, step: u64, t_s: f64, io: io::RobotIo<'_>, noise: &NoiseSpec)
    -> Local;
    /// Appends this world's channels of one sample (the state read by `begin_step`).
    fn record(&mut self, rec: &mut Recording, io: &io::Io);
    /// What `record` just wrote, for the truth: the load and every robot's point, in id order.
    fn recorded_state(&self) -> (&BodySnapshot, &[Vector2<f64>]);
    /// The load now (as `begin_step` read it) and every robot's point (contact point or tool
    /// tip) written into `points_by_id`: the global view of a step API, never an agent's.
    fn state_now(&self, points_by_id: &mut [Vector2<f64>]) -> BodySnapshot;
    /// Applies every robot's command over the control step and advances the world.
    fn step(&mut self, io: &io::Io);
    /// Mass and inertia (about its centre of mass) of what the robots move, as the physics
    /// engine has them.
    fn mass_properties(&self) -> (f64, f64);
}

fn use_parallel(exec: &ExecutionSpec, n: usize) -> bool {
    exec.threads != 1 && n >= exec.parallel_min_robots as usize
}

/// Runs `agents` (in id order, each built from its own config only) on a plan.
pub fn run_agents<A: Agent + 'static>(
    plan: &Plan,
    agents: Vec<A>,
    progress: &mut dyn Progress,
) -> Result<RunOutput, CoreError> {
    Session::with_agents(plan, agents)?.run(progress)
}

/// A run in progress: its world, router and agents built once, then stepped. Built by
/// [`Session::new`] for the algorithm a plan names, or [`Session::with_agents`] for agents built
/// elsewhere; [`Session::advance`] plays steps, [`Session::finish`] gives the output.
pub struct Session {
    inner: Box<dyn Stepper>,
    /// The worker threads of a parallel run (owned by the session, so a run that is stepped in
    /// pieces keeps its pool).
    pool: Option<Arc<rayon::ThreadPool>>,
    /// What the scenario itself warns about, appended to the agents' reports at the end.
    warnings: Vec<Warning>,
    /// What the world noticed while it ran.
    notes: Notes,
    n: usize,
    parallel_min_robots: usize,
    /// What the verdict judges at the end, and the faults' times (the algorithm's runs only).
    judging: Option<(crate::verdict::Judging, Vec<f64>)>,
}

/// What a world notices during a run and the user should be told (e.g. the payload reaching the
/// physics engine's speed cap), shared with the session that reports it at the end.
pub(crate) type Notes = Arc<Mutex<Vec<Warning>>>;

/// The pool a parallel run of `threads` worker threads runs on (0: one per core). Pools are made
/// once per thread count and kept for the process (starting one costs tens of microseconds, a
/// short run's whole set-up); a run plays its steps inside the pool (`install`), so each
/// parallel section starts on a worker instead of waking the pool from outside.
fn pool_for(threads: u32) -> Result<Arc<rayon::ThreadPool>, CoreError> {
    /// (thread count, its pool).
    type Pools = Mutex<Vec<(usize, Arc<rayon::ThreadPool>)>>;
    static POOLS: OnceLock<Pools> = OnceLock::new();
    let threads = if threads == 0 {
        std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
    } else {
        threads as usize
    };
    let mut pools = POOLS
        .get_or_init(|| Mutex::new(Vec::new()))
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some((_, p)) = pools.iter().find(|(t, _)| *t == threads) {
        return Ok(Arc::clone(p));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(move |i| format!("coop-{threads}-{i}"))
        .build()
        .map(Arc::new)
        .map_err(|e| CoreError::Io(format!("cannot start worker threads: {e}")))?;
    pools.push((threads, Arc::clone(&pool)));
    Ok(pool)
}

/// A type-erased [`engine::Engine`].
trait Stepper: Send {
    fn advance(&mut self, max_steps: u64, progress: &mut dyn Progress) -> Result<u64, CoreError>;
    fn done(&self) -> bool;
    fn probes_now(&self) -> (Vec<crate::agent::ProbeSpec>, Vec<f64>);
    fn step_index(&self) -> u64;
    fn set_parallel(&mut self, on: bool);
    fn runtime_bytes(&self) -> usize;
    fn set_truth(&mut self, columns: &'static [TruthColumn], source: Box<dyn TruthSource>);
    fn finish(self: Box<Self>) -> RunOutput;
}

impl<A: Agent, W: World + Send> Stepper for engine::Engine<A, W> {
    fn advance(&mut self, max_steps: u64, progress: &mut dyn Progress) -> Result<u64, CoreError> {
        engine::Engine::advance(self, max_steps, progress)
    }
    fn done(&self) -> bool {
        engine::Engine::done(self)
    }
    fn probes_now(&self) -> (Vec<crate::agent::ProbeSpec>, Vec<f64>) {
        engine::Engine::probes_now(self)
    }
    fn step_index(&self) -> u64 {
        engine::Engine::step_index(self)
    }
    fn set_parallel(&mut self, on: bool) {
        engine::Engine::set_parallel(self, on);
    }
    fn runtime_bytes(&self) -> usize {
        engine::Engine::runtime_bytes(self)
    }
    fn set_truth(&mut self, columns: &'static [TruthColumn], source: Box<dyn TruthSource>) {
        engine::Engine::set_truth(self, columns, source);
    }
    fn finish(self: Box<Self>) -> RunOutput {
        engine::Engine::finish(*self)
    }
}

impl Session {
    /// Builds the agents the plan's algorithm names and everything around them.
    pub fn new(plan: &Plan) -> Result<Self, CoreError> {
        build_session(plan)
    }

    /// Builds a session around `agents` (in id order, each built from its own config only).
    pub fn with_agents<A: Agent + 'static>(plan: &Plan, agents: Vec<A>) -> Result<Self, CoreError> {
        let exec = plan.spec.execution;
        let parallel = use_parallel(&exec, plan.n());
        // Stored by position.
        let agents = if plan.layout.is_identity() {
            agents
        } else {
            let mut slots: Vec<Option<A>> = agents.into_iter().map(Some).collect();
            (0..plan.n())
                .map(|p| {
                    slots[plan.layout.id_of(p) as usize]
                        .take()
                        .expect("a permutation")
                })
                .collect()
        };
        let pool = if parallel {
            Some(pool_for(exec.threads)?)
        } else {
            None
        };
        let notes = Notes::default();
        let inner: Box<dyn Stepper> = match &plan.arms {
            Some(arms) => Box::new(engine::Engine::new(
                plan,
                ArmWorld::new(arms, exec.physics, &plan.layout),
                agents,
                parallel,
            )?),
            None => Box::new(engine::Engine::new(
                plan,
                PayloadWorld::new(&plan.plant, &plan.layout, Arc::clone(&notes)),
                agents,
                parallel,
            )?),
        };
        Ok(Self {
            inner,
            pool,
            warnings: Vec::new(),
            notes,
            n: plan.n(),
            parallel_min_robots: exec.parallel_min_robots as usize,
            judging: None,
        })
    }

    /// Plays up to `max_steps` control steps; returns how many were played (0 once done).
    pub fn advance(
        &mut self,
        max_steps: u64,
        progress: &mut dyn Progress,
    ) -> Result<u64, CoreError> {
        let inner = &mut self.inner;
        match &self.pool {
            Some(pool) => pool.install(|| inner.advance(max_steps, progress)),
            None => inner.advance(max_steps, progress),
        }
    }

    /// Runs on `threads` worker threads from now on (1: serially; 0: one per core), as a run
    /// with `execution.threads = threads` would: teams below `execution.parallel_min_robots`
    /// stay serial. Results do not depend on it.
    pub fn set_threads(&mut self, threads: u32) -> Result<(), CoreError> {
        if threads == 1 || self.n < self.parallel_min_robots {
            self.pool = None;
            self.inner.set_parallel(false);
            return Ok(());
        }
        self.pool = Some(pool_for(threads)?);
        self.inner.set_parallel(true);
        Ok(())
    }

    /// Every robot's probes now, (n, total width) in id order (NaN for crashed robots), with
    /// their names and widths.
    #[must_use]
    pub fn probes_now(&self) -> (Vec<crate::agent::ProbeSpec>, Vec<f64>) {
        self.inner.probes_now()
    }

    /// The next control step to play (the number played so far).
    #[must_use]
    pub fn step_index(&self) -> u64 {
        self.inner.step_index()
    }

    /// Whether the run has played its last step (or was cancelled).
    #[must_use]
    pub fn done(&self) -> bool {
        self.inner.done()
    }

    /// Bytes the runtime holds for the team besides the agents (arenas, counters, topology,
    /// I/O).
    #[must_use]
    pub fn runtime_bytes(&self) -> usize {
        self.inner.runtime_bytes()
    }

    /// The output of the steps played so far.
    #[must_use]
    pub fn finish(self) -> RunOutput {
        let mut out = self.inner.finish();
        out.warnings.extend(self.warnings);
        let mut notes = self
            .notes
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        out.warnings.append(&mut notes);
        if let Some((judging, faults)) = &self.judging {
            let v = crate::verdict::judge(judging, faults, &out.recording.view());
            out.warnings.extend(crate::verdict::warnings(&v, self.n));
            out.verdict = Some(v);
        }
        out
    }

    /// Plays to the end and gives the output.
    pub fn run(mut self, progress: &mut dyn Progress) -> Result<RunOutput, CoreError> {
        self.advance(u64::MAX, progress)?;
        Ok(self.finish())
    }
}
