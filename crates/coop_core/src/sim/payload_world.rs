//! The payload with force robots as the loop's [`World`]: each robot senses the velocity of its
//! attachment point and acts with a force there.

use super::io::{Io, RobotIo};
use super::{Notes, World};
use crate::agent::{Local, Oracle};
use crate::net::Layout;
use crate::plant::{BodySnapshot, PayloadPlant, PlantConfig};
use crate::record::Recording;
use crate::scenario::NoiseSpec;
use nalgebra::{Rotation2, Vector2};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

pub(crate) struct PayloadWorld {
    plant: PayloadPlant,
    snap: BodySnapshot,
    /// The body's rotation at the current step: computed once, shared by every robot.
    rot: Rotation2<f64>,
    /// Attachment points in the body frame, by position.
    attach: Vec<Vector2<f64>>,
    layout: Layout,
    truth: Option<Truth>,
    /// Scratch by id: the forces handed to the plant or the recorder, points and velocities.
    forces: Vec<Vector2<f64>>,
    points: Vec<Vector2<f64>>,
    vels: Vec<Vector2<f64>>,
    /// Where a capped speed is reported (once), and the physics steps played.
    notes: Notes,
    noted: bool,
    steps: u64,
    dt_s: f64,
}

impl PayloadWorld {
    pub(crate) fn new(cfg: &PlantConfig, layout: &Layout, notes: Notes) -> Self {
        let plant = PayloadPlant::new(cfg);
        let n = plant.n_robots();
        let snap = plant.snapshot();
        Self {
            rot: Rotation2::new(snap.angle_rad),
            snap,
            attach: (0..n)
                .map(|p| plant.mounts()[layout.id_of(p) as usize].attach_in_body)
                .collect(),
            layout: layout.clone(),
            plant,
            truth: None,
            forces: Vec::new(),
            points: Vec::new(),
            vels: Vec::new(),
            notes,
            noted: false,
            steps: 0,
            dt_s: cfg.dt_s,
        }
    }

    /// Tells the user, once, that the payload reached the physics engine's speed cap.
    fn note_speed_cap(&mut self) {
        if self.noted || !self.plant.speed_capped() {
            return;
        }
        self.noted = true;
        let t = self.steps as f64 * self.dt_s;
        let msg = format!(
            "the payload reached the physics engine's speed cap of {:e} m/s by t = {t} s: from then on its \
             recorded motion is the cap's, not the dynamics' (forces, gains or dt_s make the run diverge)",
            crate::plant::MAX_SPEED_M_S
        );
        self.notes
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push(crate::warning::Warning::new("speed_cap", msg));
    }

    /// The world point of the robot at position p (what `BodySnapshot::point_in_world` gives).
    #[inline]
    fn point(&self, p: usize) -> Vector2<f64> {
        self.snap.origin_in_world + self.rot * self.attach[p]
    }
}

pub(crate) fn gaussian2(rng: &mut ChaCha8Rng) -> Vector2<f64> {
    use rand::RngExt;
    Vector2::new(rng.sample(StandardNormal), rng.sample(StandardNormal))
}

impl World for PayloadWorld {
    fn begin_step(&mut self, alive: &[bool], oracle: bool) {
        self.snap = self.plant.snapshot();
        self.rot = Rotation2::new(self.snap.angle_rad);
        if oracle {
            let n = self.attach.len();
            let points: Vec<Vector2<f64>> = (0..n)
                .map(|id| self.point(self.layout.pos_of(id as u32)))
                .collect();
            let alive_by_id: Vec<bool> = (0..n)
                .map(|id| alive[self.layout.pos_of(id as u32)])
                .collect();
            self.truth = Some(Truth::new(&self.plant, &self.snap, &points, &alive_by_id));
        }
    }

    #[inline]
    fn sense(&self, p: usize, step: u64, t_s: f64, io: RobotIo<'_>, noise: &NoiseSpec) -> Local {
        let point = self.point(p);
        let mut v = self.snap.velocity_at(&point);
        let mut f = io.force.copied().unwrap_or_else(Vector2::zeros);
        if let Some(rng) = io.rng {
            if noise.velocity_std_m_s > 0.0 {
                v += noise.velocity_std_m_s * gaussian2(rng);
            }
            if noise.force_std_n > 0.0 {
                f += noise.force_std_n * gaussian2(rng);
            }
        }
        if let Some(m) = io.v_meas {
            *m = v;
        }
        Local {
            step,
            t_s,
            v_contact_in_world: v,
            f_applied_in_world: f,
            oracle: self.truth.as_ref().map(|t| t.for_robot(&point)),
            arm: None,
        }
    }

    fn record(&mut self, rec: &mut Recording, io: &Io) {
        let n = self.attach.len();
        self.forces.clear();
        self.points.clear();
        self.vels.clear();
        for id in 0..n {
            let p = self.layout.pos_of(id as u32);
            self.forces.push(io.force[p]);
            self.points.push(self.point(p));
            self.vels.push(io.v_meas[p]);
        }
        rec.push_payload(&self.snap);
        rec.push_robots(&self.points, &self.vels, &self.forces);
    }

    fn recorded_state(&self) -> (&BodySnapshot, &[Vector2<f64>]) {
        (&self.snap, &self.points)
    }

    fn state_now(&self, points_by_id: &mut [Vector2<f64>]) -> BodySnapshot {
        for (id, out) in points_by_id.iter_mut().enumerate() {
            *out = self.point(self.layout.pos_of(id as u32));
        }
        self.snap
    }

    fn step(&mut self, io: &Io) {
        if !self.plant.physics() {
            // The load moves at its constant twist; the forces act on nothing.
            self.plant.apply_and_step(&[]);
            return;
        }
        let n = self.attach.len();
        self.forces.clear();
        self.forces
            .extend((0..n).map(|id| io.force[self.layout.pos_of(id as u32)]));
        self.plant.apply_and_step(&self.forces);
        self.steps += 1;
        self.note_speed_cap();
    }

    fn mass_properties(&self) -> (f64, f64) {
        (self.plant.total_mass_kg(), self.plant.total_inertia_kg_m2())
    }
}

/// The true load state of one step, for baseline agents ([`crate::agent::Agent::ORACLE`]).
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
    /// From every robot's point and liveness, in id order (the order of the sums).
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
            v_mean_in_world: self.v_com + self.omega * crate::geom::perp(&z_c),
        }
    }
}
