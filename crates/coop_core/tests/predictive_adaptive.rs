//! `predictive_adaptive` against what the predictive-adaptive paper proves and what the issue
//! asks: on the issue's task (four mobile manipulators carry a 3 kg load 3 m, with joint and
//! wrist noise and 15 % model errors) the load ends within 1 mm of the reference, each robot's
//! internal wrench within 5 % of its target over the last second, and the parameter estimates
//! stay bounded (Theorem 1); with exact models and no noise the prediction errors vanish and
//! the load follows a turning reference (Theorem 2's oracle); the coordinator's traffic grows
//! linearly with the team while a leaf's does not; bad input is refused before the run.

mod common;

use common::{internal_wrench, norm3, probe};
use coop_core::record::Col;

use coop_core::algorithms::el_observer::MoveSpec;
use coop_core::algorithms::predictive_adaptive::*;
use coop_core::record::Recording;
use coop_core::scenario::{AlgorithmSpec, GraphSpec, ScenarioSpec};
use coop_core::sim::{Silent, run};

const MOVE: MoveSpec = MoveSpec {
    from: [0.0, 0.0, 0.0],
    to: [3.0, 0.0, 0.0],
    t0_s: 1.0,
    duration_s: 15.0,
};

fn spec(n: usize) -> PredictiveAdaptiveSpec {
    let squeeze = |i: usize| {
        if i == 0 {
            [2.5 * (n as f64 - 1.0), 0.0, 0.0]
        } else {
            [-2.5, 0.0, 0.0]
        }
    };
    PredictiveAdaptiveSpec {
        coordinator: 0,
        reference: MOVE,
        gains: PredictiveAdaptiveGains::default(),
        prior: LeastSquaresPrior::default(),
        internal_wrench_desired: (0..n).map(squeeze).collect(),
        model_error: 0.15,
        object_mass_kg: None,
        object_inertia_kg_m2: None,
        adapt: true,
    }
}

/// The issue's noise (σ = 0.002 on joint positions and velocities, 0.2 on the wrist), the star
/// around robot 0, and three rounds per step: uplinks arrive in round 1, answers in round 2,
/// so every robot acts on same-step data.
fn scenario(p: PredictiveAdaptiveSpec, n: usize, duration_s: f64) -> ScenarioSpec {
    let mut s = common::manipulators(n, AlgorithmSpec::PredictiveAdaptive(p), duration_s);
    s.graph = GraphSpec::Star { center: 0 };
    s.rounds_per_step = 3;
    s.noise.joint_pos_std = 0.002;
    s.noise.joint_vel_std = 0.002;
    s.noise.wrench_std = 0.2;
    s
}

/// Robot i's row of a probe at sample k.
fn row<'a>(r: &'a Recording, name: &str, k: usize, i: usize) -> &'a [f64] {
    let (d, w) = probe(r, name);
    &d[(k * r.n + i) * w..(k * r.n + i + 1) * w]
}

/// Distance of the load's origin from the reference at sample k.
fn tracking_error(r: &Recording, m: &MoveSpec, k: usize) -> f64 {
    let g = m.at(r.t_s[k]).pos;
    (r[Col::PayloadPose][3 * k] - g[0]).hypot(r[Col::PayloadPose][3 * k + 1] - g[1])
}

/// The issue's task with the stated noise: final tracking error under 1 mm, each robot's
/// internal wrench within 5 % of its target over the last second, and every estimate finite
/// and within a factor 10 of the truth over the whole run (Theorem 1: P̂ bounded), with Γ
/// shrinking monotonically (information only accumulates).
#[test]
fn tracks_the_load_holds_the_squeeze_and_keeps_estimates_bounded() {
    let n = 4;
    let s = scenario(spec(n), n, 20.0);
    let truth: Vec<Vec<f64>> = s
        .robots
        .iter()
        .map(|r| r.arm.as_ref().unwrap().model().params().as_slice().to_vec())
        .collect();
    let out = run(s, &mut Silent).unwrap();
    assert!(out.warnings.is_empty(), "{:#?}", out.warnings);
    let r = &out.recording;
    let t = r.len();
    let last = t - 1;
    let err = tracking_error(r, &MOVE, last);
    let peak = (0..t)
        .map(|k| tracking_error(r, &MOVE, k))
        .fold(0.0, f64::max);
    let e_coord = norm3(&row(r, "e", last, 0)[..2]);
    println!(
        "tracking error at 20 s: {err:.2e} m (peak {peak:.2e} m; the coordinator sees {e_coord:.2e} m)"
    );
    assert!(err < 1e-3, "tracking error {err}");
    let spec = spec(n);
    for i in 0..n {
        let d = spec.internal_wrench_desired[i];
        let mut sum = 0.0;
        let mut est = 0.0;
        for k in t - 1000..t {
            let h = internal_wrench(r, k)[i];
            sum += norm3(&[h[0] - d[0], h[1] - d[1], h[2] - d[2]]) / norm3(&d);
            let f = &row(r, "f_int", k, 0)[3 * i..3 * i + 3];
            est += norm3(&[f[0] - h[0], f[1] - h[1], f[2] - h[2]]) / 1000.0;
        }
        let rel = sum / 1000.0;
        println!(
            "robot {i}: internal wrench relative error {rel:.4} (coordinator's split off the truth by {est:.3} on average)"
        );
        assert!(rel < 0.05, "robot {i}: {rel}");
    }
    // Theorem 1: bounded estimates. Per robot, the largest |π̂_j / π_j| and |π̂_j − π_j| / |π_j|
    // over the run (every π_j of these arms is non-zero).
    for (i, pi) in truth.iter().enumerate() {
        let (mut worst_ratio, mut final_rel): (f64, f64) = (0.0, 0.0);
        let mut trace_prev = f64::INFINITY;
        for k in 0..t {
            let p = &row(r, "pi_hat", k, i)[..pi.len()];
            for (e, v) in p.iter().zip(pi) {
                assert!(e.is_finite(), "robot {i}: π̂ not finite at sample {k}");
                worst_ratio = worst_ratio.max((e / v).abs()).max((v / e).abs());
            }
            let tr = row(r, "gamma_trace", k, i)[0];
            assert!(
                tr <= trace_prev * (1.0 + 1e-9),
                "robot {i}: tr Γ grew at {k}"
            );
            trace_prev = tr;
        }
        for (e, v) in row(r, "pi_hat", last, i).iter().zip(pi) {
            final_rel = final_rel.max(((e - v) / v).abs());
        }
        // What the move excites and the LS can identify: the arm's total mass m_b + Σ m_j (π
        // layout: m_j at 0, 3, 6, m_b at 9), which the base's acceleration carries.
        let total = |p: &[f64]| p[0] + p[3] + p[6] + p[9];
        let (m0, m1) = (
            total(row(r, "pi_hat", 0, i)),
            total(row(r, "pi_hat", last, i)),
        );
        println!(
            "robot {i}: π̂ within a factor {worst_ratio:.3} of π over the run, final max rel. error {final_rel:.3}; \
             total mass {m0:.2} → {m1:.2} kg (truth {:.2})",
            total(pi)
        );
        assert!(worst_ratio < 10.0, "robot {i}: {worst_ratio}");
        assert!(
            (m1 - total(pi)).abs() < 0.2 * (m0 - total(pi)).abs(),
            "robot {i}: {m0} → {m1}"
        );
        assert_eq!(row(r, "rejected", last, i)[0], 0.0);
    }
    let (m, i_o) = (3.0, 0.1);
    for k in 0..t {
        let p2 = row(r, "p2_hat", k, 0);
        assert!(p2.iter().all(|v| v.is_finite()));
        assert!(p2[0] / m < 10.0 && m / p2[0] < 10.0, "m̂ = {}", p2[0]);
        assert!(p2[3] / i_o < 10.0 && i_o / p2[3] < 10.0, "Î_O = {}", p2[3]);
        // The centre of mass (truth: at O) estimated inside the grasp circle (0.2 m).
        assert!(p2[1].hypot(p2[2]) / p2[0] < 0.2, "ĥ = {:?}", &p2[1..3]);
    }
    let p2 = row(r, "p2_hat", last, 0);
    println!("P̂_2 at 20 s: {p2:?} (truth [3, 0, 0, 0.1], start [2.55, 0, 0, 0.085])");
    let width = probe(r, "pi_hat").1;
    assert!(row(r, "e", last, 1).iter().all(|v| v.is_nan()) && width == 15);
}

/// Theorem 2's oracle (the equations page, §7 (i)): exact models and no noise make e_p ≈ 0,
/// so e follows the PD's homogeneous solution — zero — while the load turns by 1 rad and
/// translates 0.36 m in 3 s. The turn is what the corrected (15) is for: without Ṫᵀż in ā_i
/// (the grasp points' centripetal acceleration, which the paper drops) the peak error is
/// 2.4e-4 m (measured); with it the peak is the initial squeeze's 5e-5 m transient.
#[test]
fn exact_models_without_noise_track_a_turning_load() {
    let n = 4;
    let turn = MoveSpec {
        from: [0.0, 0.0, 0.0],
        to: [0.3, 0.2, 1.0],
        t0_s: 0.5,
        duration_s: 3.0,
    };
    let mut p = spec(n);
    p.model_error = 0.0;
    p.reference = turn;
    let mut s = scenario(p, n, 4.5);
    s.noise = Default::default();
    let truth: Vec<Vec<f64>> = s
        .robots
        .iter()
        .map(|r| r.arm.as_ref().unwrap().model().params().as_slice().to_vec())
        .collect();
    let out = run(s, &mut Silent).unwrap();
    let r = &out.recording;
    let t = r.len();
    let peak = (0..t)
        .map(|k| tracking_error(r, &turn, k))
        .fold(0.0, f64::max);
    let (mut ep1, mut ep2): (f64, f64) = (0.0, 0.0);
    for k in 0..t {
        ep2 = ep2.max(row(r, "e_p2", k, 0)[0]);
        for i in 0..n {
            ep1 = ep1.max(row(r, "e_p1", k, i)[0]);
        }
    }
    let phi_err = (r[Col::PayloadPose][3 * (t - 1) + 2] - 1.0).abs();
    println!(
        "peak tracking error {peak:.2e} m, final angle error {phi_err:.2e} rad, max ‖e_p1‖ {ep1:.2e}, max ‖e_p2‖ {ep2:.2e}"
    );
    assert!(peak < 1e-4, "{peak}");
    assert!(phi_err < 1e-5, "{phi_err}");
    // e_p against forces of several N: the plant's integration error (measured 6e-3 N·m) and
    // the wrists' loading at t = 0 (the load identity sees the tools, not the load: 2e-2 N).
    assert!(ep1 < 0.02 && ep2 < 0.05, "{ep1} {ep2}");
    // Nothing to learn: π̂ and P̂_2 stay at the truth.
    for (i, pi) in truth.iter().enumerate() {
        for (e, v) in row(r, "pi_hat", t - 1, i).iter().zip(pi) {
            assert!(((e - v) / v).abs() < 1e-2, "robot {i}: {e} vs {v}");
        }
    }
    let p2 = row(r, "p2_hat", t - 1, 0);
    assert!(
        (p2[0] - 3.0).abs() < 3e-2 && (p2[3] - 0.1).abs() < 1e-3,
        "{p2:?}"
    );
}

/// Centralized traffic, measured: a leaf sends one 221-byte uplink and receives one 76-byte
/// downlink per step whatever N; the coordinator receives N − 1 uplinks and sends N − 1
/// downlinks, 297 (N − 1) bytes per step; its state grows with N, a leaf's does not.
#[test]
fn coordinator_traffic_grows_linearly_while_a_leafs_does_not() {
    let mut coord = Vec::new();
    for n in [2usize, 4, 8, 16] {
        let mut s = scenario(spec(n), n, 0.02);
        // Sixteen wrists on one load: the load side of the springs needs finer sub-steps.
        s.execution.physics_substeps = if n > 8 { 8 } else { 4 };
        let out = run(s, &mut Silent).unwrap();
        let steps = out.steps as f64 + 1.0;
        let per_step = |i: usize| {
            let c = out.net_totals[i];
            (c.bytes_sent as f64 / steps, c.bytes_received as f64 / steps)
        };
        let (c_sent, c_recv) = per_step(0);
        let (l_sent, l_recv) = per_step(n - 1);
        println!(
            "n = {n:2}: coordinator {c_sent} B sent + {c_recv} B received per step, a leaf {l_sent} + {l_recv}; \
             state {} B vs {} B",
            out.state_bytes[0],
            out.state_bytes[n - 1]
        );
        assert_eq!((l_sent, l_recv), (221.0, 76.0));
        assert_eq!(
            (c_sent, c_recv),
            (76.0 * (n - 1) as f64, 221.0 * (n - 1) as f64)
        );
        coord.push((c_sent + c_recv, out.state_bytes[0], out.state_bytes[n - 1]));
    }
    // Exactly linear: the line through n = 2 and 16 predicts 4 and 8.
    let slope = (coord[3].0 - coord[0].0) / 14.0;
    assert_eq!(slope, 297.0);
    for (k, n) in [(1, 4.0), (2, 8.0)] {
        assert_eq!(coord[k].0, coord[0].0 + slope * (n - 2.0));
    }
    assert!(coord.windows(2).all(|w| w[1].1 > w[0].1), "{coord:?}");
    assert!(coord.iter().all(|c| c.2 == coord[0].2), "{coord:?}");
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
fn bad_input_is_refused_and_weak_conditions_are_warned() {
    let base = || scenario(spec(4), 4, 0.01);
    // The section as a user writes it: `kind = "predictive_adaptive"`, defaults filled in.
    let json = serde_json::to_string(&base()).unwrap();
    assert!(json.contains(r#""kind":"predictive_adaptive""#));
    // (Only the algorithm compared: serde_json's default float parsing may move a last bit.)
    let back = coop_core::scenario::from_json_str(&json).unwrap();
    assert_eq!(back.algorithm, base().algorithm);
    let minimal = r#"{"kind": "predictive_adaptive",
        "reference": {"from": [0, 0, 0], "to": [1, 0, 0], "duration_s": 5}}"#;
    let a: AlgorithmSpec = serde_json::from_str(minimal).unwrap();
    let AlgorithmSpec::PredictiveAdaptive(p) = a else {
        panic!("{a:?}")
    };
    assert_eq!((p.coordinator, p.model_error, p.adapt), (0, 0.15, true));
    assert_eq!(p.gains, PredictiveAdaptiveGains::default());
    let mut s = base();
    s.graph = GraphSpec::Ring;
    let e = refused(s);
    assert_eq!(e.field, "graph");
    assert!(e.reason.contains("star"), "{}", e.reason);
    let mut s = base();
    s.graph = GraphSpec::Star { center: 2 };
    assert_eq!(refused(s).field, "graph");

    let mut p = spec(4);
    p.coordinator = 4;
    assert_eq!(refused(scenario(p, 4, 0.01)).field, "algorithm.coordinator");

    let mut p = spec(4);
    p.internal_wrench_desired[1] = [0.0; 3];
    let e = refused(scenario(p, 4, 0.01));
    assert_eq!(e.field, "algorithm.internal_wrench_desired");
    assert!(e.reason.contains("sum to zero"), "{}", e.reason);

    let mut p = spec(4);
    p.gains.k_p = 0.0;
    assert_eq!(refused(scenario(p, 4, 0.01)).field, "algorithm.gains.k_p");
    let mut p = spec(4);
    p.prior.robot_weight = -1.0;
    assert_eq!(
        refused(scenario(p, 4, 0.01)).field,
        "algorithm.prior.robot_weight"
    );

    let mut s = base();
    s.rounds_per_step = 0;
    assert_eq!(refused(s).field, "rounds_per_step");

    let mut s = base();
    s.robots[2].arm.as_mut().unwrap().base_m = [5.0, 0.0];
    assert_eq!(refused(s).field, "robots[2].arm");

    // Sufficient conditions only: the run goes ahead and says what is not met.
    let mut p = spec(4);
    p.gains.k_i = 1500.0;
    let mut s = scenario(p, 4, 0.01);
    s.rounds_per_step = 1;
    let out = run(s, &mut Silent).unwrap();
    let has = |needle: &str| out.warnings.iter().any(|w| w.text.contains(needle));
    assert!(has("k_i·dt = 1.500"), "{:#?}", out.warnings);
    assert!(has("2 step(s) after their reading"), "{:#?}", out.warnings);
}

/// A move short enough for a test and as fast as the reproduction's: 0.5 m in 2 s from 0.5 s
/// (the septic law's peak 35/16 · 0.25 = 0.55 m/s at 1.5 s, when the arm crashes below).
const QUICK: MoveSpec = MoveSpec {
    from: [0.0, 0.0, 0.0],
    to: [0.5, 0.0, 0.0],
    t0_s: 0.5,
    duration_s: 2.0,
};
const CRASH_S: f64 = 1.5;

/// The quick move with `robot`'s crash at [`CRASH_S`], to 3 s: 1500 steps after the crash,
/// so the one-byte step tags wrap five times.
fn crash_run(robot: u32) -> coop_core::sim::RunOutput {
    let mut p = spec(4);
    p.reference = QUICK;
    let mut s = scenario(p, 4, 3.0);
    s.channel.crashes = vec![coop_core::net::Crash {
        robot,
        t_s: CRASH_S,
    }];
    run(s, &mut Silent).unwrap()
}

fn speed(r: &Recording, k: usize) -> f64 {
    r[Col::PayloadTwist][3 * k].hypot(r[Col::PayloadTwist][3 * k + 1])
}

/// What every run with a crash must show: the survivors report `team_stopped` with `why`; from
/// a few steps after the crash (the silence bound, 4 steps here, and the Stop's round trip)
/// every survivor brakes at every sample (the `braking` probe: 2, stopped) — no answer is
/// applied again, however often the tags wrap; the load goes on less than 5 cm past where it
/// was at the crash (its speed 0.55 m/s over k_v = 20 s⁻¹ is 2.8 cm, plus the steps before
/// the brake) and is at rest (under 1 cm/s) from 0.5 s after the crash to the end.
#[track_caller]
fn assert_stops(out: &coop_core::sim::RunOutput, crashed: usize, why: &str) {
    let stopped: Vec<_> = out
        .warnings
        .iter()
        .filter(|w| w.code == "team_stopped")
        .collect();
    assert!(
        stopped.iter().any(|w| w.text.contains(why)),
        "{:#?}",
        out.warnings
    );
    assert!(
        stopped
            .iter()
            .all(|w| w.text.contains("braked its tool to rest")),
        "{stopped:#?}"
    );
    let r = &out.recording;
    let (braking, width) = probe(r, "braking");
    assert_eq!(width, 1);
    let k_crash = r.t_s.iter().position(|&t| t >= CRASH_S).unwrap();
    let k_stop = k_crash + 10;
    for k in k_stop..r.len() {
        for i in (0..4).filter(|&i| i != crashed) {
            let b = braking[k * r.n + i];
            assert_eq!(b, 2.0, "robot {i} at t = {} s: braking = {b}", r.t_s[k]);
            assert!(row(r, "delay_steps", k, i)[0].is_nan());
            assert_eq!(row(r, "mu", k, i), [0.0; 3]);
        }
        assert!(braking[k * r.n + crashed].is_nan());
    }
    let x = |k: usize| r[Col::PayloadPose][3 * k];
    let on = (k_crash..r.len()).map(x).fold(f64::MIN, f64::max) - x(k_crash);
    let v_crash = speed(r, k_crash);
    let k_rest = r.t_s.iter().position(|&t| t >= CRASH_S + 0.5).unwrap();
    let v_late = (k_rest..r.len()).map(|k| speed(r, k)).fold(0.0, f64::max);
    println!(
        "robot {crashed} crashed at {CRASH_S} s (load at {:.3} m, {v_crash:.3} m/s): it went on \
         {on:.4} m; from 0.5 s after the crash its speed stays under {v_late:.2e} m/s",
        x(k_crash)
    );
    assert!(v_crash > 0.5, "{v_crash}");
    assert!(on < 0.05, "the load went on {on} m after the crash");
    assert!(v_late < 0.01, "{v_late} m/s");
}

/// A crashed coordinator leaves the others without answers: each leaf applies its last one
/// for at most the silence bound, then takes the coordinator to have crashed, brakes its tool
/// to rest from its own joint velocities and holds it there, and says so. (Zero acceleration,
/// the law before, is not a brake: computed torque for ā = 0 keeps each tool's velocity, and
/// the load coasted on 2.94 m in the reproduction's study.)
#[test]
fn the_leaves_brake_to_rest_when_the_coordinator_crashes() {
    let out = crash_run(0);
    assert_stops(&out, 0, "the coordinator fell silent for more than 4 steps");
}

/// A crashed leaf is noticed by the coordinator (silent for more than the channel's bound),
/// its frozen uplink is dropped, and the team stops; no answer computed from the dead arm's
/// last reading is ever applied — before, the coordinator kept that uplink and tagged every
/// answer with its step mod 256, and for 11 steps in every 256 an old answer read as fresh.
/// The run wraps the tag five times after the crash.
#[test]
fn a_crashed_leaf_stops_the_team_and_no_stale_answer_is_applied_across_the_tags_wrap() {
    let out = crash_run(2);
    assert_stops(&out, 2, "robot 2 fell silent for more than 4 steps");
    assert!(
        out.warnings.iter().any(
            |w| w.code == "team_stopped" && w.text.contains("the coordinator stopped the team")
        ),
        "{:#?}",
        out.warnings
    );
}
