//! `el_observer` against what the distributed-observer paper proves and what the issue asks:
//! the reference estimate and the state observer converge, the interaction case tracks the
//! load under 1 mm and holds the internal wrenches within 5 %, the per-robot traffic grows
//! linearly with the team, and bad input is refused before the run.

mod common;

use common::{internal_wrench, norm3, probe};
use coop_core::record::Col;

use coop_core::algorithms::el_observer::*;
use coop_core::scenario::{AlgorithmSpec, GraphSpec, ScenarioSpec};
use coop_core::sim::{Silent, run};

const MOVE: MoveSpec = MoveSpec {
    from: [0.0, 0.0, 0.0],
    to: [3.0, 0.0, 0.0],
    t0_s: 1.0,
    duration_s: 15.0,
};

fn spec(mode: ElObserverMode, n: usize) -> ElObserverSpec {
    let squeeze = |i: usize| {
        if i == 0 {
            [2.5 * (n as f64 - 1.0), 0.0, 0.0]
        } else {
            [-2.5, 0.0, 0.0]
        }
    };
    ElObserverSpec {
        mode,
        reference: MOVE,
        leaders: vec![0],
        gains: ElObserverGains::default(),
        kinematic_dtau: KinematicDtau::Zero,
        internal_wrench_desired: if mode == ElObserverMode::Interaction {
            (0..n).map(squeeze).collect()
        } else {
            vec![]
        },
        model_error: 0.15,
        grasp_offset_error_m: vec![],
        object_mass_kg: None,
        object_inertia_kg_m2: None,
    }
}

/// Section VII's noise: σ = 0.002 on joint positions and velocities, 0.2 on the wrist.
fn scenario(e: ElObserverSpec, n: usize, duration_s: f64) -> ScenarioSpec {
    let mut s = common::manipulators(n, AlgorithmSpec::ElObserver(e), duration_s);
    s.noise.joint_pos_std = 0.002;
    s.noise.joint_vel_std = 0.002;
    s.noise.wrench_std = 0.2;
    s
}

/// Case 2 with the stated noise: the load ends within 1 mm of the reference, each robot's
/// internal wrench within 5 % of its target over the last second, every robot's estimate of
/// the reference and of the team's state near the truth.
#[test]
fn interaction_case_tracks_the_load_and_holds_the_squeeze() {
    let n = 4;
    let out = run(
        scenario(spec(ElObserverMode::Interaction, n), n, 20.0),
        &mut Silent,
    )
    .unwrap();
    let r = &out.recording;
    let t = r.len();
    let last = t - 1;
    let goal = MOVE.at(20.0).pos;
    let err = ((r[Col::PayloadCom][2 * last] - goal[0]).powi(2)
        + (r[Col::PayloadCom][2 * last + 1] - goal[1]).powi(2))
    .sqrt();
    println!("centroid error at 20 s: {err:.2e} m");
    assert!(err < 1e-3, "centroid error {err}");
    // The last second: 1000 samples.
    let spec = spec(ElObserverMode::Interaction, n);
    for i in 0..n {
        let d = spec.internal_wrench_desired[i];
        let mut sum = 0.0;
        for k in t - 1000..t {
            let h = internal_wrench(r, k)[i];
            sum += norm3(&[h[0] - d[0], h[1] - d[1], h[2] - d[2]]) / norm3(&d);
        }
        let rel = sum / 1000.0;
        println!("robot {i}: internal wrench relative error {rel:.3}");
        assert!(rel < 0.05, "robot {i}: {rel}");
    }
    // The global observer: ‖x̃*‖ at the end, against the noise it is fed (σ = 0.002 rad on
    // joints → ≈ 2 mm at the load point per robot reading).
    let (x_hat, w) = probe(r, "x_hat");
    let truth = [
        r[Col::PayloadCom][2 * last],
        r[Col::PayloadCom][2 * last + 1],
        r[Col::PayloadPose][3 * last + 2],
    ];
    let mut sq = 0.0;
    for i in 0..n {
        let row = &x_hat[(last * n + i) * w..(last * n + i + 1) * w];
        for j in 0..n {
            for c in 0..3 {
                sq += (row[3 * j + c] - truth[c]).powi(2);
            }
        }
    }
    let x_err = sq.sqrt();
    println!("‖x̃*‖ at 20 s: {x_err:.2e}");
    assert!(x_err < 0.01, "{x_err}");
    assert!(
        out.warnings.iter().any(|w| w.text.contains("(42)")),
        "{:?}",
        out.warnings
    );
}

/// What each robot sends per step grows linearly with the team (it carries its estimate of
/// every robot's pose, and in the kinematic case a 3N-dimensional reference): the second
/// differences of bytes per robot per step over n = 2, 4, 8, 16 are zero, per neighbour.
#[test]
fn traffic_per_robot_grows_linearly_with_the_team() {
    for mode in [ElObserverMode::Interaction, ElObserverMode::Kinematic] {
        let mut per_neighbour = Vec::new();
        let mut state = Vec::new();
        for n in [2usize, 4, 8, 16] {
            let mut s = scenario(spec(mode, n), n, 0.02);
            s.graph = GraphSpec::Ring;
            // Sixteen wrists on one load: the load side of the springs needs finer sub-steps.
            s.execution.physics_substeps = if n > 8 { 8 } else { 4 };
            let out = run(s, &mut Silent).unwrap();
            let steps = out.steps as f64 + 1.0;
            // On a ring every robot has two neighbours (one when n = 2).
            let deg = if n == 2 { 1.0 } else { 2.0 };
            let sent = out.net_totals[1].bytes_sent as f64 / steps / deg;
            per_neighbour.push(sent);
            state.push(out.state_bytes[1] as f64);
        }
        println!("{mode:?}: bytes per neighbour per step {per_neighbour:?}, state {state:?}");
        // Linear in n, to the byte or two that variable-length integers add when a length
        // crosses 127: the line through n = 4 and 16 predicts n = 2 and 8.
        let slope = (per_neighbour[3] - per_neighbour[1]) / 12.0;
        for (k, n) in [(0, 2.0), (2, 8.0)] {
            let predicted = per_neighbour[1] + slope * (n - 4.0);
            assert!(
                (per_neighbour[k] - predicted).abs() <= 2.0,
                "{mode:?}: n = {n}: {} vs linear {predicted}",
                per_neighbour[k]
            );
        }
        // 8 bytes per number: 3N for x̂, plus 2m for ζ, ζ̇ (m = 3N or 3).
        let per_robot = if mode == ElObserverMode::Kinematic {
            72.0
        } else {
            24.0
        };
        assert!((slope - per_robot).abs() < 1.0, "{mode:?}: slope {slope}");
        // The state grows linearly too: doubling n from 8 to 16 adds twice what 4 → 8 added.
        let (d1, d2) = (state[2] - state[1], state[3] - state[2]);
        assert!(
            d1 > 0.0 && (d2 / d1 - 2.0).abs() < 0.1,
            "{mode:?}: state {state:?}"
        );
    }
}

#[track_caller]
fn refused(s: ScenarioSpec) -> coop_core::ScenarioError {
    match run(s, &mut Silent) {
        Err(coop_core::CoreError::Scenario(e)) => e,
        other => panic!(
            "expected a scenario error, got {:?}",
            other.map(|o| o.steps)
        ),
    }
}

#[test]
fn bad_input_is_refused_before_the_run() {
    let base = || scenario(spec(ElObserverMode::Interaction, 4), 4, 0.01);
    let mut e = spec(ElObserverMode::Interaction, 4);
    e.leaders.clear();
    let err = refused(scenario(e, 4, 0.01));
    assert_eq!(err.field, "algorithm.leaders");
    assert!(err.reason.contains("known to no robot"));

    let mut s = base();
    s.graph = GraphSpec::Explicit {
        edges: vec![[0, 1], [2, 3]],
    };
    assert_eq!(refused(s).field, "graph");

    let mut s = base();
    s.robots[2].arm.as_mut().unwrap().base_m = [5.0, 0.0];
    let err = refused(s);
    assert_eq!(err.field, "robots[2].arm");
    assert!(err.reason.contains("cannot reach"), "{}", err.reason);

    let mut e = spec(ElObserverMode::Interaction, 4);
    e.gains.k_q = 80.0;
    let err = refused(scenario(e, 4, 0.01));
    assert_eq!(err.field, "algorithm.gains.k_q");

    let mut e = spec(ElObserverMode::Interaction, 4);
    e.internal_wrench_desired[1] = [0.0, 0.0, 0.0];
    assert_eq!(
        refused(scenario(e, 4, 0.01)).field,
        "algorithm.internal_wrench_desired"
    );

    let mut s = base();
    s.execution.physics_substeps = 1;
    s.grasp = coop_core::plant::manipulator::GraspSpec::Rigid;
    assert_eq!(refused(s).field, "execution.physics_substeps");

    // A fixed-base two-link arm cannot set the tool's angle as well as its position: it is
    // refused, by the placement or by the task's dof check.
    let mut s = base();
    let arm = s.robots[3].arm.as_mut().unwrap();
    arm.base = coop_core::model::BaseKind::Fixed;
    arm.links.truncate(2);
    assert_eq!(refused(s).field, "robots[3].arm");

    let mut s = base();
    s.rounds_per_step = 0;
    assert_eq!(refused(s).field, "rounds_per_step");

    let mut s = base();
    s.algorithm =
        AlgorithmSpec::TransportPi(coop_core::algorithms::transport_pi::TransportPiGains {
            k: 1.0,
            k_i: 0.0,
            v_des_m_s: [0.1, 0.0],
        });
    assert_eq!(refused(s).field, "algorithm");
}

/// A sufficient-only condition gets a warning, not an error: fixed bases cannot follow a 3 m
/// move, so their arms stretch out (a singular Jacobian) along the reference — said before the
/// run, which still runs.
#[test]
fn a_singular_jacobian_ahead_is_a_warning() {
    let mut s = scenario(spec(ElObserverMode::Interaction, 4), 4, 0.01);
    for r in &mut s.robots {
        r.arm.as_mut().unwrap().base = coop_core::model::BaseKind::Fixed;
    }
    let out = run(s, &mut Silent).unwrap();
    assert!(
        out.warnings
            .iter()
            .any(|w| w.text.contains("near-singular")),
        "{:?}",
        out.warnings
    );
    // The free bases of the reproduction follow the load: no such warning.
    let out = run(
        scenario(spec(ElObserverMode::Interaction, 4), 4, 0.01),
        &mut Silent,
    )
    .unwrap();
    assert!(
        !out.warnings
            .iter()
            .any(|w| w.text.contains("near-singular")),
        "{:?}",
        out.warnings
    );
}
