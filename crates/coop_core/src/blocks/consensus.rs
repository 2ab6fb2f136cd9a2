//! Average consensus with Metropolis weights.
//!
//! x_i ← x_i + Σ_{j∈N_i} w_ij (x_j − x_i),   w_ij = 1 / (1 + max(d_i, d_j))
//!
//! (Xiao, Boyd & Lall 2005). The weight matrix is symmetric and doubly stochastic, so on a
//! connected graph with synchronous, lossless exchange Σ x_i is conserved exactly (up to
//! rounding) and every x_i converges to the initial average, geometrically with rate the second
//! largest eigenvalue modulus of W. Each robot needs only its own degree and its neighbours'
//! degrees, which travel with the values. With lost messages a robot updates only with what it
//! received: the step stays a convex combination (Σ_j w_ij < 1), so the team still agrees, but
//! the sum is no longer conserved.

use serde::{Deserialize, Serialize};

/// What a robot tells its neighbours each round.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConsensusMsg {
    pub value: f64,
    pub degree: u32,
}

/// The Metropolis–Hastings weight between two robots of degrees `d_i` and `d_j`.
#[must_use]
pub fn metropolis_weight(d_i: u32, d_j: u32) -> f64 {
    1.0 / (1.0 + f64::from(d_i.max(d_j)))
}

/// One robot's consensus state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MetropolisAverager {
    pub value: f64,
    pub degree: u32,
}

impl MetropolisAverager {
    #[must_use]
    pub fn new(value: f64, degree: u32) -> Self {
        Self { value, degree }
    }

    #[must_use]
    pub fn message(&self) -> ConsensusMsg {
        ConsensusMsg {
            value: self.value,
            degree: self.degree,
        }
    }

    /// One Metropolis step with whatever neighbour values arrived.
    pub fn update(&mut self, received: impl IntoIterator<Item = ConsensusMsg>) {
        let x = self.value;
        let delta: f64 = received
            .into_iter()
            .map(|m| metropolis_weight(self.degree, m.degree) * (m.value - x))
            .sum();
        self.value = x + delta;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::CommGraph;

    /// Synchronous lossless iteration, by hand: the block alone, without the router.
    #[test]
    fn ring_conserves_sum_and_agrees() {
        let g = CommGraph::ring(20).unwrap();
        let mut xs: Vec<_> = (0..20)
            .map(|i| MetropolisAverager::new(f64::from(i * i), g.degree(i) as u32))
            .collect();
        let s0: f64 = xs.iter().map(|a| a.value).sum();
        for _ in 0..3000 {
            let msgs: Vec<_> = xs.iter().map(MetropolisAverager::message).collect();
            for (i, a) in xs.iter_mut().enumerate() {
                a.update(g.neighbors(i as u32).iter().map(|&j| msgs[j as usize]));
            }
        }
        let s: f64 = xs.iter().map(|a| a.value).sum();
        assert!((s - s0).abs() < 1e-10 * s0.abs());
        let mean = s0 / 20.0;
        assert!(xs.iter().all(|a| (a.value - mean).abs() < 1e-9));
    }

    #[test]
    fn weights_are_symmetric_and_substochastic() {
        for di in 1..6 {
            for dj in 1..6 {
                assert_eq!(metropolis_weight(di, dj), metropolis_weight(dj, di));
            }
            assert!(f64::from(di) * metropolis_weight(di, di) < 1.0);
        }
    }
}
