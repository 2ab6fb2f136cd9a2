//! The nonlinear observer of z_C (Franchi et al. slides, "Observer of z_C", eq. (1)).
//!
//! With x = (z_C,x, z_C,y, ω), measured y = ω and known inputs u = (f̄_x, f̄_y, η):
//!
//!   ẋ₁ = −x₂ x₃,  ẋ₂ = x₁ x₃,  ẋ₃ = x₁ u₂ − x₂ u₁ + u₃
//!
//! and the observer (1)
//!
//!   x̂̇₁ = −x̂₂ y + u₂ (y − x̂₃),  x̂̇₂ = x̂₁ y − u₁ (y − x̂₃),
//!   x̂̇₃ = x̂₁ u₂ − x̂₂ u₁ + k_e (y − x̂₃) + u₃.
//!
//! Both are ż = M(y, u) z + b(y, u) with M = S − diag(0, 0, k_e), S skew-symmetric (the true
//! state satisfies it because x₃ = y), so the error e = x − x̂ obeys ė = M e and
//! V = ½‖e‖² has V̇ = −k_e e₃² ≤ 0 (eq. (2) and the proof). The observer converges when ω ≢ 0
//! and f̄ ≢ 0 (det of the observability matrix is −x₃ (u₁² + u₂²)).
//!
//! Sampling: each step applies the exact flow of the frozen-input linear system,
//! ẑ ← e^{dt M} ẑ + ∫₀^dt e^{s M} ds · b, so the sampled error map e ← e^{dt M} e is
//! non-expansive (e^{dt M} is the flow of ė = M e, along which ‖e‖ never grows): the Lyapunov
//! property survives discretisation, which an Euler step would break.

use nalgebra::{Matrix3, Matrix6, Vector3};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZcObserver {
    k_e: f64,
    x_hat: Vector3<f64>,
    /// ∫ ω² ‖f̄‖² dt: the running observability measure (det O = −ω ‖f̄‖²).
    excitation: f64,
}

impl ZcObserver {
    /// Gain `k_e` > 0, initial guess of z_C (ω̂ starts at the first measurement).
    #[must_use]
    pub fn new(k_e: f64, z_c_guess: [f64; 2]) -> Self {
        Self {
            k_e,
            x_hat: Vector3::new(z_c_guess[0], z_c_guess[1], f64::NAN),
            excitation: 0.0,
        }
    }

    /// The system matrix M(y, u) and input b(y, u) shared by the plant model and the observer.
    #[must_use]
    pub fn model(k_e: f64, y: f64, u: [f64; 3]) -> (Matrix3<f64>, Vector3<f64>) {
        Self::model_split(k_e, y, y, u)
    }

    /// M and b with the rotation rate `y_rot` and the measurement `y_meas` given apart (equal in
    /// the continuous-time observer).
    #[must_use]
    pub fn model_split(
        k_e: f64,
        y_rot: f64,
        y_meas: f64,
        u: [f64; 3],
    ) -> (Matrix3<f64>, Vector3<f64>) {
        let [u1, u2, u3] = u;
        let m = Matrix3::new(
            0.0, -y_rot, -u2, //
            y_rot, 0.0, u1, //
            u2, -u1, -k_e,
        );
        let y = y_meas;
        (m, Vector3::new(u2 * y, -u1 * y, k_e * y + u3))
    }

    /// Exact flow over dt of ż = M z + b with M, b frozen: (e^{dt M}, ∫₀^dt e^{sM} ds b),
    /// from one 6×6 exponential of [[M, b], [0, 0]].
    #[must_use]
    pub fn flow(m: &Matrix3<f64>, b: &Vector3<f64>, dt: f64) -> (Matrix3<f64>, Vector3<f64>) {
        let mut aug = Matrix6::zeros();
        aug.fixed_view_mut::<3, 3>(0, 0).copy_from(&(m * dt));
        aug.fixed_view_mut::<3, 1>(0, 3).copy_from(&(b * dt));
        let e = aug.exp();
        (
            e.fixed_view::<3, 3>(0, 0).into_owned(),
            e.fixed_view::<3, 1>(0, 3).into_owned(),
        )
    }

    /// One step of length `dt` with the measured ω (`y`) and the inputs (f̄_x, f̄_y, η) that act
    /// over it.
    pub fn step(&mut self, y: f64, u: [f64; 3], dt: f64) {
        if self.x_hat.z.is_nan() {
            self.x_hat.z = y;
        }
        let (m, b) = Self::model(self.k_e, y, u);
        let (phi, gamma) = Self::flow(&m, &b, dt);
        self.x_hat = phi * self.x_hat + gamma;
        self.excitation += dt * y * y * (u[0] * u[0] + u[1] * u[1]);
    }

    /// One control step [t_s, t_{s+1}) of a continuous-time plant whose inputs are held over
    /// the step, with ω sampled at both ends (`y_prev` = ω_s, `y` = ω_{s+1}). Freezing the
    /// measurement at one end value biases ẑ_C by O(dt): the true ω ramps across the step, and
    /// the innovation y − x̂₃ then carries ±Δω/2 on average. The frozen flow at the midpoint
    /// (ω_s + ω_{s+1})/2, the ramp's mean, cancels that first-order term (test below: 40× less
    /// at dt = 0.01 s).
    pub fn step_sampled(&mut self, y_prev: f64, y: f64, u: [f64; 3], dt: f64) {
        if self.x_hat.z.is_nan() {
            self.x_hat.z = y_prev;
        }
        self.step(0.5 * (y_prev + y), u, dt);
    }

    /// Current estimate of z_C.
    #[must_use]
    pub fn z_c(&self) -> [f64; 2] {
        [self.x_hat.x, self.x_hat.y]
    }

    /// ∫ ω² ‖f̄‖² dt so far: zero means z_C has not been observable at all.
    #[must_use]
    pub fn excitation(&self) -> f64 {
        self.excitation
    }

    #[must_use]
    pub fn state(&self) -> Vector3<f64> {
        self.x_hat
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A "true" system sampled with the same exact flow, driven by known inputs; the observer
    /// starts wrong. Returns V_k = ½‖x_k − x̂_k‖².
    fn errors(u_of_t: impl Fn(f64) -> [f64; 3], steps: usize) -> Vec<f64> {
        let dt = 0.01;
        let k_e = 2.0;
        let mut x = Vector3::new(0.08, -0.05, 0.6);
        let mut obs = ZcObserver::new(k_e, [0.0, 0.0]);
        let mut v = Vec::new();
        for k in 0..steps {
            let u = u_of_t(k as f64 * dt);
            let y = x.z;
            obs.step(y, u, dt);
            let (m, b) = ZcObserver::model(k_e, y, u);
            let (phi, gamma) = ZcObserver::flow(&m, &b, dt);
            x = phi * x + gamma;
            v.push(0.5 * (x - obs.state()).norm_squared());
        }
        v
    }

    #[test]
    fn lyapunov_function_never_grows_and_the_error_vanishes_when_excited() {
        let v = errors(|_| [0.5, 0.3, 0.0], 6000);
        for w in v.windows(2) {
            assert!(
                w[1] <= w[0] * (1.0 + 1e-12) + 1e-300,
                "V grew: {} → {}",
                w[0],
                w[1]
            );
        }
        // The theorem is asymptotic and gives no rate; with these inputs V falls by a factor
        // ≈ 1.9e4 in 60 s (measured), so require 1e4.
        assert!(
            v[v.len() - 1] < 1e-4 * v[0],
            "V went from {} to {}",
            v[0],
            v[v.len() - 1]
        );
    }

    /// The z_C error after 60 s of a continuous plant (RK4, 64 sub-steps per control step)
    /// with inputs held over each control step, for the end-value step and the sampled step.
    fn continuous_plant_error(dt: f64) -> (f64, f64) {
        let k_e = 2.0;
        let mut x = Vector3::new(0.08, -0.05, 0.3);
        let mut a = ZcObserver::new(k_e, [0.0, 0.0]);
        let mut b = ZcObserver::new(k_e, [0.0, 0.0]);
        let f = |x: &Vector3<f64>, u: &[f64; 3]| {
            Vector3::new(-x.y * x.z, x.x * x.z, x.x * u[1] - x.y * u[0] + u[2])
        };
        for k in 0..(60.0 / dt) as usize {
            let t = k as f64 * dt;
            let u = [
                2.0 * (1.3 * t).cos(),
                2.0 * (1.3 * t).sin(),
                0.1 * (0.7 * t).sin(),
            ];
            let w = x.z;
            let h = dt / 64.0;
            for _ in 0..64 {
                let k1 = f(&x, &u);
                let k2 = f(&(x + 0.5 * h * k1), &u);
                let k3 = f(&(x + 0.5 * h * k2), &u);
                let k4 = f(&(x + h * k3), &u);
                x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            }
            a.step(x.z, u, dt);
            b.step_sampled(w, x.z, u, dt);
        }
        let z = nalgebra::Vector2::new(x.x, x.y);
        let err = |o: &ZcObserver| (nalgebra::Vector2::from(o.z_c()) - z).norm();
        (err(&a), err(&b))
    }

    #[test]
    fn the_sampled_step_removes_the_first_order_bias() {
        let (end_1, mid_1) = continuous_plant_error(0.01);
        let (end_2, mid_2) = continuous_plant_error(0.005);
        // End value: first order (measured 4.2e-4 and 2.2e-4 m). Midpoint: 9.8e-6 and 6.2e-6 m.
        assert!(end_1 / end_2 > 1.8, "{end_1} {end_2}");
        assert!(
            mid_1 < end_1 / 40.0 && mid_2 < end_2 / 30.0,
            "{mid_1} {mid_2}"
        );
    }

    #[test]
    fn without_force_z_c_is_not_observed() {
        // f̄ ≡ 0: e₃ decays but (e₁, e₂) only rotates; V stalls at ½‖z_C error‖².
        let v = errors(|_| [0.0, 0.0, 0.1], 6000);
        assert!(v[v.len() - 1] > 0.4 * v[0]);
        let mut obs = ZcObserver::new(2.0, [0.0, 0.0]);
        for _ in 0..100 {
            obs.step(0.5, [0.0, 0.0, 0.1], 0.01);
        }
        assert_eq!(obs.excitation(), 0.0);
    }
}
