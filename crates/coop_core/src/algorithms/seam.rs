//! The seam between the runtime and an algorithm: what an algorithm provides ([`Algorithm`]),
//! what it is shown of the scenario ([`Team`] before anything is built, [`Setup`] after), and
//! how it hands its agents to the runtime ([`Launch`], from `sim`).
//!
//! The runtime (`sim`) and the scenario (`scenario`) know algorithms only through this trait;
//! `docs/adding-an-algorithm.md` walks through adding one.

use crate::agent::{Agent, AgentContext, ProbeSpec};
use crate::error::{CoreError, ScenarioError};
use crate::graph::CommGraph;
use crate::net::ChannelModel;
use crate::plant::manipulator::ManipulatorMount;
use crate::plant::{Friction, RobotMount};
use crate::record::{TruthColumn, TruthSource};
pub use crate::sim::{Launch, Launched};
use crate::verdict::Judging;
use crate::warning::Warning;
use nalgebra::Vector2;

/// What kind of robot an algorithm drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Robots {
    /// Robots that push the load with a planar force at their attachment point.
    Force,
    /// Manipulators that grasp the load (every robot has an `arm`).
    Arms,
    /// Either: the algorithm applies no force (consensus, which only talks).
    Any,
}

/// What an algorithm's section is checked against before anything is built: the team size and
/// the timing and channel every robot runs under. Parsing has happened; the general checks
/// (dt > 0, the channel's own fields) have passed.
#[derive(Debug, Clone, Copy)]
pub struct Team<'a> {
    /// Robots in the team (for per-robot lists and robot ids in the section).
    pub n: u32,
    pub dt_s: f64,
    pub duration_s: f64,
    /// Synchronous communication rounds per control step.
    pub rounds_per_step: u32,
    pub channel: &'a ChannelModel,
}

impl<'a> Team<'a> {
    /// The team of a scenario.
    #[must_use]
    pub fn of(s: &'a crate::ScenarioSpec) -> Self {
        Self {
            n: s.robots.len() as u32,
            dt_s: s.dt_s,
            duration_s: s.duration_s,
            rounds_per_step: s.rounds_per_step,
            channel: &s.channel,
        }
    }
}

/// The load's mass properties as the scenario states them: what a model-based method is given
/// as known (el_observer's object model, predictive_adaptive's first guess). A method that
/// estimates the load (franchi) never reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadPrior {
    pub mass_kg: f64,
    /// About the load's own centre of mass.
    pub inertia_kg_m2: f64,
    /// The load's centre of mass in its body frame.
    pub com_in_body_m: Vector2<f64>,
}

/// What an algorithm is shown of a built scenario, to check it, warn about it and configure its
/// agents: the graph, where each robot holds the load, the arms as placed, the load prior, the
/// timing and the channel. Never the load's state or anything a run computes; a robot's agent
/// is still built from its own [`AgentContext`] and what its algorithm's configuration says.
#[derive(Debug, Clone, Copy)]
pub struct Setup<'a> {
    pub graph: &'a CommGraph,
    /// Each robot's attachment point (load body frame) and own mass, in id order.
    pub mounts: &'a [RobotMount],
    /// Manipulators: each arm placed on its grasp at t = 0 (true model), in id order.
    pub arms: Option<&'a [ManipulatorMount]>,
    pub load: LoadPrior,
    /// The ground's friction on the load as the scenario states it (a prior, as `load`).
    pub friction: Friction,
    /// The standard deviation of each component of a robot's measured contact-point velocity
    /// as the scenario states it (`noise.velocity_std_m_s`): for warnings about a law that
    /// amplifies it. An agent is never given it.
    pub velocity_noise_std_m_s: f64,
    /// The load's body-frame pose (x, y in m, angle in rad) and twist at t = 0 as the
    /// scenario states them (for warnings about a reference that does not start there).
    pub initial_pose: [f64; 3],
    pub initial_twist: [f64; 3],
    pub dt_s: f64,
    pub duration_s: f64,
    pub rounds_per_step: u32,
    pub channel: &'a ChannelModel,
    /// The scenario's seed (for an algorithm's own per-robot draws, through
    /// [`crate::ids::rng_for`]).
    pub seed: u64,
}

impl Setup<'_> {
    /// Robots in the team.
    #[must_use]
    pub fn n(&self) -> usize {
        self.mounts.len()
    }

    /// The context robot `i` is built from: its id, its neighbours, dt.
    #[must_use]
    pub fn context(&self, i: u32) -> AgentContext {
        AgentContext {
            id: i,
            neighbors: self.graph.neighbors(i).to_vec(),
            dt_s: self.dt_s,
        }
    }

    /// Refuses a manipulator team with an arm of fewer than 3 coordinates, for an algorithm
    /// (`kind`) that controls the tool's pose (x, y, φ): such an arm cannot follow it (J Jᵀ is
    /// singular).
    ///
    /// # Errors
    /// Names the first such robot's arm.
    pub fn require_task_dof(&self, kind: &str) -> Result<(), ScenarioError> {
        for (i, m) in self.arms.unwrap_or(&[]).iter().enumerate() {
            if m.arm.dof() < 3 {
                return Err(ScenarioError::new(
                    format!("robots[{i}].arm"),
                    format!(
                        "{kind} controls the tool's x, y and angle: the arm needs at least 3 coordinates, this one has {}",
                        m.arm.dof()
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// What an algorithm driven from outside the loop declares ([`Algorithm::external`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct External {
    /// Numbers per message (0: the robots send nothing).
    pub message_width: usize,
}

/// What the runtime must reserve for one robot of an algorithm, known before any agent exists
/// (the memory check runs before anything is allocated).
#[derive(Debug, Clone, Copy)]
pub struct Footprint {
    /// `size_of` the agent and its per-neighbour state.
    pub agent_bytes: u64,
    pub edge_bytes: u64,
    /// What the agent keeps on the heap besides its struct and edges.
    pub heap_bytes_per_robot: u64,
    /// What the world keeps per robot besides the payload's (a manipulator's multibody).
    pub world_bytes_per_robot: u64,
    /// The message arenas: `Router::bytes_for` of the agent's message type.
    pub router_bytes: fn(usize, usize, bool, &ChannelModel, bool) -> u64,
}

impl Footprint {
    /// The footprint of agent type `A`, with nothing on the heap.
    #[must_use]
    pub fn of<A: Agent>() -> Self {
        Self {
            agent_bytes: std::mem::size_of::<A>() as u64,
            edge_bytes: std::mem::size_of::<A::Edge>() as u64,
            heap_bytes_per_robot: 0,
            world_bytes_per_robot: 0,
            router_bytes: crate::net::Router::<A::Msg>::bytes_for,
        }
    }

    /// The same, with `bytes` on the heap per robot.
    #[must_use]
    pub fn heap_per_robot(mut self, bytes: u64) -> Self {
        self.heap_bytes_per_robot = bytes;
        self
    }

    /// The same, with `bytes` in the world per robot.
    #[must_use]
    pub fn world_per_robot(mut self, bytes: u64) -> Self {
        self.world_bytes_per_robot = bytes;
        self
    }
}

/// What a manipulator's multibody costs the world (base, links, their colliders and joints).
pub const ARM_WORLD_BYTES: u64 = 16 << 10;

/// One algorithm: its scenario section (the type implementing this trait), how it is checked,
/// what it warns about, and the agents it runs. The runtime names no algorithm: every run goes
/// through this trait (see [`super::AlgorithmSpec::algorithm`]).
pub trait Algorithm: Send + Sync {
    /// What robots it drives.
    fn robots(&self) -> Robots;

    /// Whether its robots need messages (a run with no communication round then warns).
    fn communicates(&self) -> bool {
        true
    }

    /// Checks the section before anything is built.
    ///
    /// # Errors
    /// The first problem, naming its field (`algorithm.…`).
    fn validate(&self, _team: &Team<'_>) -> Result<(), ScenarioError> {
        Ok(())
    }

    /// Checks what needs the built scenario (the graph, the placed arms). Runs in
    /// `Plan::build`, so `validate` refuses what a run would.
    ///
    /// # Errors
    /// The first problem, naming its field.
    fn check(&self, _setup: &Setup<'_>) -> Result<(), ScenarioError> {
        Ok(())
    }

    /// What the scenario tells about a run of this algorithm before it runs (legal input that
    /// does not do what it seems to, a sufficient condition that fails).
    fn warnings(&self, _setup: &Setup<'_>) -> Vec<Warning> {
        Vec::new()
    }

    /// The probes a team of `n` reports (the recorder's `estimates` columns).
    fn probes(&self, n: usize) -> Vec<ProbeSpec>;

    /// The truth beside the estimates (record channel `truth`): the columns, each named as
    /// the probe it is the truth of…
    fn truth_columns(&self) -> &'static [TruthColumn] {
        &[]
    }

    /// …and what computes them from the world at each sample (never shown to an agent).
    /// `None` when the algorithm has no truth columns.
    fn truth(&self, _setup: &Setup<'_>) -> Option<Box<dyn TruthSource>> {
        None
    }

    /// What the verdict judges of a run ([`crate::verdict`]): each estimate against its truth
    /// column, with its tolerance and the `valid` bit its robots vouch for it with; the task's
    /// goals; and how long the robots take to notice a fault. For the user, never the agents.
    /// Nothing by default.
    fn judging(&self, _team: &Team<'_>) -> Judging {
        Judging::default()
    }

    /// Whether this algorithm's agents are driven from outside the loop (a step API or agents
    /// written in another language: [`crate::sim::env`]) and how wide their messages are.
    /// `None` (the default) for an algorithm whose agents are built by [`Algorithm::launch`].
    fn external(&self) -> Option<External> {
        None
    }

    /// What one robot costs in memory.
    fn footprint(&self, setup: &Setup<'_>) -> Footprint;

    /// Builds the team's agents and hands them to the runtime ([`Launch::agents`], once).
    ///
    /// # Errors
    /// When an allocation fails (see [`crate::error::try_vec`]).
    fn launch(&self, setup: &Setup<'_>, launch: Launch<'_>) -> Result<Launched, CoreError>;
}
