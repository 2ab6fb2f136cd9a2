//! The columnar recorder: flat `Vec<f64>` columns, one row per sample, handed to numpy without
//! a copy. Which channels and how often are the user's choice ([`RecordSpec`]); t = 0 and the
//! final instant are always kept, and validation refuses a recording that would not fit.
//!
//! Sample k holds, at time t_k: the payload's state, each robot's attachment point, the
//! velocity it measured (for manipulators: the tool's true velocity), the force it commanded
//! over [t_k, t_k + dt) (manipulators: the force of the wrist wrench), its probes after acting,
//! and its cumulative traffic counters; for manipulators also joint states, commanded
//! torques, wrist wrenches and arm outlines.

use crate::agent::ProbeSpec;
use crate::net::NetCounters;
use crate::plant::BodySnapshot;
use crate::scenario::{Channel, RecordSpec};
use nalgebra::Vector2;

/// One named estimate of every robot over time: `data` is (T, n, width), row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimateSeries {
    pub name: String,
    pub width: usize,
    pub data: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    pub n: usize,
    pub channels: Vec<Channel>,
    /// (T,)
    pub t_s: Vec<f64>,
    /// (T, 3): x, y of the body-frame origin (geometric centre) and angle θ.
    pub payload_pose: Vec<f64>,
    /// (T, 2): centre of mass of payload plus robots.
    pub payload_com: Vec<f64>,
    /// (T, 3): velocity of that centre of mass and spin ω.
    pub payload_twist: Vec<f64>,
    /// (T, n, 2)
    pub robot_pos: Vec<f64>,
    /// (T, n, 2)
    pub robot_force: Vec<f64>,
    /// (T, n, 2)
    pub robot_vel: Vec<f64>,
    /// (T, n): 1 while the robot runs, 0 after it crashed.
    pub alive: Vec<u8>,
    pub estimates: Vec<EstimateSeries>,
    /// (T, n, 8) in the order of [`NetCounters::FIELDS`].
    pub network: Vec<u64>,
    /// Manipulators only, (T, n, MAX_DOF) each, NaN past a robot's dof: true q and q̇.
    pub joint_q: Vec<f64>,
    pub joint_qd: Vec<f64>,
    /// (T, n, MAX_DOF): the generalized force each robot commanded over [t_k, t_k + dt).
    pub joint_tau: Vec<f64>,
    /// (T, n, 3): the true wrist wrench each end-effector applied on the load over the step
    /// before t_k (world frame; moment about the grasp point).
    pub wrench: Vec<f64>,
    /// (T, n, ARM_POINTS, 2): base, further joints and tip in the world, NaN past the tip.
    pub arm_points: Vec<f64>,
}

/// Points per arm outline in [`Recording::arm_points`]: the base (joint 1), joints 2…3, tip.
pub const ARM_POINTS: usize = crate::model::MAX_LINKS + 1;

impl Recording {
    #[must_use]
    pub fn new(n: usize, spec: &RecordSpec, probes: &[ProbeSpec]) -> Self {
        Self {
            n,
            channels: spec.channels.clone(),
            estimates: if spec.channels.contains(&Channel::Estimates) {
                probes
                    .iter()
                    .map(|p| EstimateSeries {
                        name: p.name.to_string(),
                        width: p.width,
                        data: Vec::new(),
                    })
                    .collect()
            } else {
                Vec::new()
            },
            ..Self::default()
        }
    }

    #[must_use]
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    fn has(&self, c: Channel) -> bool {
        self.channels.contains(&c)
    }

    /// Appends one sample's time, liveness, probes and counters. `probe_row` is every robot's
    /// probes, (n, total width), NaN for crashed robots. The world then appends its own
    /// channels ([`Recording::push_payload`], [`Recording::push_robots`],
    /// [`Recording::push_arms`]).
    pub fn push(
        &mut self,
        t_s: f64,
        alive: &[bool],
        probe_row: &[f64],
        counters: impl Fn(usize) -> NetCounters,
    ) {
        self.t_s.push(t_s);
        self.alive.extend(alive.iter().map(|&a| u8::from(a)));
        if !self.estimates.is_empty() {
            let total: usize = self.estimates.iter().map(|e| e.width).sum();
            for i in 0..self.n {
                let row = &probe_row[i * total..(i + 1) * total];
                let mut off = 0;
                for e in &mut self.estimates {
                    e.data.extend_from_slice(&row[off..off + e.width]);
                    off += e.width;
                }
            }
        }
        if self.has(Channel::Network) {
            for i in 0..self.n {
                self.network.extend(counters(i).to_array());
            }
        }
    }

    /// The payload's pose, centre of mass and twist.
    pub fn push_payload(&mut self, snap: &BodySnapshot) {
        if self.has(Channel::Payload) {
            self.payload_pose.extend([
                snap.origin_in_world.x,
                snap.origin_in_world.y,
                snap.angle_rad,
            ]);
            self.payload_com
                .extend([snap.com_in_world.x, snap.com_in_world.y]);
            self.payload_twist.extend([
                snap.v_com_in_world.x,
                snap.v_com_in_world.y,
                snap.omega_rad_s,
            ]);
        }
    }

    /// Each robot's point on the load, the velocity recorded for it and its force on the load.
    pub fn push_robots(
        &mut self,
        points_in_world: &[Vector2<f64>],
        vels: &[Vector2<f64>],
        forces: &[Vector2<f64>],
    ) {
        let flat = |out: &mut Vec<f64>, vs: &[Vector2<f64>]| {
            out.extend(vs.iter().flat_map(|v| [v.x, v.y]))
        };
        if self.has(Channel::Robots) {
            flat(&mut self.robot_pos, points_in_world);
        }
        if self.has(Channel::Forces) {
            flat(&mut self.robot_force, forces);
        }
        if self.has(Channel::Velocities) {
            flat(&mut self.robot_vel, vels);
        }
    }

    /// Manipulators' joint states, torques, wrist wrenches and arm outlines of one sample,
    /// each robot's row padded with NaN past its dof / its links.
    pub fn push_arms(&mut self, arms: &ArmSample<'_>) {
        if self.has(Channel::Joints) {
            self.joint_q.extend_from_slice(arms.q);
            self.joint_qd.extend_from_slice(arms.qd);
        }
        if self.has(Channel::Torques) {
            self.joint_tau.extend_from_slice(arms.tau);
        }
        if self.has(Channel::Wrenches) {
            self.wrench.extend_from_slice(arms.wrench);
        }
        if self.has(Channel::Arms) {
            self.arm_points.extend_from_slice(arms.points);
        }
    }
}

/// One sample of every manipulator, flat and row-major, as [`Recording::push_arms`] takes it.
pub struct ArmSample<'a> {
    /// (n, MAX_DOF) true generalized coordinates.
    pub q: &'a [f64],
    /// (n, MAX_DOF) true generalized velocities.
    pub qd: &'a [f64],
    /// (n, MAX_DOF) commanded generalized forces.
    pub tau: &'a [f64],
    /// (n, 3) true wrist wrench on the load (f_x, f_y, moment about the grasp point).
    pub wrench: &'a [f64],
    /// (n, ARM_POINTS, 2): base, joints 2…k, tip.
    pub points: &'a [f64],
}
