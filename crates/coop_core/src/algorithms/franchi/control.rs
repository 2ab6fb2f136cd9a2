//! The partially decentralized control law of the slides, and the excitation laws of the
//! identification phases, as pure functions of what a robot knows.

use super::spec::FranchiControl;
use crate::geom::perp;
use nalgebra::Vector2;

/// What the control law needs (slides: "Which quantities have to be known"): the constants m,
/// J, n, Σ‖z_i‖², and the time-varying v_C, ω, z_i, z_C. True values for `ideal`, estimates for
/// `estimated`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knowledge {
    pub mass_kg: f64,
    pub inertia_kg_m2: f64,
    pub n: f64,
    pub sum_z2_m2: f64,
    pub v_com_in_world: Vector2<f64>,
    pub omega_rad_s: f64,
    pub z_i_in_world: Vector2<f64>,
    pub z_c_in_world: Vector2<f64>,
}

/// u_C = v̇_C^d + k_v (v_C^d − v_C), u_ω = ω̇^d + k_ω (ω^d − ω), for a constant reference.
#[must_use]
pub fn references(c: &FranchiControl, k: &Knowledge) -> (Vector2<f64>, f64) {
    let u_c = c.k_v * (Vector2::from(c.v_des_m_s) - k.v_com_in_world);
    let u_w = c.k_w * (c.omega_des_rad_s - k.omega_rad_s);
    (u_c, u_w)
}

/// The slides' law with the errata's denominator Σ‖z_i‖²:
///
///   f_i = (m/n) u_C + (J u_ω − m z_C^⊥ᵀ u_C) / Σ‖z_k‖² · z_i^⊥.
///
/// Plugged into the load dynamics it gives v̇_C = u_C and ω̇ = u_ω exactly (Σ z_k^⊥ = 0), hence
/// exponential tracking with rates k_v and k_ω.
#[must_use]
pub fn tracking_force(c: &FranchiControl, k: &Knowledge) -> Vector2<f64> {
    let (u_c, u_w) = references(c, k);
    let torque = k.inertia_kg_m2 * u_w - k.mass_kg * perp(&k.z_c_in_world).dot(&u_c);
    k.mass_kg / k.n * u_c + torque / k.sum_z2_m2 * perp(&k.z_i_in_world)
}

/// Spin-up: f_i = k_s (1 − q/c²)(v_Ci − v̄). Since v_Ci − v̄ = ω z_i^⊥ exactly, the team's net
/// force is zero and its torque k_s (1 − q/c²) ω Σ‖z_k‖²: positive feedback on ω while the mean
/// squared contact speed q = ω² Σ‖z_k‖²/n is below c², negative above, so |ω| settles at
/// c / √(Σ‖z_k‖²/n) with the sign it started with. The gain factor is clamped to [−1, 1].
#[must_use]
pub fn spin_force(
    gain_n_s_m: f64,
    speed_m_s: f64,
    v_rel_in_world: &Vector2<f64>,
    q_m2_s2: f64,
) -> Vector2<f64> {
    let g = (1.0 - q_m2_s2 / (speed_m_s * speed_m_s)).clamp(-1.0, 1.0);
    gain_n_s_m * g * v_rel_in_world
}

/// Spin-up from relative velocities only: f_i = k_s g Σ_j w_ij (v_Ci − v_Cj), with symmetric
/// weights w_ij = w_ji (Metropolis) and both ends using the same step's samples. Every edge
/// then adds w_ij ż_ij at one end and −w_ij ż_ij at the other: the team's net force is zero
/// exactly, whatever the graph, with no team average to wait for; its torque about the centroid
/// is Σ_edges w_ij (z_ij^⊥)ᵀ (ω z_ij^⊥) = ω Σ_edges w_ij ‖z_ij‖² > 0 times k_s g: positive feedback
/// on ω while g > 0, with the sign ω started with. `g` is the common gain factor (see
/// [`spin_gain_factor`]); `sum` is Σ_j w_ij ż_ij.
#[must_use]
pub fn spin_force_relative(gain_n_s_m: f64, g: f64, sum: &Vector2<f64>) -> Vector2<f64> {
    gain_n_s_m * g * sum
}

/// g = 1 − (ω̂/ω_t)², clamped to [−1, 1]: the spin grows until |ω| = ω_t and is held there. A
/// function of ω̂ alone, which every robot measures of the same body, so that the robots' factors
/// agree and the net force stays zero near the target too (per-robot factors would not cancel).
#[must_use]
pub fn spin_gain_factor(omega_rad_s: Option<f64>, target_rad_s: f64) -> f64 {
    omega_rad_s.map_or(1.0, |w| (1.0 - (w / target_rad_s).powi(2)).clamp(-1.0, 1.0))
}

/// The spin hold τ_h = c (ω_ref − ω) of the phases after the spin (N·m).
#[must_use]
pub fn hold_torque_n_m(gain_n_m_s: f64, omega_ref_rad_s: f64, omega_rad_s: f64) -> f64 {
    gain_n_m_s * (omega_ref_rad_s - omega_rad_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Summing f_i over a team and taking moments about the centre of mass gives exactly
    /// m u_C and J u_ω (the slides' proof, numerically, for an asymmetric team).
    /// Any graph, any weights that are symmetric: the relative spin-up law sums to zero force,
    /// and its torque about the centroid is ω k_s g Σ_edges w ‖z_ij‖².
    #[test]
    fn the_relative_spin_law_has_zero_net_force_and_positive_torque() {
        let z = [
            Vector2::new(0.5, 0.1),
            Vector2::new(-0.3, 0.4),
            Vector2::new(-0.2, -0.6),
            Vector2::new(0.4, -0.3),
            Vector2::new(0.05, 0.02),
        ];
        let edges = [(0, 1), (1, 2), (2, 3), (3, 0), (0, 4), (2, 4)];
        let w = 0.3;
        let v_g = Vector2::new(0.07, -0.02);
        let v = |i: usize| v_g + w * perp(&z[i]);
        let weight = |a: usize, b: usize| 1.0 / (1.0 + (a + b) as f64);
        let (mut force, mut torque, mut expect) = (Vector2::zeros(), 0.0, 0.0);
        for i in 0..z.len() {
            let mut sum = Vector2::zeros();
            for &(a, b) in &edges {
                if a == i || b == i {
                    let j = if a == i { b } else { a };
                    sum += weight(a, b) * (v(i) - v(j));
                }
            }
            let f = spin_force_relative(0.5, 0.8, &sum);
            force += f;
            torque += perp(&z[i]).dot(&f);
        }
        for &(a, b) in &edges {
            expect += 0.5 * 0.8 * w * weight(a, b) * (z[a] - z[b]).norm_squared();
        }
        assert!(force.norm() < 1e-15);
        assert!((torque - expect).abs() < 1e-14 && torque > 0.0);
    }

    #[test]
    fn the_law_produces_the_commanded_accelerations() {
        let contacts = [
            Vector2::new(0.5, 0.1),
            Vector2::new(-0.3, 0.4),
            Vector2::new(-0.2, -0.6),
            Vector2::new(0.4, -0.3),
        ];
        let p_g: Vector2<f64> = contacts.iter().sum::<Vector2<f64>>() / 4.0;
        let p_c = Vector2::new(0.07, -0.04);
        let s: f64 = contacts.iter().map(|p| (p - p_g).norm_squared()).sum();
        let c = FranchiControl {
            k_v: 1.5,
            k_w: 0.7,
            v_des_m_s: [0.3, -0.1],
            omega_des_rad_s: 0.2,
        };
        let (m, j) = (3.0, 0.5);
        let mut force = Vector2::zeros();
        let mut torque = 0.0;
        let mut k = Knowledge {
            mass_kg: m,
            inertia_kg_m2: j,
            n: 4.0,
            sum_z2_m2: s,
            v_com_in_world: Vector2::new(0.1, 0.05),
            omega_rad_s: -0.3,
            z_i_in_world: Vector2::zeros(),
            z_c_in_world: p_g - p_c,
        };
        for p in &contacts {
            k.z_i_in_world = p - p_g;
            let f = tracking_force(&c, &k);
            force += f;
            torque += perp(&(p - p_c)).dot(&f);
        }
        let (u_c, u_w) = references(&c, &k);
        assert!((force / m - u_c).norm() < 1e-14);
        assert!((torque / j - u_w).abs() < 1e-14);
    }
}
