//! Manipulator scenarios end to end: the arms hold the load, the recording has every channel,
//! and bad input is refused before the run.

mod common;

use coop_core::algorithms::consensus::ConsensusSpec;
use coop_core::record::Col;
use coop_core::scenario::AlgorithmSpec;
use coop_core::sim::{Silent, run};

/// Arms that apply nothing, grasping a load at rest, hold it where it is: nothing moves (the
/// placement put every tool exactly on its grasp frame, so no wrist spring is stretched), and
/// every manipulator channel has its documented shape.
#[test]
fn idle_arms_hold_the_load_still() {
    let s = common::manipulators(4, AlgorithmSpec::Consensus(ConsensusSpec::default()), 0.5);
    let out = run(s, &mut Silent).unwrap();
    let r = &out.recording;
    let (t, n) = (r.len(), 4);
    for (k, v) in r[Col::PayloadPose].iter().enumerate() {
        assert!(v.abs() < 1e-12, "pose component {k}: {v}");
    }
    for (k, w) in r[Col::Wrench].iter().enumerate() {
        assert!(w.abs() < 1e-9, "wrench component {k}: {w}");
    }
    assert_eq!(r[Col::JointQ].len(), t * n * coop_core::model::MAX_DOF);
    assert_eq!(r[Col::JointQd].len(), t * n * coop_core::model::MAX_DOF);
    assert_eq!(r[Col::JointTau].len(), t * n * coop_core::model::MAX_DOF);
    assert_eq!(r[Col::Wrench].len(), t * n * 3);
    assert_eq!(
        r[Col::ArmPoints].len(),
        t * n * coop_core::record::ARM_POINTS * 2
    );
    // The tip (last outline point) sits on the grasp point: 0.2 m from the centre.
    let tip = &r[Col::ArmPoints]
        [2 * (coop_core::record::ARM_POINTS - 1)..2 * coop_core::record::ARM_POINTS];
    assert!(
        (tip[0] - 0.2).abs() < 1e-9 && tip[1].abs() < 1e-9,
        "{tip:?}"
    );
}

/// A team is all force robots or all manipulators, and a manipulator's mass is its arm's.
#[test]
fn mixed_teams_and_point_masses_on_arms_are_refused() {
    let mut s = common::manipulators(3, AlgorithmSpec::Consensus(ConsensusSpec::default()), 0.1);
    s.robots[1].arm = None;
    let e = coop_core::scenario::Plan::build(s).unwrap_err().to_string();
    assert!(e.starts_with("robots[1].arm"), "{e}");
    let mut s = common::manipulators(3, AlgorithmSpec::Consensus(ConsensusSpec::default()), 0.1);
    s.robots[0].mass_kg = 1.0;
    let e = coop_core::scenario::Plan::build(s).unwrap_err().to_string();
    assert!(e.starts_with("robots[0].mass_kg"), "{e}");
    let mut s = common::manipulators(3, AlgorithmSpec::Consensus(ConsensusSpec::default()), 0.1);
    s.initial.twist = [0.1, 0.0, 0.0];
    let e = coop_core::scenario::Plan::build(s).unwrap_err().to_string();
    assert!(e.starts_with("initial.twist"), "{e}");
}

/// The wrist springs are checked on the load's side too: a light load feels all of them at once.
#[test]
fn a_light_load_under_stiff_wrists_needs_more_sub_steps() {
    let mut s = common::manipulators(4, AlgorithmSpec::Consensus(ConsensusSpec::default()), 0.1);
    s.grasp = coop_core::plant::manipulator::GraspSpec::Rigid;
    s.execution.physics_substeps = 8;
    s.payload.mass_kg = Some(0.05);
    s.payload.inertia_kg_m2 = Some(0.001);
    let e = coop_core::scenario::Plan::build(s).unwrap_err().to_string();
    assert!(e.starts_with("execution.physics_substeps"), "{e}");
}
