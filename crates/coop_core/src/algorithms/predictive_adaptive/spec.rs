//! What a scenario says about the `predictive_adaptive` algorithm (the predictive-adaptive
//! paper, planar: `docs/reproductions/predictive-adaptive-equations.md`): who coordinates, the
//! load's move, the gains, the least-squares priors Γ(0), the desired internal wrenches and the
//! errors the robots start from.
//!
//! The paper gives no numeric gain, no Γ(0) and no simulation (the equations page, §0 and §11):
//! every default below is ours, chosen for the planar arms of the task at dt = 1 ms, and
//! says why.

use crate::algorithms::el_observer::spec::MoveSpec;
use serde::{Deserialize, Serialize};

/// Every gain of the control law (42)–(47), the filter (24)–(30) and the null-space term of
/// the equations page §9.
///
/// K_p = diag(k_p, k_p, k_p_phi) and K_v = diag(k_v, k_v, k_v_phi) act on the load error
/// e = z − z_d (m, m, rad). Computed torque makes them accelerations per unit error, so their
/// discrete-time limits do not depend on the arms' inertias (unlike el_observer's joint-space
/// k_q): the PD on held torques is stable for k_v·dt < 2 and k_p·dt² + 2k_v·dt < 4 (§8.5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PredictiveAdaptiveGains {
    /// K_p on x, y (s⁻²). Paper: none. 100 s⁻² with k_v = 20 s⁻¹ is critically damped at
    /// ω_n = 10 rad/s: far below the wrist's contact mode (≈ 80–260 rad/s for the compliant
    /// grasps of the tests), so the tools follow the load as the rigid-grasp proof assumes, and
    /// k_p·dt² + 2k_v·dt = 0.04 ≪ 4 at dt = 1 ms.
    pub k_p: f64,
    /// K_p on φ (s⁻²): as k_p.
    pub k_p_phi: f64,
    /// K_v on ẋ, ẏ (s⁻¹). 20: critical damping with k_p = 100; k_v·dt = 0.02 ≪ 2.
    pub k_v: f64,
    /// K_v on ω (s⁻¹).
    pub k_v_phi: f64,
    /// λ_f of the filter λ_f/(D + λ_f) applied to every signal of (23)–(30) (s⁻¹). Paper: a
    /// "known positive constant". The filtered regressor contains λ_f (Y_p − ℱY_p), a high pass
    /// of the measured momentum regressor, so velocity noise reaches Y_1f, Y_2f with gain λ_f
    /// and — errors in variables — pulls the least-squares estimates towards zero at a rate
    /// ∝ λ_f² σ_q̇². The task's accelerations (≤ 0.1 m/s², content below 1 rad/s) pass any
    /// λ_f ≳ 1 s⁻¹; 2 s⁻¹ keeps the noise part of Y_f near 0.004 m/s² for σ_q̇ = 0.002.
    /// The equations page suggests 10 s⁻¹: on the task that also meets every target,
    /// with a larger peak error during the move (0.67 mm against 0.43 mm, measured).
    /// λ_f·dt ≤ 0.1 is warned about otherwise (§8.5).
    pub lambda_f: f64,
    /// K_I = k_i·I of the internal-force integral (43) (s⁻¹). With the integral fed by the
    /// measured e_f of the previous step, e_f[k] = (1 − k_i·dt) e_f[k−1] + …: stable for
    /// k_i·dt < 2, monotone for < 1; noise σ_F leaves ≈ σ_F √(k_i·dt/(2 − k_i·dt)) per component
    /// (0.014 N for σ_F = 0.2 N). 10 s⁻¹: a 0.1 s time constant, far below the contact mode.
    pub k_i: f64,
    /// Null-space damping of redundant arms (§9), an acceleration gain (s⁻¹): the arm's own
    /// motion that leaves its tool still is given q̈_N = −k_null_v q̇ − k_null_p (θ − θ₀),
    /// projected by (I − J̄J) through Ĥ so the task never sees it. Not in the paper (its arms are
    /// non-redundant). 10 s⁻¹: k·dt = 0.01.
    pub k_null_v: f64,
    /// Null-space posture stiffness on the arm joints (s⁻²), towards their first reading θ₀:
    /// without it the bases do not follow the load (their null-space motion is unopposed).
    /// 25 s⁻² with k_null_v = 10: critically damped at 5 rad/s.
    pub k_null_p: f64,
}

impl Default for PredictiveAdaptiveGains {
    fn default() -> Self {
        Self {
            k_p: 100.0,
            k_p_phi: 100.0,
            k_v: 20.0,
            k_v_phi: 20.0,
            lambda_f: 2.0,
            k_i: 10.0,
            k_null_v: 10.0,
            k_null_p: 25.0,
        }
    }
}

/// Γ_1(0), Γ_2(0) of (33), (35): the prior covariance of the least squares, diagonal,
/// Γ_jj(0) = δ_j² / w with δ_j the expected error of the initial estimate of parameter j
/// (`rel` times its magnitude) and w the weight of that prior in the units of |e_p|²·s: the
/// prior counts as much as w/σ_e² seconds of data with a prediction-error noise floor σ_e.
/// In information form Γ⁻¹(t) = Γ⁻¹(0) + ∫ Y_fᵀY_f, so w decides how fast data overrule the
/// initial guess, and how little pure noise (at rest, Y_f is noise only) can drag it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct LeastSquaresPrior {
    /// δ_j / |π̂_j(0)|. 0.3: twice the default model error, so the truth lies within one
    /// standard deviation of the prior.
    pub rel: f64,
    /// w of every robot's (32)–(33) ((N or N·m)²·s). A robot's e_p1 noise floor is
    /// ≈ λ_f σ_q̇ × its total mass ≈ 0.1 N (measured at rest: 0.13 N rms); 0.1 N²·s counts like
    /// 10 s of it, so a second at rest drags the mass estimates by ≈ 1 % (measured: base mass
    /// −1.2 %, link masses −0.1…−0.3 %) while the move's accelerations (∫a² ≈ 0.05 m²s⁻³ per
    /// robot) still dominate for the base mass. 100× weaker (0.001) lets noise drag π̂ to the
    /// edge of C_r: thousands of refused updates (measured).
    pub robot_weight: f64,
    /// w of the load's (34)–(35) ((N or N·m)²·s). The load's e_p2 floor is smaller
    /// (≈ 0.015 N; measured at rest 0.017 N rms), and its mass signal (m a ≈ 0.3 N) too:
    /// 0.01 N²·s.
    pub load_weight: f64,
}

impl Default for LeastSquaresPrior {
    fn default() -> Self {
        Self {
            rel: 0.3,
            robot_weight: 0.1,
            load_weight: 0.01,
        }
    }
}

/// The `predictive_adaptive` section of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PredictiveAdaptiveSpec {
    /// The coordinating robot: the centre of the star graph. It alone knows the reference,
    /// the desired internal wrenches, the grasp geometry of every robot and the load's initial
    /// estimate (the paper's centralized assumption, named here).
    #[serde(default)]
    pub coordinator: u32,
    /// z_d(t): the rest-to-rest move of the load's body-frame origin O (the point the robots'
    /// `attach_m` are measured from), with the septic time law (C³ ⊃ the C² the paper needs).
    pub reference: MoveSpec,
    #[serde(default)]
    pub gains: PredictiveAdaptiveGains,
    #[serde(default)]
    pub prior: LeastSquaresPrior,
    /// F_I,d: each robot's desired internal wrench on the load (f_x, f_y, τ) in the load's body
    /// frame, the moment about O. Their sum must be zero: that is exactly F_I,d ∈ 𝒩(G) (the
    /// equations page, §3). Default: zero.
    #[serde(default)]
    pub internal_wrench_desired: Vec<[f64; 3]>,
    /// Relative error of each robot's dynamic model ([`crate::model::ArmModel::perturbed`];
    /// the task: 15 %), and of the load's initial estimate when not given below.
    #[serde(default = "model_error")]
    pub model_error: f64,
    /// P̂_2(0): the load's mass and its inertia about O as the coordinator first believes them
    /// (its centre of mass is first believed at O). Default: the scenario's values times
    /// (1 − model_error).
    #[serde(default)]
    pub object_mass_kg: Option<f64>,
    #[serde(default)]
    pub object_inertia_kg_m2: Option<f64>,
    /// Run the least squares (32)–(35). Off: the estimates stay at their initial values and the
    /// law is computed torque with a fixed model (a baseline, and a test oracle with
    /// `model_error = 0`).
    #[serde(default = "yes")]
    pub adapt: bool,
}

fn model_error() -> f64 {
    0.15
}

fn yes() -> bool {
    true
}
