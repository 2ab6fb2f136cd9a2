//! Ground friction on the payload, applied at its centre of mass.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// Viscous and Coulomb friction between payload and ground. Coulomb terms are regularised with
/// tanh(|v| / regularization) so the force is continuous through zero velocity.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Friction {
    pub viscous_n_s_per_m: f64,
    pub viscous_n_m_s_per_rad: f64,
    pub coulomb_n: f64,
    pub coulomb_n_m: f64,
    /// Speed (m/s, and rad/s for the torque) below which Coulomb friction fades linearly.
    pub regularization: f64,
}

impl Friction {
    #[must_use]
    pub fn is_zero(&self) -> bool {
        self.viscous_n_s_per_m == 0.0
            && self.viscous_n_m_s_per_rad == 0.0
            && self.coulomb_n == 0.0
            && self.coulomb_n_m == 0.0
    }

    /// Force and torque on the payload given its centre-of-mass velocity and spin.
    #[must_use]
    pub fn wrench(&self, v_com_in_world: &Vector2<f64>, omega_rad_s: f64) -> (Vector2<f64>, f64) {
        let eps = if self.regularization > 0.0 {
            self.regularization
        } else {
            1e-3
        };
        let speed = v_com_in_world.norm();
        let mut f = -self.viscous_n_s_per_m * v_com_in_world;
        if speed > 0.0 {
            f -= self.coulomb_n * (speed / eps).tanh() * v_com_in_world / speed;
        }
        let tau = -self.viscous_n_m_s_per_rad * omega_rad_s
            - self.coulomb_n_m * (omega_rad_s / eps).tanh();
        (f, tau)
    }
}
