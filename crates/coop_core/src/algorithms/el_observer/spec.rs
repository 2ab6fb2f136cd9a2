//! What a scenario says about the `el_observer` algorithm (the distributed-observer paper,
//! planar: `docs/reproductions/el-observer-equations.md`): the case, the reference and who
//! knows it, the gains, and the desired internal forces.

use serde::{Deserialize, Serialize};

/// Section VII's two cases.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ElObserverMode {
    /// Case 1: pure kinematic control of σ = [σ₁; σ₂] (absolute and relative task, (46)–(49)),
    /// u_f = 0 and Δτ_i of Theorem 5.1.
    Kinematic,
    /// Case 2: σ = σ₁ only, with the internal-force estimate (36)–(40) and the interaction
    /// control (41)–(45).
    #[default]
    Interaction,
}

/// Δτ_i of the pure kinematic case: Theorem 5.1 cancels the measured wrench (J_iᵀ h_i, the
/// default); the Section VII text sets it to zero. See the equations page, §8. With the wrench
/// cancelled nothing opposes internal forces (a loop of gain one on them): a grasp-geometry
/// error becomes a squeeze of K·δ, as the paper's Fig. 7 shows; with zero the velocity loop
/// k_q alone opposes the wrist springs and internal forces stay small.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum KinematicDtau {
    #[default]
    Wrench,
    Zero,
}

/// The task reference σ₁,d(t): a rest-to-rest move of the load point from `from` to `to`
/// (x, y, φ) with the septic time law s(τ) = 35τ⁴ − 84τ⁵ + 70τ⁶ − 20τ⁷ (C³: zero velocity,
/// acceleration and jerk at both ends, as Theorem 4.2 needs), over [t0_s, t0_s + duration_s].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MoveSpec {
    pub from: [f64; 3],
    pub to: [f64; 3],
    #[serde(default = "one_s")]
    pub t0_s: f64,
    pub duration_s: f64,
}

fn one_s() -> f64 {
    1.0
}

/// Every gain, with Section VII's values where the paper gives them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ElObserverGains {
    /// k_o of the global state observer (17).
    pub k_o: f64,
    /// k_c of γ = ζ − k_c σ(x̂) (Table I, (18)).
    pub k_c: f64,
    /// k₁ (on the boundary-layer sign of the position-level error) and k₂ (on sig^½ of the
    /// velocity-level error) of the finite-time reference estimate (15); the paper gives no
    /// values. k₁ must exceed max |ζ̈_d|.
    pub k_1: f64,
    pub k_2: f64,
    /// Boundary layer ε_s replacing sign(s) by sat(s/ε_s) (discrete time).
    pub boundary_layer: f64,
    /// K_π = k_pi·I of the parameter update (25).
    pub k_pi: f64,
    /// k_q of the control law (24). The paper uses 80 on 6-DOF industrial arms; explicit
    /// velocity feedback of gain k on an inertia m is stable only for k·dt/m < 2; with the
    /// planar arms' smallest model inertia (≈ 0.0065 kg·m²) at dt = 1 ms validation allows
    /// k_q·dt/m < 1.5, i.e. k_q < 9.7: default 8.
    pub k_q: f64,
    /// k_n of the null-space term (50).
    pub k_n: f64,
    /// K = k_momentum·I of the momentum observer (36). The paper uses 300 rad/s. The
    /// observer takes the robot's own load-point velocity for the load's, which holds only
    /// below the wrist's contact mode (≈ 80–260 rad/s for the compliant grasps here): above it
    /// the robot's own light motion reads as load momentum and the loop diverges. Default 30.
    pub k_momentum: f64,
    /// k_f of the force integral (41) and (43).
    pub k_f: f64,
    /// ε of the adaptive robust gain (45).
    pub epsilon: f64,
}

impl Default for ElObserverGains {
    fn default() -> Self {
        Self {
            k_o: 10.0,
            k_c: 4.0,
            k_1: 4.0,
            k_2: 2.0,
            boundary_layer: 1e-3,
            k_pi: 150.0,
            k_q: 8.0,
            k_n: 5.0,
            k_momentum: 30.0,
            k_f: 0.01,
            epsilon: 1e-3,
        }
    }
}

/// The `el_observer` section of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ElObserverSpec {
    #[serde(default)]
    pub mode: ElObserverMode,
    /// The load point's move σ₁,d(t).
    pub reference: MoveSpec,
    /// Robots that know σ_d (b_i = 1); at least one.
    #[serde(default = "leader")]
    pub leaders: Vec<u32>,
    #[serde(default)]
    pub gains: ElObserverGains,
    #[serde(default)]
    pub kinematic_dtau: KinematicDtau,
    /// Desired internal wrench of each robot (world frame, at the load point): (f_x, f_y, τ).
    /// Their sum must be zero (internal forces do no work on the load). Default: zero.
    #[serde(default)]
    pub internal_wrench_desired: Vec<[f64; 3]>,
    /// Relative error of each robot's dynamic model (the paper: 15 %).
    #[serde(default = "model_error")]
    pub model_error: f64,
    /// An error in robot i's knowledge of its grasp-to-load-point offset (tool frame, m):
    /// the paper's Fig. 7 "error in the knowledge of the object geometry". Default: none.
    #[serde(default)]
    pub grasp_offset_error_m: Vec<[f64; 2]>,
    /// The load's mass and inertia as the robots know them (Assumption 3.4); default: the
    /// scenario's payload.
    #[serde(default)]
    pub object_mass_kg: Option<f64>,
    #[serde(default)]
    pub object_inertia_kg_m2: Option<f64>,
}

fn leader() -> Vec<u32> {
    vec![0]
}

fn model_error() -> f64 {
    0.15
}

/// σ₁,d and its first three derivatives at t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefSample {
    pub pos: [f64; 3],
    pub vel: [f64; 3],
    pub acc: [f64; 3],
    pub jerk: [f64; 3],
}

impl MoveSpec {
    /// The septic rest-to-rest law and its derivatives.
    #[must_use]
    pub fn at(&self, t_s: f64) -> RefSample {
        let tau = ((t_s - self.t0_s) / self.duration_s).clamp(0.0, 1.0);
        let inside = t_s > self.t0_s && t_s < self.t0_s + self.duration_s;
        let t = self.duration_s;
        let (s, ds, dds, ddds) = {
            let (t2, t3, t4) = (tau * tau, tau * tau * tau, tau * tau * tau * tau);
            let s = t4 * (35.0 - 84.0 * tau + 70.0 * t2 - 20.0 * t3);
            let ds = 140.0 * t3 - 420.0 * t4 + 420.0 * t4 * tau - 140.0 * t3 * t3;
            let dds = 420.0 * t2 - 1680.0 * t3 + 2100.0 * t4 - 840.0 * t4 * tau;
            let ddds = 840.0 * tau - 5040.0 * t2 + 8400.0 * t3 - 4200.0 * t4;
            if inside {
                (s, ds / t, dds / (t * t), ddds / (t * t * t))
            } else {
                (s, 0.0, 0.0, 0.0)
            }
        };
        let mut out = RefSample {
            pos: [0.0; 3],
            vel: [0.0; 3],
            acc: [0.0; 3],
            jerk: [0.0; 3],
        };
        for c in 0..3 {
            let d = self.to[c] - self.from[c];
            out.pos[c] = self.from[c] + s * d;
            out.vel[c] = ds * d;
            out.acc[c] = dds * d;
            out.jerk[c] = ddds * d;
        }
        out
    }

    /// max_t |ζ̈_d| over the move for a given k_c (ζ̈_d = σ⃛_d + k_c σ̈_d), sampled finely: what
    /// k₁ of (15) must exceed.
    #[must_use]
    pub fn max_zeta_ddot(&self, k_c: f64) -> f64 {
        let mut m: f64 = 0.0;
        for k in 0..=2000 {
            let t = self.t0_s + self.duration_s * f64::from(k) / 2000.0;
            let r = self.at(t);
            for c in 0..3 {
                m = m.max((r.jerk[c] + k_c * r.acc[c]).abs());
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The septic law's derivatives against central differences of the one below them.
    #[test]
    fn septic_derivatives_are_consistent() {
        let m = MoveSpec {
            from: [0.0, 1.0, 0.2],
            to: [3.0, 1.0, -0.1],
            t0_s: 1.0,
            duration_s: 15.0,
        };
        let h = 1e-5;
        for k in 1..50 {
            let t = 1.0 + 15.0 * f64::from(k) / 50.0;
            let (a, b, c) = (m.at(t - h), m.at(t), m.at(t + h));
            for i in 0..3 {
                assert!(((c.pos[i] - a.pos[i]) / (2.0 * h) - b.vel[i]).abs() < 1e-8);
                assert!(((c.vel[i] - a.vel[i]) / (2.0 * h) - b.acc[i]).abs() < 1e-8);
                assert!(((c.acc[i] - a.acc[i]) / (2.0 * h) - b.jerk[i]).abs() < 1e-7);
            }
        }
        assert_eq!(m.at(0.0).pos, [0.0, 1.0, 0.2]);
        for (a, b) in m.at(30.0).pos.iter().zip([3.0, 1.0, -0.1]) {
            assert!((a - b).abs() < 1e-15);
        }
        // 3 m in 15 s at k_c = 4: the equations page gives max |ζ̈_d| = 0.40.
        let z = m.max_zeta_ddot(4.0);
        assert!((z - 0.40).abs() < 0.01, "{z}");
    }
}
