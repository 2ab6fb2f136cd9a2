//! Building a [`ScenarioSpec`] in Rust (tests, benchmarks, workloads) without writing every
//! section: [`ScenarioSpec::new`] takes what a file must give and fills in the rest as the
//! parser does for a file that leaves it out (checked below against the parser), and `with_*`
//! set one section each.

use super::spec::{
    AlgorithmSpec, ExecutionSpec, GraphSpec, InitialSpec, NoiseSpec, PayloadSpec, RecordSpec,
    RobotSpec, ScenarioSpec,
};
use crate::net::ChannelModel;
use crate::plant::manipulator::GraspSpec;
use crate::plant::{Friction, Obstacle};

impl ScenarioSpec {
    /// A scenario of the given load, team, algorithm and timing, every other key at the
    /// default a scenario file gets when it leaves the key out.
    #[must_use]
    pub fn new(
        payload: PayloadSpec,
        robots: Vec<RobotSpec>,
        algorithm: AlgorithmSpec,
        duration_s: f64,
        dt_s: f64,
    ) -> Self {
        // The defaults of the serde attributes on `ScenarioSpec` (the test below checks them
        // against what the parser fills in for a file that leaves the keys out).
        Self {
            name: String::new(),
            payload,
            robots,
            graph: GraphSpec::default(),
            algorithm,
            noise: NoiseSpec::default(),
            channel: ChannelModel::default(),
            rounds_per_step: 1,
            initial: InitialSpec::default(),
            friction: Friction::default(),
            obstacles: Vec::new(),
            grasp: GraspSpec::default(),
            duration_s,
            dt_s,
            seed: 0,
            record: RecordSpec::default(),
            verdict: crate::verdict::VerdictSpec::default(),
            execution: ExecutionSpec::default(),
        }
    }

    #[must_use]
    pub fn with_name(self, name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            ..self
        }
    }

    #[must_use]
    pub fn with_graph(self, graph: GraphSpec) -> Self {
        Self { graph, ..self }
    }

    #[must_use]
    pub fn with_seed(self, seed: u64) -> Self {
        Self { seed, ..self }
    }

    #[must_use]
    pub fn with_rounds_per_step(self, rounds_per_step: u32) -> Self {
        Self {
            rounds_per_step,
            ..self
        }
    }

    #[must_use]
    pub fn with_noise(self, noise: NoiseSpec) -> Self {
        Self { noise, ..self }
    }

    #[must_use]
    pub fn with_channel(self, channel: ChannelModel) -> Self {
        Self { channel, ..self }
    }

    #[must_use]
    pub fn with_initial(self, initial: InitialSpec) -> Self {
        Self { initial, ..self }
    }

    #[must_use]
    pub fn with_friction(self, friction: Friction) -> Self {
        Self { friction, ..self }
    }

    #[must_use]
    pub fn with_obstacles(self, obstacles: Vec<Obstacle>) -> Self {
        Self { obstacles, ..self }
    }

    #[must_use]
    pub fn with_record(self, record: RecordSpec) -> Self {
        Self { record, ..self }
    }

    #[must_use]
    pub fn with_execution(self, execution: ExecutionSpec) -> Self {
        Self { execution, ..self }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::Shape;

    #[test]
    fn new_fills_in_what_a_file_that_leaves_the_keys_out_gets() {
        let text = r#"
            duration_s = 2.0
            dt_s = 0.01
            payload = { shape = { kind = "box", half_extents_m = [0.5, 0.25] }, mass_kg = 2.0 }
            robots = [{ attach_m = [0.5, 0.0], mass_kg = 0.1 }, { attach_m = [-0.5, 0.0], mass_kg = 0.1 }]
            algorithm = { kind = "transport_pi", k = 0.5 }
        "#;
        let parsed = crate::scenario::from_toml_str(text).unwrap();
        let built = ScenarioSpec::new(
            parsed.payload.clone(),
            parsed.robots.clone(),
            parsed.algorithm.clone(),
            2.0,
            0.01,
        );
        assert_eq!(built, parsed);
        let s = built.with_seed(3).with_rounds_per_step(2).with_name("x");
        assert_eq!((s.seed, s.rounds_per_step, s.name.as_str()), (3, 2, "x"));
        assert!(matches!(s.payload.shape, Shape::Box { .. }));
    }
}
