//! The scenario format. Every struct rejects unknown keys, every physical field carries its unit.

pub use super::arms::ArmSpec;
pub use crate::algorithms::AlgorithmSpec;
use crate::check::{Checked, err, non_negative, positive, robot_id};
use crate::error::GraphError;
use crate::graph::CommGraph;
use crate::net::ChannelModel;
use crate::plant::manipulator::GraspSpec;
use crate::plant::{Friction, Obstacle, Shape};
pub use crate::record::{Channel, RecordSpec};
pub use crate::verdict::VerdictSpec;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// A whole run, as a user writes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    #[serde(default)]
    pub name: String,
    pub payload: PayloadSpec,
    pub robots: Vec<RobotSpec>,
    #[serde(default)]
    pub graph: GraphSpec,
    pub algorithm: AlgorithmSpec,
    #[serde(default)]
    pub noise: NoiseSpec,
    #[serde(default)]
    pub channel: ChannelModel,
    /// Synchronous communication rounds per control step (R).
    #[serde(default = "one")]
    pub rounds_per_step: u32,
    #[serde(default)]
    pub initial: InitialSpec,
    #[serde(default)]
    pub friction: Friction,
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// How manipulators hold the load (manipulator scenarios only).
    #[serde(default)]
    pub grasp: GraspSpec,
    pub duration_s: f64,
    pub dt_s: f64,
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub record: RecordSpec,
    /// Tolerances of the verdict that compares every valid estimate with its truth, where
    /// they differ from the algorithm's defaults (`crate::verdict`).
    #[serde(default, skip_serializing_if = "VerdictSpec::is_default")]
    pub verdict: VerdictSpec,
    #[serde(default)]
    pub execution: ExecutionSpec,
}

fn one() -> u32 {
    1
}

fn yes() -> bool {
    true
}

/// The load: outline, mass properties and where its centre of mass sits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    pub shape: Shape,
    pub mass_kg: Option<f64>,
    /// About the load's own centre of mass. Default: uniform lamina of the shape.
    pub inertia_kg_m2: Option<f64>,
    /// Areal density, used when `mass_kg` is not given.
    pub density_kg_m2: Option<f64>,
    /// The load's centre of mass in its body frame (origin = geometric centre).
    #[serde(default)]
    pub com_offset_m: [f64; 2],
}

/// One robot: where it holds the load (body frame, origin = geometric centre) and its mass;
/// for a manipulator, its arm (then `attach_m` is its grasp point and `mass_kg` must be 0: the
/// arm's bodies carry the mass).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    pub attach_m: [f64; 2],
    #[serde(default)]
    pub mass_kg: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arm: Option<ArmSpec>,
}

crate::tagged::tagged_enum! {
    /// Who can talk to whom.
    #[derive(Debug, Clone, PartialEq, Serialize, Default, schemars::JsonSchema)]
    #[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
    pub enum GraphSpec {
        #[default]
        Ring,
        Line,
        Complete,
        Star {
            #[serde(default)]
            center: u32,
        },
        /// Robot i to i ± o (mod n) for each offset o (a ring lattice; {1} is the ring).
        Circulant {
            offsets: Vec<u32>,
        },
        /// Each robot to its k nearest others by attachment point, symmetrised.
        KNearest {
            k: u32,
        },
        /// Robots whose attachment points are within `radius_m`.
        Disk {
            radius_m: f64,
        },
        /// n points uniform in the unit square drawn from `seed`, linked within `radius`.
        RandomGeometric {
            radius: f64,
            seed: u64,
        },
        Explicit {
            edges: Vec<[u32; 2]>,
        },
    }
}

impl GraphSpec {
    /// The spec's own rules for a team of `n` (fields named under `graph.`); what only the
    /// built graph can tell (a list with a duplicate edge, a disk radius that links nobody) is
    /// `CommGraph`'s, reported with the same rule ([`CommGraph::edge_list_error`]).
    ///
    /// # Errors
    /// The first field that breaks one.
    pub fn validate(&self, n: u32) -> Checked {
        match self {
            Self::Star { center } => robot_id("graph.center", *center, n),
            Self::KNearest { k } if *k == 0 || *k >= n => err(
                "graph.k",
                format!("must be in 1..{n} for {n} robots, got {k}"),
            ),
            Self::Circulant { offsets } => {
                if offsets.is_empty() {
                    return err("graph.offsets", "needs at least one offset");
                }
                match offsets.iter().find(|o| **o == 0 || **o >= n) {
                    Some(o) => err(
                        "graph.offsets",
                        format!("each offset must be in 1..{n} for {n} robots, got {o}"),
                    ),
                    None => Ok(()),
                }
            }
            Self::Disk { radius_m } => positive("graph.radius_m", *radius_m),
            Self::RandomGeometric { radius, .. } => positive("graph.radius", *radius),
            Self::Explicit { edges } => {
                let list: Vec<_> = edges.iter().map(|&[a, b]| (a, b)).collect();
                match crate::graph::CommGraph::edge_list_error(n, &list) {
                    Some((i, e)) => err(format!("graph.edges[{i}]"), e.to_string()),
                    None => Ok(()),
                }
            }
            _ => Ok(()),
        }
    }

    /// The graph it names, over robots at `points` (body frame).
    ///
    /// # Errors
    /// What [`CommGraph`]'s builders refuse.
    pub fn build(&self, n: u32, points: &[Vector2<f64>]) -> Result<CommGraph, GraphError> {
        match self {
            Self::Ring => CommGraph::ring(n),
            Self::Circulant { offsets } => CommGraph::circulant(n, offsets),
            Self::Line => CommGraph::line(n),
            Self::Complete => CommGraph::complete(n),
            Self::Star { center } => CommGraph::star(n, *center),
            Self::KNearest { k } => CommGraph::k_nearest(points, *k),
            Self::Disk { radius_m } => CommGraph::disk(points, *radius_m),
            Self::RandomGeometric { radius, seed } => {
                CommGraph::random_geometric(n, *radius, *seed)
            }
            Self::Explicit { edges } => {
                let e: Vec<_> = edges.iter().map(|[a, b]| (*a, *b)).collect();
                CommGraph::from_edges(n, &e)
            }
        }
    }
}

/// Sensor noise, Gaussian, drawn from each robot's own stream.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct NoiseSpec {
    /// Standard deviation of each component of the measured contact-point velocity.
    pub velocity_std_m_s: f64,
    /// Standard deviation of each component of the robot's reading of its own applied force.
    pub force_std_n: f64,
    /// Manipulators: of each joint position reading (rad, or m for a base coordinate).
    pub joint_pos_std: f64,
    /// Manipulators: of each joint velocity reading (rad/s, or m/s).
    pub joint_vel_std: f64,
    /// Manipulators: of each wrist wrench component (N, and N·m for the moment).
    pub wrench_std: f64,
}

impl NoiseSpec {
    /// Every standard deviation finite and ≥ 0.
    ///
    /// # Errors
    /// The first that is not.
    pub fn validate(&self) -> Checked {
        non_negative("noise.velocity_std_m_s", self.velocity_std_m_s)?;
        non_negative("noise.force_std_n", self.force_std_n)?;
        non_negative("noise.joint_pos_std", self.joint_pos_std)?;
        non_negative("noise.joint_vel_std", self.joint_vel_std)?;
        non_negative("noise.wrench_std", self.wrench_std)?;
        Ok(())
    }

    /// Whether no sensor has any noise (then no robot needs a noise stream).
    #[must_use]
    pub fn is_zero(&self) -> bool {
        self.velocity_std_m_s == 0.0
            && self.force_std_n == 0.0
            && self.joint_pos_std == 0.0
            && self.joint_vel_std == 0.0
            && self.wrench_std == 0.0
    }
}

/// The payload's state at t = 0.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct InitialSpec {
    /// Body-frame origin (x, y) in m and angle in rad.
    pub pose: [f64; 3],
    /// Velocity of the system's centre of mass (m/s) and spin (rad/s).
    pub twist: [f64; 3],
}

/// The most worker threads a run (or a batch) may ask for. A fixed number rather than a multiple
/// of this machine's cores, so that a scenario valid here is valid on any machine it is sent to;
/// more threads than cores only adds switching, and tens of thousands of them take minutes to
/// start (and their stacks gigabytes of address space).
pub const MAX_THREADS: u32 = 1024;

/// How the run is executed. Never changes results: serial and parallel are bit-identical.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ExecutionSpec {
    /// Worker threads; 0 means one per core; at most [`MAX_THREADS`].
    pub threads: u32,
    /// Teams smaller than this run serially (the split costs more than it saves).
    pub parallel_min_robots: u32,
    /// Integrate the payload (false freezes it: for benchmarks of the agents alone).
    #[serde(default = "yes")]
    pub physics: bool,
    /// Physics sub-steps per control step: the robots' forces are held over the control step
    /// and re-applied at the moving attachment points each sub-step. 1 is one rapier step
    /// (itself 4 internal solver sub-steps with the lever arms frozen); more approach
    /// continuous-time dynamics, at a cost linear in the count.
    #[serde(default = "one")]
    pub physics_substeps: u32,
    /// Send every message through its real wire encoding and back (slower; for checking).
    pub wire_roundtrip: bool,
    /// Where robots are stored in memory (never changes results, only speed).
    pub locality: Locality,
    /// Refuse a run whose estimated memory exceeds this (bytes); it is refused anyway above
    /// what the machine has available.
    pub max_memory_bytes: Option<u64>,
}

/// How the runtime orders robots in memory ([`crate::graph::ordering`]).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Locality {
    /// The graph order when the team is large and its ids scatter neighbours in memory.
    #[default]
    Auto,
    /// Robots stored in id order.
    Off,
    /// Always the graph order (reverse Cuthill–McKee).
    Graph,
}

impl Default for ExecutionSpec {
    fn default() -> Self {
        Self {
            threads: 0,
            parallel_min_robots: 4096,
            physics: true,
            physics_substeps: 1,
            wire_roundtrip: false,
            locality: Locality::Auto,
            max_memory_bytes: None,
        }
    }
}
