//! `force_ants` behind the runtime's seam: its section is [`ForceAntsSpec`].

use super::agent::{ForceAntsAgent, ForceAntsConfig, Role};
use super::spec::{ForceAntsLaw, ForceAntsSpec};
use crate::agent::{Agent, ProbeSpec};
use crate::algorithms::{Algorithm, Footprint, Launch, Launched, Robots, Setup, Team};
use crate::check::{Checked, err, finite_all, non_negative, positive, robot_id};
use crate::error::CoreError;
use crate::ids::{Stream, rng_for};
use crate::verdict::{Goal, GoalMeasure, Judging};
use crate::warning::Warning;
use nalgebra::Vector2;
use rand::RngExt;

impl Algorithm for ForceAntsSpec {
    fn robots(&self) -> Robots {
        Robots::Force
    }

    /// Without communication: the papers' point.
    fn communicates(&self) -> bool {
        false
    }

    fn validate(&self, team: &Team<'_>) -> Checked {
        let a = "algorithm";
        robot_id(&format!("{a}.leader"), self.leader, team.n)?;
        finite_all(&format!("{a}.v_des_m_s"), &self.v_des_m_s)?;
        non_negative(&format!("{a}.leader_gain_n_s_m"), self.leader_gain_n_s_m)?;
        non_negative(&format!("{a}.steer_gain_n_per_m"), self.steer_gain_n_per_m)?;
        non_negative(&format!("{a}.initial_force_n"), self.initial_force_n)?;
        if let Some(f) = self.leader_max_force_n {
            positive(&format!("{a}.leader_max_force_n"), f)?;
        }
        if let Some(m) = self.model_mass_kg {
            positive(&format!("{a}.model_mass_kg"), m)?;
        }
        if let Some(c) = self.model_viscous_n_s_per_m {
            non_negative(&format!("{a}.model_viscous_n_s_per_m"), c)?;
        }
        match self.law {
            ForceAntsLaw::Consensus => {
                positive(&format!("{a}.sync_gain_per_s"), self.sync_gain_per_s)?;
                // Each step shrinks the followers' disagreement by 1 − γ N dt.
                let per_step = self.sync_gain_per_s * f64::from(team.n) * team.dt_s;
                if per_step >= 1.0 {
                    return err(
                        format!("{a}.sync_gain_per_s"),
                        format!(
                            "γ·N·dt = {per_step:.3} for N = {} robots at dt = {} s: the sampled consensus \
                             overshoots (it diverges at 2); use γ < {:.4e}",
                            team.n,
                            team.dt_s,
                            1.0 / (f64::from(team.n) * team.dt_s)
                        ),
                    );
                }
            }
            ForceAntsLaw::Kinematic => {
                non_negative(&format!("{a}.follower_force_n"), self.follower_force_n)?;
                non_negative(&format!("{a}.follower_time_s"), self.follower_time_s)?;
                non_negative(&format!("{a}.min_speed_m_s"), self.min_speed_m_s)?;
            }
        }
        Ok(())
    }

    fn warnings(&self, setup: &Setup<'_>) -> Vec<Warning> {
        let mut w = Vec::new();
        if self.law == ForceAntsLaw::Consensus {
            if setup.friction.coulomb_n > 0.0 {
                w.push(Warning::new(
"coulomb_unmodelled", format!(
                    "friction.coulomb_n = {} N: the consensus law reads the team's force as M a + c v, \
                     without kinetic friction, so the followers under-push by its share (the kinematic \
                     law is the papers' law for friction-dominated loads)",
                    setup.friction.coulomb_n
                )));
            }
            w.extend(rotation_warning(self, setup).map(|t| Warning::new("rotation_amplified", t)));
            w.extend(
                noise_warning(self, setup).map(|t| Warning::new("velocity_noise_amplified", t)),
            );
        }
        w
    }

    /// Nothing estimated is vouched for (the robots estimate only the team's total force, which
    /// they act on at once). The goal, for the consensus law with steering: the load's velocity
    /// within 2 % of v_des (relative), over the last [`GOAL_WINDOW_S`] of a run at least
    /// [`GOAL_FROM_S`] long — the page's loops settle in 4.6 s (plank) and 6.1 s (piano), and a
    /// counted crash re-synchronises within a second. The kinematic law has no goal it must
    /// reach: its page predicts its speed, below v_des ((N − 1) F̄ + k_L (v_des − v) = c v).
    fn judging(&self, _team: &Team<'_>) -> Judging {
        let v = Vector2::from(self.v_des_m_s).norm();
        if self.law != ForceAntsLaw::Consensus || self.steer_gain_n_per_m <= 0.0 || v <= 0.0 {
            return Judging::default();
        }
        Judging {
            checks: Vec::new(),
            goals: vec![Goal {
                name: "velocity",
                what: format!(
                    "the load's centre of mass at v_des = ({}, {}) m/s, within 2 %",
                    self.v_des_m_s[0], self.v_des_m_s[1]
                ),
                measure: GoalMeasure::Velocity {
                    v_des_m_s: self.v_des_m_s,
                    relative: true,
                },
                tolerance: 0.02,
                unit: "1",
                from_s: GOAL_FROM_S,
                window_s: GOAL_WINDOW_S,
                due: None,
            }],
            detection_s: 0.0,
        }
    }

    fn probes(&self, n: usize) -> Vec<ProbeSpec> {
        ForceAntsAgent::probe_specs(n)
    }

    fn footprint(&self, _setup: &Setup<'_>) -> Footprint {
        Footprint::of::<ForceAntsAgent>()
    }

    fn launch(&self, setup: &Setup<'_>, launch: Launch<'_>) -> Result<Launched, CoreError> {
        let shared = ForceAntsAgent::shared(config(self, setup));
        launch.agents(|i| {
            let role = if i == self.leader {
                Role::Leader
            } else {
                Role::Follower
            };
            // A follower's own start, from its own stream (the leader starts from its law).
            let f0 = if role == Role::Follower && self.initial_force_n > 0.0 {
                let a: f64 = rng_for(setup.seed, Stream::AgentInit, u64::from(i)).random::<f64>()
                    * std::f64::consts::TAU;
                Vector2::new(a.cos(), a.sin()) * self.initial_force_n
            } else {
                Vector2::zeros()
            };
            ForceAntsAgent::new(&setup.context(i), role, &shared, f0)
        })
    }
}

/// The velocity goal is judged in runs at least this long (s)…
const GOAL_FROM_S: f64 = 10.0;
/// …over their last this long (s).
const GOAL_WINDOW_S: f64 = 5.0;

/// Everything the team moves: the load and the robots' own masses.
fn moved_mass_kg(setup: &Setup<'_>) -> f64 {
    setup.load.mass_kg + setup.mounts.iter().map(|m| m.mass_kg).sum::<f64>()
}

/// The team's constants: the section, with the followers' load model filled from the scenario
/// where the section leaves it out (the load and the robots they stand on, and the ground's
/// viscous friction — what a model-based follower is given).
#[must_use]
pub fn config(spec: &ForceAntsSpec, setup: &Setup<'_>) -> ForceAntsConfig {
    ForceAntsConfig {
        law: spec.law,
        dt_s: setup.dt_s,
        n: setup.n(),
        model_mass_kg: spec.model_mass_kg.unwrap_or_else(|| moved_mass_kg(setup)),
        model_viscous_n_s_per_m: spec
            .model_viscous_n_s_per_m
            .unwrap_or(setup.friction.viscous_n_s_per_m),
        sync_gain_per_s: spec.sync_gain_per_s,
        follower_force_n: spec.follower_force_n,
        follower_time_s: spec.follower_time_s,
        min_speed_m_s: spec.min_speed_m_s,
        v_des_m_s: Vector2::from(spec.v_des_m_s),
        steer_gain_n_per_m: spec.steer_gain_n_per_m,
        leader_gain_n_s_m: spec.leader_gain_n_s_m,
        leader_max_force_n: spec.leader_max_force_n,
    }
}

/// Velocity noise reaches the consensus law through the differenced velocity in
/// S_i = M (v_i[k] − v_i[k−1])/dt + c v_i[k−1]. Filtered by the law, f[k+1] = a f[k] + γ dt S[k]
/// with a = 1 − γ N dt, white noise of std σ per axis leaves each robot's force with a
/// stationary noise of std γ M σ √(2 / (1 + a)) per axis — independent of dt, and independent
/// from robot to robot, so the forces no longer agree. Set against each robot's share
/// c ‖v_des‖ / N of the force that holds the goal speed: above 5 % the alignment is visibly
/// off (the 20-robot plank: 10 % at σ = 1 mm/s, forces 14° apart; 100 % at 1 cm/s). Measured:
/// the disagreement's std is 0.0101 N against 0.0105 predicted at σ = 1 mm/s
/// (docs/reproductions/force-ants.md).
fn noise_warning(spec: &ForceAntsSpec, setup: &Setup<'_>) -> Option<String> {
    let sigma = setup.velocity_noise_std_m_s;
    if sigma <= 0.0 {
        return None;
    }
    let c = config(spec, setup);
    let a = 1.0 - c.sync_gain_per_s * c.n as f64 * c.dt_s;
    let noise_n = c.sync_gain_per_s * c.model_mass_kg * sigma * (2.0 / (1.0 + a)).sqrt();
    if noise_n <= 0.0 {
        return None;
    }
    let share_n = setup.friction.viscous_n_s_per_m * c.v_des_m_s.norm() / c.n as f64;
    let ratio = noise_n / share_n;
    (ratio >= 0.05).then(|| {
        format!(
            "noise.velocity_std_m_s = {sigma} m/s: the consensus law differentiates the measured \
             velocity, which leaves each robot's force with an independent noise of ≈ {noise_n:.3} N \
             per axis (γ M σ), {:.0} % of its share of the force at the goal speed ({share_n:.3} N): \
             the forces do not align; lower sync_gain_per_s, or use the kinematic law",
            100.0 * ratio
        )
    })
}

/// The consensus law amplifies rotation where the robots stand far from the centre of mass.
/// A robot at r_i (from the system's centre of mass) reads M a_i + c v_i, which a turning load
/// biases by M (α r_i^⊥ − ω² r_i) + c ω r_i^⊥; with the forces settled at S_i/N their torque
/// adds (M α + c ω) ⟨r²⟩ to the load's (⟨r²⟩ the robots' mean squared distance), so
/// (J − M ⟨r²⟩) α = −(c_w − c ⟨r²⟩) ω + the leader's steering torque: a spin decays only while
/// J > M ⟨r²⟩ and c_w > c ⟨r²⟩ (M, c the robots' model, J, c_w the load's; the robots'
/// centroid at the centre of mass).
fn rotation_warning(spec: &ForceAntsSpec, setup: &Setup<'_>) -> Option<String> {
    let n = setup.n();
    if n < 2 {
        return None;
    }
    let c = config(spec, setup);
    let m_true = moved_mass_kg(setup);
    let com = (setup.load.com_in_body_m * setup.load.mass_kg
        + setup
            .mounts
            .iter()
            .map(|m| m.attach_in_body * m.mass_kg)
            .sum::<Vector2<f64>>())
        / m_true;
    let j = setup.load.inertia_kg_m2
        + setup.load.mass_kg * (setup.load.com_in_body_m - com).norm_squared()
        + setup
            .mounts
            .iter()
            .map(|m| m.mass_kg * (m.attach_in_body - com).norm_squared())
            .sum::<f64>();
    let r2 = setup
        .mounts
        .iter()
        .map(|m| (m.attach_in_body - com).norm_squared())
        .sum::<f64>()
        / n as f64;
    let inertia_margin = j - c.model_mass_kg * r2;
    let c_w = setup.friction.viscous_n_m_s_per_rad;
    let damping_margin = c_w - c.model_viscous_n_s_per_m * r2;
    (inertia_margin <= 0.0 || damping_margin < 0.0).then(|| {
        format!(
            "the robots stand ⟨r²⟩ = {r2:.4} m² from the centre of mass on average: their consensus \
             amplifies rotation (J = {j:.4} kg·m² against M·⟨r²⟩ = {:.4}; c_w = {c_w:.4} N·m·s against \
             c·⟨r²⟩ = {:.4}), so a spin grows instead of decaying; place them closer to the centre of \
             mass or give the load more rotational friction",
            c.model_mass_kg * r2,
            c.model_viscous_n_s_per_m * r2
        )
    })
}
