//! `predictive_adaptive` behind the runtime's seam: from the [`Setup`] to each robot's
//! [`PredictiveAdaptiveConfig`] — its own model (with the scenario's error) and, for the
//! coordinator, every robot's grasp geometry, the reference, the desired internal wrenches and
//! the load's first guess — and the section's checks and warnings.

use super::agent::{PredictiveAdaptiveAgent, PredictiveAdaptiveConfig, STALE_STEPS};
use super::coordinator::{CoordinatorConfig, GraspGeometry};
use super::robot::RobotConfig;
use super::spec::PredictiveAdaptiveSpec;
use crate::agent::{Agent, ProbeSpec};
use crate::algorithms::manipulation;
use crate::algorithms::manipulation::{
    validate_internal_wrenches, validate_model_error, validate_move, validate_object_model,
};
use crate::algorithms::seam::ARM_WORLD_BYTES;
use crate::algorithms::{Algorithm, Footprint, Launch, Launched, Robots, Setup, Team};
use crate::check::{Checked, non_negative, positive, robot_id};
use crate::error::{CoreError, ScenarioError};
use crate::geom::Pose2;
use crate::model::BaseKind;
use crate::plant::manipulator::ManipulatorMount;
use crate::record::{TruthColumn, TruthSource};
use crate::verdict::{Judging, LoadPoint};
use crate::warning::Warning;
use nalgebra::{Vector2, Vector3};

impl Algorithm for PredictiveAdaptiveSpec {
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
        PredictiveAdaptiveAgent::probe_specs(n)
    }

    /// The task's goals: the reference moves the load's body-frame origin O (the reproduction's
    /// "task is the load's body-frame origin against the reference"), so the goals of
    /// [`manipulation::move_goals`] are judged at O; no estimate is vouched for. The faults the
    /// robots notice: a silent robot, taken to have crashed after `silence_steps` (the
    /// coordinator of a leaf, a leaf of the coordinator), and answers from data more than
    /// [`STALE_STEPS`] old; the answers are [`delay_steps`] late besides.
    fn judging(&self, team: &Team<'_>) -> Judging {
        let late = u64::from(delay_steps(
            team.channel.latency_rounds,
            team.rounds_per_step,
        ));
        let silence = manipulation::silence_steps(team.rounds_per_step, team.channel);
        let steps = STALE_STEPS.max(silence) + late + 1;
        Judging {
            checks: Vec::new(),
            goals: manipulation::move_goals(&self.reference, LoadPoint::Origin),
            detection_s: steps as f64 * team.dt_s,
        }
    }

    /// The coordinator holds one uplink per robot; the others O(1).
    fn truth_columns(&self) -> &'static [TruthColumn] {
        manipulation::TRUTH
    }

    fn truth(&self, setup: &Setup<'_>) -> Option<Box<dyn TruthSource>> {
        manipulation::truth(setup, &self.reference)
    }

    fn footprint(&self, _setup: &Setup<'_>) -> Footprint {
        Footprint::of::<PredictiveAdaptiveAgent>()
            .heap_per_robot(4096 + 200)
            .world_per_robot(ARM_WORLD_BYTES)
    }

    fn launch(&self, setup: &Setup<'_>, launch: Launch<'_>) -> Result<Launched, CoreError> {
        launch.agents(|i| {
            PredictiveAdaptiveAgent::new(&setup.context(i), config(setup, self, i as usize))
        })
    }
}

/// The placed arms (validation has made sure every robot has one).
fn arms<'a>(setup: &Setup<'a>) -> &'a [ManipulatorMount] {
    setup.arms.expect("validated: every robot has an arm")
}

/// Robot i's configuration.
#[must_use]
pub fn config(
    setup: &Setup<'_>,
    spec: &PredictiveAdaptiveSpec,
    i: usize,
) -> PredictiveAdaptiveConfig {
    let arms = arms(setup);
    let robot = RobotConfig {
        model: arms[i].arm.perturbed(spec.model_error),
        gains: spec.gains,
        prior: spec.prior,
        adapt: spec.adapt,
    };
    let coordinator = (i == spec.coordinator as usize).then(|| {
        let n = setup.n();
        let grasps = arms
            .iter()
            .map(|m| GraspGeometry {
                r_body_m: Vector2::new(m.grasp_in_load[0], m.grasp_in_load[1]),
                psi_rad: m.grasp_in_load[2],
            })
            .collect();
        let internal_wrench_desired = (0..n)
            .map(|j| {
                Vector3::from(
                    spec.internal_wrench_desired
                        .get(j)
                        .copied()
                        .unwrap_or([0.0; 3]),
                )
            })
            .collect();
        CoordinatorConfig {
            grasps,
            internal_wrench_desired,
            reference: spec.reference,
            gains: spec.gains,
            prior: spec.prior,
            adapt: spec.adapt,
            load_guess: load_guess(setup, spec),
            rounds_per_step: setup.rounds_per_step,
        }
    });
    PredictiveAdaptiveConfig {
        robot,
        coordinator_id: spec.coordinator,
        coordinator,
        silence_steps: manipulation::silence_steps(setup.rounds_per_step, setup.channel),
    }
}

/// P̂_2(0) = (m̂, 0, 0, Î_O): the given guesses, or the scenario's mass and inertia about the
/// centre of mass, both times (1 − model_error); the centre of mass first believed at O, so
/// the first inertia about O is the one about the centre of mass (the guess carries no truth
/// about where the centre of mass is).
#[must_use]
pub fn load_guess(setup: &Setup<'_>, spec: &PredictiveAdaptiveSpec) -> [f64; 4] {
    let f = 1.0 - spec.model_error;
    let m = spec.object_mass_kg.unwrap_or(f * setup.load.mass_kg);
    let i_o = spec
        .object_inertia_kg_m2
        .unwrap_or(f * setup.load.inertia_kg_m2);
    [m, 0.0, 0.0, i_o]
}

/// Checks that need the built graph: a star centred on the coordinator (the centralized
/// algorithm's topology: every robot talks to the coordinator and to nobody else), enough
/// rounds to communicate at all, and answers that can arrive within [`STALE_STEPS`] of their
/// readings — else no robot would ever apply one, and the one-byte step tags could alias
/// (they are exact for data less than 256 steps old: `msg`).
pub fn check(setup: &Setup<'_>, spec: &PredictiveAdaptiveSpec) -> Result<(), ScenarioError> {
    setup.require_task_dof("predictive_adaptive")?;
    let n = setup.n() as u32;
    let c = spec.coordinator;
    let star = (0..n).all(|i| {
        let nb = setup.graph.neighbors(i);
        if i == c {
            nb.len() == (n - 1) as usize
        } else {
            nb == [c]
        }
    });
    if !star {
        return Err(ScenarioError::new(
            "graph",
            format!(
                "predictive_adaptive is centralized: it needs a star centred on the coordinator \
                 (graph = {{kind = \"star\", center = {c}}}), where robot {c} talks to every robot and \
                 the others only to it"
            ),
        ));
    }
    if setup.rounds_per_step == 0 {
        return Err(ScenarioError::new(
            "rounds_per_step",
            "predictive_adaptive needs at least one communication round per step (3 for same-step \
             data at latency 1)",
        ));
    }
    let late = delay_steps(setup.channel.latency_rounds, setup.rounds_per_step);
    if u64::from(late) > STALE_STEPS {
        return Err(ScenarioError::new(
            "channel.latency_rounds",
            format!(
                "with latency_rounds = {} and rounds_per_step = {} the coordinator's answers \
                 arrive {late} steps after the readings they answer: more than the {STALE_STEPS} \
                 after which a robot no longer applies an answer, so no robot would ever move \
                 (rounds_per_step ≥ 2·latency_rounds + 1 gives same-step answers)",
                setup.channel.latency_rounds, setup.rounds_per_step
            ),
        ));
    }
    Ok(())
}

/// The steps of delay between a robot's reading and the command it applies: uplinks arrive in
/// round L, answers in round 2L, so d = ⌈(2L + 1)/R⌉ − 1.
#[must_use]
pub fn delay_steps(latency_rounds: u32, rounds_per_step: u32) -> u32 {
    (2 * latency_rounds + 1).div_ceil(rounds_per_step.max(1)) - 1
}

/// Conditions that are only sufficient (the equations page, §8): the discrete-time bounds on
/// the gains (§8.5), the delay the proof does not cover, a reference that does not start where
/// the load is, and fixed-base arms singular along the path.
#[must_use]
pub fn warnings(setup: &Setup<'_>, spec: &PredictiveAdaptiveSpec) -> Vec<Warning> {
    let mut w = Vec::new();
    let g = spec.gains;
    let dt = setup.dt_s;
    if g.k_i * dt >= 1.0 {
        w.push(Warning::new(
            "discrete_integral",
            format!(
                "k_i·dt = {:.3} ≥ 1: the internal-force integral (43) overshoots in discrete time \
             (it diverges at ≥ 2); Theorem 2's e_f → 0 is for continuous time",
                g.k_i * dt
            ),
        ));
    }
    if g.lambda_f * dt > 0.1 {
        w.push(Warning::new(
"filter_coarse", format!(
            "lambda_f·dt = {:.3} > 0.1: the sampled filter (24)–(30) is no longer close to λ_f/(D + λ_f)",
            g.lambda_f * dt
        )));
    }
    for (axis, kp, kv) in [("x, y", g.k_p, g.k_v), ("φ", g.k_p_phi, g.k_v_phi)] {
        if kv * dt >= 2.0 || kp * dt * dt + 2.0 * kv * dt >= 4.0 {
            w.push(Warning::new(
"pd_discrete", format!(
                "the PD of (44) on {axis} (k_p = {kp}, k_v = {kv}) fails the discrete-time (Jury) \
                 condition k_v·dt < 2 and k_p·dt² + 2k_v·dt < 4 at dt = {dt}: e may not converge"
            )));
        }
    }
    if g.k_null_v * dt >= 2.0 || g.k_null_p * dt * dt + 2.0 * g.k_null_v * dt >= 4.0 {
        w.push(Warning::new(
"null_space_discrete", format!(
            "the null-space gains (k_null_v = {}, k_null_p = {}) fail k·dt < 2 at dt = {dt}: the arms' \
             self-motion may not settle",
            g.k_null_v, g.k_null_p
        )));
    }
    let (l, r) = (setup.channel.latency_rounds, setup.rounds_per_step);
    let d = delay_steps(l, r);
    if d > 0 {
        w.push(Warning::new(
"delayed_answers", format!(
            "rounds_per_step = {r} with latency_rounds = {l}: the robots act on the coordinator's \
             answer {d} step(s) after their reading (same-step needs rounds_per_step ≥ {}); the \
             paper's proof assumes no delay",
            2 * l + 1
        )));
    }
    // The reference starts where the load is?
    let [x, y, th] = setup.initial_pose;
    let f = spec.reference.from;
    let gap = (f[0] - x).hypot(f[1] - y);
    if gap > 1e-6 || (f[2] - th).abs() > 1e-6 {
        w.push(Warning::new(
"reference_jump", format!(
            "the reference starts {gap:.3e} m and {:.3e} rad away from the load's origin O: the team jumps to it",
            (f[2] - th).abs()
        )));
    }
    if let Some(sing) = singular_on_path(setup, spec) {
        w.push(Warning::new("singular_on_path", sing));
    }
    w
}

/// Assumption (3) of the paper: nonsingular along z_d. A free base gives its tool every
/// direction (J ⊇ [I₂ 0; …, 1]), so only fixed-base arms are checked: each is placed on its
/// grasp point at 21 poses of the reference and σ_min(J) is compared with 10⁻³ of its reach.
fn singular_on_path(setup: &Setup<'_>, spec: &PredictiveAdaptiveSpec) -> Option<String> {
    let r = &spec.reference;
    for (i, m) in setup.arms.unwrap_or(&[]).iter().enumerate() {
        let arm = &m.arm;
        if arm.base != BaseKind::Fixed {
            continue;
        }
        let reach: f64 = arm.links.iter().map(|l| l.length_m).sum();
        let [gx, gy, psi] = m.grasp_in_load;
        for k in 0..=20 {
            let t = r.t0_s + r.duration_s * f64::from(k) / 20.0;
            let target = Pose2::from_array(r.at(t).pos).world_from_body_frame([gx, gy], psi);
            // From the guess the arm was placed from, so that it keeps its elbow.
            let (q, miss_m, miss_rad) = arm.reach(&m.q_guess, target);
            if miss_m > 1e-9 || miss_rad > 1e-9 {
                return Some(format!(
                    "robot {i} cannot reach its grasp point at t = {t:.2} s of the reference"
                ));
            }
            let sv = arm.jacobian(&q).svd(false, false).singular_values;
            if sv.min() < 1e-3 * reach {
                return Some(format!(
                    "robot {i}'s Jacobian is (nearly) singular at t = {t:.2} s of the reference \
                     (σ_min = {:.2e}): assumption (3) of the paper fails there",
                    sv.min()
                ));
            }
        }
    }
    None
}

/// The `predictive_adaptive` section: the coordinator, the reference, the desired internal
/// wrenches (in 𝒩(G): they sum to zero), the errors, the gains and the priors. That the graph
/// is a star around the coordinator is checked once the graph is built.
pub(super) fn validate(p: &PredictiveAdaptiveSpec, n: u32) -> Checked {
    robot_id("algorithm.coordinator", p.coordinator, n)?;
    validate_move(&p.reference)?;
    validate_internal_wrenches(
        &p.internal_wrench_desired,
        n,
        " (moments about the load's origin; that is F_I,d ∈ 𝒩(G))",
    )?;
    validate_model_error(p.model_error)?;
    validate_object_model(p.object_mass_kg, p.object_inertia_kg_m2)?;
    let g = &p.gains;
    // Theorem 2 needs K_p, K_v, K_I symmetric positive definite and λ_f > 0.
    for (name, v) in [
        ("k_p", g.k_p),
        ("k_p_phi", g.k_p_phi),
        ("k_v", g.k_v),
        ("k_v_phi", g.k_v_phi),
        ("lambda_f", g.lambda_f),
        ("k_i", g.k_i),
    ] {
        positive(&format!("algorithm.gains.{name}"), v)?;
    }
    for (name, v) in [("k_null_v", g.k_null_v), ("k_null_p", g.k_null_p)] {
        non_negative(&format!("algorithm.gains.{name}"), v)?;
    }
    // Γ_1(0), Γ_2(0) symmetric positive definite.
    let pr = &p.prior;
    for (name, v) in [
        ("rel", pr.rel),
        ("robot_weight", pr.robot_weight),
        ("load_weight", pr.load_weight),
    ] {
        positive(&format!("algorithm.prior.{name}"), v)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::el_observer::MoveSpec;
    use crate::net::ChannelModel;
    use crate::verdict::GoalMeasure;

    /// The goals are the move's, at O (the point the reference moves), and the detection delay
    /// is the longer of the stale bound (10 steps) and the silence bound (4 on this perfect
    /// channel: ⌈(2·3 + 2)/3⌉ + 1), plus the answers' lateness (one step at latency 2 with
    /// three rounds per step), plus one.
    #[test]
    fn the_move_goals_are_judged_at_the_origin() {
        let spec = PredictiveAdaptiveSpec {
            coordinator: 0,
            reference: MoveSpec {
                from: [0.0, 0.0, 0.0],
                to: [3.0, 1.0, 0.0],
                t0_s: 1.0,
                duration_s: 15.0,
            },
            gains: Default::default(),
            prior: Default::default(),
            internal_wrench_desired: Vec::new(),
            model_error: 0.15,
            object_mass_kg: None,
            object_inertia_kg_m2: None,
            adapt: true,
        };
        let channel = ChannelModel {
            latency_rounds: 2,
            ..ChannelModel::default()
        };
        let team = Team {
            n: 4,
            dt_s: 1e-3,
            duration_s: 20.0,
            rounds_per_step: 3,
            channel: &channel,
        };
        let j = spec.judging(&team);
        assert!(j.checks.is_empty());
        let names: Vec<_> = j.goals.iter().map(|g| g.name).collect();
        assert_eq!(names, ["position", "overshoot"]);
        for g in &j.goals {
            match g.measure {
                GoalMeasure::Position { point, to_m } => {
                    assert_eq!((point, to_m), (LoadPoint::Origin, [3.0, 1.0]));
                    assert!((g.from_s - (16.0 + manipulation::SETTLE_S)).abs() < 1e-12);
                }
                GoalMeasure::Overshoot { point, to_m, .. } => {
                    assert_eq!((point, to_m), (LoadPoint::Origin, [3.0, 1.0]));
                }
                other => panic!("unexpected goal {other:?}"),
            }
        }
        assert!((j.detection_s - (STALE_STEPS + 1 + 1) as f64 * 1e-3).abs() < 1e-15);
    }
}
