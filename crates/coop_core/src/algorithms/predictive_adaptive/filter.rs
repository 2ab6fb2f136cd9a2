//! The filtered dynamics (22)–(31) without accelerations, sampled.
//!
//! Any dynamics of the form d/dt(Y_p π) + Y_r π = u (momentum Y_p π, the rest Y_r π, the
//! generalized force u) give, through ℱ = λ/(D + λ), Y_f π = u_f with
//! Y_f = λ (Y_p − ℱY_p) + ℱY_r and u_f = ℱu (the equations page, §4–§5): the robot's
//! (Y_p π = M q̇, u = τ − JᵀF) and the load's (Y_2p P_2 = S ż, u = GF) alike. Nothing is
//! differentiated: ℱ D x = λ (x − ℱx).
//!
//! **Sampling** [our choice, exact]: with a = e^{−λ dt} and c = (1 − a)/dt (→ λ as dt → 0),
//!
//! - ℱY_p[k] = a ℱY_p[k−1] + (1 − a) Y_p[k−1] (the momentum filter lags one sample),
//! - ℱY_r[k] = a ℱY_r[k−1] + (1 − a) ½(Y_r[k−1] + Y_r[k]) (trapezoid over the interval),
//! - u_f[k] = a u_f[k−1] + (1 − a) u_k, u_k the force held or measured over [t_{k−1}, t_k],
//!
//! and Y_f[k] = c (Y_p[k] − ℱY_p[k]) + ℱY_r[k]. With ℱY_p[0] = Y_p[0] and the other states 0,
//! e_k := Y_f[k] π − u_f[k] obeys e_k = a e_{k−1} + (1 − a)·(residual of the plant's step
//! against p_k − p_{k−1} = dt (u_k − Ȳ_r π)), so e_0 = 0 and the identity (23), (28) holds from
//! t = 0 up to the plant's integration error over one step (O(dt²) per step, not O(λ dt)).

use super::dense;
use nalgebra::{DMatrix, DVector};

/// The filters of one dynamics: rows = its coordinates, cols = its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct FilteredRegression {
    a: f64,
    c: f64,
    yp_f: DMatrix<f64>,
    yr_f: DMatrix<f64>,
    u_f: DVector<f64>,
    y_f: DMatrix<f64>,
    /// Y_p and Y_r of the previous sample (`None` before the first).
    last: Option<(DMatrix<f64>, DMatrix<f64>)>,
}

impl FilteredRegression {
    /// Filters of bandwidth `lambda` (1/s) sampled every `dt_s`, for `rows` coordinates and
    /// `cols` parameters.
    #[must_use]
    pub fn new(lambda: f64, dt_s: f64, rows: usize, cols: usize) -> Self {
        let a = (-lambda * dt_s).exp();
        Self {
            a,
            c: (1.0 - a) / dt_s,
            yp_f: DMatrix::zeros(rows, cols),
            yr_f: DMatrix::zeros(rows, cols),
            u_f: DVector::zeros(rows),
            y_f: DMatrix::zeros(rows, cols),
            last: None,
        }
    }

    /// The discrete λ: c = (1 − e^{−λ dt})/dt.
    #[must_use]
    pub fn c(&self) -> f64 {
        self.c
    }

    /// Feeds sample k: the momentum regressor Y_p[k] and the rest regressor Y_r[k] at t_k, and
    /// the generalized force over [t_{k−1}, t_k] (ignored at the first sample, which has no
    /// interval). Afterwards [`Self::y_f`] and [`Self::u_f`] are Y_f[k] and u_f[k].
    pub fn step(&mut self, yp: &DMatrix<f64>, yr: &DMatrix<f64>, u: &DVector<f64>) {
        let (a, b) = (self.a, 1.0 - self.a);
        match self.last.as_mut() {
            None => {
                self.yp_f.copy_from(yp);
                self.last = Some((yp.clone(), yr.clone()));
            }
            Some((yp_last, yr_last)) => {
                dense::blend(&mut self.yp_f, a, b, yp_last);
                dense::blend(&mut self.yr_f, a, 0.5 * b, yr_last);
                dense::axpy(&mut self.yr_f, 0.5 * b, yr);
                for (f, v) in self.u_f.iter_mut().zip(u.iter()) {
                    *f = a * *f + b * v;
                }
                yp_last.copy_from(yp);
                yr_last.copy_from(yr);
            }
        }
        let c = self.c;
        for ((y, p), (pf, rf)) in self
            .y_f
            .as_mut_slice()
            .iter_mut()
            .zip(yp.as_slice())
            .zip(self.yp_f.as_slice().iter().zip(self.yr_f.as_slice()))
        {
            *y = c * (p - pf) + rf;
        }
    }

    /// Y_f[k] (24), (29).
    #[must_use]
    pub fn y_f(&self) -> &DMatrix<f64> {
        &self.y_f
    }

    /// u_f[k]: τ_f − (JᵀF)_f (25)–(26) for a robot, (GF)_f (30) for the load.
    #[must_use]
    pub fn u_f(&self) -> &DVector<f64> {
        &self.u_f
    }

    /// The prediction error (27), (31): e_p = u_f − Y_f θ̂ (= −Y_f θ̃ when the identity holds).
    #[must_use]
    pub fn prediction_error(&self, theta: &DVector<f64>) -> DVector<f64> {
        &self.u_f - dense::mul_vec(&self.y_f, theta)
    }
}

/// The least squares (32)–(35): θ̂̇ = Γ Y_fᵀ e_p, Γ̇ = −Γ Y_fᵀ Y_f Γ, discretised in information
/// form — Γ⁻¹[k] = Γ⁻¹[k−1] + Y_fᵀ Y_f dt, θ̂[k] = θ̂[k−1] + Γ[k] Y_fᵀ e_p dt with e_p from
/// θ̂[k−1] — which is exactly recursive least squares of the stacked identities weighted by dt
/// with the prior (θ̂(0), Γ(0)), and keeps Γ symmetric positive definite (Γ̇'s Euler step would
/// not). Γ[k] comes from the matrix-inversion lemma, Γ − ΓYᵀ(I/dt + YΓYᵀ)⁻¹YΓ: one inverse of
/// the size of e_p, not of θ.
#[derive(Debug, Clone, PartialEq)]
pub struct LeastSquares {
    pub theta: DVector<f64>,
    pub gamma: DMatrix<f64>,
}

/// An update computed but not yet applied (so a caller can refuse it: the region C_r).
#[derive(Debug, Clone, PartialEq)]
pub struct Update {
    pub theta: DVector<f64>,
    pub gamma: DMatrix<f64>,
}

impl LeastSquares {
    #[must_use]
    pub fn new(theta0: DVector<f64>, gamma0: DMatrix<f64>) -> Self {
        Self {
            theta: theta0,
            gamma: gamma0,
        }
    }

    /// The update of one sample (regressor `y_f`, prediction error `e_p` = u_f − Y_f θ̂), or
    /// `None` if I/dt + YΓYᵀ cannot be inverted (never, for Γ > 0 and finite data).
    #[must_use]
    pub fn propose(&self, y_f: &DMatrix<f64>, e_p: &DVector<f64>, dt_s: f64) -> Option<Update> {
        let gyt = dense::mul_tr(&self.gamma, y_f);
        let mut s = dense::mul(y_f, &gyt);
        let m = s.nrows();
        for (i, v) in s.as_mut_slice().iter_mut().enumerate() {
            if i % (m + 1) == 0 {
                *v += 1.0 / dt_s;
            }
        }
        let k = dense::mul(&gyt, &dense::spd_inverse(&s)?);
        let mut gamma = self.gamma.clone();
        dense::axpy(&mut gamma, -1.0, &dense::mul_tr(&k, &gyt));
        // Rounding leaves an antisymmetric part of ε‖Γ‖; remove it so Γ stays symmetric.
        let p = gamma.nrows();
        let g = gamma.as_mut_slice();
        for j in 0..p {
            for i in j + 1..p {
                let m = 0.5 * (g[j * p + i] + g[i * p + j]);
                g[j * p + i] = m;
                g[i * p + j] = m;
            }
        }
        let step = dense::mul_vec(&gamma, &dense::tr_mul_vec(y_f, e_p));
        let theta = &self.theta + dt_s * step;
        if theta.iter().all(|v| v.is_finite()) {
            Some(Update { theta, gamma })
        } else {
            None
        }
    }

    pub fn commit(&mut self, u: Update) {
        self.theta = u.theta;
        self.gamma = u.gamma;
    }
}

/// Γ(0) = diag(δ_j²)/w with δ_j = rel · max(|θ_j(0)|, 10⁻³ max_k |θ_k(0)|) (the spec's
/// [`super::spec::LeastSquaresPrior`]): a parameter believed zero still gets a small prior
/// variance instead of none.
#[must_use]
pub fn prior_gamma(theta0: &DVector<f64>, rel: f64, weight: f64) -> DMatrix<f64> {
    let big = theta0.amax();
    DMatrix::from_diagonal(&theta0.map(|t| {
        let d = rel * t.abs().max(1e-3 * big);
        d * d / weight
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::arm::tests::{all_arms, random_vec};
    use crate::model::{ArmModel, BaseKind};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Recursive least squares equals the batch solution of the stacked, dt-weighted normal
    /// equations with the prior — and so recovers θ from noise-free data.
    #[test]
    fn least_squares_is_batch_least_squares() {
        let mut rng = ChaCha8Rng::seed_from_u64(40);
        let (m, p, dt) = (3, 6, 1e-3);
        let theta = DVector::from_vec(random_vec(p, 2.0, &mut rng));
        let theta0 = DVector::from_vec(random_vec(p, 2.0, &mut rng));
        let gamma0 = DMatrix::identity(p, p) * 10.0;
        let mut ls = LeastSquares::new(theta0.clone(), gamma0.clone());
        let mut info = gamma0.clone().try_inverse().unwrap();
        let mut rhs = &info * &theta0;
        for _ in 0..3000 {
            let y = DMatrix::from_fn(m, p, |_, _| rng.random::<f64>() - 0.5);
            let u = &y * &theta;
            let e = &u - &y * &ls.theta;
            let up = ls.propose(&y, &e, dt).unwrap();
            ls.commit(up);
            info += dt * y.transpose() * &y;
            rhs += dt * y.transpose() * u;
        }
        let batch = info.clone().cholesky().unwrap().solve(&rhs);
        // Same normal equations, recursively: rounding of O(3000) rank-3 updates, ~1e-12.
        let d = (&ls.theta - &batch).amax();
        assert!(d < 1e-9, "recursive vs batch: {d:e}");
        assert!((&ls.gamma - info.try_inverse().unwrap()).amax() < 1e-9);
        let mut long = LeastSquares::new(theta0, DMatrix::identity(p, p) * 1e6);
        for _ in 0..3000 {
            let y = DMatrix::from_fn(m, p, |_, _| rng.random::<f64>() - 0.5);
            let e = &y * &theta - &y * &long.theta;
            let up = long.propose(&y, &e, dt).unwrap();
            long.commit(up);
        }
        let e = (&long.theta - &theta).amax();
        // Noise-free data: only the prior pulls θ̂ from θ, by Γ⁻¹(0)/(Γ⁻¹(0) + Σ YᵀY dt) ≈
        // 1e-6/0.25 of |θ₀ − θ| ≤ 4.
        assert!(e < 1e-4, "with a weak prior: {e:e}");
    }

    /// A fixed-base two-link arm integrated finely (RK4 at dt/50) under known torques, with no
    /// acceleration measured: the sampled filtered identity Y_f π = τ_f holds for the true π
    /// to the integration error over one sample, far below the λ dt the equations page allows.
    fn simulate(arm: &ArmModel, steps: usize, dt: f64, lambda: f64) -> (f64, f64) {
        let n = arm.dof();
        let np = arm.n_params();
        let pi = arm.params();
        let mut filt = FilteredRegression::new(lambda, dt, n, np);
        let mut q = vec![0.3; n];
        let mut qd = vec![0.0; n];
        let zero = vec![0.0; n];
        let (mut worst, mut scale): (f64, f64) = (0.0, 0.0);
        let mut tau_prev = DVector::zeros(n);
        let accel = |q: &[f64], qd: &[f64], tau: &DVector<f64>| -> Vec<f64> {
            let m = arm.mass_matrix(q);
            let rhs = tau - arm.regressor(q, qd, qd, &vec![0.0; q.len()]) * &pi;
            m.cholesky().unwrap().solve(&rhs).as_slice().to_vec()
        };
        for k in 0..steps {
            let t = k as f64 * dt;
            let yp = arm.regressor(&q, &zero, &zero, &qd);
            let y_qq = arm.regressor(&q, &qd, &qd, &zero);
            let h = 1e-6;
            let qp: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + h * b).collect();
            let qm: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a - h * b).collect();
            let ymd = (arm.regressor(&qp, &zero, &zero, &qd)
                - arm.regressor(&qm, &zero, &zero, &qd))
                / (2.0 * h);
            let yr = y_qq - ymd;
            filt.step(&yp, &yr, &tau_prev);
            let e = filt.prediction_error(&pi);
            worst = worst.max(e.amax());
            scale = scale.max(filt.u_f().amax());
            // The torque held over [t_k, t_{k+1}].
            let tau = DVector::from_fn(n, |i, _| (1.0 + i as f64) * (2.0 * t + i as f64).sin());
            let sub = 50;
            let hh = dt / sub as f64;
            for _ in 0..sub {
                let f = |q: &[f64], qd: &[f64]| (qd.to_vec(), accel(q, qd, &tau));
                let add = |a: &[f64], s: f64, b: &[f64]| -> Vec<f64> {
                    a.iter().zip(b).map(|(x, y)| x + s * y).collect()
                };
                let (k1q, k1v) = f(&q, &qd);
                let (k2q, k2v) = f(&add(&q, hh / 2.0, &k1q), &add(&qd, hh / 2.0, &k1v));
                let (k3q, k3v) = f(&add(&q, hh / 2.0, &k2q), &add(&qd, hh / 2.0, &k2v));
                let (k4q, k4v) = f(&add(&q, hh, &k3q), &add(&qd, hh, &k3v));
                for i in 0..n {
                    q[i] += hh / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i]);
                    qd[i] += hh / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
                }
            }
            tau_prev = tau;
        }
        (worst, scale)
    }

    #[test]
    fn filtered_identity_holds_without_acceleration() {
        let arm = all_arms(41)
            .into_iter()
            .find(|a| a.base == BaseKind::Fixed && a.n_links() == 2)
            .unwrap();
        let (dt, lambda) = (1e-3, 10.0);
        let (worst, scale) = simulate(&arm, 3000, dt, lambda);
        eprintln!("filtered identity: max |Y_f π − τ_f| = {worst:.2e} of max |τ_f| = {scale:.2}");
        // The trapezoid's local error O(dt³ |d³/dt³ (Y_r π)|) per step, filtered: measured
        // ~1e-6 relative; λ dt = 1e-2 is what a one-sided rule would leave. Assert 1e-4.
        assert!(worst < 1e-4 * scale, "{worst} vs {scale}");
    }

    /// Filter and least squares together, on the same simulated arm: from a 30 % wrong π the
    /// estimate predicts the dynamics (‖Y(π̂ − π)‖ on fresh motion) to a small fraction of the
    /// initial error — the identifiable part of π is recovered, the rest kept at its prior.
    #[test]
    fn filtered_least_squares_recovers_the_identifiable_parameters() {
        let arm = all_arms(42)
            .into_iter()
            .find(|a| a.base == BaseKind::Fixed && a.n_links() == 2)
            .unwrap();
        let (n, np, dt, lambda) = (arm.dof(), arm.n_params(), 1e-3, 10.0);
        let pi = arm.params();
        let pi0 = pi.map(|v| 1.3 * v);
        let mut ls = LeastSquares::new(pi0.clone(), prior_gamma(&pi0, 0.5, 1e-6));
        let mut filt = FilteredRegression::new(lambda, dt, n, np);
        let zero = vec![0.0; n];
        let mut q = vec![0.3; n];
        let mut qd = vec![0.0; n];
        let mut tau_prev = DVector::zeros(n);
        let test_err = |p: &DVector<f64>| -> f64 {
            let mut rng = ChaCha8Rng::seed_from_u64(7);
            (0..50)
                .map(|_| {
                    let v: Vec<Vec<f64>> = (0..3).map(|_| random_vec(n, 2.0, &mut rng)).collect();
                    (arm.regressor(&v[0], &v[1], &v[1], &v[2]) * (p - &pi)).norm()
                })
                .sum::<f64>()
        };
        let before = test_err(&pi0);
        for k in 0..20_000 {
            let t = k as f64 * dt;
            let yp = arm.regressor(&q, &zero, &zero, &qd);
            let h = 1e-6;
            let qp: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + h * b).collect();
            let qm: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a - h * b).collect();
            let yr = arm.regressor(&q, &qd, &qd, &zero)
                - (arm.regressor(&qp, &zero, &zero, &qd) - arm.regressor(&qm, &zero, &zero, &qd))
                    / (2.0 * h);
            filt.step(&yp, &yr, &tau_prev);
            let e = filt.prediction_error(&ls.theta);
            if k > 0 {
                let up = ls.propose(filt.y_f(), &e, dt).unwrap();
                ls.commit(up);
            }
            let tau = DVector::from_fn(n, |i, _| {
                3.0 * (1.3 * t + i as f64).sin() + (0.4 * t * (i as f64 + 1.0)).cos()
            });
            // Semi-implicit Euler in 10 sub-steps (the identity's error is then O(dt²)).
            for _ in 0..10 {
                let m = arm.mass_matrix(&q);
                let rhs = &tau - arm.regressor(&q, &qd, &qd, &zero) * &pi;
                let a = m.cholesky().unwrap().solve(&rhs);
                for i in 0..n {
                    qd[i] += dt / 10.0 * a[i];
                    q[i] += dt / 10.0 * qd[i];
                }
            }
            tau_prev = tau;
        }
        let after = test_err(&ls.theta);
        eprintln!("‖Y(π̂ − π)‖: {before:.3} → {after:.2e}");
        // Measured 6e-3 of the initial error (the remainder: semi-implicit Euler is not the
        // trapezoid the filter assumes, an O(dt²) mismatch per step); 2 % leaves margin.
        assert!(after < 0.02 * before, "{after} vs {before}");
    }
}
