//! PI average consensus (Freeman, Yang & Lynch, CDC 2006), sampled with step h:
//!
//!   x_i ← x_i + h [ γ (r_i − x_i) − k_P Σ_j w_ij (x_i − x_j) + k_I Σ_j w_ij (η_i − η_j) ]
//!   η_i ← η_i + h [ −k_I Σ_j w_ij (x_i − x_j) ]
//!
//! with symmetric weights w_ij (Metropolis). Σ η_i is invariant (the integrator exchanges only
//! differences), and at an equilibrium the x_i agree (η̇ = 0 on a connected graph) and then
//! Σ γ (r_i − x) = 0, i.e. x = mean(r): constant inputs are averaged with zero steady-state error
//! *from any initial x_i*, unlike [`super::dynamic_consensus`], which needs x_i(0) = r_i(0) and
//! loses the average for good when a message is lost. The price is a slower, filtered response.

use super::consensus::metropolis_weight;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PiMsg {
    pub x: f64,
    pub eta: f64,
    pub degree: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PiGains {
    pub gamma: f64,
    pub k_p: f64,
    pub k_i: f64,
    /// Step per update (s, or 1 per round).
    pub h: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiAverage {
    x: f64,
    eta: f64,
    degree: u32,
    gains: PiGains,
}

impl PiAverage {
    #[must_use]
    pub fn new(x0: f64, degree: u32, gains: PiGains) -> Self {
        Self {
            x: x0,
            eta: 0.0,
            degree,
            gains,
        }
    }

    #[must_use]
    pub fn estimate(&self) -> f64 {
        self.x
    }

    #[must_use]
    pub fn integral(&self) -> f64 {
        self.eta
    }

    #[must_use]
    pub fn message(&self) -> PiMsg {
        PiMsg {
            x: self.x,
            eta: self.eta,
            degree: self.degree,
        }
    }

    /// One step with the neighbours' messages and this robot's input r.
    pub fn update(&mut self, received: impl IntoIterator<Item = PiMsg>, r: f64) {
        let g = self.gains;
        let (mut dx, mut deta) = (0.0, 0.0);
        for m in received {
            let w = metropolis_weight(self.degree, m.degree);
            dx += w * (self.x - m.x);
            deta += w * (self.eta - m.eta);
        }
        let x = self.x + g.h * (g.gamma * (r - self.x) - g.k_p * dx + g.k_i * deta);
        self.eta -= g.h * g.k_i * dx;
        self.x = x;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::CommGraph;

    #[test]
    fn averages_constant_inputs_from_any_start_and_conserves_the_integral_sum() {
        let g = CommGraph::ring(10).unwrap();
        let gains = PiGains {
            gamma: 1.0,
            k_p: 1.0,
            k_i: 1.0,
            h: 0.2,
        };
        let r: Vec<f64> = (0..10).map(|i| (i * i) as f64).collect();
        let mean = r.iter().sum::<f64>() / 10.0;
        // Deliberately wrong starts: the PI estimator does not need x(0) = r.
        let mut xs: Vec<_> = (0..10)
            .map(|i| PiAverage::new(-50.0 + i as f64, 2, gains))
            .collect();
        // The slowest mode of this ring decays by ≈ 0.4 % per step (measured: an error of 80
        // is down to 1.1e-8 after 6 000 steps), so 12 000 steps reach the rounding floor.
        for _ in 0..12_000 {
            let msgs: Vec<_> = xs.iter().map(PiAverage::message).collect();
            for (i, a) in xs.iter_mut().enumerate() {
                a.update(
                    g.neighbors(i as u32).iter().map(|&j| msgs[j as usize]),
                    r[i],
                );
            }
            let s: f64 = xs.iter().map(PiAverage::integral).sum();
            assert!(s.abs() < 1e-9, "Σ η drifted to {s}");
        }
        for a in &xs {
            assert!(
                (a.estimate() - mean).abs() < 1e-9,
                "{} vs {mean}",
                a.estimate()
            );
        }
    }
}
