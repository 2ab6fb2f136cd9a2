//! What a manipulator's own sensors read from the plant: joint positions and velocities.

use super::{MAX_DOF, RobotBodies};
use nalgebra::Vector2;
use rapier2d_f64::prelude::*;

/// One robot's generalized coordinates and velocities, in its q ordering (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointReading {
    pub dof: usize,
    pub q: [f64; MAX_DOF],
    pub qd: [f64; MAX_DOF],
}

/// Absolute link angles φ_j and spins, base first (its angle is constant, its spin zero).
fn link_angles(world: &PhysicsWorld, r: &RobotBodies) -> ([f64; 3], [f64; 3]) {
    let mut phi = [0.0; 3];
    let mut w = [0.0; 3];
    for (j, h) in r.links.iter().enumerate() {
        let b = &world.bodies[*h];
        phi[j] = b.rotation().angle();
        w[j] = b.angvel();
    }
    (phi, w)
}

/// q̇ in the robot's ordering: base velocity (free base), then θ̇_j = ω_j − ω_{j−1}.
pub(super) fn generalized_velocity(world: &PhysicsWorld, r: &RobotBodies) -> [f64; MAX_DOF] {
    let mut qd = [0.0; MAX_DOF];
    let mut o = 0;
    if r.base_free {
        let v = world.bodies[r.base].linvel();
        qd[0] = v.x;
        qd[1] = v.y;
        o = 2;
    }
    let (_, w) = link_angles(world, r);
    let mut prev = 0.0;
    for j in 0..r.links.len() {
        qd[o + j] = w[j] - prev;
        prev = w[j];
    }
    qd
}

/// Reads q and q̇. Relative joint angles are unwrapped against the last reading, so a joint that
/// turns past ±π keeps counting (the plant is read every control step, far below a half turn).
pub(super) fn read(world: &PhysicsWorld, r: &mut RobotBodies) -> JointReading {
    let mut q = [0.0; MAX_DOF];
    let mut o = 0;
    if r.base_free {
        let p = world.bodies[r.base].translation();
        q[0] = p.x;
        q[1] = p.y;
        o = 2;
    }
    let (phi, _) = link_angles(world, r);
    let mut prev = r.base_angle_rad;
    for j in 0..r.links.len() {
        let rel = super::grasp::wrap(phi[j] - prev);
        let last = r.theta_unwrapped[j];
        let theta = last + super::grasp::wrap(rel - last);
        r.theta_unwrapped[j] = theta;
        q[o + j] = theta;
        prev = phi[j];
    }
    JointReading {
        dof: o + r.links.len(),
        q,
        qd: generalized_velocity(world, r),
    }
}

/// World positions of the base (which carries joint 1), the other joints and the tip.
pub(super) fn arm_points(world: &PhysicsWorld, r: &RobotBodies) -> Vec<Vector2<f64>> {
    let b = world.bodies[r.base].translation();
    let mut pts = vec![Vector2::new(b.x, b.y)];
    for h in r.links.iter().skip(1) {
        let p = world.bodies[*h].translation();
        pts.push(Vector2::new(p.x, p.y));
    }
    let [x, y, _] = tip_pose(world, r);
    pts.push(Vector2::new(x, y));
    pts
}

/// The end-effector pose (x, y, φ): the last link's tip and angle.
pub(super) fn tip_pose(world: &PhysicsWorld, r: &RobotBodies) -> [f64; 3] {
    let b = &world.bodies[*r.links.last().expect("an arm has links")];
    let p = b.position() * Vector::new(r.tip_length_m, 0.0);
    [p.x, p.y, b.rotation().angle()]
}

/// The end-effector's (tip's) velocity in the world.
pub(super) fn tip_velocity(world: &PhysicsWorld, r: &RobotBodies) -> Vector2<f64> {
    let b = &world.bodies[*r.links.last().expect("an arm has links")];
    let p = b.position() * Vector::new(r.tip_length_m, 0.0);
    let v = b.velocity_at_point(p);
    Vector2::new(v.x, v.y)
}
