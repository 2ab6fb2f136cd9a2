//! Ground friction on the payload, applied at its centre of mass.

use crate::check::{Checked, err, non_negative};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// Viscous and Coulomb friction between payload and ground, each on translation and rotation.
///
/// Viscous friction (−c v) is applied explicitly, from the velocity at the start of the step.
/// Coulomb friction is solved implicitly for the step, so it sticks and slips exactly instead of
/// chattering: with w the velocity the step would reach without it, the load stops when
/// |w| ≤ dt F_c / m (static friction cancels the rest) and otherwise slides with friction
/// −F_c ŵ. The same holds for the spin with the torque and the inertia.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Friction {
    pub viscous_n_s_per_m: f64,
    pub viscous_n_m_s_per_rad: f64,
    /// Coulomb force (μ m g), N.
    pub coulomb_n: f64,
    /// Coulomb torque, N·m.
    pub coulomb_n_m: f64,
}

impl Friction {
    /// The friction's own rules (fields named under `friction.`): every coefficient ≥ 0, and
    /// explicit viscous friction stable at `dt_s` on a load of at least `mass_kg`.
    ///
    /// # Errors
    /// The first field that breaks one.
    pub fn validate(&self, mass_kg: f64, dt_s: f64) -> Checked {
        let f = self;
        non_negative("friction.viscous_n_s_per_m", f.viscous_n_s_per_m)?;
        non_negative("friction.viscous_n_m_s_per_rad", f.viscous_n_m_s_per_rad)?;
        non_negative("friction.coulomb_n", f.coulomb_n)?;
        non_negative("friction.coulomb_n_m", f.coulomb_n_m)?;
        if f.viscous_n_s_per_m > 0.0 {
            // Explicit viscous friction is stable only while c dt / m < 2; insist on < 1 (no
            // overshoot).
            let m = mass_kg;
            if f.viscous_n_s_per_m * dt_s >= m {
                return err(
                    "friction.viscous_n_s_per_m",
                    format!("c·dt must stay below the mass ({m} kg): reduce dt_s or c"),
                );
            }
        }
        Ok(())
    }
}

/// What the friction model needs to know about the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepState {
    pub v_com_in_world: Vector2<f64>,
    pub omega_rad_s: f64,
    /// Sum of the other forces on the body, and their torque about the centre of mass.
    pub f_applied_in_world: Vector2<f64>,
    pub tau_applied_n_m: f64,
    pub mass_kg: f64,
    pub inertia_kg_m2: f64,
    pub dt_s: f64,
}

impl Friction {
    #[must_use]
    pub fn is_zero(&self) -> bool {
        self.viscous_n_s_per_m == 0.0
            && self.viscous_n_m_s_per_rad == 0.0
            && self.coulomb_n == 0.0
            && self.coulomb_n_m == 0.0
    }

    /// Friction force and torque on the payload for one step.
    #[must_use]
    pub fn wrench(&self, s: &StepState) -> (Vector2<f64>, f64) {
        let f_visc = -self.viscous_n_s_per_m * s.v_com_in_world;
        let tau_visc = -self.viscous_n_m_s_per_rad * s.omega_rad_s;
        let mut f = f_visc;
        if self.coulomb_n > 0.0 && s.mass_kg > 0.0 {
            let w = s.v_com_in_world + s.dt_s * (s.f_applied_in_world + f_visc) / s.mass_kg;
            let cap = s.dt_s * self.coulomb_n / s.mass_kg;
            let speed = w.norm();
            f += if speed <= cap {
                -s.mass_kg * w / s.dt_s
            } else {
                -self.coulomb_n * w / speed
            };
        }
        let mut tau = tau_visc;
        if self.coulomb_n_m > 0.0 && s.inertia_kg_m2 > 0.0 {
            let w = s.omega_rad_s + s.dt_s * (s.tau_applied_n_m + tau_visc) / s.inertia_kg_m2;
            let cap = s.dt_s * self.coulomb_n_m / s.inertia_kg_m2;
            tau += if w.abs() <= cap {
                -s.inertia_kg_m2 * w / s.dt_s
            } else {
                -self.coulomb_n_m * w.signum()
            };
        }
        (f, tau)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(v: f64, f_app: f64) -> StepState {
        StepState {
            v_com_in_world: Vector2::new(v, 0.0),
            omega_rad_s: 0.0,
            f_applied_in_world: Vector2::new(f_app, 0.0),
            tau_applied_n_m: 0.0,
            mass_kg: 2.0,
            inertia_kg_m2: 1.0,
            dt_s: 0.01,
        }
    }

    #[test]
    fn static_friction_holds_a_push_below_the_threshold() {
        let fr = Friction {
            coulomb_n: 1.0,
            ..Default::default()
        };
        let (f, _) = fr.wrench(&state(0.0, 0.8));
        assert!((f.x + 0.8).abs() < 1e-12, "cancels the push: {f:?}");
        let (f, _) = fr.wrench(&state(0.0, 1.5));
        assert!(
            (f.x + 1.0).abs() < 1e-12,
            "slides with kinetic friction: {f:?}"
        );
    }

    #[test]
    fn never_reverses_the_motion() {
        let fr = Friction {
            coulomb_n: 10.0,
            ..Default::default()
        };
        let s = state(0.01, 0.0);
        let (f, _) = fr.wrench(&s);
        let v_next = s.v_com_in_world.x + s.dt_s * f.x / s.mass_kg;
        assert!(v_next.abs() < 1e-15);
    }
}
