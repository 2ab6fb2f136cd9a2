//! `el_observer` behind the runtime's seam: from the [`Setup`] to each robot's
//! [`ElObserverConfig`] — its own model (with the scenario's error), its grasp geometry (with
//! the scenario's error), the reference if it is a leader — and the section's checks and
//! warnings.

use super::agent::{ElObserverAgent, ElObserverConfig, KAPPA_STABILITY};
use super::spec::{ElObserverMode, ElObserverSpec};
use crate::agent::{Agent, ProbeSpec};
use crate::algorithms::manipulation;
use crate::algorithms::manipulation::{
    validate_internal_wrenches, validate_model_error, validate_move, validate_object_model,
};
use crate::algorithms::seam::ARM_WORLD_BYTES;
use crate::algorithms::{Algorithm, Footprint, Launch, Launched, Robots, Setup, Team};
use crate::check::{Checked, err, finite_all, non_negative, positive, robot_id};
use crate::error::{CoreError, ScenarioError};
use crate::geom::Pose2;
use crate::graph::CommGraph;
use crate::plant::manipulator::ManipulatorMount;
use crate::record::{TruthColumn, TruthSource};
use crate::verdict::{Judging, LoadPoint};
use crate::warning::Warning;
use nalgebra::{DMatrix, Vector2};

impl Algorithm for ElObserverSpec {
    fn robots(&self) -> Robots {
        Robots::Arms
    }

    fn validate(&self, team: &Team<'_>) -> Checked {
        validate(self, team.n)
    }

    fn check(&self, setup: &Setup<'_>) -> Checked {
        check(setup, self)
    }

    fn warnings(&self, setup: &Setup<'_>) -> Vec<Warning> {
        warnings(setup, self)
    }

    fn probes(&self, n: usize) -> Vec<ProbeSpec> {
        ElObserverAgent::probe_specs(n)
    }

    /// The task's goals (the load point, its centre of mass, at the move's end, and no
    /// overshoot: [`manipulation::move_goals`]); no estimate is vouched for. A robot notices a
    /// crash within its silence bound, and the stop crosses the team in at most n − 1 rounds.
    fn judging(&self, team: &Team<'_>) -> Judging {
        let r = team.rounds_per_step.max(1);
        let steps = manipulation::silence_steps(r, team.channel)
            + u64::from(team.n.saturating_sub(1) + team.channel.latency_rounds)
                .div_ceil(u64::from(r))
            + 1;
        Judging {
            checks: Vec::new(),
            goals: manipulation::move_goals(&self.reference, LoadPoint::Com),
            detection_s: steps as f64 * team.dt_s,
        }
    }

    /// Every robot keeps (and every message carries) an estimate of the whole team: 3N numbers
    /// for x̂, ẋ̂, s, ṡ, ζ, ζ̇ and each neighbour's last message (d the mean degree).
    fn truth_columns(&self) -> &'static [TruthColumn] {
        manipulation::TRUTH
    }

    fn truth(&self, setup: &Setup<'_>) -> Option<Box<dyn TruthSource>> {
        manipulation::truth(setup, &self.reference)
    }

    fn footprint(&self, setup: &Setup<'_>) -> Footprint {
        let n = setup.n() as u64;
        let d = (2 * setup.graph.edge_count() as u64)
            .checked_div(n)
            .unwrap_or(0);
        let latency = u64::from(setup.channel.latency_rounds);
        Footprint::of::<ElObserverAgent>()
            .heap_per_robot(8 * 3 * n * (6 + 3 * (d + latency + 1)))
            .world_per_robot(ARM_WORLD_BYTES)
    }

    fn launch(&self, setup: &Setup<'_>, launch: Launch<'_>) -> Result<Launched, CoreError> {
        launch.agents(|i| ElObserverAgent::new(&setup.context(i), config(setup, self, i as usize)))
    }
}

/// The placed arms (validation has made sure every robot has one).
fn arms<'a>(setup: &Setup<'a>) -> &'a [ManipulatorMount] {
    setup.arms.expect("validated: every robot has an arm")
}

/// Robot i's configuration. The load point p_o is the load's centre of mass; in robot i's
/// tool frame it sits at ρ_e = R(−α_i)(c − g_i) (g_i the grasp point, α_i the grasp angle, c the
/// centre of mass, all in the load's body frame), plus the scenario's geometry error.
#[must_use]
pub fn config(setup: &Setup<'_>, spec: &ElObserverSpec, i: usize) -> ElObserverConfig {
    let m = &arms(setup)[i];
    let [gx, gy, grasp_angle_rad] = m.grasp_in_load;
    let c = setup.load.com_in_body_m;
    let g = Vector2::new(gx, gy);
    let (s, co) = (-grasp_angle_rad).sin_cos();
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
        n: setup.n(),
        reference: spec.leaders.contains(&id).then_some(spec.reference),
        model: m.arm.perturbed(spec.model_error),
        rho_in_tool_m: rho,
        load_angle_in_tool_rad: -grasp_angle_rad,
        internal_wrench_desired: spec
            .internal_wrench_desired
            .get(i)
            .copied()
            .unwrap_or([0.0; 3]),
        object_mass_kg: spec.object_mass_kg.unwrap_or(setup.load.mass_kg),
        object_inertia_kg_m2: spec
            .object_inertia_kg_m2
            .unwrap_or(setup.load.inertia_kg_m2),
        silence_steps: manipulation::silence_steps(setup.rounds_per_step, setup.channel),
    }
}

/// Checks that need the built world: the graph must be connected (every robot must learn the
/// reference), the observers must be stable in discrete time, and the velocity loop k_q must be
/// stable at dt for every robot's model at its initial configuration (explicit feedback:
/// k_q·dt/m_min < [`KAPPA_STABILITY`]).
pub fn check(setup: &Setup<'_>, spec: &ElObserverSpec) -> Result<(), ScenarioError> {
    if !setup.graph.is_connected() {
        return Err(ScenarioError::new(
            "graph",
            "el_observer needs a connected graph: the reference and the team's state reach every robot only through it",
        ));
    }
    setup.require_task_dof("el_observer")?;
    if setup.rounds_per_step == 0 {
        return Err(ScenarioError::new(
            "rounds_per_step",
            "el_observer needs at least one communication round per step: its observer and reference estimate run in it",
        ));
    }
    let dt = setup.dt_s;
    // Explicit Euler of the observer (17): stable while k_o·dt·(2 d_max + 1) < 2 (the
    // spectrum of L + Π_i lies in [0, 2 d_max + 1]); of the momentum observer (36): K·dt < 2.
    let d_max = (0..setup.n() as u32)
        .map(|i| setup.graph.degree(i))
        .max()
        .unwrap_or(0) as f64;
    let k_o = spec.gains.k_o * dt * (2.0 * d_max + 1.0);
    if k_o >= 2.0 {
        return Err(ScenarioError::new(
            "algorithm.gains.k_o",
            format!(
                "k_o·dt·(2·max degree + 1) = {k_o:.2}: the observer (17) diverges in discrete time (needs < 2)"
            ),
        ));
    }
    if spec.gains.k_momentum * dt >= 2.0 {
        return Err(ScenarioError::new(
            "algorithm.gains.k_momentum",
            format!(
                "k_momentum·dt = {:.2}: the momentum observer (36) diverges in discrete time (needs < 2)",
                spec.gains.k_momentum * dt
            ),
        ));
    }
    for (i, m) in setup.arms.unwrap_or(&[]).iter().enumerate() {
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
pub fn lambda_l(graph: &CommGraph) -> Option<f64> {
    let n = graph.n() as usize;
    if n > 64 {
        return None;
    }
    let mut l = DMatrix::<f64>::zeros(n, n);
    for (a, b) in graph.edges() {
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
pub fn warnings(setup: &Setup<'_>, spec: &ElObserverSpec) -> Vec<Warning> {
    let mut w = Vec::new();
    let g = spec.gains;
    let n = setup.n() as f64;
    if let Some(lam) = lambda_l(setup.graph) {
        let bound = g.k_o * lam / (2.0 * n * n);
        if g.k_c >= bound {
            w.push(Warning::new(
"sufficient_condition", format!(
                "the gains do not meet the sufficient condition {}: k_c = {} ≥ k_o·λ_L/(2N²) = {bound:.3e} \
                 (λ_L = {lam:.3}); the paper's own gains do not either, convergence is not guaranteed by Theorem {}",
                if spec.mode == ElObserverMode::Interaction { "(42) (its first part, (31a))" } else { "(31)" },
                g.k_c,
                if spec.mode == ElObserverMode::Interaction { "6.1" } else { "5.1" },
            )));
        }
    }
    let z = spec.reference.max_zeta_ddot(g.k_c);
    if g.k_1 <= z {
        w.push(Warning::new(
"finite_time_gain", format!(
            "k_1 = {} does not exceed max |ζ̈_d| = {z:.3} of the reference: the finite-time estimate (15) cannot follow it",
            g.k_1
        )));
    }
    w.extend(singular_ahead(setup, spec));
    let c = setup.load.com_in_body_m;
    let p0 = Pose2::from_array(setup.initial_pose).world_from_body_frame([c.x, c.y], 0.0);
    let f = spec.reference.from;
    let gap = (f[0] - p0[0]).hypot(f[1] - p0[1]);
    if gap > 1e-6 || (f[2] - p0[2]).abs() > 1e-6 {
        w.push(Warning::new(
"reference_jump", format!(
            "the reference starts {gap:.3e} m and {:.3e} rad away from the load's centre of mass: the team jumps to it",
            (f[2] - p0[2]).abs()
        )));
    }
    w
}

/// Assumption 3.2 (J_i full rank along the trajectory) checked ahead of the run: each arm is
/// moved along the reference with minimum-norm steps (what q̇_r = J† ẋ_r does without the
/// null-space term), and a robot whose smallest singular value of J_i falls below 2 % of its
/// initial value gets a warning with the time. Sufficient-only: the run is not refused.
#[must_use]
pub fn singular_ahead(setup: &Setup<'_>, spec: &ElObserverSpec) -> Vec<Warning> {
    let arms = setup.arms.unwrap_or(&[]);
    let sigma_min = |j: &nalgebra::Matrix3xX<f64>| {
        (j * j.transpose())
            .symmetric_eigenvalues()
            .min()
            .max(0.0)
            .sqrt()
    };
    let r = &spec.reference;
    let start = r.at(r.t0_s).pos;
    let mut out = Vec::new();
    for (i, m) in arms.iter().enumerate() {
        let arm = &m.arm;
        let mut q = DMatrix::from_column_slice(m.q0.len(), 1, &m.q0);
        let tool0 = arm.tool_pose(q.as_slice());
        let s0 = sigma_min(&arm.jacobian(q.as_slice()));
        for k in 1..=400 {
            let t = r.t0_s + r.duration_s * f64::from(k) / 400.0;
            let p = r.at(t).pos;
            // The tool keeps its offset to the load point; the load point follows σ₁,d (a
            // rotation of the reference turns the tool about the load point).
            let turned = Pose2::from_array([p[0], p[1], p[2] - start[2]]);
            let [tx, ty] = turned.world_from_body([tool0[0] - start[0], tool0[1] - start[1]]);
            let target = [tx, ty, tool0[2] + p[2] - start[2]];
            for _ in 0..3 {
                let j = arm.jacobian(q.as_slice());
                let now = arm.tool_pose(q.as_slice());
                let e = nalgebra::Vector3::new(
                    target[0] - now[0],
                    target[1] - now[1],
                    target[2] - now[2],
                );
                // Damped least squares, so a near-singular arm does not jump elbows.
                let damped = &j * j.transpose() + nalgebra::Matrix3::identity() * 1e-6;
                let Some(inv) = damped.try_inverse() else {
                    break;
                };
                q += j.transpose() * inv * e;
            }
            let sm = sigma_min(&arm.jacobian(q.as_slice()));
            if sm < 0.02 * s0 {
                out.push(Warning::new(
"jacobian_near_singular", format!(
                    "robot {i}: the Jacobian becomes near-singular along the reference at t ≈ {t:.2} s \
                     (smallest singular value {sm:.2e}, {s0:.2e} at the start): Assumption 3.2 may fail"
                )));
                break;
            }
        }
    }
    out
}

/// The `el_observer` section: who knows the reference, the desired internal wrenches, the
/// errors, the gains.
pub(super) fn validate(e: &ElObserverSpec, n: u32) -> Checked {
    if e.leaders.is_empty() {
        return err(
            "algorithm.leaders",
            "the reference is known to no robot: name at least one",
        );
    }
    let mut seen = std::collections::BTreeSet::new();
    for (k, &l) in e.leaders.iter().enumerate() {
        robot_id(&format!("algorithm.leaders[{k}]"), l, n)?;
        if !seen.insert(l) {
            return err(
                format!("algorithm.leaders[{k}]"),
                format!("robot {l} is listed twice"),
            );
        }
    }
    validate_move(&e.reference)?;
    validate_internal_wrenches(&e.internal_wrench_desired, n, "")?;
    let k = e.grasp_offset_error_m.len();
    if k != 0 && k != n as usize {
        return err(
            "algorithm.grasp_offset_error_m",
            format!("needs one entry per robot ({n}) or none, got {k}"),
        );
    }
    for (i, d) in e.grasp_offset_error_m.iter().enumerate() {
        finite_all(&format!("algorithm.grasp_offset_error_m[{i}]"), d)?;
    }
    validate_model_error(e.model_error)?;
    validate_object_model(e.object_mass_kg, e.object_inertia_kg_m2)?;
    let g = &e.gains;
    for (name, v) in [
        ("k_o", g.k_o),
        ("k_c", g.k_c),
        ("k_1", g.k_1),
        ("k_2", g.k_2),
        ("boundary_layer", g.boundary_layer),
        ("k_q", g.k_q),
        ("epsilon", g.epsilon),
    ] {
        positive(&format!("algorithm.gains.{name}"), v)?;
    }
    for (name, v) in [
        ("k_pi", g.k_pi),
        ("k_n", g.k_n),
        ("k_momentum", g.k_momentum),
        ("k_f", g.k_f),
    ] {
        non_negative(&format!("algorithm.gains.{name}"), v)?;
    }
    Ok(())
}
