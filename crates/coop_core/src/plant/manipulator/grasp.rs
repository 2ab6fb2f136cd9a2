//! The grasp: how an end-effector holds the load, and the wrench it applies on it.
//!
//! Every grasp is a wrist spring–damper between the tip frame of the last link and the grasp
//! frame on the load (translation and rotation), applied by the plant at each sub-step, so its
//! wrench is known exactly — that is the wrist sensor's reading before noise.
//!
//! Why not a rapier fixed joint: the arms are reduced-coordinate multibodies (exact chain
//! dynamics), and a joint between a multibody link and an ordinary body goes through rapier's
//! generic joint constraint, whose 2-D Jacobian fill for the ordinary body leaves its angular
//! inverse-inertia term at zero (rapier2d 0.36.1, `generic_joint_constraint_builder.rs`,
//! `fill_jacobians`: `out_invm_j[DIM] *= self.ii` multiplies an entry never written). The load
//! then never receives the joint's torque and cannot turn. A stiff spring is what a real wrist
//! is anyway: [`GraspSpec::Rigid`] is one whose deflection is 0.1 mm under 10 N.

use super::RobotBodies;
use rapier2d_f64::prelude::*;
use serde::Serialize;

crate::tagged::tagged_enum! {
    /// How end-effectors hold the load.
    #[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, schemars::JsonSchema)]
    #[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
    pub enum GraspSpec {
        /// A stiff wrist: [`GraspSpec::RIGID`]'s spring (0.1 mm and 0.01 rad of deflection under
        /// 10 N and 10 N·m, about critically damped for kilogram-scale links).
        #[default]
        Rigid,
        /// No grasp: the arms move freely and the load drifts on its own (identification runs,
        /// tests of the arm dynamics).
        Released,
        /// A wrist spring–damper: force K (p_grasp − p_tip) + D (v_grasp − v_tip) on the tip, and
        /// the rotational analogue on the angle; the load gets the opposite.
        Compliant {
            stiffness_n_per_m: f64,
            damping_n_s_per_m: f64,
            stiffness_n_m_per_rad: f64,
            damping_n_m_s_per_rad: f64,
        },
    }
}

/// A wrist spring–damper's four coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WristSpring {
    pub stiffness_n_per_m: f64,
    pub damping_n_s_per_m: f64,
    pub stiffness_n_m_per_rad: f64,
    pub damping_n_m_s_per_rad: f64,
}

impl GraspSpec {
    /// The stiff wrist of [`GraspSpec::Rigid`]: K = 1e5 N/m, 1e3 N·m/rad; D = 2√(K·1 kg) and
    /// 2√(K_r·0.05 kg·m²) (critical for a 1 kg, 0.05 kg·m² end body).
    pub const RIGID: WristSpring = WristSpring {
        stiffness_n_per_m: 1e5,
        damping_n_s_per_m: 632.0,
        stiffness_n_m_per_rad: 1e3,
        damping_n_m_s_per_rad: 14.0,
    };

    /// The wrist spring, or `None` for released arms.
    #[must_use]
    pub fn spring(&self) -> Option<WristSpring> {
        match *self {
            GraspSpec::Rigid => Some(Self::RIGID),
            GraspSpec::Compliant {
                stiffness_n_per_m,
                damping_n_s_per_m,
                stiffness_n_m_per_rad,
                damping_n_m_s_per_rad,
            } => Some(WristSpring {
                stiffness_n_per_m,
                damping_n_s_per_m,
                stiffness_n_m_per_rad,
                damping_n_m_s_per_rad,
            }),
            GraspSpec::Released => None,
        }
    }
}

/// Applies every wrist spring–damper for this sub-step and writes the wrench each tip applies
/// on the load into `out` (world frame, moment about the grasp point; zero when released).
pub(super) fn apply_springs(
    world: &mut PhysicsWorld,
    load: RigidBodyHandle,
    robots: &[RobotBodies],
    grasps_in_load: &[[f64; 3]],
    spec: &GraspSpec,
    out: &mut [[f64; 3]],
) {
    let Some(WristSpring {
        stiffness_n_per_m: k,
        damping_n_s_per_m: d,
        stiffness_n_m_per_rad: k_r,
        damping_n_m_s_per_rad: d_r,
    }) = spec.spring()
    else {
        out.fill([0.0; 3]);
        return;
    };
    for ((r, g), h) in robots.iter().zip(grasps_in_load).zip(out.iter_mut()) {
        let tip_h = *r.links.last().expect("an arm has links");
        let (tip_p, tip_v, tip_angle, tip_w) = {
            let b = &world.bodies[tip_h];
            let p = b.position() * Vector::new(r.tip_length_m, 0.0);
            (p, b.velocity_at_point(p), b.rotation().angle(), b.angvel())
        };
        let lb = &world.bodies[load];
        let gp = lb.position() * Vector::new(g[0], g[1]);
        let gv = lb.velocity_at_point(gp);
        let g_angle = lb.rotation().angle() + g[2];
        let g_w = lb.angvel();
        let e_angle = wrap(g_angle - tip_angle);
        let f_on_tip = (gp - tip_p) * k + (gv - tip_v) * d;
        let m_on_tip = k_r * e_angle + d_r * (g_w - tip_w);
        world.bodies[tip_h].add_force_at_point(f_on_tip, tip_p, true);
        world.bodies[tip_h].add_torque(m_on_tip, true);
        world.bodies[load].add_force_at_point(-f_on_tip, gp, true);
        world.bodies[load].add_torque(-m_on_tip, true);
        *h = [-f_on_tip.x, -f_on_tip.y, -m_on_tip];
    }
}

/// An angle difference wrapped to (−π, π].
pub(super) fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a.rem_euclid(t);
    if w > std::f64::consts::PI { w - t } else { w }
}
