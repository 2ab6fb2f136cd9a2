//! The payload with force robots as the loop's [`World`]: each robot senses the velocity of its
//! attachment point and acts with a force there.

use super::{RobotIo, World, gaussian2};
use crate::agent::{Command, Local, Oracle};
use crate::plant::{BodySnapshot, PayloadPlant, PlantConfig};
use crate::record::Recording;
use crate::scenario::NoiseSpec;
use nalgebra::Vector2;

pub(crate) struct PayloadWorld {
    plant: PayloadPlant,
    snap: BodySnapshot,
    /// Attachment points in the world at the current step.
    points: Vec<Vector2<f64>>,
    truth: Option<Truth>,
    /// Scratch: the forces handed to the plant or the recorder, the velocities recorded.
    forces: Vec<Vector2<f64>>,
    vels: Vec<Vector2<f64>>,
}

impl PayloadWorld {
    pub(crate) fn new(cfg: &PlantConfig) -> Self {
        let plant = PayloadPlant::new(cfg);
        let n = plant.n_robots();
        Self {
            snap: plant.snapshot(),
            plant,
            points: vec![Vector2::zeros(); n],
            truth: None,
            forces: vec![Vector2::zeros(); n],
            vels: vec![Vector2::zeros(); n],
        }
    }
}

fn force_of(cmd: &Command) -> Vector2<f64> {
    match cmd {
        Command::Force(f) => *f,
        Command::Idle | Command::Generalized(_) => Vector2::zeros(),
    }
}

impl World for PayloadWorld {
    fn begin_step(&mut self, alive: &[bool], oracle: bool) {
        self.snap = self.plant.snapshot();
        for (p, m) in self.points.iter_mut().zip(self.plant.mounts()) {
            *p = self.snap.point_in_world(&m.attach_in_body);
        }
        self.truth = oracle.then(|| Truth::new(&self.plant, &self.snap, &self.points, alive));
    }

    fn sense(&self, i: usize, t_s: f64, r: &mut RobotIo, noise: &NoiseSpec) -> Local {
        let p = self.points[i];
        let mut v = self.snap.velocity_at(&p);
        let mut f = force_of(&r.cmd);
        if noise.velocity_std_m_s > 0.0 {
            v += noise.velocity_std_m_s * gaussian2(&mut r.rng);
        }
        if noise.force_std_n > 0.0 {
            f += noise.force_std_n * gaussian2(&mut r.rng);
        }
        r.v_meas = v;
        Local {
            t_s,
            v_contact_in_world: v,
            f_applied_in_world: f,
            oracle: self.truth.as_ref().map(|t| t.for_robot(&p)),
            arm: None,
        }
    }

    fn record(&mut self, rec: &mut Recording, io: &[RobotIo]) {
        for ((f, v), r) in self.forces.iter_mut().zip(&mut self.vels).zip(io) {
            *f = force_of(&r.cmd);
            *v = r.v_meas;
        }
        rec.push_payload(&self.snap);
        rec.push_robots(&self.points, &self.vels, &self.forces);
    }

    fn step(&mut self, io: &[RobotIo]) {
        for (f, r) in self.forces.iter_mut().zip(io) {
            *f = force_of(&r.cmd);
        }
        self.plant.apply_and_step(&self.forces);
    }

    fn mass_properties(&self) -> (f64, f64) {
        (self.plant.total_mass_kg(), self.plant.total_inertia_kg_m2())
    }
}

/// The true load state of one step, for baseline agents ([`Agent::ORACLE`]).
pub(crate) struct Truth {
    mass_kg: f64,
    inertia_kg_m2: f64,
    n: usize,
    p_g: Vector2<f64>,
    sum_z2_m2: f64,
    com: Vector2<f64>,
    v_com: Vector2<f64>,
    omega: f64,
}

impl Truth {
    fn new(
        plant: &PayloadPlant,
        snap: &BodySnapshot,
        points: &[Vector2<f64>],
        alive: &[bool],
    ) -> Self {
        let live: Vec<&Vector2<f64>> = points
            .iter()
            .zip(alive)
            .filter_map(|(p, a)| a.then_some(p))
            .collect();
        let n = live.len();
        let p_g = live.iter().copied().sum::<Vector2<f64>>() / n.max(1) as f64;
        let sum_z2_m2 = live.iter().map(|p| (*p - p_g).norm_squared()).sum();
        Self {
            mass_kg: plant.total_mass_kg(),
            inertia_kg_m2: plant.total_inertia_kg_m2(),
            n,
            p_g,
            sum_z2_m2,
            com: snap.com_in_world,
            v_com: snap.v_com_in_world,
            omega: snap.omega_rad_s,
        }
    }

    fn for_robot(&self, p_i: &Vector2<f64>) -> Oracle {
        let z_c = self.p_g - self.com;
        Oracle {
            mass_kg: self.mass_kg,
            inertia_kg_m2: self.inertia_kg_m2,
            n: self.n,
            sum_z2_m2: self.sum_z2_m2,
            v_com_in_world: self.v_com,
            omega_rad_s: self.omega,
            z_i_in_world: p_i - self.p_g,
            z_c_in_world: z_c,
            v_mean_in_world: self.v_com + self.omega * crate::plant::convert::perp(&z_c),
        }
    }
}
