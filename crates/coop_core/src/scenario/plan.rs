//! A validated scenario, resolved into what the runtime builds from.

use super::spec::*;
use super::validate::validate;
use crate::error::{CoreError, ScenarioError};
use crate::graph::CommGraph;
use crate::plant::{MassSpec, PlantConfig, RobotMount};
use nalgebra::Vector2;

/// Everything a run needs, derived once from a valid [`ScenarioSpec`].
#[derive(Debug, Clone)]
pub struct Plan {
    pub spec: ScenarioSpec,
    pub graph: CommGraph,
    pub plant: PlantConfig,
    pub steps: u64,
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
        let graph = match &spec.graph {
            GraphSpec::Ring => CommGraph::ring(n),
            GraphSpec::Circulant { offsets } => CommGraph::circulant(n, offsets),
            GraphSpec::Line => CommGraph::line(n),
            GraphSpec::Complete => CommGraph::complete(n),
            GraphSpec::Star { center } => CommGraph::star(n, *center),
            GraphSpec::KNearest { k } => CommGraph::k_nearest(&points, *k),
            GraphSpec::Disk { radius_m } => CommGraph::disk(&points, *radius_m),
            GraphSpec::RandomGeometric { radius, seed } => {
                CommGraph::random_geometric(n, *radius, *seed)
            }
            GraphSpec::Explicit { edges } => {
                let e: Vec<_> = edges.iter().map(|[a, b]| (*a, *b)).collect();
                CommGraph::from_edges(n, &e)
            }
        }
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
        let steps = (spec.duration_s / spec.dt_s).round() as u64;
        Ok(Self {
            spec,
            graph,
            plant,
            steps,
        })
    }

    #[must_use]
    pub fn n(&self) -> usize {
        self.spec.robots.len()
    }
}
