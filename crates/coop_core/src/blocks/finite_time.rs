//! The finite-time distributed estimate of a reference signal, (14)–(15) of the
//! distributed-observer paper: each robot runs a double integrator per component,
//! ζ̈ = u, u = k₁ sat(s/ε) + k₂ sig(ṡ)^½, with s the position-level consensus error
//! Σ_j(ζ_j − ζ) + b(ζ_d − ζ) and ṡ the velocity-level one.
//!
//! The ordering is the one that converges (the equations page, §5): the discontinuous term on
//! the lowest-order error, behind an integrator, where it can cancel the unknown reference
//! acceleration (k₁ > max |ζ̈_d|); the printed ordering (sign on ṡ) freezes any offset with
//! k₂ |s|^½ ≤ k₁. The exact sign limit-cycles in discrete time; a boundary layer ε replaces it
//! by sat(s/ε), leaving a residual |s| ≈ ε |ζ̈_d| / k₁.

/// One robot's estimate of an m-dimensional reference and its derivative.
#[derive(Debug, Clone, PartialEq)]
pub struct FiniteTimeEstimate {
    pub zeta: Vec<f64>,
    pub zeta_dot: Vec<f64>,
    pub k_1: f64,
    pub k_2: f64,
    pub boundary_layer: f64,
}

/// sig(x)^½ = sign(x) |x|^½.
#[must_use]
pub fn sig_half(x: f64) -> f64 {
    x.signum() * x.abs().sqrt()
}

impl FiniteTimeEstimate {
    #[must_use]
    pub fn new(zeta0: Vec<f64>, k_1: f64, k_2: f64, boundary_layer: f64) -> Self {
        let m = zeta0.len();
        Self {
            zeta: zeta0,
            zeta_dot: vec![0.0; m],
            k_1,
            k_2,
            boundary_layer,
        }
    }

    /// The input u of (15) for position- and velocity-level errors `s`, `s_dot`.
    #[must_use]
    pub fn input(&self, s: f64, s_dot: f64) -> f64 {
        self.k_1 * (s / self.boundary_layer).clamp(-1.0, 1.0) + self.k_2 * sig_half(s_dot)
    }

    /// Advances (14) by dt with the errors of each component (explicit Euler: ζ with the old
    /// ζ̇, then ζ̇ with u).
    pub fn step(&mut self, s: &[f64], s_dot: &[f64], dt_s: f64) {
        for c in 0..self.zeta.len() {
            let u = self.input(s[c], s_dot[c]);
            self.zeta[c] += dt_s * self.zeta_dot[c];
            self.zeta_dot[c] += dt_s * u;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four robots on a path, the reference known to one end only, tracking a moving scalar
    /// reference: the error goes below 1e-2 in finite time and stays at the boundary-layer
    /// floor; the printed ordering (sign on ṡ, sig^½ on s) does not converge.
    #[test]
    fn a_path_of_four_finds_the_reference_and_the_swapped_law_stalls() {
        let dt = 1e-3;
        let reference = |t: f64| (0.5 * t).sin() + 0.2 * t; // |ζ̈_d| ≤ 0.25
        let d_reference = |t: f64| 0.5 * (0.5 * t).cos() + 0.2;
        let run = |swapped: bool| {
            let mut r: Vec<FiniteTimeEstimate> = (0..4)
                .map(|i| FiniteTimeEstimate::new(vec![0.8 * f64::from(i as u8)], 2.0, 1.0, 1e-3))
                .collect();
            let mut worst_late: f64 = 0.0;
            for k in 0..20_000 {
                let t = f64::from(k) * dt;
                let z: Vec<f64> = r.iter().map(|e| e.zeta[0]).collect();
                let zd: Vec<f64> = r.iter().map(|e| e.zeta_dot[0]).collect();
                let mut s = [0.0; 4];
                let mut sd = [0.0; 4];
                for i in 0..4usize {
                    for j in [i.wrapping_sub(1), i + 1] {
                        if j < 4 {
                            s[i] += z[j] - z[i];
                            sd[i] += zd[j] - zd[i];
                        }
                    }
                }
                s[0] += reference(t) - z[0];
                sd[0] += d_reference(t) - zd[0];
                for i in 0..4 {
                    if swapped {
                        r[i].step(&[sd[i]], &[s[i]], dt);
                    } else {
                        r[i].step(&[s[i]], &[sd[i]], dt);
                    }
                }
                if t > 12.0 {
                    for e in &r {
                        worst_late = worst_late.max((e.zeta[0] - reference(t)).abs());
                    }
                }
            }
            worst_late
        };
        let ours = run(false);
        let printed = run(true);
        assert!(ours < 1e-2, "ordering B: {ours}");
        assert!(
            printed > 10.0 * ours,
            "the printed ordering should stall: {printed} vs {ours}"
        );
    }
}
