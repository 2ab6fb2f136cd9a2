//! Scenario builders shared by the integration tests.
#![allow(dead_code)]

use coop_core::algorithms::consensus::ConsensusSpec;
use coop_core::plant::Shape;
use coop_core::record::Col;
use coop_core::record::Recording;
use coop_core::scenario::*;

/// The ring load of Farivarnejad & Berman Section VI: m_o = 1 kg, I_o = 0.33 kg·m², so a thin
/// ring of radius √0.33 m, six robots of 0.05 kg at the given angles (degrees, load frame).
pub fn berman(angles_deg: &[f64], k: f64, k_i: f64, duration_s: f64) -> ScenarioSpec {
    let r = 0.33f64.sqrt();
    let payload = PayloadSpec {
        shape: Shape::Ring {
            radius_m: r,
            width_m: 0.01,
        },
        mass_kg: Some(1.0),
        inertia_kg_m2: Some(0.33),
        density_kg_m2: None,
        com_offset_m: [0.0, 0.0],
    };
    let robots = angles_deg
        .iter()
        .map(|a| RobotSpec {
            attach_m: [r * a.to_radians().cos(), r * a.to_radians().sin()],
            mass_kg: 0.05,
            arm: None,
        })
        .collect();
    let gains = coop_core::algorithms::transport_pi::TransportPiGains {
        k,
        k_i,
        v_des_m_s: [0.1, 0.0],
    };
    ScenarioSpec::new(
        payload,
        robots,
        AlgorithmSpec::TransportPi(gains),
        duration_s,
        0.01,
    )
    .with_name("berman")
    .with_rounds_per_step(0)
    .with_seed(1)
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
    s.algorithm = AlgorithmSpec::Consensus(ConsensusSpec { values });
    s.rounds_per_step = 1;
    s.duration_s = f64::from(steps) * s.dt_s;
    s
}

/// The unknown load of the franchi reproduction: m = 3 kg, J = 0.5 kg·m² about its centre of
/// mass, n massless robots spread around a 0.5 m radius (angles and radii jittered so that no
/// symmetry helps), the centre of mass 0.1 m from the contacts' centroid. The load starts with
/// a small counter-clockwise spin (0.05 rad/s) for the spin-up to amplify.
pub fn franchi(n: usize, sigma: f64, seed: u64) -> ScenarioSpec {
    use coop_core::algorithms::franchi::FranchiSpec;
    let pts: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let j = (i as f64 * 2.399_963).sin(); // golden-angle jitter, deterministic
            let a = std::f64::consts::TAU * (i as f64 + 0.3 * j) / n as f64;
            let r = 0.5 * (1.0 + 0.1 * (i as f64 * 1.7).cos());
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    let g = pts.iter().fold([0.0, 0.0], |s, p| {
        [s[0] + p[0] / n as f64, s[1] + p[1] / n as f64]
    });
    let dir = 30f64.to_radians();
    let mut s = berman(&[0.0, 90.0], 0.1, 0.0, 60.0);
    s.name = "franchi".into();
    s.payload = PayloadSpec {
        shape: Shape::Disc { radius_m: 0.6 },
        mass_kg: Some(3.0),
        inertia_kg_m2: Some(0.5),
        density_kg_m2: None,
        // z_C = p_G − p_C has length 0.1 m.
        com_offset_m: [g[0] - 0.1 * dir.cos(), g[1] - 0.1 * dir.sin()],
    };
    s.robots = pts
        .iter()
        .map(|p| RobotSpec {
            attach_m: *p,
            mass_kg: 0.0,
            arm: None,
        })
        .collect();
    s.graph = GraphSpec::Ring;
    // The slides' excitation: fixed amplitudes, so identification ends when they planned.
    let mut f = FranchiSpec::default();
    f.excitation.max_speed_m_s = 0.0;
    s.algorithm = AlgorithmSpec::Franchi(f);
    s.rounds_per_step = 1;
    s.noise.velocity_std_m_s = sigma;
    s.initial.twist = [0.0, 0.0, 0.05];
    s.duration_s = FranchiSpec::default().phases.identification_s() + 20.0;
    s.seed = seed;
    s
}

/// Section VII's planar analogue: `n` mobile manipulators (free base, three links) around a
/// 3 kg square load, grasping it at 0.2 m from its centre with the tool pointing inwards,
/// bases 1 m out; a compliant wrist; dt = 1 ms.
pub fn manipulators(n: usize, algorithm: AlgorithmSpec, duration_s: f64) -> ScenarioSpec {
    use coop_core::model::{BaseKind, LinkParams};
    use coop_core::plant::manipulator::GraspSpec;
    let link = |l: f64, m: f64| LinkParams {
        length_m: l,
        mass_kg: m,
        com_m: l / 2.0,
        inertia_kg_m2: m * l * l / 12.0,
        friction_n_m_s: 0.5,
    };
    let robots = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            RobotSpec {
                attach_m: [0.2 * a.cos(), 0.2 * a.sin()],
                mass_kg: 0.0,
                arm: Some(ArmSpec {
                    base: BaseKind::Free,
                    base_m: [1.0 * a.cos(), 1.0 * a.sin()],
                    base_angle_rad: a + std::f64::consts::PI,
                    base_mass_kg: 20.0,
                    base_friction_n_s_m: 5.0,
                    links: vec![link(0.5, 3.0), link(0.4, 2.0), link(0.2, 1.0)],
                    grasp_angle_rad: a + std::f64::consts::PI,
                    joint_guess_rad: None,
                }),
            }
        })
        .collect();
    let mut s = consensus(n, GraphSpec::Line, None, 1);
    s.payload = PayloadSpec {
        shape: coop_core::plant::Shape::Box {
            half_extents_m: [0.2, 0.2],
        },
        mass_kg: Some(3.0),
        inertia_kg_m2: Some(0.1),
        density_kg_m2: None,
        com_offset_m: [0.0, 0.0],
    };
    s.robots = robots;
    s.algorithm = algorithm;
    s.grasp = GraspSpec::Compliant {
        stiffness_n_per_m: 2e4,
        damping_n_s_per_m: 300.0,
        stiffness_n_m_per_rad: 500.0,
        damping_n_m_s_per_rad: 5.0,
    };
    s.dt_s = 1e-3;
    s.duration_s = duration_s;
    s.rounds_per_step = 1;
    s.execution.physics_substeps = 4;
    s
}

/// A probe's data and width.
pub fn probe<'a>(r: &'a Recording, name: &str) -> (&'a [f64], usize) {
    let e = r.estimates.iter().find(|e| e.name == name).unwrap();
    (&e.data, e.width)
}

/// Each robot's true internal wrench at the load's centre of mass at sample k:
/// h_i − (1/N) Σ_j h_j, with each wrist moment moved from the tip to the centre of mass.
pub fn internal_wrench(r: &Recording, k: usize) -> Vec<[f64; 3]> {
    let n = r.n;
    let c = [r[Col::PayloadCom][2 * k], r[Col::PayloadCom][2 * k + 1]];
    let h: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let w = &r[Col::Wrench][3 * (k * n + i)..3 * (k * n + i) + 3];
            let p = &r[Col::RobotPos][2 * (k * n + i)..2 * (k * n + i) + 2];
            let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
            [w[0], w[1], w[2] + dx * w[1] - dy * w[0]]
        })
        .collect();
    let mean: Vec<f64> = (0..3)
        .map(|c| h.iter().map(|v| v[c]).sum::<f64>() / n as f64)
        .collect();
    h.iter()
        .map(|v| [v[0] - mean[0], v[1] - mean[1], v[2] - mean[2]])
        .collect()
}

pub fn norm3(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}
