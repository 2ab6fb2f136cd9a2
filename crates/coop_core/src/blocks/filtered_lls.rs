//! Filtered online least squares, the slides' "simple useful algorithm" (Slotine & Li).
//!
//! For ẏ = Φ(t) θ with y ∈ ℝᵐ and the regressor Φ ∈ ℝ^{m×p} measured and θ ∈ ℝᵖ constant and
//! unknown, low-pass both sides with gain k_f (ẏ_f = k_f (y − y_f), Φ̇_f = k_f (Φ − Φ_f)); then
//!
//!   e = k_f (y − y_f) − Φ_f θ  obeys  ė = −k_f e,
//!
//! so with y_f(0) = y(0) and Φ_f(0) = 0 the identity k_f (y − y_f) = Φ_f θ holds for all t with
//! nothing differentiated. With the sampled filter of [`super::lowpass`] and a plant sampled the
//! same way (y_{k+1} = y_k + dt Φ_k θ), e_{k+1} = (1 − k_f dt) e_k, so it holds exactly at every
//! sample. θ is then the least-squares solution of the stacked identities, kept as normal
//! equations (Σ Φ_fᵀ Φ_f) θ = Σ Φ_fᵀ k_f (y − y_f), optionally with exponential forgetting.
//!
//! The estimate is reported valid only when the information matrix is well conditioned
//! (its smallest eigenvalue above `min_information`): without excitation θ is not observable,
//! and the block says so instead of returning a number.
//!
//! The gains ([`LlsGains`]) are kept apart from the state ([`FilteredLls`]): an agent that runs
//! one fit per neighbour stores them once. For one or two parameters the smallest eigenvalue
//! and the solve are in closed form, with the same arithmetic as the general path (a test
//! checks them bit for bit), so a fit costs a few flops and no allocation.

use nalgebra::{SMatrix, SVector};

/// The constants of a fit: filter gain, forgetting, excitation threshold, burn-in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LlsGains {
    alpha: f64,
    k_f: f64,
    forgetting: f64,
    min_information: f64,
    /// Samples after each (re)start that only run the filters (see `with_burn_in`).
    burn_in: u32,
}

impl LlsGains {
    /// Filter gain `k_f` (1/s), sample period `dt_s` (needs 0 < k_f dt ≤ 1), forgetting factor
    /// λ ∈ (0, 1] applied per sample (1 = none), and the excitation threshold.
    #[must_use]
    pub fn new(k_f: f64, dt_s: f64, forgetting: f64, min_information: f64) -> Option<Self> {
        let alpha = k_f * dt_s;
        let ok = alpha > 0.0
            && alpha <= 1.0
            && forgetting > 0.0
            && forgetting <= 1.0
            && min_information >= 0.0;
        ok.then_some(Self {
            alpha,
            k_f,
            forgetting,
            min_information,
            burn_in: 0,
        })
    }

    /// Runs the filters for `samples` after every (re)start before fitting. The filters start
    /// at y_f = y₀, so the first sample's noise sits in every later k_f (y − y_f) until it
    /// decays as (1 − k_f dt)ᵏ: with noisy y that is a bias of θ of the order of the noise over
    /// the signal's range, not a variance. A burn-in of 5/(k_f dt) samples leaves e⁻⁵ of it.
    #[must_use]
    pub fn with_burn_in(mut self, samples: u32) -> Self {
        self.burn_in = samples;
        self
    }

    /// The burn-in that leaves e⁻⁵ of the initial sample's noise.
    #[must_use]
    pub fn settling_samples(&self) -> u32 {
        (5.0 / self.alpha).ceil() as u32
    }
}

/// The state of one fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FilteredLls<const M: usize, const P: usize> {
    y_f: Option<SVector<f64, M>>,
    phi_f: SMatrix<f64, M, P>,
    info: SMatrix<f64, P, P>,
    rhs: SVector<f64, P>,
    since_start: u32,
}

/// A scalar parameter with a vector measurement: ẏ = θ u (e.g. v̇ = m⁻¹ f).
pub type ScalarLls<const M: usize> = FilteredLls<M, 1>;

impl<const M: usize, const P: usize> Default for FilteredLls<M, P> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const M: usize, const P: usize> FilteredLls<M, P> {
    /// A fit that has seen nothing.
    #[must_use]
    pub fn new() -> Self {
        Self {
            y_f: None,
            phi_f: SMatrix::zeros(),
            info: SMatrix::zeros(),
            rhs: SVector::zeros(),
            since_start: 0,
        }
    }

    /// Feeds sample k: the measurement y_k and the regressor Φ_k that acts over [t_k, t_{k+1}).
    /// The first call only starts the filters (y_f = y, Φ_f = 0): fitting before the filters
    /// have seen data would bias θ.
    #[inline]
    pub fn update(&mut self, g: &LlsGains, y: &SVector<f64, M>, phi: &SMatrix<f64, M, P>) {
        let Some(y_f) = self.y_f.as_mut() else {
            self.y_f = Some(*y);
            self.phi_f += g.alpha * (phi - self.phi_f);
            self.since_start = 0;
            return;
        };
        self.since_start = self.since_start.saturating_add(1);
        if self.since_start > g.burn_in {
            // Identity at this sample, from the filter states before they take in (y_k, Φ_k).
            let lhs = g.k_f * (y - *y_f);
            self.info = g.forgetting * self.info + self.phi_f.transpose() * self.phi_f;
            self.rhs = g.forgetting * self.rhs + self.phi_f.transpose() * lhs;
        }
        *y_f += g.alpha * (y - *y_f);
        self.phi_f += g.alpha * (phi - self.phi_f);
    }

    /// Restarts the filters at the next sample, keeping what has been learned. After a gap in
    /// the data (a lost message) the identity k_f (y − y_f) = Φ_f θ no longer holds for the old
    /// filter states; restarted ones (y_f = y, Φ_f = 0) satisfy it again exactly, so the fit stays
    /// unbiased and only the information of the filters' transient is lost.
    pub fn restart(&mut self) {
        self.y_f = None;
        self.phi_f = SMatrix::zeros();
    }

    /// Smallest eigenvalue of the information matrix Σ Φ_fᵀ Φ_f: the excitation so far.
    #[must_use]
    pub fn information(&self) -> f64 {
        match P {
            1 => self.info[(0, 0)],
            _ => {
                // Through a dynamic matrix: nalgebra's eigen-solver is not generic over const P.
                let m = nalgebra::DMatrix::from_column_slice(P, P, self.info.as_slice());
                m.symmetric_eigenvalues()
                    .iter()
                    .copied()
                    .fold(f64::INFINITY, f64::min)
            }
        }
    }

    /// θ̂, when the data excite every direction of θ; `None` otherwise.
    #[must_use]
    pub fn estimate(&self, g: &LlsGains) -> Option<SVector<f64, P>> {
        if self.information() <= g.min_information {
            return None;
        }
        if P == 1 {
            // The Cholesky solve of a 1×1 system, as nalgebra does it: l = √a, then b / l / l.
            let l = self.info[(0, 0)].sqrt();
            return Some(SVector::from_element(self.rhs[0] / l / l));
        }
        self.info.cholesky().map(|c| c.solve(&self.rhs))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ids::{Stream, rng_for};
    use nalgebra::{Matrix2x1, Vector1, Vector2};
    use rand::RngExt;
    use rand_distr::StandardNormal;

    /// v_{k+1} = v_k + dt θ f_k, the way the plant integrates, with θ = 1/m.
    #[test]
    fn recovers_a_scalar_exactly_from_sampled_data() {
        let (dt, theta) = (0.01, 1.0 / 3.0);
        let g = LlsGains::new(5.0, dt, 1.0, 1e-9).unwrap();
        let mut lls = ScalarLls::<2>::new();
        let mut rng = rng_for(1, Stream::AgentInit, 0);
        let mut v = Vector2::new(0.2, -0.1);
        assert!(lls.estimate(&g).is_none(), "nothing seen: not valid");
        for k in 0..2000 {
            let f = Vector2::new((0.7 * k as f64 * dt).sin(), rng.random::<f64>() - 0.5);
            lls.update(&g, &v, &Matrix2x1::from_column_slice(f.as_slice()));
            v += dt * theta * f;
        }
        let est = lls.estimate(&g).unwrap().x;
        assert!((est - theta).abs() < 1e-12, "{est} vs {theta}");
    }

    #[test]
    fn recovers_a_vector_parameter_and_noise_averages_out() {
        // ẏ = φᵀ θ with y scalar and θ ∈ ℝ², measured with noise.
        let (dt, theta) = (0.01, Vector2::new(2.0, -0.5));
        let g = LlsGains::new(2.0, dt, 1.0, 1e-6).unwrap();
        let mut lls = FilteredLls::<1, 2>::new();
        let mut rng = rng_for(2, Stream::SensorNoise, 0);
        let mut y = 0.0;
        for k in 0..100_000 {
            let t = k as f64 * dt;
            let phi = SMatrix::<f64, 1, 2>::new(t.sin(), (0.3 * t).cos());
            let noise: f64 = rng.sample(StandardNormal);
            lls.update(&g, &Vector1::new(y + 1e-3 * noise), &phi);
            y += dt * (phi * theta).x;
        }
        let est = lls.estimate(&g).unwrap();
        assert!((est - theta).norm() < 2e-2, "{est:?}");
    }

    #[test]
    fn without_excitation_there_is_no_estimate() {
        // Φ only ever excites the first component of θ ∈ ℝ².
        let g = LlsGains::new(2.0, 0.01, 1.0, 1e-6).unwrap();
        let mut lls = FilteredLls::<1, 2>::new();
        for _ in 0..1000 {
            lls.update(&g, &Vector1::new(0.0), &SMatrix::<f64, 1, 2>::new(1.0, 0.0));
        }
        assert!(lls.estimate(&g).is_none());
    }

    /// The closed forms for one parameter are the general path's arithmetic, bit for bit.
    #[test]
    fn closed_forms_match_the_general_solver_bit_for_bit() {
        let mut rng = rng_for(9, Stream::AgentInit, 0);
        for _ in 0..10_000 {
            let a: f64 = rng.random::<f64>() * 10f64.powi(rng.random_range(-8..8));
            let b: f64 = (rng.random::<f64>() - 0.5) * 10f64.powi(rng.random_range(-8..8));
            let lls = ScalarLls::<1> {
                y_f: None,
                phi_f: SMatrix::zeros(),
                info: SMatrix::from_element(a),
                rhs: SVector::from_element(b),
                since_start: 0,
            };
            let m = nalgebra::DMatrix::from_column_slice(1, 1, lls.info.as_slice());
            let eig = m.symmetric_eigenvalues()[0];
            assert_eq!(lls.information().to_bits(), eig.to_bits());
            let g = LlsGains::new(1.0, 0.01, 1.0, 0.0).unwrap();
            let general = lls.info.cholesky().map(|c| c.solve(&lls.rhs)).unwrap();
            assert_eq!(lls.estimate(&g).unwrap()[0].to_bits(), general[0].to_bits());
        }
    }
}
