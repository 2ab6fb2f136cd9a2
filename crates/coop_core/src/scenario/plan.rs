//! A validated scenario, resolved into what the runtime builds from.

use super::arms::{check_wrist, place};
use super::spec::*;
use super::validate::validate;
use crate::algorithms::{LoadPrior, Setup};
use crate::error::{CoreError, ScenarioError};
use crate::geom::Pose2;
use crate::graph::CommGraph;
use crate::net::Layout;
use crate::plant::manipulator::ManipulatorPlantConfig;
use crate::plant::{MassSpec, PlantConfig, RobotMount};
use nalgebra::Vector2;

/// Everything a run needs, derived once from a valid [`ScenarioSpec`].
#[derive(Debug, Clone)]
pub struct Plan {
    pub spec: ScenarioSpec,
    pub graph: CommGraph,
    pub plant: PlantConfig,
    /// The manipulator world, when the robots have arms (then `plant` is unused).
    pub arms: Option<ManipulatorPlantConfig>,
    pub steps: u64,
    /// Where the runtime stores each robot (results are indexed by id whatever it is).
    pub layout: Layout,
}

impl Plan {
    /// Validates, then resolves the graph and the plant. Fails before anything runs.
    pub fn build(spec: ScenarioSpec) -> Result<Self, CoreError> {
        validate(&spec)?;
        let n = spec.robots.len() as u32;
        let points: Vec<Vector2<f64>> = spec
            .robots
            .iter()
            .map(|r| Vector2::from(r.attach_m))
            .collect();
        let graph = spec
            .graph
            .build(n, &points)
            .map_err(|e| ScenarioError::new("graph", e.to_string()))?;
        for (i, f) in spec.channel.link_failures.iter().enumerate() {
            if graph.slot_of(f.a, f.b).is_none() {
                return Err(ScenarioError::new(
                    format!("channel.link_failures[{i}]"),
                    format!("({}, {}) is not an edge of the graph", f.a, f.b),
                )
                .into());
            }
        }
        let p = &spec.payload;
        let (load_mass_kg, load_inertia_kg_m2) = MassSpec {
            mass_kg: p.mass_kg,
            inertia_kg_m2: p.inertia_kg_m2,
            density_kg_m2: p.density_kg_m2,
        }
        .resolve(&p.shape);
        let plant = PlantConfig {
            shape: p.shape.clone(),
            load_mass_kg,
            load_inertia_kg_m2,
            load_com_in_body: Vector2::from(p.com_offset_m),
            robots: spec
                .robots
                .iter()
                .map(|r| RobotMount {
                    attach_in_body: Vector2::from(r.attach_m),
                    mass_kg: r.mass_kg,
                })
                .collect(),
            initial_pose: spec.initial.pose,
            initial_twist: spec.initial.twist,
            friction: spec.friction,
            obstacles: spec.obstacles.clone(),
            dt_s: spec.dt_s,
            physics: spec.execution.physics,
            substeps: spec.execution.physics_substeps,
        };
        let arms = arm_world(&spec, &plant)?;
        let steps = (spec.duration_s / spec.dt_s).round() as u64;
        let plan = Self {
            spec,
            graph,
            plant,
            arms,
            steps,
            layout: Layout::identity(),
        }
        .with_locality();
        plan.spec.algorithm.algorithm().check(&plan.setup())?;
        crate::sim::memory::check(&plan)?;
        Ok(plan)
    }

    /// Chooses where the runtime stores each robot (see [`Locality`]): the graph order when
    /// asked, or, by default, when the team outgrows the caches and its numbering scatters
    /// neighbours (the median neighbour more than 64 robots away in memory) and the graph order
    /// brings them at least 8× closer.
    fn with_locality(mut self) -> Self {
        use crate::graph::ordering::{median_edge_span, reverse_cuthill_mckee};
        const LARGE_TEAM: usize = 4096;
        let mode = self.spec.execution.locality;
        if mode == Locality::Off || (mode == Locality::Auto && self.n() < LARGE_TEAM) {
            return self;
        }
        let identity = median_edge_span(&self.graph, |i| i as usize);
        if mode == Locality::Auto && identity <= 64 {
            return self;
        }
        let order = reverse_cuthill_mckee(&self.graph);
        let mut pos = vec![0usize; order.len()];
        for (p, &i) in order.iter().enumerate() {
            pos[i as usize] = p;
        }
        let graph_order = median_edge_span(&self.graph, |i| pos[i as usize]);
        if mode == Locality::Graph || graph_order * 8 <= identity {
            self.layout = Layout::from_order(order).expect("a permutation");
        }
        self
    }

    #[must_use]
    pub fn n(&self) -> usize {
        self.spec.robots.len()
    }

    /// What the verdict judges of this run, with the scenario's tolerances (validated when the
    /// plan was built), and the scheduled faults' times.
    #[must_use]
    pub fn judging(&self) -> (crate::verdict::Judging, Vec<f64>) {
        let s = &self.spec;
        let j = s
            .algorithm
            .algorithm()
            .judging(&crate::algorithms::Team::of(s));
        let j = j
            .clone()
            .with_tolerances("verdict.tolerances", &s.verdict.tolerances)
            .unwrap_or(j);
        (j, crate::verdict::fault_times_s(&s.channel))
    }

    /// What the plan's algorithm is shown of it ([`Setup`]).
    #[must_use]
    pub fn setup(&self) -> Setup<'_> {
        Setup {
            graph: &self.graph,
            mounts: &self.plant.robots,
            arms: self.arms.as_ref().map(|a| a.robots.as_slice()),
            load: LoadPrior {
                mass_kg: self.plant.load_mass_kg,
                inertia_kg_m2: self.plant.load_inertia_kg_m2,
                com_in_body_m: self.plant.load_com_in_body,
            },
            friction: self.spec.friction,
            velocity_noise_std_m_s: self.spec.noise.velocity_std_m_s,
            initial_pose: self.spec.initial.pose,
            initial_twist: self.spec.initial.twist,
            dt_s: self.spec.dt_s,
            duration_s: self.spec.duration_s,
            rounds_per_step: self.spec.rounds_per_step,
            channel: &self.spec.channel,
            seed: self.spec.seed,
        }
    }
}

/// Each arm placed on its grasp frame at the initial load pose, and the wrist checked; `None`
/// for force robots (validation has made sure a team is all one or the other).
fn arm_world(
    spec: &ScenarioSpec,
    plant: &PlantConfig,
) -> Result<Option<ManipulatorPlantConfig>, ScenarioError> {
    if spec.robots.iter().all(|r| r.arm.is_none()) {
        return Ok(None);
    }
    let pose = Pose2::from_array(spec.initial.pose);
    let mut mounts = Vec::with_capacity(spec.robots.len());
    for (i, r) in spec.robots.iter().enumerate() {
        let Some(arm) = &r.arm else { continue };
        let [gx, gy] = r.attach_m;
        let g = [gx, gy, arm.grasp_angle_rad];
        let target = pose.world_from_body_frame(r.attach_m, arm.grasp_angle_rad);
        mounts.push(place(arm, &format!("robots[{i}].arm"), g, target)?);
    }
    check_wrist(
        &spec.grasp,
        &mounts,
        (
            plant.load_mass_kg,
            plant.load_inertia_kg_m2,
            plant.load_com_in_body,
        ),
        spec.dt_s,
        spec.execution.physics_substeps,
    )?;
    Ok(Some(ManipulatorPlantConfig {
        load_mass_kg: plant.load_mass_kg,
        load_inertia_kg_m2: plant.load_inertia_kg_m2,
        load_com_in_body: plant.load_com_in_body,
        load_pose0: spec.initial.pose,
        robots: mounts,
        grasp: spec.grasp,
        dt_s: spec.dt_s,
        substeps: spec.execution.physics_substeps,
    }))
}
