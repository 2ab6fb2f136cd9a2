//! The payload world against rigid-body mechanics we can solve by hand.

mod common;

use coop_core::plant::{Obstacle, Shape};
use coop_core::record::Col;
use coop_core::scenario::GraphSpec;
use coop_core::sim::{Silent, run};

/// Two massless idle robots on a disc: the payload moves only by its initial twist.
fn coasting(twist: [f64; 3], duration_s: f64) -> coop_core::ScenarioSpec {
    let mut s = common::consensus(2, GraphSpec::Ring, Some(vec![0.0, 1.0]), 1);
    s.payload.shape = Shape::Disc { radius_m: 0.5 };
    s.payload.mass_kg = Some(2.0);
    s.payload.inertia_kg_m2 = Some(0.25);
    s.initial.twist = twist;
    s.duration_s = duration_s;
    s
}

#[test]
fn viscous_friction_decays_like_the_sampled_ode() {
    let mut s = coasting([0.5, 0.0, 1.0], 5.0);
    s.friction.viscous_n_s_per_m = 0.4;
    s.friction.viscous_n_m_s_per_rad = 0.05;
    let out = run(s, &mut Silent).unwrap();
    let tw = &out.recording[Col::PayloadTwist];
    for (k, w) in tw.chunks(3).enumerate() {
        // Force held over each step: v_{k+1} = v_k (1 − c dt / m).
        let v = 0.5 * (1.0 - 0.4 * 0.01 / 2.0f64).powi(k as i32);
        let om = 1.0 * (1.0 - 0.05 * 0.01 / 0.25f64).powi(k as i32);
        assert!(
            (w[0] - v).abs() < 1e-12 && (w[2] - om).abs() < 1e-12,
            "step {k}: {w:?} vs {v}, {om}"
        );
    }
}

#[test]
fn coulomb_friction_stops_the_load() {
    let mut s = coasting([0.3, 0.0, 0.0], 2.0);
    s.friction.coulomb_n = 1.0;
    let out = run(s, &mut Silent).unwrap();
    let tw = &out.recording[Col::PayloadTwist];
    // Deceleration F/m = 0.5 m/s² exactly: v_k = 0.3 − 0.005 k, stopped for good at k = 60.
    for (k, w) in tw.chunks(3).enumerate() {
        let v = (0.3 - 0.005 * k as f64).max(0.0);
        assert!((w[0] - v).abs() < 1e-12, "step {k}: {} vs {v}", w[0]);
    }
}

#[test]
fn a_wall_stops_the_load() {
    let mut s = coasting([0.5, 0.0, 0.0], 6.0);
    s.obstacles = vec![Obstacle::Wall {
        from_m: [1.5, -2.0],
        to_m: [1.5, 2.0],
        thickness_m: 0.1,
    }];
    let out = run(s, &mut Silent).unwrap();
    let max_x = out.recording[Col::PayloadPose]
        .chunks(3)
        .map(|p| p[0])
        .fold(f64::MIN, f64::max);
    // The disc (radius 0.5) meets the wall's face at x = 1.45 when its centre is at 0.95.
    assert!(max_x < 0.97, "passed through the wall: {max_x}");
    assert!(max_x > 0.9, "stopped too early: {max_x}");
}

#[test]
fn centre_of_mass_offset_and_density_are_honoured() {
    let mut s = coasting([0.0, 0.0, 0.0], 0.02);
    s.payload.mass_kg = None;
    s.payload.inertia_kg_m2 = None;
    s.payload.density_kg_m2 = Some(3.0);
    s.payload.com_offset_m = [0.1, -0.05];
    s.robots[0].mass_kg = 0.5;
    s.robots[1].mass_kg = 0.5;
    let out = run(s.clone(), &mut Silent).unwrap();
    let m_load = 3.0 * std::f64::consts::PI * 0.25;
    assert!((out.total_mass_kg - (m_load + 1.0)).abs() < 1e-12);
    let com = &out.recording[Col::PayloadCom][..2];
    let expected = [
        (m_load * 0.1 + 0.5 * s.robots[0].attach_m[0] + 0.5 * s.robots[1].attach_m[0])
            / (m_load + 1.0),
        (m_load * -0.05 + 0.5 * s.robots[0].attach_m[1] + 0.5 * s.robots[1].attach_m[1])
            / (m_load + 1.0),
    ];
    assert!(
        (com[0] - expected[0]).abs() < 1e-12 && (com[1] - expected[1]).abs() < 1e-12,
        "{com:?} vs {expected:?}"
    );
}

#[test]
fn polygon_and_box_payloads_run() {
    for shape in [
        Shape::Box {
            half_extents_m: [0.4, 0.2],
        },
        Shape::Polygon {
            vertices_m: vec![[-0.5, -0.3], [0.6, -0.2], [0.3, 0.4], [-0.4, 0.3]],
        },
    ] {
        let mut s = common::berman(&[10.0, 100.0, 200.0, 300.0], 0.1, 0.0, 1.0);
        s.robots
            .iter_mut()
            .for_each(|r| r.attach_m = [r.attach_m[0] * 0.3, r.attach_m[1] * 0.3]);
        s.payload.shape = shape;
        s.payload.inertia_kg_m2 = None;
        let out = run(s, &mut Silent).unwrap();
        assert!(
            out.recording[Col::PayloadTwist]
                .iter()
                .all(|v| v.is_finite())
        );
        assert!(out.recording[Col::PayloadTwist][out.recording[Col::PayloadTwist].len() - 3] > 0.0);
    }
}
