//! The load with manipulators as the loop's [`World`]: each robot senses its own joints and
//! wrist, and acts with base forces and joint torques.

use super::World;
use super::io::{Io, RobotIo};
use crate::agent::{ArmSense, Local};
use crate::model::MAX_DOF;
use crate::net::Layout;
use crate::plant::BodySnapshot;
use crate::plant::manipulator::{JointReading, ManipulatorPlant, ManipulatorPlantConfig};
use crate::record::{ARM_POINTS, ArmSample, Recording};
use crate::scenario::NoiseSpec;
use nalgebra::Vector2;
use rand::RngExt;
use rand_distr::StandardNormal;

pub(crate) struct ArmWorld {
    plant: ManipulatorPlant,
    readings: Vec<JointReading>,
    /// Generalized forces handed to the plant.
    tau: Vec<[f64; MAX_DOF]>,
    /// Recording scratch (flat, row-major).
    scratch: Scratch,
    /// When false the world is frozen (benchmarks of the agents alone).
    physics: bool,
    layout: Layout,
}

#[derive(Default)]
struct Scratch {
    q: Vec<f64>,
    qd: Vec<f64>,
    tau: Vec<f64>,
    wrench: Vec<f64>,
    points: Vec<f64>,
    tips: Vec<Vector2<f64>>,
    tip_vels: Vec<Vector2<f64>>,
    forces: Vec<Vector2<f64>>,
    /// The load as last recorded.
    load: Option<BodySnapshot>,
}

impl ArmWorld {
    pub(crate) fn new(cfg: &ManipulatorPlantConfig, physics: bool, layout: &Layout) -> Self {
        let plant = ManipulatorPlant::new(cfg);
        let n = plant.n_robots();
        Self {
            readings: Vec::with_capacity(n),
            tau: vec![[0.0; MAX_DOF]; n],
            plant,
            scratch: Scratch::default(),
            physics,
            layout: layout.clone(),
        }
    }
}

impl ArmWorld {
    /// The load as the plant has it now.
    fn load_now(&self) -> BodySnapshot {
        let l = self.plant.load();
        BodySnapshot {
            origin_in_world: Vector2::new(l.pose[0], l.pose[1]),
            angle_rad: l.pose[2],
            com_in_world: l.com_in_world,
            v_com_in_world: Vector2::new(l.twist[0], l.twist[1]),
            omega_rad_s: l.twist[2],
        }
    }
}

impl World for ArmWorld {
    fn begin_step(&mut self, _alive: &[bool], _oracle: bool) {
        // No manipulator agent is an oracle: a centralized baseline gets its data through
        // messages, so its cost is measured.
        self.readings.clear();
        for i in 0..self.plant.n_robots() {
            self.readings.push(self.plant.read_joints(i));
        }
    }

    fn sense(&self, p: usize, step: u64, t_s: f64, io: RobotIo<'_>, noise: &NoiseSpec) -> Local {
        let i = self.layout.id_of(p) as usize;
        let JointReading { dof, mut q, mut qd } = self.readings[i];
        let mut wrench = self.plant.wrist_wrench(i);
        if let Some(rng) = io.rng {
            let mut add = |v: &mut [f64], std: f64| {
                if std > 0.0 {
                    for x in v {
                        *x += std * rng.sample::<f64, _>(StandardNormal);
                    }
                }
            };
            add(&mut q[..dof], noise.joint_pos_std);
            add(&mut qd[..dof], noise.joint_vel_std);
            add(&mut wrench, noise.wrench_std);
        }
        Local {
            step,
            t_s,
            v_contact_in_world: Vector2::zeros(),
            f_applied_in_world: Vector2::zeros(),
            oracle: None,
            arm: Some(ArmSense {
                dof,
                q,
                qd,
                wrench_on_load: wrench,
                tau_applied: io.tau.copied().unwrap_or([0.0; MAX_DOF]),
            }),
        }
    }

    fn record(&mut self, rec: &mut Recording, io: &Io) {
        let n = self.plant.n_robots();
        let s = &mut self.scratch;
        s.q.clear();
        s.qd.clear();
        s.tau.clear();
        s.wrench.clear();
        s.points.clear();
        s.tips.clear();
        s.tip_vels.clear();
        s.forces.clear();
        for (i, r) in self.readings.iter().enumerate().take(n) {
            let tau = io.tau[self.layout.pos_of(i as u32)];
            let pad = |out: &mut Vec<f64>, v: &[f64; MAX_DOF]| {
                out.extend((0..MAX_DOF).map(|k| if k < r.dof { v[k] } else { f64::NAN }));
            };
            pad(&mut s.q, &r.q);
            pad(&mut s.qd, &r.qd);
            pad(&mut s.tau, &tau);
            let h = self.plant.wrist_wrench(i);
            s.wrench.extend_from_slice(&h);
            s.forces.push(Vector2::new(h[0], h[1]));
            let pts = self.plant.arm_points(i);
            for k in 0..ARM_POINTS {
                let p = pts.get(k).map_or([f64::NAN; 2], |p| [p.x, p.y]);
                s.points.extend_from_slice(&p);
            }
            let tip = self.plant.tip_pose(i);
            s.tips.push(Vector2::new(tip[0], tip[1]));
            s.tip_vels.push(self.plant.tip_velocity(i));
        }
        let load = self.load_now();
        rec.push_payload(&load);
        let s = &mut self.scratch;
        s.load = Some(load);
        rec.push_robots(&s.tips, &s.tip_vels, &s.forces);
        rec.push_arms(&ArmSample {
            q: &s.q,
            qd: &s.qd,
            tau: &s.tau,
            wrench: &s.wrench,
            points: &s.points,
        });
    }

    fn recorded_state(&self) -> (&BodySnapshot, &[Vector2<f64>]) {
        let load = self.scratch.load.as_ref().expect("recorded before");
        (load, &self.scratch.tips)
    }

    fn state_now(&self, points_by_id: &mut [Vector2<f64>]) -> BodySnapshot {
        for (i, out) in points_by_id.iter_mut().enumerate() {
            let tip = self.plant.tip_pose(i);
            *out = Vector2::new(tip[0], tip[1]);
        }
        self.load_now()
    }

    fn step(&mut self, io: &Io) {
        for (i, t) in self.tau.iter_mut().enumerate() {
            *t = io.tau[self.layout.pos_of(i as u32)];
        }
        if self.physics {
            self.plant.apply_and_step(&self.tau);
        }
    }

    fn mass_properties(&self) -> (f64, f64) {
        self.plant.load_mass_properties()
    }
}
