//! What a scenario says about the `franchi` algorithm: the mode, the phases and their
//! excitation, the estimator gains and the tracking task. Every robot gets the same copy; it
//! holds nothing about the load, the team or the graph.

use serde::{Deserialize, Serialize};

/// `ideal`: the partially decentralized law of the slides fed with the true values (the
/// baseline). `estimated`: the same law fed with the robot's own estimates (fully
/// decentralized).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum FranchiMode {
    #[default]
    Estimated,
    Ideal,
}

/// Durations of the identification phases, in order; tracking runs after the last one until
/// the end of the run. See `docs/reproductions/franchi.md` for why this order.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct FranchiPhases {
    /// Spin the load up and learn the kinematics: z_ij, z_i, ω, n, Σ‖z_i‖².
    pub spin_s: f64,
    /// Apply f_i = k_z(t) z_i^⊥ (zero net force) and learn J⁻¹.
    pub inertia_s: f64,
    /// Apply a common rotating force (Σ f ≠ 0 while ω ≠ 0) and observe z_C.
    pub observe_s: f64,
    /// Keep that excitation and learn m⁻¹ (the observer keeps running).
    pub mass_s: f64,
    /// How many times a phase may be extended when the team has not settled by its end (each
    /// time by its last whole excitation periods, or half the spin): a robot whose estimate of the
    /// phase is not ready shortly before the end asks, the ask floods, and every robot extends
    /// at the same step (`agent/extend.rs`). 0: the durations above, fixed.
    pub max_extensions: u32,
}

impl Default for FranchiPhases {
    fn default() -> Self {
        Self {
            spin_s: 20.0,
            inertia_s: 10.0,
            observe_s: 15.0,
            mass_s: 10.0,
            max_extensions: 6,
        }
    }
}

impl FranchiPhases {
    /// The planned duration of an identification phase (0 for the others).
    #[must_use]
    pub fn duration_s(&self, phase: super::phase::Phase) -> f64 {
        use super::phase::Phase;
        match phase {
            Phase::Spin => self.spin_s,
            Phase::Inertia => self.inertia_s,
            Phase::Observe => self.observe_s,
            Phase::Mass => self.mass_s,
            Phase::Track | Phase::Settle => 0.0,
        }
    }

    /// Time at which tracking starts.
    #[must_use]
    pub fn identification_s(&self) -> f64 {
        self.spin_s + self.inertia_s + self.observe_s + self.mass_s
    }
}

/// How the team excites the load during identification.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct FranchiExcitation {
    /// The one bit the team is told: +1 if the identification spin is counter-clockwise, −1 if
    /// clockwise. Velocities alone cannot tell a load spinning at ω from the same load turned
    /// by π spinning at −ω (every v_Ci is the same), so this bit fixes the sign of ω and of
    /// every z.
    pub spin_sign: f64,
    /// Starting gain k_s (N·s/m) of the spin-up law f_i = k_s g Σ_j w_ij (v_Ci − v_Cj)
    /// (`control::spin_force_relative`). Its torque is k_s g ω Σ_edges w_ij ‖z_ij‖², which no
    /// robot knows, and the load's J is unknown too: the gain doubles every
    /// `spin_gain_doubling_s` on the common clock until some robot sees |ω̂| reach half the
    /// target, and is held from that step on (flooded, so every robot holds the same gain).
    /// Starting small keeps a light load's spin loop stable; doubling reaches a heavy one's.
    pub spin_gain_n_s_m: f64,
    /// Seconds per doubling of the spin-up gain (0: a fixed gain).
    pub spin_gain_doubling_s: f64,
    /// c: sets the spin the spin-up holds, |ω| = c / 0.5 m (the rms speed of contacts 0.5 m
    /// from their centroid; 0.3 rad/s by default).
    pub spin_speed_m_s: f64,
    /// Gain c (N·m·s/rad) of the spin hold τ_h = c (ω_ref − ω̂) that the team adds, through
    /// zero-sum forces τ_h/Σ‖z_i‖² · z_i^⊥, in the observe and mass phases (ω_ref: ω̂ when the
    /// spin phase ended). It keeps ω away from 0 and from locking onto the rotating force; the
    /// torque is known to every robot, so η accounts for it.
    pub spin_hold_n_m_s: f64,
    /// Amplitude τ₀ of the torque k_z(t) Σ‖z_i‖² = τ₀ sin(2πt/T) of the inertia phase.
    pub inertia_torque_n_m: f64,
    pub inertia_period_s: f64,
    /// Magnitude of the total force F (team sum) of the observe and mass phases, rotating in
    /// the world frame: F (cos 2πt/T, sin 2πt/T); each robot applies F/n̂.
    pub force_n: f64,
    pub force_period_s: f64,
    /// The load's peak speed the excitation aims to stay under (m/s): the torque and the force
    /// above are scaled each period by a power of two the team agrees on, from the response it
    /// measures (`agent/amplitude.rs`): the centroid circles at up to half this, ω swings by up
    /// to half the spin. 0: the amplitudes above, fixed (the slides').
    pub max_speed_m_s: f64,
}

impl Default for FranchiExcitation {
    fn default() -> Self {
        Self {
            spin_sign: 1.0,
            spin_gain_n_s_m: 0.02,
            spin_gain_doubling_s: 1.0,
            spin_speed_m_s: 0.15,
            spin_hold_n_m_s: 2.0,
            inertia_torque_n_m: 0.05,
            inertia_period_s: 4.0,
            force_n: 1.0,
            force_period_s: 5.0,
            max_speed_m_s: 0.5,
        }
    }
}

/// Estimator gains and thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct FranchiEstimator {
    /// Filter gain k_f (1/s) of the filtered least squares of J⁻¹ and m⁻¹.
    pub lls_k_f: f64,
    /// Filter gain k_f (1/s) of the fit of d_ij. Its measurement (the axis angle) is noisy
    /// sample by sample while its signal grows with the window: a long window (small k_f, the
    /// filter then nearly integrates) uses the noise best.
    pub pair_k_f: f64,
    /// A relative contact velocity ‖ż_ij‖ below this carries no usable direction: the axis of
    /// z_ij is then predicted, not measured. A floor: the gate is also 4 √2 σ̂, from the robot's
    /// own estimate σ̂ of its velocity noise (`pair::ACQUIRE_SNR`), whichever is higher.
    pub min_rel_speed_m_s: f64,
    /// Time constant (s) of the α-β tracker of the axis of z_ij: 0 trusts each sample; larger
    /// averages the noise over about that long. In time, not in samples, so that a run at a
    /// finer dt averages over the same span (its per-sample gain is a = 1 − e^(−dt/τ), the
    /// rate gain a²/(2 − a)).
    pub axis_time_s: f64,
    /// Time constant (s) of the α-β tracker of ω̂ (0: each step's least-squares value). Only
    /// what acts in real time reads ω̂ (forces, the turning of estimates); the fits take the
    /// unfiltered value, so a slow tracker costs them no lag.
    pub omega_time_s: f64,
    /// Seconds a pair must have been tracked before its samples feed the fit of d_ij (lets the
    /// tracker's transient pass: "start the filters before the data you fit").
    pub warmup_s: f64,
    /// Gain k_e (1/s) of the z_C observer. Not given: 2‖f̄‖, from the excitation the team
    /// applies (f̄ = Ĵ⁻¹ Σ f): the observer's error exchanges energy between z_C and ω at a rate
    /// ‖f̄‖ and loses it only through k_e, so a gain far below ‖f̄‖ leaves it ringing and one far
    /// above slaves ω and slows z_C (rate ≈ ‖f̄‖²/k_e); near 2‖f̄‖ it converges fastest for any
    /// load (measured: the certified bound after the reproduction's observe phase).
    pub observer_k_e: Option<f64>,
    /// Steps between a velocity sample and its use, at least the channel's delay: a robot pairs
    /// its own velocity of step s with a neighbour's of the same step. Not given: derived from
    /// the channel ([`FranchiEstimator::delay_for`]).
    pub delay_steps: Option<u32>,
    /// Steps without any message from a neighbour after which the neighbour is taken as gone
    /// (crashed, or its link failed) and the link is dropped at this end. Not given: derived
    /// from the channel so that lost messages alone almost never reach it
    /// ([`FranchiEstimator::silence_for`]).
    pub silence_steps: Option<u32>,
    /// After the team's membership changes, the time its averages and its centroid get to
    /// re-converge among the survivors before identification resumes (s).
    pub settle_s: f64,
    /// What a robot must be able to show before it vouches for an estimate (sets its `valid`
    /// bit; see `agent/vouch.rs`): m, J and Σ‖z_i‖² settled to this relative change…
    pub accuracy_rel: f64,
    /// …and z_i, z_C to this distance (m); z_C's certified error bound below it too.
    pub accuracy_z_m: f64,
    /// The prior the z_C observer's certificate starts from: the load's centre of mass is at
    /// most this far from the contacts' centroid (m).
    pub com_prior_m: f64,
}

/// A sample of step s is repeated in the messages of steps s … s + HISTORY − 1.
const REPEATS: u32 = super::msg::HISTORY as u32;

impl FranchiEstimator {
    /// The per-sample gain of a tracker with time constant `tau_s` at step `dt_s`: the
    /// discrete first-order lag a = 1 − e^(−dt/τ) (1 for τ = 0: trust each sample).
    #[must_use]
    pub fn per_sample_gain(tau_s: f64, dt_s: f64) -> f64 {
        if tau_s > 0.0 {
            -(-dt_s / tau_s).exp_m1()
        } else {
            1.0
        }
    }

    /// The fewest steps between a sample and its use that the channel allows: a sample of step
    /// s sent in round 0 arrives in round sR + L; it is used at the end of step s + D, round
    /// (s + D)R + R − 1.
    #[must_use]
    pub fn min_delay(latency_rounds: u32, rounds_per_step: u32) -> u32 {
        let r = rounds_per_step.max(1);
        (latency_rounds + 1).saturating_sub(r).div_ceil(r).max(1)
    }

    /// The most: a pair tracker holds `pair::SLOTS` samples.
    #[must_use]
    pub fn max_delay() -> u32 {
        (super::pair::SLOTS - 1) as u32
    }

    /// `delay_steps` as given, or derived: the channel's minimum, and on a lossy channel every
    /// repeat of a sample given its chance to arrive before the sample is used (a sample is then
    /// missing with probability p^HISTORY instead of p; a missing sample restarts the pair's
    /// fit).
    #[must_use]
    pub fn delay_for(&self, latency_rounds: u32, rounds_per_step: u32, drop_prob: f64) -> u32 {
        self.delay_steps.unwrap_or_else(|| {
            let need = Self::min_delay(latency_rounds, rounds_per_step);
            let extra = if drop_prob > 0.0 { REPEATS - 1 } else { 0 };
            (need + extra).min(Self::max_delay()).max(need)
        })
    }

    /// `silence_steps` as given, or derived: a live neighbour is silent for r rounds with
    /// probability p^r (p = drop_prob); r is chosen so that p^r ≤ 10⁻¹², then the latency and
    /// one step of margin are added. Without drops: the latency and three steps.
    #[must_use]
    pub fn silence_for(&self, latency_rounds: u32, rounds_per_step: u32, drop_prob: f64) -> u32 {
        self.silence_steps.unwrap_or_else(|| {
            let r = f64::from(rounds_per_step.max(1));
            let quiet_rounds = if drop_prob > 0.0 && drop_prob < 1.0 {
                ((1e-12f64).ln() / drop_prob.ln()).ceil()
            } else {
                2.0 * r
            };
            let steps = ((quiet_rounds + f64::from(latency_rounds)) / r).ceil() + 1.0;
            steps.clamp(3.0, f64::from(u32::MAX)) as u32
        })
    }
}

impl Default for FranchiEstimator {
    fn default() -> Self {
        Self {
            lls_k_f: 2.0,
            pair_k_f: 1.0,
            min_rel_speed_m_s: 1e-3,
            axis_time_s: 0.0,
            omega_time_s: 0.0,
            warmup_s: 2.0,
            observer_k_e: None,
            delay_steps: None,
            silence_steps: None,
            settle_s: 5.0,
            accuracy_rel: 0.02,
            accuracy_z_m: 0.005,
            com_prior_m: 3.0,
        }
    }
}

/// The tracking task and the gains of the control law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct FranchiControl {
    /// k_v (1/s) in u_C = v̇_C^d + k_v (v_C^d − v_C).
    pub k_v: f64,
    /// k_ω (1/s) in u_ω = ω̇^d + k_ω (ω^d − ω).
    pub k_w: f64,
    /// Desired velocity of the centre of mass, world frame.
    pub v_des_m_s: [f64; 2],
    pub omega_des_rad_s: f64,
}

impl Default for FranchiControl {
    fn default() -> Self {
        Self {
            k_v: 1.0,
            k_w: 1.0,
            v_des_m_s: [0.2, 0.0],
            omega_des_rad_s: 0.0,
        }
    }
}

/// The `franchi` algorithm's section of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct FranchiSpec {
    pub mode: FranchiMode,
    pub phases: FranchiPhases,
    pub excitation: FranchiExcitation,
    pub estimator: FranchiEstimator,
    pub control: FranchiControl,
}
