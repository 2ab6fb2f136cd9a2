//! Distributed estimation of positions relative to the centroid from relative measurements
//! (after Aragüés, Carlone, Sagüés & Calafiore, Systems & Control Letters 2012).
//!
//! Robot i measures z_ij = p_i − p_j for each neighbour j and wants p_i − p_G, with
//! p_G = (1/n) Σ p_k — without knowing any absolute position or n. With symmetric weights w_ij
//! (Metropolis) each robot iterates
//!
//!   x_i ← x_i − Σ_{j∈N_i} w_ij (x_i − x_j − z_ij),   x_i(0) = 0.
//!
//! Because w_ij = w_ji and z_ij = −z_ji, Σ_i x_i is invariant, so it stays 0 = Σ_i (p_i − p_G).
//! The error e_i = x_i − (p_i − p_G) follows e ← W e, plain average consensus of a zero-mean
//! vector, so e → 0 geometrically at the rate of W's second eigenvalue. With noisy z_ij the
//! fixed point is the weighted least-squares estimate the paper analyses.

use super::consensus::metropolis_weight;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CentroidMsg {
    pub x: [f64; 2],
    pub degree: u32,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentroidEstimator {
    x: Vector2<f64>,
    degree: u32,
}

impl CentroidEstimator {
    /// Starts at x_i = 0: the zero mean that the iteration then preserves.
    #[must_use]
    pub fn new(degree: u32) -> Self {
        Self {
            x: Vector2::zeros(),
            degree,
        }
    }

    /// The estimate of p_i − p_G.
    #[must_use]
    pub fn estimate(&self) -> Vector2<f64> {
        self.x
    }

    /// Rotates the estimate by `angle_rad`: the prediction step when the positions being
    /// estimated rotate together (a rigid body spinning at ω rotates every p_i − p_G by ω dt).
    /// If every robot rotates by the same angle, Σ x_i = 0 is kept.
    pub fn rotate(&mut self, angle_rad: f64) {
        self.x = nalgebra::Rotation2::new(angle_rad) * self.x;
    }

    /// Sets the estimate (an [`CentroidEstimator::update`] computed by the caller, term by
    /// term as messages arrive).
    pub fn set(&mut self, x: Vector2<f64>) {
        self.x = x;
    }

    #[must_use]
    pub fn message(&self) -> CentroidMsg {
        CentroidMsg {
            x: self.x.into(),
            degree: self.degree,
        }
    }

    /// One step, from each neighbour's message paired with this robot's own measurement
    /// z_ij = p_i − p_j of that neighbour.
    pub fn update(&mut self, received: impl IntoIterator<Item = (CentroidMsg, Vector2<f64>)>) {
        let x = self.x;
        let mut next = x;
        for (m, z_ij) in received {
            next -= metropolis_weight(self.degree, m.degree) * (x - Vector2::from(m.x) - z_ij);
        }
        self.x = next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::CommGraph;
    use crate::ids::{Stream, rng_for};
    use rand::RngExt;

    #[test]
    fn converges_to_positions_relative_to_the_centroid_keeping_zero_mean() {
        let n = 20;
        let mut rng = rng_for(3, Stream::AgentInit, 0);
        let p: Vec<Vector2<f64>> = (0..n)
            .map(|_| Vector2::new(rng.random::<f64>() * 2.0, rng.random::<f64>()))
            .collect();
        let pg: Vector2<f64> = p.iter().sum::<Vector2<f64>>() / n as f64;
        let g = CommGraph::k_nearest(&p, 3).unwrap();
        assert!(g.is_connected());
        let mut est: Vec<_> = (0..n)
            .map(|i| CentroidEstimator::new(g.degree(i as u32) as u32))
            .collect();
        for _ in 0..5000 {
            let msgs: Vec<_> = est.iter().map(CentroidEstimator::message).collect();
            for (i, e) in est.iter_mut().enumerate() {
                e.update(
                    g.neighbors(i as u32)
                        .iter()
                        .map(|&j| (msgs[j as usize], p[i] - p[j as usize])),
                );
            }
            let mean: Vector2<f64> = est.iter().map(CentroidEstimator::estimate).sum();
            assert!(mean.norm() < 1e-12, "mean drifted to {mean:?}");
        }
        for (i, e) in est.iter().enumerate() {
            assert!((e.estimate() - (p[i] - pg)).norm() < 1e-9, "robot {i}");
        }
    }
}
