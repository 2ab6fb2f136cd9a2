//! The estimates an `el_observer` robot reports (analysis only; they never travel). Widths
//! grow with the team: `x_hat` is the robot's estimate of every robot's pose.

use crate::agent::ProbeSpec;
use crate::model::MAX_PARAMS;
use nalgebra::Vector3;

/// The probes of a team of n, in the order [`ProbeRow`] writes them.
#[must_use]
pub fn specs(n: usize) -> Vec<ProbeSpec> {
    vec![
        // x_i: the load point's pose from this robot's own (noisy) joints.
        ProbeSpec {
            name: "x",
            width: 3,
        },
        // ⁱx̂: this robot's estimate of x_1 … x_N.
        ProbeSpec {
            name: "x_hat",
            width: 3 * n,
        },
        // ⁱζ: the reference estimate (3N numbers in the kinematic case, 3 then NaN otherwise).
        ProbeSpec {
            name: "zeta",
            width: 3 * n,
        },
        // π̂_i, NaN past the robot's parameter count.
        ProbeSpec {
            name: "pi_hat",
            width: MAX_PARAMS,
        },
        // ĥ_int,i (38), at the load point, world frame.
        ProbeSpec {
            name: "h_int_hat",
            width: 3,
        },
        // u_f,i (41).
        ProbeSpec {
            name: "u_f",
            width: 3,
        },
        // κ_i (45).
        ProbeSpec {
            name: "kappa",
            width: 1,
        },
        // ‖q̃_σ,i‖ = ‖q̇_r − q̇‖.
        ProbeSpec {
            name: "q_err",
            width: 1,
        },
    ]
}

/// Writes one robot's probes in order.
pub struct ProbeRow<'a> {
    out: &'a mut [f64],
    n: usize,
}

impl<'a> ProbeRow<'a> {
    pub fn new(out: &'a mut [f64], n: usize) -> Self {
        out.fill(f64::NAN);
        Self { out, n }
    }

    fn at(&mut self, offset: usize, v: &[f64]) {
        self.out[offset..offset + v.len()].copy_from_slice(v);
    }

    pub fn x(&mut self, x: &Vector3<f64>) {
        self.at(0, x.as_slice());
    }
    pub fn x_hat(&mut self, v: &[f64]) {
        self.at(3, v);
    }
    pub fn zeta(&mut self, v: &[f64]) {
        self.at(3 + 3 * self.n, v);
    }
    pub fn pi_hat(&mut self, v: &[f64], max: usize) {
        self.at(3 + 6 * self.n, &v[..v.len().min(max)]);
    }
    pub fn h_int_hat(&mut self, v: &Vector3<f64>) {
        self.at(3 + 6 * self.n + MAX_PARAMS, v.as_slice());
    }
    pub fn u_f(&mut self, v: &[f64; 3]) {
        self.at(6 + 6 * self.n + MAX_PARAMS, v);
    }
    pub fn kappa(&mut self, v: f64) {
        self.at(9 + 6 * self.n + MAX_PARAMS, &[v]);
    }
    pub fn q_err(&mut self, v: f64) {
        self.at(10 + 6 * self.n + MAX_PARAMS, &[v]);
    }
}
