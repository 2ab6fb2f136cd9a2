//! The franchi estimator and controller against the plant's truth: what the slides prove
//! (every estimate converges when the excitation conditions hold, and the estimated law then
//! tracks like the ideal one), what they do not promise (noise), and the decentralization claim.

mod common;

use coop_core::agent::Agent;
use coop_core::algorithms::franchi::{FranchiAgent, FranchiMode, FranchiShared, FranchiSpec};
use coop_core::record::Col;
use coop_core::record::Recording;
use coop_core::scenario::{AlgorithmSpec, GraphSpec, Plan, ScenarioSpec};
use coop_core::sim::{RunOutput, Silent, agent_context, run, run_agents, run_plan};

/// Worst-robot errors of every estimate at one sample, against the plant's truth.
#[derive(Debug, Clone, Copy)]
struct Errors {
    m_rel: f64,
    j_rel: f64,
    s_rel: f64,
    z_i_m: f64,
    z_c_m: f64,
}

fn est<'a>(rec: &'a Recording, name: &str) -> (&'a [f64], usize) {
    let e = rec.estimates.iter().find(|e| e.name == name).unwrap();
    (&e.data, e.width)
}

fn errors_at(out: &RunOutput, k: usize) -> Errors {
    let rec = &out.recording;
    let n = rec.n;
    let pos = |i: usize| {
        [
            rec[Col::RobotPos][(k * n + i) * 2],
            rec[Col::RobotPos][(k * n + i) * 2 + 1],
        ]
    };
    let g = (0..n).fold([0.0, 0.0], |a, i| {
        [a[0] + pos(i)[0] / n as f64, a[1] + pos(i)[1] / n as f64]
    });
    let com = &rec[Col::PayloadCom][2 * k..2 * k + 2];
    let s_true: f64 = (0..n)
        .map(|i| (pos(i)[0] - g[0]).powi(2) + (pos(i)[1] - g[1]).powi(2))
        .sum();
    // The worst robot; NaN (estimate missing) wins.
    let worst = |name: &str, f: &dyn Fn(usize, &[f64]) -> f64| {
        let (d, w) = est(rec, name);
        (0..n)
            .map(|i| f(i, &d[(k * n + i) * w..(k * n + i + 1) * w]))
            .fold(0.0f64, |a, b| {
                if a.is_nan() || b.is_nan() {
                    f64::NAN
                } else {
                    a.max(b)
                }
            })
    };
    let dist = |v: &[f64], x: f64, y: f64| ((v[0] - x).powi(2) + (v[1] - y).powi(2)).sqrt();
    Errors {
        m_rel: worst("m", &|_, v| (v[0] / out.total_mass_kg - 1.0).abs()),
        j_rel: worst("J", &|_, v| (v[0] / out.total_inertia_kg_m2 - 1.0).abs()),
        s_rel: worst("S", &|_, v| (v[0] / s_true - 1.0).abs()),
        z_i_m: worst("z_i", &|i, v| dist(v, pos(i)[0] - g[0], pos(i)[1] - g[1])),
        z_c_m: worst("z_c", &|_, v| dist(v, g[0] - com[0], g[1] - com[1])),
    }
}

fn with_mode(mut s: ScenarioSpec, mode: FranchiMode) -> ScenarioSpec {
    if let AlgorithmSpec::Franchi(f) = &mut s.algorithm {
        f.mode = mode;
    }
    s
}

fn sample_at(out: &RunOutput, t_s: f64) -> usize {
    out.recording
        .t_s
        .iter()
        .position(|t| *t >= t_s - 1e-9)
        .unwrap()
}

/// RMS of ‖v_C − v_C^d‖ and |ω − ω^d| over [t0, end].
fn tracking_rms(out: &RunOutput, spec: &FranchiSpec, t0_s: f64) -> (f64, f64) {
    let rec = &out.recording;
    let k0 = sample_at(out, t0_s);
    let (mut v2, mut w2, mut c) = (0.0, 0.0, 0.0);
    for k in k0..rec.len() {
        let tw = &rec[Col::PayloadTwist][3 * k..3 * k + 3];
        let vd = spec.control.v_des_m_s;
        v2 += (tw[0] - vd[0]).powi(2) + (tw[1] - vd[1]).powi(2);
        w2 += (tw[2] - spec.control.omega_des_rad_s).powi(2);
        c += 1.0;
    }
    ((v2 / c).sqrt(), (w2 / c).sqrt())
}

#[test]
fn noise_free_every_estimate_converges_and_tracking_matches_the_ideal_law() {
    let spec = FranchiSpec::default();
    let t_id = spec.phases.identification_s();
    for n in [6, 20] {
        let scenario = common::franchi(n, 0.0, 1);
        let est_run = run(
            with_mode(scenario.clone(), FranchiMode::Estimated),
            &mut Silent,
        )
        .unwrap();
        assert!(est_run.warnings.is_empty(), "{:?}", est_run.warnings);
        // At the end of identification (the estimates are then frozen).
        let e = errors_at(&est_run, sample_at(&est_run, t_id - 0.01));
        // The done-when of the issue: 0.1 % and 1 mm.
        assert!(
            e.m_rel < 1e-3 && e.j_rel < 1e-3 && e.s_rel < 1e-3,
            "n = {n}: {e:?}"
        );
        assert!(e.z_i_m < 1e-3 && e.z_c_m < 1e-3, "n = {n}: {e:?}");
        // Tracking, after its first 5 s: the estimated law converges like the ideal one.
        let ideal = run(with_mode(scenario, FranchiMode::Ideal), &mut Silent).unwrap();
        let (v_est, w_est) = tracking_rms(&est_run, &spec, t_id + 5.0);
        let (v_id, w_id) = tracking_rms(&ideal, &spec, t_id + 5.0);
        // Both start from rest-ish at a different state, so compare against the scale of the
        // task (0.2 m/s): both must be a few per cent of it and within 1 mm/s of each other.
        assert!(
            v_id < 0.01 && v_est < 0.01,
            "n = {n}: v rms {v_est} vs ideal {v_id}"
        );
        assert!((v_est - v_id).abs() < 1e-3, "n = {n}: {v_est} vs {v_id}");
        assert!(
            w_est < 0.01 && w_id < 0.01,
            "n = {n}: ω rms {w_est} vs ideal {w_id}"
        );
    }
}

#[test]
fn without_rotation_the_result_says_nothing_is_observable() {
    let mut s = common::franchi(6, 0.0, 1);
    s.initial.twist = [0.0; 3];
    s.duration_s = FranchiSpec::default().phases.spin_s + 2.0;
    let out = run(s, &mut Silent).unwrap();
    assert!(
        out.warnings
            .iter()
            .any(|w| w.text.starts_with("every robot: the load never turned")),
        "{:?}",
        out.warnings
    );
    // And no estimate is made up: ω̂, z_i and the rest stay NaN.
    let k = out.recording.len() - 1;
    assert!(errors_at(&out, k).z_i_m.is_nan());
}

#[test]
fn a_mirrored_spin_is_reported() {
    let mut s = common::franchi(6, 0.0, 1);
    s.initial.twist = [0.0, 0.0, -0.05];
    s.duration_s = 1.0;
    let out = run(s, &mut Silent).unwrap();
    assert!(
        out.warnings.iter().any(|w| w.text.contains("mirrored")),
        "{:?}",
        out.warnings
    );
}

/// Bytes a robot sends per step and the size of its state, for a team of `n` on a ring
/// (degree 2 whatever n), after a few steps.
fn footprint(n: usize) -> (Vec<u64>, Vec<usize>) {
    let mut s = common::franchi(n, 0.0, 1);
    s.graph = GraphSpec::Ring;
    s.duration_s = 0.2;
    s.record.channels = vec![coop_core::scenario::Channel::Network];
    let out = run(s, &mut Silent).unwrap();
    let steps = out.steps + 1;
    let bytes = out
        .net_totals
        .iter()
        .map(|c| c.bytes_sent / steps)
        .collect();
    (bytes, out.state_bytes)
}

#[test]
fn bytes_and_state_per_robot_do_not_grow_with_the_team() {
    let (b6, s6) = footprint(6);
    assert!(b6.iter().all(|b| *b == b6[0]) && s6.iter().all(|s| *s == s6[0]));
    assert!(b6[0] > 0);
    for n in [60, 600, 6000] {
        let (b, s) = footprint(n);
        assert!(
            b.iter().all(|x| *x == b6[0]),
            "n = {n}: bytes/step {:?}",
            &b[..3]
        );
        assert!(
            s.iter().all(|x| *x == s6[0]),
            "n = {n}: state {:?}",
            &s[..3]
        );
    }
}

#[test]
fn agents_are_built_from_their_own_config_only() {
    // The runtime's agents are exactly what one builds from (id, neighbours, dt) and the
    // algorithm section: the same run, bit for bit. The constructor takes nothing else, and
    // the estimated agent never asks for the truth.
    const { assert!(!<FranchiAgent as Agent>::ORACLE) };
    let mut s = common::franchi(6, 0.01, 3);
    s.duration_s = 3.0;
    let plan = Plan::build(s).unwrap();
    let AlgorithmSpec::Franchi(spec) = plan.spec.algorithm else {
        unreachable!()
    };
    // What every robot's copy of the section has in common is built once for the team.
    let c = &plan.spec.channel;
    let shared = FranchiShared::new(
        &spec,
        plan.spec.dt_s,
        c.latency_rounds,
        plan.spec.rounds_per_step,
        c.drop_prob,
    );
    let agents: Vec<FranchiAgent> = (0..plan.n() as u32)
        .map(|i| FranchiAgent::new(&agent_context(&plan, i), &shared))
        .collect();
    let by_hand = run_agents(&plan, agents, &mut Silent).unwrap();
    let by_runtime = run_plan(&plan, &mut Silent).unwrap();
    // Bit for bit (NaN ≠ NaN, so compare bit patterns).
    let bits = |r: &Recording| -> Vec<u64> {
        let mut v: Vec<u64> = r[Col::PayloadPose].iter().map(|x| x.to_bits()).collect();
        v.extend(r[Col::RobotForce].iter().map(|x| x.to_bits()));
        for e in &r.estimates {
            v.extend(e.data.iter().map(|x| x.to_bits()));
        }
        v
    };
    assert!(bits(&by_hand.recording) == bits(&by_runtime.recording));
}

#[test]
fn drops_and_latency_degrade_but_do_not_break_the_estimates() {
    let t_id = FranchiSpec::default().phases.identification_s();
    // Nothing tuned: delay_steps and silence_steps are derived from the channel.
    let run_with = |drop_prob: f64, latency: u32| {
        let mut s = common::franchi(6, 0.0, 1);
        s.channel.drop_prob = drop_prob;
        s.channel.latency_rounds = latency;
        let out = run(s, &mut Silent).unwrap();
        assert!(out.warnings.is_empty(), "{:?}", out.warnings);
        errors_at(&out, sample_at(&out, t_id - 0.01))
    };
    // Latency alone costs nothing: push-sum and the paired samples are exact under delay.
    let e = run_with(0.0, 2);
    assert!(e.m_rel < 1e-3 && e.j_rel < 1e-3 && e.s_rel < 1e-3, "{e:?}");
    assert!(e.z_i_m < 1e-3 && e.z_c_m < 1e-3, "{e:?}");
    // 10 % drops: the averages (push-sum) lose nothing; the centroid iteration turns
    // asymmetric when one direction of an exchange is lost, but ẑ_i subtracts the team's mean
    // of x_i (a push-sum average too), so its drift (4.6 cm before) does not reach the
    // estimates. Measured: m 6e-5, J 3e-5, z_i < 1 mm, z_C 0.7 mm.
    let e = run_with(0.1, 2);
    println!("10 % drops, latency 2: {e:?}");
    assert!(e.m_rel < 0.01 && e.j_rel < 0.01 && e.s_rel < 0.01, "{e:?}");
    assert!(e.z_c_m < 0.005 && e.z_i_m < 0.005, "{e:?}");
}
