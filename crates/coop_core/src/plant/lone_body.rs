//! One free rigid body with nothing to touch, stepped as rapier 0.36.1 steps it — bit for bit —
//! without a physics world around it.
//!
//! Why: a payload with no obstacles is a single dynamic body whose only inputs are the forces
//! the robots hand it. rapier's pipeline for it (broad and narrow phase, islands, the staged
//! solver's stage machine, quarantine checks) costs ≈ 4 µs a step and ≈ 30 KB of workspace per
//! world, of which the arithmetic that moves the body is ≈ 30 floating-point operations per
//! solver sub-step. A batch of 1 024 environments is then bound by that overhead and by memory
//! (57 MB of worlds against an 8 MiB L3), not by the dynamics. This file replays exactly those
//! operations, in rapier's order and with rapier's own maths types (glamx `Pose2`/`Rot2`,
//! parry's `MassProperties`), so a run is the same run to the last bit with either
//! (`tests::replays_rapier_bit_for_bit` holds it to that on random bodies, forces and faults,
//! and every reproduction's JSON is unchanged).
//!
//! What one `step` (one rapier `PhysicsWorld::step` of length `dt`) does for a lone dynamic body,
//! with the rapier source it follows:
//! 1. effective force `f = f_user + g m s_g`, torque `τ = τ_user`
//!    (`RigidBodyForces::compute_effective_force_and_torque`);
//! 2. the solver body is the centre-of-mass pose `P · T(c_local)`, and its per-sub-step velocity
//!    increment is `Δv = f ⊙ m⁻¹ h`, `Δω = I⁻¹ τ h` with `h = dt / num_solver_iterations`
//!    (`staged_island_solver/worker.rs`, first stage; `init.rs` for `h`);
//! 3. `num_solver_iterations` times: `v += Δv`, `ω += Δω`, the speed cap, then the linearised
//!    pose update `q ← normalize(q + i ω h q)`, `x += v h` (worker.rs "integrate positions",
//!    `RigidBodyVelocity::integrate_linearized`); no constraint touches a lone body;
//! 4. write-back: damping `v / (1 + dt d)`, pose `P = P_com · T(−c_local)` (worker.rs last stage);
//! 5. a non-finite pose quarantines the body — it stays at its last pose, at rest, disabled —
//!    otherwise the pose is taken and the world-frame mass properties follow it
//!    (`advance_to_final_positions`, `Quarantine::apply_end_step`).
//!
//! Valid only while rapier's version is pinned (`=0.36.1` in the workspace): a rapier update
//! must re-run the equivalence test before anything else.

use rapier2d_f64::math::{Pose, Real, Rotation, Vector};
use rapier2d_f64::prelude::{MassProperties, PhysicsWorld, RigidBodyHandle};

/// A lone dynamic body's state and the constants of its step, read from the rapier world it was
/// built in (so the mass properties are rapier's own to the bit).
#[derive(Debug, Clone)]
pub(super) struct LoneBody {
    position: Pose,
    linvel: Vector,
    angvel: Real,
    user_force: Vector,
    user_torque: Real,
    local_mprops: MassProperties,
    world_com: Vector,
    effective_inv_mass: Vector,
    effective_world_inv_inertia: Real,
    /// `g m s_g`: constant (gravity, mass and scale do not change).
    gravity_force: Vector,
    linear_damping: Real,
    angular_damping: Real,
    /// rapier's step length (one call of `step`) and its solver sub-step `h`.
    dt_s: Real,
    h_s: Real,
    solver_substeps: usize,
    max_linear_velocity: Real,
    /// rapier disabled the body after a non-finite pose (its quarantine): it no longer moves.
    quarantined: bool,
}

impl LoneBody {
    /// The body `body` of `world` as it stands before its first step. `None` when the world
    /// holds anything this replay does not cover (another body, joints, spin capping, extra
    /// solver iterations, locked axes): the caller keeps rapier's pipeline then.
    pub(super) fn from_world(world: &PhysicsWorld, body: RigidBodyHandle) -> Option<Self> {
        let b = &world.bodies[body];
        let p = &world.integration_parameters;
        let lone = world.bodies.len() == 1
            && world.colliders.len() == b.colliders().len()
            && world.impulse_joints.is_empty()
            && world.multibody_joints.multibodies().next().is_none()
            && world.soft_bodies.is_empty()
            && b.is_dynamic()
            && b.is_enabled()
            && !b.is_ccd_enabled()
            && b.locked_axes().is_empty()
            && b.additional_solver_iterations() == 0
            && b.additional_pgs_iterations() == 0
            && !b.is_sleeping()
            && p.num_solver_iterations >= 1
            && p.dt > 0.0
            && b.is_fast_rotation_allowed();
        if !lone {
            return None;
        }
        let mp = b.mass_properties();
        Some(Self {
            position: *b.position(),
            linvel: b.linvel(),
            angvel: b.angvel(),
            user_force: b.user_force(),
            user_torque: b.user_torque(),
            local_mprops: mp.local_mprops,
            world_com: mp.world_com,
            effective_inv_mass: mp.effective_inv_mass,
            effective_world_inv_inertia: mp.effective_world_inv_inertia,
            gravity_force: world.gravity * mp.effective_mass() * b.gravity_scale(),
            linear_damping: b.linear_damping(),
            angular_damping: b.angular_damping(),
            dt_s: p.dt,
            h_s: p.dt / p.num_solver_iterations as Real,
            solver_substeps: p.num_solver_iterations,
            max_linear_velocity: p.max_linear_velocity(),
            quarantined: false,
        })
    }

    pub(super) fn position(&self) -> &Pose {
        &self.position
    }

    pub(super) fn center_of_mass(&self) -> Vector {
        self.world_com
    }

    pub(super) fn linvel(&self) -> Vector {
        self.linvel
    }

    pub(super) fn angvel(&self) -> Real {
        self.angvel
    }

    pub(super) fn local_mprops(&self) -> &MassProperties {
        &self.local_mprops
    }

    pub(super) fn dt_s(&self) -> Real {
        self.dt_s
    }

    /// `RigidBody::reset_forces` and `reset_torques`: a zero (of either sign) is left as it is.
    pub(super) fn reset_forces(&mut self) {
        if self.user_force != Vector::ZERO {
            self.user_force = Vector::ZERO;
        }
        if self.user_torque != 0.0 {
            self.user_torque = 0.0;
        }
    }

    /// `RigidBody::add_force`: a zero force is not added (so the sign of a zero sum is rapier's).
    pub(super) fn add_force(&mut self, force: Vector) {
        if force != Vector::ZERO {
            self.user_force += force;
        }
    }

    /// `RigidBody::add_torque`, likewise.
    pub(super) fn add_torque(&mut self, torque: Real) {
        if torque != 0.0 {
            self.user_torque += torque;
        }
    }

    /// One rapier step of length `dt` (steps 1–5 of the module's doc).
    pub(super) fn step(&mut self) {
        if self.quarantined {
            return;
        }
        let force = self.user_force + self.gravity_force;
        let torque = self.user_torque;
        let h = self.h_s;
        let mut pose = self
            .position
            .prepend_translation(self.local_mprops.local_com);
        let (mut lin, mut ang) = (self.linvel, self.angvel);
        let incr_ang = self.effective_world_inv_inertia * torque * h;
        let incr_lin = force * self.effective_inv_mass * h;
        for _ in 0..self.solver_substeps {
            lin += incr_lin;
            ang += incr_ang;
            if self.max_linear_velocity != Real::MAX {
                let n = lin.length();
                if n > self.max_linear_velocity {
                    lin *= self.max_linear_velocity / n;
                }
            }
            let dang = ang * h;
            let (re, im) = (pose.rotation.re, pose.rotation.im);
            pose.rotation = Rotation::from_cos_sin_unchecked(re - dang * im, im + dang * re);
            pose.rotation.normalize_mut();
            pose.translation += lin * h;
        }
        self.linvel = lin * (1.0 / (1.0 + self.dt_s * self.linear_damping));
        self.angvel = ang * (1.0 / (1.0 + self.dt_s * self.angular_damping));
        let next = Pose::from_parts(pose.translation, pose.rotation)
            .prepend_translation(-self.local_mprops.local_com);
        if !next.is_finite() {
            // `Quarantine::apply_end_step` with `sanitize_body_dynamics`.
            self.linvel = Vector::ZERO;
            self.angvel = 0.0;
            self.user_force = Vector::ZERO;
            self.user_torque = 0.0;
            self.quarantined = true;
            return;
        }
        self.position = next;
        self.world_com = self.local_mprops.world_com(&self.position);
        self.effective_world_inv_inertia =
            self.local_mprops.world_inv_inertia(&self.position.rotation);
        self.effective_inv_mass = Vector::splat(self.local_mprops.inv_mass);
    }
}

#[cfg(test)]
mod tests {
    use crate::plant::{BodySnapshot, Friction, PayloadPlant, PlantConfig, RobotMount, Shape};
    use nalgebra::Vector2;
    use proptest::prelude::*;

    fn bits(s: &BodySnapshot) -> [u64; 7] {
        [
            s.origin_in_world.x.to_bits(),
            s.origin_in_world.y.to_bits(),
            s.angle_rad.to_bits(),
            s.com_in_world.x.to_bits(),
            s.com_in_world.y.to_bits(),
            s.v_com_in_world.x.to_bits(),
            s.v_com_in_world.y.to_bits(),
        ]
    }

    fn shape(kind: u8, a: f64, b: f64) -> Shape {
        match kind % 4 {
            0 => Shape::Disc { radius_m: a },
            1 => Shape::Ring {
                radius_m: a,
                width_m: 0.3 * a,
            },
            2 => Shape::Box {
                half_extents_m: [a, b],
            },
            _ => Shape::Polygon {
                vertices_m: vec![[a, 0.0], [0.0, b], [-a, 0.0], [0.0, -b]],
            },
        }
    }

    /// A force of each class the loop can hand the plant: ordinary, exactly zero (either sign),
    /// huge (the speed cap), and one not finite (rapier's quarantine).
    fn force(class: u8, x: f64, y: f64) -> Vector2<f64> {
        match class % 16 {
            0 => Vector2::new(0.0, 0.0),
            1 => Vector2::new(-0.0, 0.0),
            2 => Vector2::new(x, -0.0),
            3 => Vector2::new(x * 1e9, y * 1e9),
            _ => Vector2::new(x, y),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn config(
        kind: u8,
        size: (f64, f64),
        mass_kg: f64,
        com: (f64, f64),
        robots: &[(f64, f64, f64)],
        pose: [f64; 3],
        twist: [f64; 3],
        friction: Option<(f64, f64)>,
        substeps: u32,
        dt_s: f64,
    ) -> PlantConfig {
        let (a, b) = size;
        PlantConfig {
            shape: shape(kind, a, b),
            load_mass_kg: mass_kg,
            load_inertia_kg_m2: 0.5 * mass_kg * (a * a + b * b) / 2.0,
            load_com_in_body: Vector2::new(com.0, com.1),
            robots: robots
                .iter()
                .map(|&(x, y, m)| RobotMount {
                    attach_in_body: Vector2::new(x, y),
                    mass_kg: m,
                })
                .collect(),
            initial_pose: pose,
            initial_twist: twist,
            friction: friction.map_or_else(Friction::default, |(c, mu)| Friction {
                viscous_n_s_per_m: c,
                viscous_n_m_s_per_rad: 0.1 * c,
                coulomb_n: mu,
                coulomb_n_m: 0.1 * mu,
            }),
            obstacles: vec![],
            dt_s,
            physics: true,
            substeps,
        }
    }

    /// Steps the replay and rapier's pipeline side by side and asks for every bit of the state.
    fn same_run(cfg: &PlantConfig, forces: &[Vec<Vector2<f64>>]) -> Result<(), TestCaseError> {
        let mut lone = PayloadPlant::new(cfg);
        let mut world = PayloadPlant::with_rapier_pipeline(cfg);
        prop_assert!(lone.is_lone_body() && !world.is_lone_body());
        prop_assert_eq!(
            lone.total_mass_kg().to_bits(),
            world.total_mass_kg().to_bits()
        );
        prop_assert_eq!(
            lone.total_inertia_kg_m2().to_bits(),
            world.total_inertia_kg_m2().to_bits()
        );
        for (k, f) in forces.iter().enumerate() {
            let (a, b) = (lone.snapshot(), world.snapshot());
            prop_assert_eq!(bits(&a), bits(&b), "step {}: {:?} vs {:?}", k, a, b);
            prop_assert_eq!(a.omega_rad_s.to_bits(), b.omega_rad_s.to_bits());
            lone.apply_and_step(f);
            world.apply_and_step(f);
        }
        prop_assert_eq!(lone.speed_capped(), world.speed_capped());
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]

        #[test]
        fn replays_rapier_bit_for_bit(
            kind in 0u8..4,
            size in (0.1f64..2.0, 0.1f64..2.0),
            mass_kg in 0.05f64..50.0,
            com in (-0.3f64..0.3, -0.3f64..0.3),
            robots in prop::collection::vec((-1.5f64..1.5, -1.5f64..1.5, prop_oneof![Just(0.0), 0.0f64..5.0]), 1..7),
            pose in (-5.0f64..5.0, -5.0f64..5.0, -7.0f64..7.0),
            twist in (-2.0f64..2.0, -2.0f64..2.0, -20.0f64..20.0),
            friction in prop::option::of((0.0f64..1.0, 0.0f64..3.0)),
            substeps in 1u32..4,
            dt_s in prop_oneof![Just(0.01), 0.0005f64..0.05],
            steps in prop::collection::vec(prop::collection::vec((0u8..16, -20.0f64..20.0, -20.0f64..20.0), 6), 1..80),
        ) {
            let cfg = config(kind, size, mass_kg, com, &robots, [pose.0, pose.1, pose.2],
                [twist.0, twist.1, twist.2], friction, substeps, dt_s);
            let forces: Vec<Vec<Vector2<f64>>> = steps
                .iter()
                .map(|row| row.iter().take(robots.len()).map(|&(c, x, y)| force(c, x, y)).collect())
                .collect();
            same_run(&cfg, &forces)?;
        }
    }

    /// A force that is not finite: rapier quarantines the body (last pose, at rest, disabled)
    /// and so does the replay, for every step after it too.
    #[test]
    fn a_non_finite_force_freezes_the_body_as_rapier_does() {
        let cfg = config(
            2,
            (0.5, 0.3),
            3.0,
            (0.05, 0.0),
            &[(0.4, 0.0, 1.0), (-0.4, 0.1, 0.0)],
            [1.0, 2.0, 0.3],
            [0.2, -0.1, 0.5],
            None,
            2,
            0.01,
        );
        let ok = vec![Vector2::new(1.0, 0.5), Vector2::new(-0.3, 0.2)];
        let bad = vec![Vector2::new(f64::NAN, 0.0), Vector2::new(0.0, 1.0)];
        let inf = vec![Vector2::new(f64::INFINITY, 0.0), Vector2::new(0.0, 1.0)];
        let forces = [
            vec![ok.clone(); 5],
            vec![bad],
            vec![ok.clone(); 5],
            vec![inf],
            vec![ok],
        ]
        .concat();
        same_run(&cfg, &forces).unwrap();
        let mut plant = PayloadPlant::new(&cfg);
        for f in &forces[..6] {
            plant.apply_and_step(f);
        }
        let frozen = plant.snapshot();
        assert_eq!(frozen.v_com_in_world, Vector2::zeros());
        assert!(frozen.origin_in_world.iter().all(|x| x.is_finite()));
    }

    /// Obstacles keep rapier's pipeline (contacts are rapier's to solve).
    #[test]
    fn obstacles_keep_the_pipeline() {
        let mut cfg = config(
            0,
            (0.5, 0.5),
            1.0,
            (0.0, 0.0),
            &[(0.5, 0.0, 0.0)],
            [0.0; 3],
            [0.0; 3],
            None,
            1,
            0.01,
        );
        assert!(PayloadPlant::new(&cfg).is_lone_body());
        cfg.obstacles = vec![crate::plant::Obstacle::Wall {
            from_m: [3.0, -1.0],
            to_m: [3.0, 1.0],
            thickness_m: 0.1,
        }];
        assert!(!PayloadPlant::new(&cfg).is_lone_body());
    }
}
