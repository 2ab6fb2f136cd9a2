//! Discrete-time dynamic average consensus (Zhu & Martínez, Automatica 2010, first-order form):
//!
//!   x_i(k+1) = x_i(k) + Σ_{j∈N_i} w_ij (x_j(k) − x_i(k)) + r_i(k+1) − r_i(k),
//!
//! with symmetric Metropolis weights w_ij. Each robot tracks the average of time-varying inputs
//! r_i. Started at x_i(0) = r_i(0), the sum is invariant: Σ x_i(k) = Σ r_i(k) for every k (the
//! consensus term sums to zero, the input term adds exactly the inputs' change), so the mean of
//! the estimates *is* the mean of the inputs and only the disagreement has to decay. For
//! constant inputs every x_i converges to the average; for inputs whose differences change
//! slowly the error stays bounded by the inputs' rate over the graph's spectral gap.
//!
//! A robot's own input passes straight into its own estimate (the r_i(k+1) − r_i(k) term), so
//! sensor noise on r_i shows up in x_i undamped, and a message lost breaks the invariance.

use super::consensus::metropolis_weight;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// What a robot tells its neighbours each round.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DynamicMsg<const D: usize> {
    #[serde(with = "serde_arrays")]
    pub x: [f64; D],
    pub degree: u32,
}

mod serde_arrays {
    //! serde for [f64; D] with a const-generic D.
    use serde::de::{Deserializer, Error, SeqAccess, Visitor};
    use serde::ser::{SerializeTuple, Serializer};

    pub fn serialize<S: Serializer, const D: usize>(a: &[f64; D], s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(D)?;
        for v in a {
            t.serialize_element(v)?;
        }
        t.end()
    }

    pub fn deserialize<'de, De: Deserializer<'de>, const D: usize>(
        d: De,
    ) -> Result<[f64; D], De::Error> {
        struct V<const D: usize>;
        impl<'de, const D: usize> Visitor<'de> for V<D> {
            type Value = [f64; D];
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{D} floats")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; D], A::Error> {
                let mut out = [0.0; D];
                for (i, o) in out.iter_mut().enumerate() {
                    *o = seq
                        .next_element()?
                        .ok_or_else(|| A::Error::invalid_length(i, &self))?;
                }
                Ok(out)
            }
        }
        d.deserialize_tuple(D, V::<D>)
    }
}

/// One robot's tracker of the team average of a D-vector input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicAverage<const D: usize> {
    x: SVector<f64, D>,
    r_prev: SVector<f64, D>,
    degree: u32,
}

impl<const D: usize> DynamicAverage<D> {
    /// Starts at x(0) = r(0), the initialisation that makes the sum invariant.
    #[must_use]
    pub fn new(r0: SVector<f64, D>, degree: u32) -> Self {
        Self {
            x: r0,
            r_prev: r0,
            degree,
        }
    }

    #[must_use]
    pub fn estimate(&self) -> SVector<f64, D> {
        self.x
    }

    #[must_use]
    pub fn message(&self) -> DynamicMsg<D> {
        DynamicMsg {
            x: self.x.into(),
            degree: self.degree,
        }
    }

    /// One step with the neighbours' messages of the previous round and the new input r(k+1).
    pub fn update(
        &mut self,
        received: impl IntoIterator<Item = DynamicMsg<D>>,
        r: &SVector<f64, D>,
    ) {
        let x = self.x;
        let mut next = x + (r - self.r_prev);
        for m in received {
            next += metropolis_weight(self.degree, m.degree) * (SVector::from(m.x) - x);
        }
        self.x = next;
        self.r_prev = *r;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::CommGraph;
    use nalgebra::Vector2;

    fn run(
        g: &CommGraph,
        steps: usize,
        r: impl Fn(usize, usize) -> Vector2<f64>,
    ) -> Vec<Vec<DynamicAverage<2>>> {
        let n = g.n() as usize;
        let mut xs: Vec<_> = (0..n)
            .map(|i| DynamicAverage::new(r(i, 0), g.degree(i as u32) as u32))
            .collect();
        let mut hist = vec![xs.clone()];
        for k in 1..=steps {
            let msgs: Vec<_> = xs.iter().map(DynamicAverage::message).collect();
            for (i, a) in xs.iter_mut().enumerate() {
                a.update(
                    g.neighbors(i as u32).iter().map(|&j| msgs[j as usize]),
                    &r(i, k),
                );
            }
            hist.push(xs.clone());
        }
        hist
    }

    #[test]
    fn message_survives_the_wire() {
        let m = DynamicMsg::<3> {
            x: [1.5, -2.0, f64::MAX],
            degree: 4,
        };
        let bytes = crate::net::wire::encode(1, 2, 3, 4, &m).unwrap();
        let (_, back): (_, DynamicMsg<3>) = crate::net::wire::decode(&bytes).unwrap();
        assert_eq!(back, m);
        // Fixed size: 3 f64 + a 1-byte varint, whatever the values.
        assert_eq!(crate::net::encoded_len(&m), 25);
    }

    #[test]
    fn sum_of_estimates_equals_sum_of_inputs_at_every_step() {
        let g = CommGraph::ring(12).unwrap();
        let r = |i: usize, k: usize| {
            let t = k as f64 * 0.01;
            Vector2::new((i as f64 + t).sin(), 0.1 * i as f64 * t)
        };
        for (k, xs) in run(&g, 500, r).iter().enumerate() {
            let sx: Vector2<f64> = xs.iter().map(DynamicAverage::estimate).sum();
            let sr: Vector2<f64> = (0..12).map(|i| r(i, k)).sum();
            assert!((sx - sr).norm() < 1e-12, "step {k}");
        }
    }

    #[test]
    fn tracks_constant_inputs_exactly_and_slow_inputs_closely() {
        let g = CommGraph::ring(12).unwrap();
        let hist = run(&g, 4000, |i, _| Vector2::new(i as f64, -(i as f64)));
        let mean = Vector2::new(5.5, -5.5);
        assert!(
            hist.last()
                .unwrap()
                .iter()
                .all(|a| (a.estimate() - mean).norm() < 1e-9)
        );
        // Inputs r_i = c_i + 0.01 sin(0.5 t): a common drift is tracked exactly; differences are
        // constant, so the error still vanishes.
        let hist = run(&g, 4000, |i, k| {
            Vector2::new(i as f64 + 0.01 * (0.005 * k as f64).sin(), 0.0)
        });
        let k = 4000;
        let m = 5.5 + 0.01 * (0.005 * k as f64).sin();
        assert!(hist[k].iter().all(|a| (a.estimate().x - m).abs() < 1e-9));
    }
}
