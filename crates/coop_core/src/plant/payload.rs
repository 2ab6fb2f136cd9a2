//! The payload world: one dynamic rigid body carrying point-mass robots, pushed by their forces.

use super::colliders::{obstacle_shape, payload_shape};
use super::convert::{perp, to_na, to_rapier};
use super::friction::{Friction, StepState};
use super::lone_body::LoneBody;
use super::shape::{Obstacle, Shape};
use nalgebra::{Rotation2, Vector2};
use rapier2d_f64::prelude::*;

/// A robot attached to the payload: where (body frame, relative to the geometric centre) and
/// how heavy. Robots are point masses rigidly fixed to the body; mass may be zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotMount {
    pub attach_in_body: Vector2<f64>,
    pub mass_kg: f64,
}

/// Everything the plant is built from (a validated scenario provides it).
#[derive(Debug, Clone, PartialEq)]
pub struct PlantConfig {
    pub shape: Shape,
    pub load_mass_kg: f64,
    /// Load inertia about the load's own centre of mass.
    pub load_inertia_kg_m2: f64,
    /// The load's centre of mass in the body frame; need not be the geometric centre.
    pub load_com_in_body: Vector2<f64>,
    pub robots: Vec<RobotMount>,
    /// Body-frame origin (geometric centre) and angle at t = 0.
    pub initial_pose: [f64; 3],
    /// Velocity of the system's centre of mass and spin at t = 0.
    pub initial_twist: [f64; 3],
    pub friction: Friction,
    pub obstacles: Vec<Obstacle>,
    pub dt_s: f64,
    /// When false there are no dynamics: the load keeps its initial twist and moves as a rigid
    /// body at that constant twist, whatever the robots do (benchmarks of the agents and the
    /// message layer, whose sensors still see a load in motion).
    pub physics: bool,
    /// Physics sub-steps per control step (≥ 1); more approach continuous-time dynamics under
    /// forces held over the control step.
    pub substeps: u32,
}

/// The payload's state at one instant, read once per step and shared by every robot's sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodySnapshot {
    pub origin_in_world: Vector2<f64>,
    pub angle_rad: f64,
    /// Centre of mass of payload plus robots.
    pub com_in_world: Vector2<f64>,
    pub v_com_in_world: Vector2<f64>,
    pub omega_rad_s: f64,
}

impl BodySnapshot {
    #[must_use]
    pub fn point_in_world(&self, p_in_body: &Vector2<f64>) -> Vector2<f64> {
        self.origin_in_world + Rotation2::new(self.angle_rad) * p_in_body
    }

    /// The state after moving `t_s` at this constant twist: the centre of mass translates at
    /// v_com, the body turns at ω about it (exact, not integrated).
    #[must_use]
    pub fn moved(&self, t_s: f64) -> BodySnapshot {
        let com = self.com_in_world + t_s * self.v_com_in_world;
        let turn = Rotation2::new(self.omega_rad_s * t_s);
        BodySnapshot {
            origin_in_world: com + turn * (self.origin_in_world - self.com_in_world),
            angle_rad: self.angle_rad + self.omega_rad_s * t_s,
            com_in_world: com,
            ..*self
        }
    }

    /// Rigid-body velocity of a world point: v = v_com + ω (p − p_com)^⊥.
    #[must_use]
    pub fn velocity_at(&self, p_in_world: &Vector2<f64>) -> Vector2<f64> {
        self.v_com_in_world + self.omega_rad_s * perp(&(p_in_world - self.com_in_world))
    }
}

/// The payload's speed cap (m/s). rapier caps every body's speed after each solver sub-step
/// (400 m/s by default) and its spin at 45° per step (78.5 rad/s at dt = 10 ms) to keep its
/// continuous collision detection reliable; the payload does not use CCD, and a capped velocity
/// would become the recorded truth without a word. So the spin is left uncapped
/// (`allow_fast_rotation`) and the speed cap is raised far above any physical use; a run that
/// still reaches it says so ([`PayloadPlant::speed_capped`]).
pub const MAX_SPEED_M_S: f64 = 1e5;

/// Set the speed cap of `world` to [`MAX_SPEED_M_S`] (rapier scales it by its length unit, 1 m).
pub(crate) fn raise_speed_cap(world: &mut PhysicsWorld) {
    let p = &mut world.integration_parameters;
    p.normalized_max_linear_velocity = MAX_SPEED_M_S / p.length_unit;
}

/// Whether a speed has reached the cap (rapier scales it down to the cap exactly).
#[must_use]
pub(crate) fn at_speed_cap(speed_m_s: f64) -> bool {
    speed_m_s >= MAX_SPEED_M_S * (1.0 - 1e-9)
}

/// How the payload is stepped. Both give the same numbers to the bit (see [`LoneBody`]).
/// The lone body is the common, hot case: kept inline (≈ 200 bytes), the world boxed.
#[allow(clippy::large_enum_variant)]
enum Dynamics {
    /// Nothing to touch: rapier's step replayed for the one body (no world kept).
    Lone(LoneBody),
    /// Obstacles (contacts): rapier's whole pipeline.
    World {
        world: Box<PhysicsWorld>,
        body: RigidBodyHandle,
    },
}

pub struct PayloadPlant {
    dynamics: Dynamics,
    mounts: Vec<RobotMount>,
    friction: Friction,
    physics: bool,
    substeps: u32,
    /// Without physics: the state at t = 0 and the steps played since.
    kinematic: Option<(BodySnapshot, u64)>,
    dt_s: f64,
    /// Whether the payload's speed has reached [`MAX_SPEED_M_S`].
    capped: bool,
}

impl PayloadPlant {
    /// The plant for `cfg`: a load with no obstacles is stepped without a rapier world
    /// ([`LoneBody`], the same numbers ≈ 20× faster and ≈ 300× smaller), one with obstacles by
    /// rapier's pipeline.
    #[must_use]
    pub fn new(cfg: &PlantConfig) -> Self {
        Self::build(cfg, true)
    }

    /// The plant for `cfg` stepped by rapier's whole pipeline even where nothing can touch the
    /// load: the reference [`PayloadPlant::new`]'s replay is tested against, and the bench's
    /// comparison.
    #[must_use]
    pub fn with_rapier_pipeline(cfg: &PlantConfig) -> Self {
        Self::build(cfg, false)
    }

    /// Whether the load is stepped without a rapier world (see [`PayloadPlant::new`]).
    #[must_use]
    pub fn is_lone_body(&self) -> bool {
        matches!(self.dynamics, Dynamics::Lone(_))
    }

    fn build(cfg: &PlantConfig, replay_lone: bool) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        let substeps = cfg.substeps.max(1);
        world.integration_parameters.dt = cfg.dt_s / f64::from(substeps);
        raise_speed_cap(&mut world);
        // Robots are point masses on the body, summed once (exact parallel-axis sums) rather
        // than one collider each, so the broad phase does not grow with n.
        let robots_mass: MassProperties = cfg
            .robots
            .iter()
            .map(|r| MassProperties::new(to_rapier(&r.attach_in_body), r.mass_kg, 0.0))
            .sum();
        let [x, y, th] = cfg.initial_pose;
        let rb = RigidBodyBuilder::dynamic()
            .pose(Pose::new(Vector::new(x, y), th))
            .additional_mass_properties(robots_mass)
            .allow_fast_rotation(true)
            .can_sleep(false);
        let load =
            ColliderBuilder::new(payload_shape(&cfg.shape)).mass_properties(MassProperties::new(
                to_rapier(&cfg.load_com_in_body),
                cfg.load_mass_kg,
                cfg.load_inertia_kg_m2,
            ));
        let (body, _) = world.insert(rb, load);
        {
            let b = &mut world.bodies[body];
            b.recompute_mass_properties_from_colliders(&world.colliders);
            b.set_linvel(
                Vector::new(cfg.initial_twist[0], cfg.initial_twist[1]),
                true,
            );
            b.set_angvel(cfg.initial_twist[2], true);
        }
        for o in &cfg.obstacles {
            let (pose, shape) = obstacle_shape(o);
            world.insert(
                RigidBodyBuilder::fixed().pose(pose),
                ColliderBuilder::new(shape),
            );
        }
        let dynamics = match replay_lone.then(|| LoneBody::from_world(&world, body)) {
            Some(Some(lone)) => Dynamics::Lone(lone),
            _ => Dynamics::World {
                world: Box::new(world),
                body,
            },
        };
        let mut plant = Self {
            dynamics,
            mounts: cfg.robots.clone(),
            friction: cfg.friction,
            physics: cfg.physics,
            substeps,
            kinematic: None,
            dt_s: cfg.dt_s,
            capped: false,
        };
        if !cfg.physics {
            plant.kinematic = Some((plant.snapshot(), 0));
        }
        plant
    }

    /// Whether the payload's speed has reached [`MAX_SPEED_M_S`] at some physics step (then
    /// rapier held it there: the recorded motion is not the dynamics').
    #[must_use]
    pub fn speed_capped(&self) -> bool {
        self.capped
    }

    /// Whether stepping integrates the world (false: frozen, for benchmarks of the agents).
    #[must_use]
    pub fn physics(&self) -> bool {
        self.physics
    }

    #[must_use]
    pub fn n_robots(&self) -> usize {
        self.mounts.len()
    }

    #[must_use]
    pub fn mounts(&self) -> &[RobotMount] {
        &self.mounts
    }

    #[must_use]
    pub fn snapshot(&self) -> BodySnapshot {
        if let Some((s0, k)) = &self.kinematic {
            return s0.moved(*k as f64 * self.dt_s);
        }
        let (pose, com, linvel, angvel) = match &self.dynamics {
            Dynamics::Lone(b) => (b.position(), b.center_of_mass(), b.linvel(), b.angvel()),
            Dynamics::World { world, body } => {
                let b = &world.bodies[*body];
                (b.position(), b.center_of_mass(), b.linvel(), b.angvel())
            }
        };
        BodySnapshot {
            origin_in_world: to_na(pose.translation),
            angle_rad: pose.rotation.angle(),
            com_in_world: to_na(com),
            v_com_in_world: to_na(linvel),
            omega_rad_s: angvel,
        }
    }

    /// The body's mass properties about its own centre of mass (payload and robots).
    fn local_mprops(&self) -> &MassProperties {
        match &self.dynamics {
            Dynamics::Lone(b) => b.local_mprops(),
            Dynamics::World { world, body } => &world.bodies[*body].mass_properties().local_mprops,
        }
    }

    /// Total mass (payload + robots) as rapier sees it.
    #[must_use]
    pub fn total_mass_kg(&self) -> f64 {
        self.local_mprops().mass()
    }

    /// Total inertia about the system's centre of mass as rapier sees it.
    #[must_use]
    pub fn total_inertia_kg_m2(&self) -> f64 {
        let mp = self.local_mprops();
        if mp.inv_principal_inertia > 0.0 {
            1.0 / mp.inv_principal_inertia
        } else {
            0.0
        }
    }

    /// Holds each robot's force (world frame) over the control step and advances the world by
    /// dt, in `substeps` equal sub-steps; each re-applies the forces at the attachment points'
    /// current positions (the lever arms follow the body) and adds ground friction.
    pub fn apply_and_step(&mut self, forces_in_world: &[Vector2<f64>]) {
        if let Some((_, k)) = &mut self.kinematic {
            *k += 1;
            return;
        }
        for _ in 0..self.substeps {
            self.substep(forces_in_world);
        }
    }

    fn substep(&mut self, forces_in_world: &[Vector2<f64>]) {
        let snap = self.snapshot();
        let (mass_kg, inertia_kg_m2) = (self.total_mass_kg(), self.total_inertia_kg_m2());
        let dt_s = match &self.dynamics {
            Dynamics::Lone(b) => b.dt_s(),
            Dynamics::World { world, .. } => world.integration_parameters.dt,
        };
        let mut f_sum = Vector2::zeros();
        let mut tau_sum = 0.0;
        // The lever arms at the sub-step's midpoint. A force held in the world frame at a point
        // of the body has the torque r(t) × f, with r = p − p_com turning at ω over the step;
        // rapier's integrator takes the torque it is handed as constant, so handing it the
        // torque of the pose at the step's start (what `add_force_at_point` does) is the
        // mean torque only to O(ω dt): at ω = 0.3 rad/s and dt = 10 ms it put every
        // identification of z_C from ω̇ off by ≈ |z_C| ω dt/2 = 0.15 mm (Franchi et al.'s
        // observer assumes the continuous plant). The torque at the midpoint angle θ + ω dt/2
        // is the mean to O((ω dt)²) at no cost.
        let rot = Rotation2::new(snap.angle_rad);
        let rot_mid = Rotation2::new(snap.angle_rad + 0.5 * snap.omega_rad_s * dt_s);
        let com_in_body = rot.inverse() * (snap.com_in_world - snap.origin_in_world);
        let (mut user_force, mut user_torque) = (rapier2d_f64::math::Vector::ZERO, 0.0);
        for (m, f) in self.mounts.iter().zip(forces_in_world) {
            let r = rot_mid * (m.attach_in_body - com_in_body);
            let tau = perp(&r).dot(f);
            user_force += to_rapier(f);
            user_torque += tau;
            f_sum += f;
            tau_sum += tau;
        }
        // Wrenches added in this order (the sum's rounding is rapier's accumulation order).
        let mut wrenches = [
            (user_force, user_torque),
            (rapier2d_f64::math::Vector::ZERO, 0.0),
        ];
        if !self.friction.is_zero() {
            let (f, tau) = self.friction.wrench(&StepState {
                v_com_in_world: snap.v_com_in_world,
                omega_rad_s: snap.omega_rad_s,
                f_applied_in_world: f_sum,
                tau_applied_n_m: tau_sum,
                mass_kg,
                inertia_kg_m2,
                dt_s,
            });
            wrenches[1] = (to_rapier(&f), tau);
        }
        // rapier keeps user forces and torques across steps: both are cleared first
        // (reset_forces alone leaves the torque accumulating). A zero wrench adds nothing.
        let speed = match &mut self.dynamics {
            Dynamics::Lone(b) => {
                b.reset_forces();
                for (f, tau) in wrenches {
                    b.add_force(f);
                    b.add_torque(tau);
                }
                b.step();
                b.linvel().length()
            }
            Dynamics::World { world, body } => {
                let b = &mut world.bodies[*body];
                b.reset_forces(true);
                b.reset_torques(true);
                for (f, tau) in wrenches {
                    b.add_force(f, true);
                    b.add_torque(tau, true);
                }
                world.step();
                world.bodies[*body].linvel().length()
            }
        };
        if !self.capped {
            self.capped = at_speed_cap(speed);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One robot on a spinning disc pushes with a force held in the world frame. Its lever arm
    /// turns over the step, so the continuous plant's spin changes by
    /// Δω = F |r| (sin(θ₀ + ω dt) − sin θ₀) / (ω J) (r = |r|(cos θ, sin θ), f = (0, F), spin
    /// nearly constant). The torque of the start pose is off by ≈ (ω dt / 2) tan θ₀ relative
    /// (0.8 % here); the midpoint's by O((ω dt)²) (measured 2e-5).
    #[test]
    fn a_held_force_turns_the_load_as_the_continuous_plant_does() {
        let (r_m, j_kg_m2, f_n, omega, theta0, dt) = (0.5, 0.25, 1.0, 2.0, 0.7, 0.01);
        let cfg = PlantConfig {
            shape: Shape::Disc { radius_m: 0.6 },
            load_mass_kg: 2.0,
            load_inertia_kg_m2: j_kg_m2,
            load_com_in_body: Vector2::zeros(),
            robots: vec![RobotMount {
                attach_in_body: Vector2::new(r_m, 0.0),
                mass_kg: 0.0,
            }],
            initial_pose: [0.0, 0.0, theta0],
            initial_twist: [0.0, 0.0, omega],
            friction: Friction::default(),
            obstacles: vec![],
            dt_s: dt,
            physics: true,
            substeps: 1,
        };
        let mut plant = PayloadPlant::new(&cfg);
        plant.apply_and_step(&[Vector2::new(0.0, f_n)]);
        let d_omega = plant.snapshot().omega_rad_s - omega;
        let continuous =
            f_n * r_m * ((theta0 + omega * dt).sin() - theta0.sin()) / (omega * j_kg_m2);
        let start_pose = f_n * r_m * theta0.cos() * dt / j_kg_m2;
        assert!(
            (start_pose / continuous - 1.0).abs() > 5e-3,
            "the case must tell the two apart"
        );
        assert!(
            (d_omega / continuous - 1.0).abs() < 1e-4,
            "Δω = {d_omega}, continuous {continuous}, start pose {start_pose}"
        );
    }
}
