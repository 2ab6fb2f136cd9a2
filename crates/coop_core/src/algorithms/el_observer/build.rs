//! From a scenario to each robot's [`ElObserverConfig`]: its own model (with the scenario's
//! error), its grasp geometry (with the scenario's error), the reference if it is a leader; and
//! the checks and warnings that need the built graph.

use super::agent::{ElObserverConfig, KAPPA_STABILITY};
use super::spec::ElObserverSpec;
use crate::error::ScenarioError;
use crate::scenario::Plan;
use nalgebra::{DMatrix, Vector2};

/// Robot i's configuration. The load point p_o is the load's centre of mass; in robot i's
/// tool frame it sits at ρ_e = R(−α_i)(c − g_i) (g_i the grasp point, α_i the grasp angle, c the
/// centre of mass, all in the load's body frame), plus the scenario's geometry error.
#[must_use]
pub fn config(plan: &Plan, spec: &ElObserverSpec, i: usize) -> ElObserverConfig {
    let r = &plan.spec.robots[i];
    let arm = r.arm.as_ref().expect("validated: every robot has an arm");
    let c = Vector2::from(plan.spec.payload.com_offset_m);
    let g = Vector2::from(r.attach_m);
    let (s, co) = (-arm.grasp_angle_rad).sin_cos();
    let d = c - g;
    let mut rho = Vector2::new(co * d.x - s * d.y, s * d.x + co * d.y);
    if let Some(e) = spec.grasp_offset_error_m.get(i) {
        rho += Vector2::from(*e);
    }
    let id = i as u32;
    ElObserverConfig {
        mode: spec.mode,
        gains: spec.gains,
        kinematic_dtau: spec.kinematic_dtau,
        n: plan.n(),
        reference: spec.leaders.contains(&id).then_some(spec.reference),
        model: arm.model().perturbed(spec.model_error),
        rho_in_tool_m: rho,
        load_angle_in_tool_rad: -arm.grasp_angle_rad,
        internal_wrench_desired: spec
            .internal_wrench_desired
            .get(i)
            .copied()
            .unwrap_or([0.0; 3]),
        object_mass_kg: spec.object_mass_kg.unwrap_or(plan.plant.load_mass_kg),
        object_inertia_kg_m2: spec
            .object_inertia_kg_m2
            .unwrap_or(plan.plant.load_inertia_kg_m2),
    }
}

/// Checks that need the built world: the graph must be connected (every robot must learn the
/// reference), and the velocity loop k_q must be stable at dt for every robot's model at its
/// initial configuration (explicit feedback: k_q·dt/m_min < [`KAPPA_STABILITY`]).
pub fn check(plan: &Plan, spec: &ElObserverSpec) -> Result<(), ScenarioError> {
    if !plan.graph.is_connected() {
        return Err(ScenarioError::new(
            "graph",
            "el_observer needs a connected graph: the reference and the team's state reach every robot only through it",
        ));
    }
    let Some(arms) = &plan.arms else {
        return Ok(());
    };
    let dt = plan.spec.dt_s;
    for (i, m) in arms.robots.iter().enumerate() {
        let model = m.arm.perturbed(spec.model_error);
        let m_min = model.mass_matrix(&m.q0).symmetric_eigenvalues().min();
        let k = spec.gains.k_q * dt / m_min;
        if k >= KAPPA_STABILITY {
            return Err(ScenarioError::new(
                "algorithm.gains.k_q",
                format!(
                    "k_q·dt/m_min = {k:.2} for robot {i} (m_min = {m_min:.4} kg·m², its smallest model inertia): explicit velocity feedback needs < {KAPPA_STABILITY}; use k_q < {:.1} or a smaller dt_s",
                    KAPPA_STABILITY * m_min / dt
                ),
            ));
        }
    }
    Ok(())
}

/// λ_L = λ_min(L ⊗ I + Π*) = min_k λ_min(L + e_k e_kᵀ) (the equations page, §6), or `None`
/// for teams too large to bother.
#[must_use]
pub fn lambda_l(plan: &Plan) -> Option<f64> {
    let n = plan.n();
    if n > 64 {
        return None;
    }
    let mut l = DMatrix::<f64>::zeros(n, n);
    for (a, b) in plan.graph.edges() {
        let (a, b) = (a as usize, b as usize);
        l[(a, b)] -= 1.0;
        l[(b, a)] -= 1.0;
        l[(a, a)] += 1.0;
        l[(b, b)] += 1.0;
    }
    (0..n)
        .map(|k| {
            let mut m = l.clone();
            m[(k, k)] += 1.0;
            m.symmetric_eigenvalues().min()
        })
        .reduce(f64::min)
}

/// Conditions the paper states as sufficient only: (31a) k_c < k_o λ_L / (2N²), and
/// k₁ > max |ζ̈_d| for the finite-time estimate (15); and a reference that does not start where
/// the load is.
#[must_use]
pub fn warnings(plan: &Plan, spec: &ElObserverSpec) -> Vec<String> {
    let mut w = Vec::new();
    let g = spec.gains;
    let n = plan.n() as f64;
    if let Some(lam) = lambda_l(plan) {
        let bound = g.k_o * lam / (2.0 * n * n);
        if g.k_c >= bound {
            w.push(format!(
                "the gains do not meet the sufficient condition (31): k_c = {} ≥ k_o·λ_L/(2N²) = {bound:.3e} \
                 (λ_L = {lam:.3}); the paper's own gains do not either, convergence is not guaranteed by Theorem 5.1",
                g.k_c
            ));
        }
    }
    let z = spec.reference.max_zeta_ddot(g.k_c);
    if g.k_1 <= z {
        w.push(format!(
            "k_1 = {} does not exceed max |ζ̈_d| = {z:.3} of the reference: the finite-time estimate (15) cannot follow it",
            g.k_1
        ));
    }
    let [x, y, th] = plan.spec.initial.pose;
    let c = plan.spec.payload.com_offset_m;
    let (s, co) = th.sin_cos();
    let p0 = [x + co * c[0] - s * c[1], y + s * c[0] + co * c[1], th];
    let f = spec.reference.from;
    let gap = (f[0] - p0[0]).hypot(f[1] - p0[1]);
    if gap > 1e-6 || (f[2] - p0[2]).abs() > 1e-6 {
        w.push(format!(
            "the reference starts {gap:.3e} m and {:.3e} rad away from the load's centre of mass: the team jumps to it",
            (f[2] - p0[2]).abs()
        ));
    }
    w
}
