//! Building the manipulator world from its config, and applying generalized forces to it.

use super::{MAX_DOF, ManipulatorMount, ManipulatorPlant, ManipulatorPlantConfig, RobotBodies};
use crate::model::BaseKind;
use rapier2d_f64::prelude::*;

impl ManipulatorPlant {
    /// Builds the world at the configuration the mounts give (each `q0` already places the tip
    /// on its grasp frame; validation has checked that).
    #[must_use]
    pub fn new(cfg: &ManipulatorPlantConfig) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        let substeps = cfg.substeps.max(1);
        world.integration_parameters.dt = cfg.dt_s / f64::from(substeps);
        // The load is not capped at rapier's 400 m/s and 45° per step either (see
        // `plant::MAX_SPEED_M_S`).
        crate::plant::payload::raise_speed_cap(&mut world);
        let [x, y, th] = cfg.load_pose0;
        // The load's mass goes through a collider (nothing else has one, so it never
        // touches anything): a collider-less body's rotational inertia is not seen by the
        // joint solver, which then holds the load's angle fixed.
        let (load, _) = world.insert(
            RigidBodyBuilder::dynamic()
                .pose(Pose::new(Vector::new(x, y), th))
                .allow_fast_rotation(true)
                .can_sleep(false),
            ColliderBuilder::ball(0.01).mass_properties(MassProperties::new(
                Vector::new(cfg.load_com_in_body.x, cfg.load_com_in_body.y),
                cfg.load_mass_kg,
                cfg.load_inertia_kg_m2,
            )),
        );
        world.bodies[load].recompute_mass_properties_from_colliders(&world.colliders);
        let robots = cfg
            .robots
            .iter()
            .map(|m| build_robot(&mut world, m))
            .collect::<Vec<_>>();
        Self {
            wrench: vec![[0.0; 3]; robots.len()],
            sub_wrench: vec![[0.0; 3]; robots.len()],
            world,
            load,
            robots,
            grasps_in_load: cfg.robots.iter().map(|m| m.grasp_in_load).collect(),
            grasp: cfg.grasp,
            substeps,
        }
    }
}

/// One robot's bodies and joints. Link j's body frame sits at joint j with its x axis along the
/// link, so its centre of mass is at (c_j, 0) and its tip at (l_j, 0).
fn build_robot(world: &mut PhysicsWorld, m: &ManipulatorMount) -> RobotBodies {
    let arm = &m.arm;
    let free = matches!(arm.base, BaseKind::Free);
    let (bx, by, o) = if free {
        (m.q0[0], m.q0[1], 2)
    } else {
        (arm.base_pos_in_world_m.x, arm.base_pos_in_world_m.y, 0)
    };
    let base_pose = Pose::new(Vector::new(bx, by), arm.base_angle_rad);
    let base = if free {
        // A free base is a multibody link on a world anchor, translating with its rotation
        // locked: the whole arm is then one reduced-coordinate chain.
        let anchor = world.insert_body(RigidBodyBuilder::fixed().pose(base_pose));
        let b = world.insert_body(
            RigidBodyBuilder::dynamic()
                .pose(base_pose)
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    arm.base_mass_kg,
                    0.0,
                ))
                .can_sleep(false),
        );
        world
            .multibody_joints
            .insert(
                anchor,
                b,
                GenericJointBuilder::new(JointAxesMask::ANG_X).contacts_enabled(false),
                true,
            )
            .expect("a new chain");
        b
    } else {
        world.insert_body(RigidBodyBuilder::fixed().pose(base_pose))
    };
    let mut links = Vec::with_capacity(arm.links.len());
    let mut parent = base;
    let mut parent_tip = 0.0;
    let mut joint = Vector::new(bx, by);
    let mut phi = arm.base_angle_rad;
    for (j, l) in arm.links.iter().enumerate() {
        phi += m.q0[o + j];
        let h = world.insert_body(
            RigidBodyBuilder::dynamic()
                .pose(Pose::new(joint, phi))
                .additional_mass_properties(MassProperties::new(
                    Vector::new(l.com_m, 0.0),
                    l.mass_kg,
                    l.inertia_kg_m2,
                ))
                .can_sleep(false),
        );
        // Reduced coordinates (rapier's multibody joints): the arm's dynamics are solved
        // exactly, where a chain of impulse joints is an iterative approximation.
        let jh = world
            .multibody_joints
            .insert(
                parent,
                h,
                // The joint's zero is the initial configuration (a multibody is rebuilt from
                // its joint coordinates, which start at zero): the parent-side frame carries
                // the initial relative angle.
                GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                    .local_frame1(Pose::new(Vector::new(parent_tip, 0.0), m.q0[o + j]))
                    .local_frame2(Pose::IDENTITY)
                    .contacts_enabled(false),
                true,
            )
            .expect("a chain grows from its base");
        // rapier gives every angular multibody DoF a default damping of 0.1; joint friction
        // is the arm's own (`friction_n_m_s`), applied explicitly, so remove it.
        if let Some((mb, _)) = world.multibody_joints.get_mut(jh) {
            mb.damping_mut().fill(0.0);
        }
        links.push(h);
        parent = h;
        parent_tip = l.length_m;
        joint += Vector::new(phi.cos(), phi.sin()) * l.length_m;
    }
    let tip_length_m = parent_tip;
    let mut friction = Vec::with_capacity(MAX_DOF);
    if free {
        friction.extend([arm.base_friction_n_s_m; 2]);
    }
    friction.extend(arm.links.iter().map(|l| l.friction_n_m_s));
    RobotBodies {
        base,
        base_free: free,
        base_angle_rad: arm.base_angle_rad,
        theta_unwrapped: m.q0[o..].to_vec(),
        links,
        tip_length_m,
        friction,
    }
}

/// Applies one robot's generalized force u for the coming sub-step (rapier keeps user forces
/// across steps, so both forces and torques are reset first): the base force on the base, and
/// each joint torque +τ_j on link j and −τ_j on its parent (a locked or fixed base absorbs it).
pub(super) fn apply_generalized(world: &mut PhysicsWorld, r: &RobotBodies, u: &[f64; MAX_DOF]) {
    for h in std::iter::once(&r.base).chain(&r.links) {
        let b = &mut world.bodies[*h];
        b.reset_forces(true);
        b.reset_torques(true);
    }
    let mut o = 0;
    if r.base_free {
        world.bodies[r.base].add_force(Vector::new(u[0], u[1]), true);
        o = 2;
    }
    let mut parent = r.base;
    for (j, h) in r.links.iter().enumerate() {
        let tau = u[o + j];
        world.bodies[*h].add_torque(tau, true);
        world.bodies[parent].add_torque(-tau, true);
        parent = *h;
    }
}
