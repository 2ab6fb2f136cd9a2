//! What a scenario says about `force_ants`: which follower law, who leads and where to, the
//! gains, and the load model the followers are given.

use serde::{Deserialize, Serialize};

/// The followers' law (see [`super::law`]).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ForceAntsLaw {
    /// Force consensus through the load (the papers' class "large objects, inertia and viscous
    /// friction dominate"): every robot reads the team's total force off the motion it
    /// measures (M a + c v) and moves its own force towards its share of it; the leader adds
    /// its steering.
    #[default]
    Consensus,
    /// Alignment with the measured velocity (the class "small objects, kinetic friction
    /// dominates"): each follower turns and scales its force towards a fixed magnitude along
    /// the velocity it measures.
    Kinematic,
}

/// The `force_ants` section. Every key is optional.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ForceAntsSpec {
    pub law: ForceAntsLaw,
    /// The robot that knows the goal.
    pub leader: u32,
    /// The leader's goal: the load's velocity it steers to, world frame (m/s).
    pub v_des_m_s: [f64; 2],
    /// Consensus: the leader runs the followers' law and steers the synchronised team by
    /// adding k_s (v_des − v_L) to the rate of its own force (N/m = (N/s)/(m/s)); the team's
    /// total force then changes at exactly that rate, an integral of the velocity error.
    pub steer_gain_n_per_m: f64,
    /// Kinematic: the leader's velocity feedback f_L = k_L (v_des − v_L) (N·s/m).
    pub leader_gain_n_s_m: f64,
    /// Kinematic: the most force the leader applies (N); none: unbounded.
    pub leader_max_force_n: Option<f64>,
    /// Consensus: γ of f_i' = γ (M a_i + c v_i − N f_i) (1/s per robot). The followers'
    /// forces then agree at the rate γ N; the sampled law needs γ·N·dt < 1.
    pub sync_gain_per_s: f64,
    /// Kinematic: the magnitude every follower pushes with, along the velocity it measures (N).
    pub follower_force_n: f64,
    /// Kinematic: the time constant τ of f_i' = (u_i − f_i)/τ (s).
    pub follower_time_s: f64,
    /// Kinematic: below this speed the follower's target shrinks linearly to zero (m/s): the
    /// direction of a near-zero velocity is noise.
    pub min_speed_m_s: f64,
    /// Each follower starts pushing with a force of this magnitude in a direction of its own
    /// (uniform, drawn from its own stream of the scenario's seed) (N): the unaligned start the
    /// papers' synchronisation claim is about. 0: every follower starts at rest.
    pub initial_force_n: f64,
    /// Consensus: the mass M the followers assume for everything the team moves (kg); none:
    /// the scenario's load plus the robots.
    pub model_mass_kg: Option<f64>,
    /// Consensus: the viscous ground friction c the followers assume (N·s/m); none: the
    /// scenario's `friction.viscous_n_s_per_m`.
    pub model_viscous_n_s_per_m: Option<f64>,
}

impl Default for ForceAntsSpec {
    fn default() -> Self {
        Self {
            law: ForceAntsLaw::Consensus,
            leader: 0,
            v_des_m_s: [0.1, 0.0],
            steer_gain_n_per_m: 5.0,
            leader_gain_n_s_m: 2.0,
            leader_max_force_n: None,
            sync_gain_per_s: 0.5,
            follower_force_n: 0.5,
            follower_time_s: 0.5,
            min_speed_m_s: 0.01,
            initial_force_n: 0.0,
            model_mass_kg: None,
            model_viscous_n_s_per_m: None,
        }
    }
}
