//! transport_pi against the properties Farivarnejad & Berman prove.

mod common;

use coop_core::algorithms::transport_pi::{BermanGeometry, analyze};
use coop_core::record::Col;
use coop_core::sim::{Silent, run};

fn geometry(s: &coop_core::ScenarioSpec) -> BermanGeometry {
    BermanGeometry {
        load_mass_kg: s.payload.mass_kg.unwrap(),
        load_inertia_kg_m2: s.payload.inertia_kg_m2.unwrap(),
        load_com_in_body: s.payload.com_offset_m,
        robot_attach_in_body: s.robots.iter().map(|r| r.attach_m).collect(),
        robot_mass_kg: s.robots.iter().map(|r| r.mass_kg).collect(),
        k: 0.08,
        theta_o_rad: 0.0,
        dt_s: s.dt_s,
    }
}

/// V = ½ m (s_x² + s_y²) + ½ I ω², eq. (9), from the recording.
fn lyapunov(out: &coop_core::RunOutput, m: f64, i: f64) -> Vec<f64> {
    let tw = &out.recording[Col::PayloadTwist];
    tw.chunks(3)
        .map(|w| 0.5 * m * ((w[0] - 0.1).powi(2) + w[1].powi(2)) + 0.5 * i * w[2].powi(2))
        .collect()
}

/// Least-squares slope of ln V over the samples where V/V0 lies in [lo, hi].
fn decay_rate(t: &[f64], v: &[f64], lo: f64, hi: f64) -> f64 {
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(v)
        .filter(|(_, x)| **x <= hi * v[0] && **x >= lo * v[0])
        .map(|(t, x)| (*t, x.ln()))
        .collect();
    assert!(pts.len() > 100, "too few samples in the fit window");
    let n = pts.len() as f64;
    let (st, sy) = pts.iter().fold((0.0, 0.0), |(a, b), (t, y)| (a + t, b + y));
    let (mt, my) = (st / n, sy / n);
    let (num, den) = pts.iter().fold((0.0, 0.0), |(a, b), (t, y)| {
        (a + (t - mt) * (y - my), b + (t - mt).powi(2))
    });
    -num / den
}

#[test]
fn physics_engine_has_the_papers_mass_and_inertia() {
    let s = common::berman(&[0.0, 60.0, 120.0, 180.0, 240.0, 300.0], 0.08, 0.0, 0.02);
    let a = analyze(&geometry(&s));
    let out = run(s, &mut Silent).unwrap();
    assert!((out.total_mass_kg - a.m_kg).abs() < 1e-12);
    assert!(
        (out.total_inertia_kg_m2 - a.i_kg_m2).abs() < 1e-12,
        "{} vs {}",
        out.total_inertia_kg_m2,
        a.i_kg_m2
    );
}

/// Theorem 3.1 with the rate we derive: V decays like exp(−2 ε29 t) once the loop is near M
/// (discrete-time correction −2 ln(1 − ε29 dt)/dt). 1 % as the issue asks.
#[test]
fn lyapunov_decays_at_the_derived_rate() {
    for angles in [
        vec![0.0, 60.0, 120.0, 180.0, 240.0, 300.0],
        vec![90.0, 108.0, 126.0, 144.0, 162.0, 180.0],
    ] {
        let s = common::berman(&angles, 0.08, 0.0, 200.0);
        let a = analyze(&geometry(&s));
        let out = run(s, &mut Silent).unwrap();
        let v = lyapunov(&out, a.m_kg, a.i_kg_m2);
        // V must never increase (V̇ = −z1ᵀ Q z1 ≤ 0), up to rounding.
        for w in v.windows(2) {
            assert!(
                w[1] <= w[0] * (1.0 + 1e-9) + 1e-30,
                "V rose from {} to {}",
                w[0],
                w[1]
            );
        }
        let rate = decay_rate(&out.recording.t_s, &v, 1e-16, 1e-4);
        let rel = (rate - a.decay_rate_v_discrete).abs() / a.decay_rate_v_discrete;
        assert!(
            rel < 0.01,
            "angles {angles:?}: measured {rate}, theory {}",
            a.decay_rate_v_discrete
        );
    }
}

/// Theorem 5.1: with the integral term the drift from the desired path goes to zero.
#[test]
fn pi_removes_the_drift() {
    let s = common::berman(
        &[90.0, 108.0, 126.0, 144.0, 162.0, 180.0],
        0.1,
        0.005,
        200.0,
    );
    let out = run(s, &mut Silent).unwrap();
    let com = &out.recording[Col::PayloadCom];
    let y0 = com[1];
    let drift: Vec<f64> = com.chunks(2).map(|c| (c[1] - y0).abs()).collect();
    let max = drift.iter().copied().fold(0.0, f64::max);
    let last = *drift.last().unwrap();
    assert!(max > 0.05, "the clustered team should drift first ({max})");
    assert!(last < 1e-3, "final drift {last}");
}
