//! Scenario builders shared by the integration tests.
#![allow(dead_code)]

use coop_core::plant::Shape;
use coop_core::scenario::*;

/// The ring load of Farivarnejad & Berman Section VI: m_o = 1 kg, I_o = 0.33 kg·m², so a thin
/// ring of radius √0.33 m, six robots of 0.05 kg at the given angles (degrees, load frame).
pub fn berman(angles_deg: &[f64], k: f64, k_i: f64, duration_s: f64) -> ScenarioSpec {
    let r = 0.33f64.sqrt();
    ScenarioSpec {
        name: "berman".into(),
        payload: PayloadSpec {
            shape: Shape::Ring {
                radius_m: r,
                width_m: 0.01,
            },
            mass_kg: Some(1.0),
            inertia_kg_m2: Some(0.33),
            density_kg_m2: None,
            com_offset_m: [0.0, 0.0],
        },
        robots: angles_deg
            .iter()
            .map(|a| RobotSpec {
                attach_m: [r * a.to_radians().cos(), r * a.to_radians().sin()],
                mass_kg: 0.05,
            })
            .collect(),
        graph: GraphSpec::Ring,
        algorithm: AlgorithmSpec::TransportPi(
            coop_core::algorithms::transport_pi::TransportPiGains {
                k,
                k_i,
                v_des_m_s: [0.1, 0.0],
            },
        ),
        noise: NoiseSpec::default(),
        channel: Default::default(),
        rounds_per_step: 0,
        initial: InitialSpec::default(),
        friction: Default::default(),
        obstacles: vec![],
        duration_s,
        dt_s: 0.01,
        seed: 1,
        record: RecordSpec::default(),
        execution: ExecutionSpec::default(),
    }
}

/// `n` robots evenly on a disc's rim running Metropolis consensus on the given graph.
pub fn consensus(n: usize, graph: GraphSpec, values: Option<Vec<f64>>, steps: u32) -> ScenarioSpec {
    let mut s = berman(
        &(0..n)
            .map(|i| 360.0 * i as f64 / n as f64)
            .collect::<Vec<_>>(),
        0.1,
        0.0,
        1.0,
    );
    s.name = "consensus".into();
    s.robots.iter_mut().for_each(|r| r.mass_kg = 0.0);
    s.graph = graph;
    s.algorithm = AlgorithmSpec::Consensus { values };
    s.rounds_per_step = 1;
    s.duration_s = f64::from(steps) * s.dt_s;
    s
}
