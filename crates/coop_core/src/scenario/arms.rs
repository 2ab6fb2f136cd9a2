//! Manipulator robots in a scenario: each robot's arm, how it is placed on its grasp point at
//! t = 0 (inverse kinematics), and the checks a manipulator world needs before it is built.

use crate::error::ScenarioError;
use crate::model::{ArmModel, BaseKind, LinkParams};
use crate::plant::manipulator::{GraspSpec, ManipulatorMount};
use nalgebra::{DVector, Matrix2, Vector2};
use serde::{Deserialize, Serialize};

/// One robot's arm as a user writes it. The arm's tool grasps the load at the robot's
/// `attach_m`, with the tool's x axis at `grasp_angle_rad` in the load's body frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    pub base: BaseKind,
    /// Where a fixed base is bolted, or where a free base starts: the arm's joints are solved
    /// so that the tool reaches the grasp point from here (the base does not move for it).
    pub base_m: [f64; 2],
    /// Constant base orientation ψ_b.
    #[serde(default)]
    pub base_angle_rad: f64,
    /// Free base only.
    #[serde(default)]
    pub base_mass_kg: f64,
    /// Free base only: viscous friction of each translation.
    #[serde(default)]
    pub base_friction_n_s_m: f64,
    /// 1 to 3 links, from the base outwards.
    pub links: Vec<LinkParams>,
    /// The tool's x axis relative to the load's body frame at the grasp.
    #[serde(default)]
    pub grasp_angle_rad: f64,
    /// Joint angles θ_1 … θ_k to start the placement from (they choose the elbow); default
    /// 0.4, −0.8, 0.4 rad from the base–grasp direction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_guess_rad: Option<Vec<f64>>,
}

impl ArmSpec {
    /// The true arm (what the plant is built from and, perturbed, what controllers start from).
    #[must_use]
    pub fn model(&self) -> ArmModel {
        ArmModel {
            base: self.base,
            base_pos_in_world_m: Vector2::from(self.base_m),
            base_angle_rad: self.base_angle_rad,
            base_mass_kg: self.base_mass_kg,
            base_friction_n_s_m: self.base_friction_n_s_m,
            links: self.links.clone(),
        }
    }
}

/// Places robot `i`'s arm on its grasp frame (world pose `target`) with its base at `base_m`:
/// damped Gauss–Newton on the arm's joints from the guess, so the result is the configuration
/// nearest the guess (the elbow the guess picks). Fails, naming the field, when the tool
/// cannot reach the grasp frame from there (out of reach, or too few links to set both the
/// position and the angle).
pub fn place(
    spec: &ArmSpec,
    path: &str,
    grasp_in_load: [f64; 3],
    target: [f64; 3],
) -> Result<ManipulatorMount, ScenarioError> {
    // The fields of the scenario format first (the model calls base_m base_pos_in_world_m).
    let named = [
        ("base_m[0]", spec.base_m[0]),
        ("base_m[1]", spec.base_m[1]),
        ("grasp_angle_rad", spec.grasp_angle_rad),
    ];
    for (field, v) in named {
        if !v.is_finite() {
            return Err(ScenarioError::new(
                format!("{path}.{field}"),
                format!("must be a finite number, got {v}"),
            ));
        }
    }
    let arm = spec.model();
    arm.validate()
        .map_err(|e| ScenarioError::new(format!("{path}.{}", e.field), e.reason))?;
    let k = arm.n_links();
    let nb = arm.n_base();
    let mut q = DVector::zeros(arm.dof());
    if nb == 2 {
        q[0] = spec.base_m[0];
        q[1] = spec.base_m[1];
    }
    match &spec.joint_guess_rad {
        Some(g) if g.len() != k => {
            return Err(ScenarioError::new(
                format!("{path}.joint_guess_rad"),
                format!("needs one angle per link ({k}), got {}", g.len()),
            ));
        }
        Some(g) => {
            for (j, a) in g.iter().enumerate() {
                if !a.is_finite() {
                    return Err(ScenarioError::new(
                        format!("{path}.joint_guess_rad[{j}]"),
                        "must be finite",
                    ));
                }
                q[nb + j] = *a;
            }
        }
        None => {
            let dir = (target[1] - spec.base_m[1]).atan2(target[0] - spec.base_m[0]);
            let bends = [0.4, -0.8, 0.4];
            for j in 0..k {
                q[nb + j] = bends[j]
                    + if j == 0 {
                        dir - spec.base_angle_rad
                    } else {
                        0.0
                    };
            }
        }
    }
    let q_guess = q.as_slice().to_vec();
    let (q0, miss_m, miss_rad) = arm.reach(&q_guess, target);
    if miss_m > 1e-9 || miss_rad > 1e-9 {
        return Err(ScenarioError::new(
            path.to_string(),
            format!(
                "the arm cannot reach its grasp point: the closest tool pose found is {miss_m:.3e} m and {miss_rad:.3e} rad away \
                 (move base_m, change the links or joint_guess_rad)"
            ),
        ));
    }
    Ok(ManipulatorMount {
        arm,
        q0,
        q_guess,
        grasp_in_load,
    })
}

/// The explicit wrist springs are stable only while K·h²/m and D·h/m stay small (h the
/// sub-step), on both sides of every spring: at each tool, m its smallest effective mass
/// (inertia), 1/λ_max(J_p M⁻¹ J_pᵀ) (translation) and 1/(J_φ M⁻¹ J_φᵀ) (rotation), at the
/// initial configuration; at the load, which feels all N springs at once, its mass and inertia
/// against ΣK, ΣD and Σ(K_r + K |r_i|²), Σ(D_r + D |r_i|²) (r_i from its centre of mass to grasp
/// i). This asks for ≤ 0.5 each and says which sub-step count would do.
pub fn check_wrist(
    grasp: &GraspSpec,
    mounts: &[ManipulatorMount],
    load: (f64, f64, Vector2<f64>),
    dt_s: f64,
    substeps: u32,
) -> Result<(), ScenarioError> {
    let Some(w) = grasp.spring() else {
        return Ok(());
    };
    for (name, v) in [
        ("grasp.stiffness_n_per_m", w.stiffness_n_per_m),
        ("grasp.damping_n_s_per_m", w.damping_n_s_per_m),
        ("grasp.stiffness_n_m_per_rad", w.stiffness_n_m_per_rad),
        ("grasp.damping_n_m_s_per_rad", w.damping_n_m_s_per_rad),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(ScenarioError::new(
                name,
                format!("must be finite and ≥ 0, got {v}"),
            ));
        }
    }
    let mut need: u32 = 1;
    for m in mounts {
        let q = &m.q0;
        let Some(minv) = m.arm.mass_matrix(q).try_inverse() else {
            continue;
        };
        let j = m.arm.jacobian(q);
        let jp = j.rows(0, 2);
        let a: Matrix2<f64> = (jp * &minv * jp.transpose())
            .fixed_view::<2, 2>(0, 0)
            .into();
        let lin_max = a.symmetric_eigenvalues().max();
        let jr = j.rows(2, 1);
        let rot = (jr * &minv * jr.transpose())[(0, 0)];
        for (k, d, inv_m) in [
            (w.stiffness_n_per_m, w.damping_n_s_per_m, lin_max),
            (w.stiffness_n_m_per_rad, w.damping_n_m_s_per_rad, rot),
        ] {
            // Smallest s with K (dt/s)² / m ≤ 0.5 and D (dt/s) / m ≤ 0.5.
            let s_k = (k * inv_m * dt_s * dt_s / 0.5).sqrt();
            let s_d = d * inv_m * dt_s / 0.5;
            need = need.max(s_k.max(s_d).ceil() as u32);
        }
    }
    let (m_load, i_load, com) = load;
    let (mut k_lin, mut d_lin, mut k_rot, mut d_rot) = (0.0, 0.0, 0.0, 0.0);
    for m in mounts {
        let r2 = (Vector2::new(m.grasp_in_load[0], m.grasp_in_load[1]) - com).norm_squared();
        k_lin += w.stiffness_n_per_m;
        d_lin += w.damping_n_s_per_m;
        k_rot += w.stiffness_n_m_per_rad + w.stiffness_n_per_m * r2;
        d_rot += w.damping_n_m_s_per_rad + w.damping_n_s_per_m * r2;
    }
    for (k, d, inv_m) in [(k_lin, d_lin, 1.0 / m_load), (k_rot, d_rot, 1.0 / i_load)] {
        let s_k = (k * inv_m * dt_s * dt_s / 0.5).sqrt();
        let s_d = d * inv_m * dt_s / 0.5;
        need = need.max(s_k.max(s_d).ceil() as u32);
    }
    if substeps < need {
        return Err(ScenarioError::new(
            "execution.physics_substeps",
            format!(
                "the wrist spring of the grasp is unstable at {substeps} physics sub-step(s) per control step: \
                 it needs at least {need} at dt_s = {dt_s} (or a softer `grasp`)"
            ),
        ));
    }
    Ok(())
}
