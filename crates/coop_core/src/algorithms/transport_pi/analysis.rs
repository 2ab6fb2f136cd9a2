//! The closed-loop analysis of Farivarnejad & Berman, Sections II–IV.
//!
//! Everything is computed for the whole rigid system (load + point-mass robots) about its
//! centre of mass CM_o, with r_i from CM_o to robot i and r_c from CM_o to the load's centre of
//! mass, as in eqs. (1)–(7). These are analysis tools for the user: no agent calls them.

use nalgebra::{Matrix3, Rotation2, Vector2};
use serde::{Deserialize, Serialize};

/// The geometry and gains the analysis needs. Positions are in the load's body frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BermanGeometry {
    pub load_mass_kg: f64,
    /// I_o, about the load's own centre of mass.
    pub load_inertia_kg_m2: f64,
    pub load_com_in_body: [f64; 2],
    pub robot_attach_in_body: Vec<[f64; 2]>,
    pub robot_mass_kg: Vec<f64>,
    pub k: f64,
    /// θ_o at which f_s and f_c are evaluated (ξ and the eigenvalues do not depend on it).
    pub theta_o_rad: f64,
    /// Control period, for the discrete-time decay rate.
    pub dt_s: f64,
}

/// Every quantity of the paper's analysis, plus the decay rates of V we derive from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BermanAnalysis {
    pub n: usize,
    /// m = m_o + Σ m_r, eq. (1).
    pub m_kg: f64,
    /// I = I_o + m_o‖r_c‖² + Σ m_r‖r_i‖², eq. (1).
    pub i_kg_m2: f64,
    /// CM_o in the body frame.
    pub cm_in_body: [f64; 2],
    /// r_c in the body frame and its norm.
    pub r_c: [f64; 2],
    pub r_c_norm: f64,
    /// c_t = kN, c_r = k Σ‖r_i‖², eq. (6).
    pub c_t: f64,
    pub c_r: f64,
    /// f_s, f_c of eq. (7) at θ_o.
    pub f_s: f64,
    pub f_c: f64,
    /// ξ = √(f_s² + f_c²) = ‖Σ r_i‖ (Proposition 3.2).
    pub xi: f64,
    /// ξ_cr = √(N Σ‖r_i‖²), eq. (18).
    pub xi_cr: f64,
    /// Radius of gyration r_g = √(I/m), eq. (28).
    pub r_g: f64,
    /// λ1, λ2, λ3 of Q by eq. (13).
    pub eig_q: [f64; 3],
    pub lambda_min_q: f64,
    /// ε = λ_min(Q) / λ_max(P), eq. (26).
    pub eps_eq26: f64,
    /// ε of eq. (29), with the k² under the square root that its derivation requires (the
    /// printed equation drops it; see docs/reproductions/farivarnejad-berman.md).
    pub eps_eq29: f64,
    /// Asymptotic decay rate of V (1/s): 2 ε29 in continuous time.
    pub decay_rate_v_continuous: f64,
    /// The same for the sampled loop (force held over dt, symplectic Euler):
    /// −2 ln(1 − ε29 dt) / dt.
    pub decay_rate_v_discrete: f64,
}

/// Eqs. (1), (6), (7), (12)–(13), (18), (26), (28), (29).
#[must_use]
pub fn analyze(g: &BermanGeometry) -> BermanAnalysis {
    let n = g.robot_attach_in_body.len();
    let m_r_total: f64 = g.robot_mass_kg.iter().sum();
    let m = g.load_mass_kg + m_r_total;
    let load_com = Vector2::from(g.load_com_in_body);
    let p: Vec<Vector2<f64>> = g
        .robot_attach_in_body
        .iter()
        .map(|a| Vector2::from(*a))
        .collect();
    let cm = (g.load_mass_kg * load_com
        + p.iter()
            .zip(&g.robot_mass_kg)
            .map(|(pi, mi)| *mi * pi)
            .sum::<Vector2<f64>>())
        / m;
    let r_c = load_com - cm;
    let r: Vec<Vector2<f64>> = p.iter().map(|pi| pi - cm).collect();
    let sum_r2: f64 = r.iter().map(Vector2::norm_squared).sum();
    let i_total = g.load_inertia_kg_m2
        + g.load_mass_kg * r_c.norm_squared()
        + r.iter()
            .zip(&g.robot_mass_kg)
            .map(|(ri, mi)| mi * ri.norm_squared())
            .sum::<f64>();
    let k = g.k;
    let c_t = k * n as f64;
    let c_r = k * sum_r2;
    // In the world frame at θ_o: f_s = Σ‖r_i‖ sin(θ_o + θ_i) = Σ r_i,y, f_c = Σ r_i,x.
    let sum_r_world = Rotation2::new(g.theta_o_rad) * r.iter().sum::<Vector2<f64>>();
    let (f_s, f_c) = (sum_r_world.y, sum_r_world.x);
    let xi = (f_s * f_s + f_c * f_c).sqrt();
    let root = (4.0 * k * k * xi * xi + (c_t - c_r).powi(2)).sqrt();
    let eig_q = [c_t, 0.5 * ((c_t + c_r) + root), 0.5 * ((c_t + c_r) - root)];
    let lambda_min_q = eig_q.iter().copied().fold(f64::INFINITY, f64::min);
    let eps_eq26 = lambda_min_q / m.max(i_total);
    let r_g = (i_total / m).sqrt();
    let rg2 = r_g * r_g;
    let eps_eq29 = ((rg2 * c_t + c_r)
        - (4.0 * rg2 * k * k * xi * xi + (rg2 * c_t - c_r).powi(2)).sqrt())
        / (2.0 * m * rg2);
    // λ3 of Q2 never exceeds c_t (Proposition 4.1 applied to Q2), so eq. (29) is the minimum.
    let eps_eq29 = eps_eq29.min(c_t / m);
    BermanAnalysis {
        n,
        m_kg: m,
        i_kg_m2: i_total,
        cm_in_body: [cm.x, cm.y],
        r_c: [r_c.x, r_c.y],
        r_c_norm: r_c.norm(),
        c_t,
        c_r,
        f_s,
        f_c,
        xi,
        xi_cr: (n as f64 * sum_r2).sqrt(),
        r_g,
        eig_q,
        lambda_min_q,
        eps_eq26,
        eps_eq29,
        decay_rate_v_continuous: 2.0 * eps_eq29,
        decay_rate_v_discrete: -2.0 * (1.0 - eps_eq29 * g.dt_s).ln() / g.dt_s,
    }
}

/// Q of eq. (12) at θ_o, for checking eq. (13) numerically.
#[must_use]
pub fn q_matrix(a: &BermanAnalysis, k: f64) -> Matrix3<f64> {
    Matrix3::new(
        a.c_t,
        0.0,
        k * a.f_s, //
        0.0,
        a.c_t,
        -k * a.f_c, //
        k * a.f_s,
        -k * a.f_c,
        a.c_r,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring(angles_deg: &[f64]) -> BermanGeometry {
        let r = 0.33f64.sqrt();
        BermanGeometry {
            load_mass_kg: 1.0,
            load_inertia_kg_m2: 0.33,
            load_com_in_body: [0.0, 0.0],
            robot_attach_in_body: angles_deg
                .iter()
                .map(|a| [r * a.to_radians().cos(), r * a.to_radians().sin()])
                .collect(),
            robot_mass_kg: vec![0.05; angles_deg.len()],
            k: 0.08,
            theta_o_rad: 0.3,
            dt_s: 0.01,
        }
    }

    #[test]
    fn equally_spaced_gives_the_papers_lambda_min() {
        let a = analyze(&ring(&[0.0, 60.0, 120.0, 180.0, 240.0, 300.0]));
        assert!(a.xi < 1e-12 && a.r_c_norm < 1e-12);
        // λ_min(Q) = min(c_t, c_r) = k N I_o / m_o = 0.08 · 6 · 0.33 = 0.1584.
        assert!((a.lambda_min_q - 0.1584).abs() < 1e-12);
    }

    #[test]
    fn eq13_matches_numerical_eigenvalues_and_xi_is_norm_of_sum() {
        let g = ring(&[0.0, 18.0, 36.0, 54.0, 72.0, 90.0]);
        let a = analyze(&g);
        let mut num: Vec<f64> = q_matrix(&a, g.k)
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .collect();
        num.sort_by(f64::total_cmp);
        let mut ours = a.eig_q.to_vec();
        ours.sort_by(f64::total_cmp);
        for (x, y) in num.iter().zip(&ours) {
            assert!((x - y).abs() < 1e-12);
        }
        // ξ does not depend on θ_o (Proposition 3.2), and ξ ≤ ξ_cr (Proposition 3.3).
        let b = analyze(&BermanGeometry {
            theta_o_rad: 2.0,
            ..g
        });
        assert!((a.xi - b.xi).abs() < 1e-12 && a.xi < a.xi_cr);
        // r_c = −(m_r/m) Σ r_{i,c}, eq. (32): ‖r_c‖ = ξ m_r / m_o for equal robot masses.
        assert!((a.r_c_norm - a.xi * 0.05 / 1.0).abs() < 1e-12);
    }

    #[test]
    fn eps29_is_the_slowest_rate_of_the_frozen_linear_loop() {
        // m ż2 = −A2 z2 with A2 = D Q D (up to signs), D = diag(1, 1, 1/r_g): the slowest mode
        // of P⁻¹Q is exactly ε29.
        let g = ring(&[10.0, 50.0, 130.0, 170.0, 250.0, 330.0]);
        let a = analyze(&g);
        let p_inv_sqrt = Matrix3::from_diagonal(&nalgebra::Vector3::new(
            1.0 / a.m_kg.sqrt(),
            1.0 / a.m_kg.sqrt(),
            1.0 / a.i_kg_m2.sqrt(),
        ));
        let s = p_inv_sqrt * q_matrix(&a, g.k) * p_inv_sqrt;
        let min = s
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        assert!((min - a.eps_eq29).abs() < 1e-12, "{min} vs {}", a.eps_eq29);
        assert!(a.eps_eq26 <= a.eps_eq29 + 1e-15);
    }
}
