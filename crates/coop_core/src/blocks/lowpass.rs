//! First-order low-pass filter, ẏ_f = k_f (y − y_f), sampled.
//!
//! The step is the explicit Euler one, y_f ← y_f + α (y − y_f) with α = k_f dt (≤ 1). That
//! choice is deliberate: the plant is sampled the same way (the force is held over a step and
//! rapier integrates velocities v_{k+1} = v_k + dt a_k), and with both sampled alike the filtered
//! least-squares identity k_f (y − y_f) = θ u_f holds *exactly* at every sample, not up to
//! O(dt) (see [`super::filtered_lls`]).

use nalgebra::SVector;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowPass<const D: usize> {
    /// α = k_f dt.
    alpha: f64,
    k_f: f64,
    state: SVector<f64, D>,
}

impl<const D: usize> LowPass<D> {
    /// A filter of gain `k_f` (1/s) sampled every `dt_s`, starting at `initial`. Returns `None`
    /// unless 0 < k_f dt ≤ 1 (beyond that the Euler filter overshoots).
    #[must_use]
    pub fn new(k_f: f64, dt_s: f64, initial: SVector<f64, D>) -> Option<Self> {
        let alpha = k_f * dt_s;
        (alpha > 0.0 && alpha <= 1.0 && alpha.is_finite()).then_some(Self {
            alpha,
            k_f,
            state: initial,
        })
    }

    /// Feeds the sample y_k; returns y_f after the step.
    pub fn step(&mut self, y: &SVector<f64, D>) -> SVector<f64, D> {
        self.state += self.alpha * (y - self.state);
        self.state
    }

    /// The current output y_f.
    #[must_use]
    pub fn value(&self) -> SVector<f64, D> {
        self.state
    }

    #[must_use]
    pub fn k_f(&self) -> f64 {
        self.k_f
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector1;

    #[test]
    fn step_response_is_geometric_and_constant_is_a_fixed_point() {
        let mut f = LowPass::new(2.0, 0.01, Vector1::new(0.0)).unwrap();
        for k in 1..=500 {
            let out = f.step(&Vector1::new(1.0)).x;
            let expect = 1.0 - (1.0f64 - 0.02).powi(k);
            assert!((out - expect).abs() < 1e-14);
        }
        let mut g = LowPass::new(2.0, 0.01, Vector1::new(3.0)).unwrap();
        assert_eq!(g.step(&Vector1::new(3.0)).x, 3.0);
        assert!(LowPass::<1>::new(200.0, 0.01, Vector1::zeros()).is_none());
    }
}
