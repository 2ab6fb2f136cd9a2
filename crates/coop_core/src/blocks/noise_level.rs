//! A robot's estimate of its own velocity sensor's noise, from its readings alone.
//!
//! For a smooth signal sampled at dt with white noise of variance σ² per component, the second
//! difference Δ²v_k = v_k − 2 v_{k−1} + v_{k−2} is the noise's (variance 6σ²) plus the signal's
//! jerk times dt², which at a control rate is far below any noise worth estimating. So
//! σ̂² = ⟨‖Δ²v‖²⟩ / 12 (two components), averaged with a time constant: exact for white noise,
//! zero for an exact sensor, and it needs nothing but the robot's own velocity.

use nalgebra::Vector2;

#[derive(Debug, Clone, Copy, Default)]
pub struct NoiseLevel {
    /// The two readings before the last one.
    prev: [Option<Vector2<f64>>; 2],
    /// Running mean of ‖Δ²v‖² / 12, and the weight gathered so far (a mean over the samples seen
    /// until the time constant is reached, then exponential).
    var: f64,
    weight: f64,
}

impl NoiseLevel {
    /// Feeds the reading of the next step; `gain` is the exponential weight of one sample
    /// (1 − e^(−dt/τ)).
    pub fn update(&mut self, v: Vector2<f64>, gain: f64) {
        if let [Some(a), Some(b)] = self.prev {
            let d2 = v - 2.0 * a + b;
            let sample = d2.norm_squared() / 12.0;
            self.weight = (self.weight + 1.0).min(1.0 / gain);
            self.var += (sample - self.var) / self.weight;
        }
        self.prev = [Some(v), self.prev[0]];
    }

    /// Forgets the readings before a gap (steps the robot did not see).
    pub fn gap(&mut self) {
        self.prev = [None, None];
    }

    /// σ̂ per component (m/s); 0 before three readings.
    #[must_use]
    pub fn std(&self) -> f64 {
        self.var.max(0.0).sqrt()
    }

    /// How many second differences the estimate holds (up to the time constant's worth).
    #[must_use]
    pub fn samples(&self) -> f64 {
        self.weight
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn recovers_the_noise_of_a_moving_reading_and_zero_without_noise() {
        let dt = 0.01;
        for sigma in [0.0, 0.005, 0.02] {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
            let n = Normal::new(0.0, 1.0).unwrap();
            let mut est = NoiseLevel::default();
            for k in 0..20_000 {
                let t = k as f64 * dt;
                // A load circling and speeding up: 0.3 m/s, 1.3 rad/s (0.5 m/s² centripetal).
                let v = (0.3 + 0.0005 * t) * Vector2::new((1.3 * t).cos(), (1.3 * t).sin());
                let noise = sigma * Vector2::new(n.sample(&mut rng), n.sample(&mut rng));
                est.update(v + noise, 1.0 - (-dt / 5.0f64).exp());
            }
            let got = est.std();
            if sigma == 0.0 {
                // The signal's own floor: |v̈| dt² / √12 = 0.5 · 1e-4 / 3.5.
                assert!(got < 2e-5, "{got}");
            } else {
                assert!((got / sigma - 1.0).abs() < 0.1, "{sigma}: {got}");
            }
        }
    }
}
