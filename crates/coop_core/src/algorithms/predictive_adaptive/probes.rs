//! The estimates a `predictive_adaptive` robot reports (analysis only; they never travel).
//! The coordinator's rows carry the load-level quantities; on the other robots those columns
//! are NaN. `f_int` grows with the team: the coordinator splits every robot's wrench.

use crate::agent::ProbeSpec;
use crate::model::MAX_PARAMS;
use nalgebra::Vector3;

/// Columns before `f_int` (whose width is 3n).
const FIXED: usize = MAX_PARAMS + 23;

/// The probes of a team of n, in the order [`ProbeRow`] writes them.
#[must_use]
pub fn specs(n: usize) -> Vec<ProbeSpec> {
    let p = |name, width| ProbeSpec { name, width };
    vec![
        // π̂_i of (32), NaN past the robot's parameter count (layout of ArmModel::params).
        p("pi_hat", MAX_PARAMS),
        // tr Γ_1i (33): the robot's least-squares covariance, decreasing.
        p("gamma_trace", 1),
        // ‖e_p1,i‖ (27).
        p("e_p1", 1),
        // μ_i: the wrench the robot was told to apply on the load (world, N and N·m about its
        // grasp point): its internal part (43) plus its share of the motion.
        p("mu", 3),
        // Steps between the data behind the applied command and this step (0 = same step; NaN
        // when the robot braked instead).
        p("delay_steps", 1),
        // Least-squares updates refused so far because π̂_i would have left C_r.
        p("rejected", 1),
        // What the robot did: 0 applied the coordinator's answer, 1 braked (no answer from
        // data at most STALE_STEPS old), 2 braked, stopped for good (a robot fell silent).
        p("braking", 1),
        // Coordinator: the load pose z = (x_O, y_O, φ) it estimates from the tools.
        p("z", 3),
        // Coordinator: the tracking error e = z − z_d (16) and ė.
        p("e", 3),
        p("e_dot", 3),
        // Coordinator: P̂_2 = (m, h_x, h_y, I_O) of (34).
        p("p2_hat", 4),
        // Coordinator: ‖e_p2‖ (31) and tr Γ_2 (35).
        p("e_p2", 1),
        p("gamma2_trace", 1),
        // Coordinator: every robot's internal wrench F_I,j as split by (49) from the measured
        // wrenches (world frame, moment about O), robot j at columns 3j..3j+3.
        p("f_int", 3 * n),
    ]
}

/// The team size from a row's width.
#[must_use]
pub fn team_size(width: usize) -> usize {
    width.saturating_sub(FIXED) / 3
}

/// Writes one robot's probes in order; whatever is not written stays NaN.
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

    pub fn pi_hat(&mut self, v: &[f64]) {
        self.at(0, v);
    }
    pub fn gamma_trace(&mut self, v: f64) {
        self.at(MAX_PARAMS, &[v]);
    }
    pub fn e_p1(&mut self, v: f64) {
        self.at(MAX_PARAMS + 1, &[v]);
    }
    pub fn mu(&mut self, v: &Vector3<f64>) {
        self.at(MAX_PARAMS + 2, v.as_slice());
    }
    pub fn delay(&mut self, v: f64) {
        self.at(MAX_PARAMS + 5, &[v]);
    }
    pub fn rejected(&mut self, v: f64) {
        self.at(MAX_PARAMS + 6, &[v]);
    }
    pub fn braking(&mut self, v: f64) {
        self.at(MAX_PARAMS + 7, &[v]);
    }
    pub fn z(&mut self, v: &Vector3<f64>) {
        self.at(MAX_PARAMS + 8, v.as_slice());
    }
    pub fn e(&mut self, v: &Vector3<f64>) {
        self.at(MAX_PARAMS + 11, v.as_slice());
    }
    pub fn e_dot(&mut self, v: &Vector3<f64>) {
        self.at(MAX_PARAMS + 14, v.as_slice());
    }
    pub fn p2_hat(&mut self, v: &[f64]) {
        self.at(MAX_PARAMS + 17, v);
    }
    pub fn e_p2(&mut self, v: f64) {
        self.at(MAX_PARAMS + 21, &[v]);
    }
    pub fn gamma2_trace(&mut self, v: f64) {
        self.at(MAX_PARAMS + 22, &[v]);
    }
    pub fn f_int(&mut self, v: &[Vector3<f64>]) {
        for (j, w) in v.iter().enumerate().take(self.n) {
            self.at(FIXED + 3 * j, w.as_slice());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The writers' offsets match the declared widths.
    #[test]
    fn offsets_match_the_specs() {
        for n in [2, 5] {
            let s = specs(n);
            let total: usize = s.iter().map(|p| p.width).sum();
            assert_eq!(total, FIXED + 3 * n);
            assert_eq!(team_size(total), n);
            let mut row = vec![0.0; total];
            let mut w = ProbeRow::new(&mut row, n);
            w.gamma2_trace(1.0);
            w.f_int(&vec![Vector3::new(2.0, 3.0, 4.0); n]);
            assert_eq!(row[FIXED - 1], 1.0);
            assert_eq!(row[total - 1], 4.0);
            assert!(row[FIXED - 2].is_nan());
        }
    }
}
