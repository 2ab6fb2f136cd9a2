//! Dynamic average consensus that survives lost and late messages: push-sum (ratio) consensus
//! with running sums (Hadjicostis, Domínguez-García & Charalambous, "Robust distributed
//! average consensus via exchange of running sums", IEEE TAC 2016), with the inputs' changes
//! injected as in dynamic consensus (Zhu & Martínez 2010).
//!
//! Each robot holds mass (y_i, w_i). Every round it keeps 1/(d_i + 1) of it and offers the same
//! share to each neighbour by adding it to running totals (σ_i, τ_i) that it broadcasts. A
//! receiver takes from neighbour j only what is new since the last total it got from j:
//! y_i += σ_j − ρ_ji, ρ_ji ← σ_j. A lost message loses nothing: its share stays in σ_j and
//! arrives with the next one that gets through; a late one simply arrives late. So
//! Σ_i y_i + (mass in transit) = Σ_i r_i at all times, Σ w = n likewise, and y_i / w_i converges
//! to the average of the r_i (for constant inputs; it tracks slowly varying ones), over any
//! connected graph with bounded delays and drops that are not permanent.

use nalgebra::SVector;

/// What a robot broadcasts: its running totals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushSumTotals<const D: usize> {
    pub sigma: SVector<f64, D>,
    pub tau: f64,
}

/// What a robot keeps about one neighbour: the last totals it took from it (ρ_ji).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushSumLink<const D: usize> {
    sigma: SVector<f64, D>,
    tau: f64,
}

impl<const D: usize> Default for PushSumLink<D> {
    fn default() -> Self {
        Self {
            sigma: SVector::zeros(),
            tau: 0.0,
        }
    }
}

/// One robot's mass and running totals. What it keeps per neighbour ([`PushSumLink`]) is held
/// by the caller, one per neighbour, so that a team's links can live in one flat array.
#[derive(Debug, Clone, PartialEq)]
pub struct PushSum<const D: usize> {
    y: SVector<f64, D>,
    w: f64,
    r_prev: SVector<f64, D>,
    sigma: SVector<f64, D>,
    tau: f64,
}

impl<const D: usize> PushSum<D> {
    /// Starts with y = r(0), w = 1 and nothing offered or received yet.
    #[must_use]
    pub fn new(r0: SVector<f64, D>) -> Self {
        Self {
            y: r0,
            w: 1.0,
            r_prev: r0,
            sigma: SVector::zeros(),
            tau: 0.0,
        }
    }

    /// The estimate of the team average, y / w.
    #[must_use]
    pub fn estimate(&self) -> SVector<f64, D> {
        self.y / self.w
    }

    /// Takes in the totals that arrived from the neighbour whose link is `link`: only what is
    /// new since the last totals taken from it. Older totals (a reordering) add nothing.
    #[inline]
    pub fn receive(&mut self, link: &mut PushSumLink<D>, t: &PushSumTotals<D>) {
        if t.tau < link.tau {
            return;
        }
        self.y += t.sigma - link.sigma;
        self.w += t.tau - link.tau;
        link.sigma = t.sigma;
        link.tau = t.tau;
    }

    /// Injects the input's change since the last call (once per step).
    pub fn input(&mut self, r: &SVector<f64, D>) {
        self.y += r - self.r_prev;
        self.r_prev = *r;
    }

    /// Keeps 1/(d + 1) of the mass (d = `degree`), offers the rest, and returns the totals to
    /// broadcast.
    pub fn share(&mut self, degree: usize) -> PushSumTotals<D> {
        let k = 1.0 / (degree as f64 + 1.0);
        let (dy, dw) = (self.y * k, self.w * k);
        self.sigma += dy;
        self.tau += dw;
        self.y = dy;
        self.w = dw;
        PushSumTotals {
            sigma: self.sigma,
            tau: self.tau,
        }
    }

    /// Starts afresh over a new set of robots: the mass is the last input again (y = r, w = 1)
    /// and nothing has been offered. The sums are exact only for a fixed set of members, so
    /// when one leaves every survivor restarts, with its links at zero and ignoring totals sent
    /// before the restart; Σ y = Σ r and Σ w = n then hold again over the survivors.
    pub fn restart(&mut self) {
        self.y = self.r_prev;
        self.w = 1.0;
        self.sigma = SVector::zeros();
        self.tau = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::CommGraph;
    use crate::ids::{Stream, rng_for};
    use nalgebra::Vector1;
    use rand::RngExt;

    /// Rounds with messages lost with probability `drop` and delivered `latency` rounds late.
    fn run(n: u32, drop: f64, latency: usize, rounds: usize) -> (Vec<f64>, f64) {
        let g = CommGraph::ring(n).unwrap();
        let r: Vec<f64> = (0..n).map(|i| f64::from(i * i)).collect();
        let mut ps: Vec<PushSum<1>> = (0..n)
            .map(|i| PushSum::new(Vector1::new(r[i as usize])))
            .collect();
        let mut links: Vec<Vec<PushSumLink<1>>> = (0..n)
            .map(|i| vec![PushSumLink::default(); g.degree(i)])
            .collect();
        let mut rng = rng_for(5, Stream::AgentInit, 0);
        // in_flight[t] = messages (to, from-index, totals) delivered at round t.
        let mut in_flight: Vec<Vec<(usize, usize, PushSumTotals<1>)>> =
            vec![Vec::new(); rounds + latency + 1];
        for t in 0..rounds {
            for (i, p) in ps.iter_mut().enumerate() {
                for m in in_flight[t].iter().filter(|m| m.0 == i) {
                    p.receive(&mut links[i][m.1], &m.2);
                }
            }
            for (i, p) in ps.iter_mut().enumerate() {
                let totals = p.share(g.degree(i as u32));
                for &j in g.neighbors(i as u32) {
                    if rng.random::<f64>() >= drop {
                        let back = g
                            .neighbors(j)
                            .iter()
                            .position(|&k| k as usize == i)
                            .unwrap();
                        in_flight[t + latency].push((j as usize, back, totals));
                    }
                }
            }
        }
        let mean = r.iter().sum::<f64>() / f64::from(n);
        (ps.iter().map(|p| p.estimate().x).collect(), mean)
    }

    #[test]
    fn converges_to_the_average_despite_drops_and_latency() {
        for (drop, latency) in [(0.0, 1), (0.1, 1), (0.3, 3)] {
            let (est, mean) = run(12, drop, latency, 6000);
            for e in est {
                assert!(
                    (e - mean).abs() < 1e-9 * mean,
                    "drop {drop} latency {latency}: {e}"
                );
            }
        }
    }
}
