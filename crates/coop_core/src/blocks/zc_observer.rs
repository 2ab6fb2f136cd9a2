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
//! Its own convergence, certified: the error obeys e_k = Ψ_k e_0 with Ψ_k = e^{dt M_k} ⋯ e^{dt M_1}
//! (exact for exact inputs), and the observer keeps Ψ_k (one 3×3 product per step, from the flow
//! it computes anyway). With a prior bound ‖e_0‖ ≤ B on how far the centre of mass may be from
//! the first guess, ‖ẑ_C − z_C‖ ≤ ‖Ψ_k[1..2, :]‖_F · B ([`ZcObserver::error_bound`]): a number the
//! robot can check without knowing z_C. It falls at the rate the excitation actually gives (a
//! heavier load, a weaker force: slower), which no fixed duration does.
//!
//! And its noise, predicted: a measured ω off by ν moves the estimate as ė = M e − g ν with
//! g = ∂(M(y) x̂ + b(y))/∂y = (u₂ − x̂₂, x̂₁ − u₁, k_e); for white ν of variance σ_y² per step the
//! error's covariance follows P ← Φ P Φᵀ + dt² σ_y² g gᵀ (the linear error system's own
//! recursion, one 3×3 update per step). [`ZcObserver::noise_std`] is √(P₁₁ + P₂₂): what the
//! noise alone leaves in ẑ_C, from the robot's estimate of its own noise.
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
    /// The error's transition since the start, Ψ = Π e^{dt M} (see the module).
    psi: Matrix3<f64>,
    /// The error's covariance from the measurement's noise (see the module).
    cov: Matrix3<f64>,
}

impl ZcObserver {
    /// Gain `k_e` > 0, initial guess of z_C (ω̂ starts at the first measurement).
    #[must_use]
    pub fn new(k_e: f64, z_c_guess: [f64; 2]) -> Self {
        Self {
            k_e,
            x_hat: Vector3::new(z_c_guess[0], z_c_guess[1], f64::NAN),
            excitation: 0.0,
            psi: Matrix3::identity(),
            cov: Matrix3::zeros(),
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
        self.step_noisy(y, u, dt, 0.0);
    }

    /// The same, with `var_y` the variance of the measured ω's noise at this step (rad²/s²).
    pub fn step_noisy(&mut self, y: f64, u: [f64; 3], dt: f64, var_y: f64) {
        if self.x_hat.z.is_nan() {
            self.x_hat.z = y;
        }
        let (m, b) = Self::model(self.k_e, y, u);
        let (phi, gamma) = Self::flow(&m, &b, dt);
        let g = Vector3::new(u[1] - self.x_hat.y, self.x_hat.x - u[0], self.k_e);
        self.cov = phi * self.cov * phi.transpose() + (dt * dt * var_y) * g * g.transpose();
        self.x_hat = phi * self.x_hat + gamma;
        self.psi = phi * self.psi;
        self.excitation += dt * y * y * (u[0] * u[0] + u[1] * u[1]);
    }

    /// A bound on ‖ẑ_C − z_C‖ (m) for exact inputs, given that the initial error was at most
    /// `prior_m` (see the module): ‖Ψ[1..2, :]‖_F · prior.
    #[must_use]
    pub fn error_bound(&self, prior_m: f64) -> f64 {
        self.psi.fixed_view::<2, 3>(0, 0).norm() * prior_m
    }

    /// One control step [t_s, t_{s+1}) of a continuous-time plant whose inputs are held over
    /// the step, with ω sampled at both ends (`y_prev` = ω_s, `y` = ω_{s+1}). Freezing the
    /// measurement at one end value biases ẑ_C by O(dt): the true ω ramps across the step, and
    /// the innovation y − x̂₃ then carries ±Δω/2 on average. The frozen flow at the midpoint
    /// (ω_s + ω_{s+1})/2, the ramp's mean, cancels that first-order term (test below: 40× less
    /// at dt = 0.01 s).
    pub fn step_sampled(&mut self, y_prev: f64, y: f64, u: [f64; 3], dt: f64) {
        self.step_sampled_noisy(y_prev, y, u, dt, 0.0);
    }

    /// The same, with `var_y` the variance of each measured ω's noise (the midpoint's is half).
    pub fn step_sampled_noisy(&mut self, y_prev: f64, y: f64, u: [f64; 3], dt: f64, var_y: f64) {
        if self.x_hat.z.is_nan() {
            self.x_hat.z = y_prev;
        }
        self.step_noisy(0.5 * (y_prev + y), u, dt, 0.5 * var_y);
    }

    /// The standard deviation of ẑ_C's error that the measurement noise alone leaves (m).
    #[must_use]
    pub fn noise_std(&self) -> f64 {
        (self.cov[(0, 0)] + self.cov[(1, 1)]).max(0.0).sqrt()
    }

    /// Changes the gain k_e from the next step on. V̇ = −k_e e₃² ≤ 0 holds for any positive gain,
    /// so a gain set step by step (piecewise constant) keeps the Lyapunov property and the
    /// certificate.
    pub fn set_gain(&mut self, k_e: f64) {
        self.k_e = k_e;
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

    /// The certificate holds: the true error never exceeds the bound, and the bound falls as
    /// the excitation acts (from the prior to 1.6e-3 of it here, measured; the z rows of Ψ need not
    /// shrink at every step, only ‖Ψ‖₂ as a whole).
    #[test]
    fn the_error_bound_holds_and_falls_with_excitation() {
        let dt = 0.01;
        let mut x = Vector3::new(0.3, -0.2, 0.4);
        let prior = x.xy().norm();
        let mut obs = ZcObserver::new(2.0, [0.0, 0.0]);
        let mut last = f64::INFINITY;
        for k in 0..6000 {
            let t = k as f64 * dt;
            let u = [0.8 * (1.2 * t).cos(), 0.8 * (1.2 * t).sin(), 0.05];
            obs.step(x.z, u, dt);
            let (m, b) = ZcObserver::model(2.0, x.z, u);
            let (phi, gamma) = ZcObserver::flow(&m, &b, dt);
            x = phi * x + gamma;
            let err = (nalgebra::Vector2::from(obs.z_c()) - x.xy()).norm();
            let bound = obs.error_bound(prior);
            assert!(err <= bound * (1.0 + 1e-9), "step {k}: {err} > {bound}");
            last = bound;
        }
        assert!(last < 1e-2 * prior, "{last}");
    }

    /// The predicted noise matches the spread of the estimate over independent noisy runs
    /// (within 25 %: 200 runs, the sample spread's own error is ≈ 5 %, the linearisation's the
    /// rest).
    #[test]
    fn the_predicted_noise_matches_the_spread_of_noisy_runs() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let dt = 0.01;
        let sigma_y = 0.02;
        let mut finals = Vec::new();
        let mut predicted = 0.0;
        for run in 0..200u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(run);
            let noise = Normal::new(0.0, sigma_y).unwrap();
            let mut x = Vector3::new(0.1, -0.05, 0.4);
            let mut obs = ZcObserver::new(4.0, [0.1, -0.05]);
            for k in 0..3000 {
                let t = k as f64 * dt;
                let u = [2.0 * (1.2 * t).cos(), 2.0 * (1.2 * t).sin(), 0.0];
                obs.step_noisy(x.z + noise.sample(&mut rng), u, dt, sigma_y * sigma_y);
                let (m, b) = ZcObserver::model(4.0, x.z, u);
                let (phi, gamma) = ZcObserver::flow(&m, &b, dt);
                x = phi * x + gamma;
            }
            finals.push(nalgebra::Vector2::from(obs.z_c()) - x.xy());
            predicted = obs.noise_std();
        }
        let spread =
            (finals.iter().map(|e| e.norm_squared()).sum::<f64>() / finals.len() as f64).sqrt();
        assert!(
            (spread / predicted - 1.0).abs() < 0.25,
            "spread {spread}, predicted {predicted}"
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
