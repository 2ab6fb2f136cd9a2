//! Robot i's estimate of z_ij = p_Ci − p_Cj for one neighbour j, from the two contact
//! velocities only (slides, "Kinematic part").
//!
//! Rigid body: ż_ij = v_Ci − v_Cj = ω z_ij^⊥, so the measured ż_ij^⊥/‖ż_ij‖ = ȳ_ij equals
//! −sign(ω) z_ij/‖z_ij‖: the axis of z_ij, up to a sign that flips with ω. This tracker keeps
//! the unit vector u_ij = z_ij/‖z_ij‖ itself, resolving the sign by continuity (the axis turns
//! by ω dt ≪ π/2 per step), with an α-β tracker on its angle whose rate is ω. The first sign is
//! the team's spin bit. The length d_ij = ‖z_ij‖ is the constant of
//!
//!   u̇_ij = d_ij⁻¹ ż_ij,
//!
//! (the slides' ż_ij = d_ij ẏ_ij with the sign resolved), fitted by filtered least squares
//! ([`crate::blocks::filtered_lls`]) with y = u_ij and regressor ż_ij, and frozen when
//! identification ends. Then ẑ_ij = d̂_ij u_ij.

use crate::blocks::filtered_lls::{LlsGains, ScalarLls};
use crate::geom::perp;
use crate::ids::RobotId;
use nalgebra::{Matrix1, Vector1, Vector2};

/// Velocity samples kept per neighbour (a ring indexed by step).
pub const SLOTS: usize = 8;

/// Consecutive samples above the gate before the first axis is taken.
pub const ACQUIRE: u32 = 20;

/// A sample's relative speed must be this many times its noise (√2 σ̂) to carry a direction
/// (at 4, the angle's noise is below 1/4 rad and its sign is right but for a 3-σ event).
pub const ACQUIRE_SNR: f64 = 4.0;

/// After identification, a sample is taken to carry a direction only if the relative speed the
/// load's turn should give is this many times its noise (the angle's noise is then below
/// 1/SNR_GATE rad per sample).
pub const SNR_GATE: f64 = 10.0;

/// The α-β gains and gates shared by all pairs of a robot.
#[derive(Debug, Clone, Copy)]
pub struct PairGains {
    pub alpha: f64,
    pub beta: f64,
    pub min_rel_speed_m_s: f64,
    pub warmup_steps: u32,
    pub spin_sign: f64,
    pub dt_s: f64,
}

#[derive(Debug, Clone)]
pub struct PairTracker {
    pub neighbor: RobotId,
    /// The neighbour's velocity samples by step % SLOTS, and the step each holds (u32::MAX:
    /// none; steps stay below 2³² since a run has at most 10⁹).
    sample_steps: [u32; SLOTS],
    samples: [[f64; 2]; SLOTS],
    /// u_ij at step `at`, and its rate (= ω).
    axis: Option<Vector2<f64>>,
    /// Its angle, unwrapped (the tracker's state).
    angle_rad: f64,
    /// The fit's sample of the step before `at` (None after a gap).
    prev_angle: Option<f64>,
    prev_tangential: Option<f64>,
    rate_rad_s: f64,
    at: u64,
    /// The latest relative velocity measured, at step `at` (None if that sample was missing).
    rel_vel: Option<Vector2<f64>>,
    excited_steps: u32,
    /// Consecutive samples with ‖ż‖ above the gate.
    above: u32,
    lls: ScalarLls<1>,
    d_m: Option<f64>,
    excluded: bool,
}

impl PairTracker {
    #[must_use]
    pub fn new(neighbor: RobotId) -> Self {
        Self {
            neighbor,
            sample_steps: [u32::MAX; SLOTS],
            samples: [[0.0; 2]; SLOTS],
            axis: None,
            angle_rad: 0.0,
            prev_angle: None,
            prev_tangential: None,
            rate_rad_s: 0.0,
            at: 0,
            rel_vel: None,
            excited_steps: 0,
            above: 0,
            lls: ScalarLls::new(),
            d_m: None,
            excluded: false,
        }
    }

    /// Stores a velocity sample of the neighbour (from any message; duplicates are harmless).
    pub fn store(&mut self, step: u64, v: [f64; 2]) {
        let i = (step % SLOTS as u64) as usize;
        let (held, step) = (self.sample_steps[i], step as u32);
        if held == u32::MAX || held < step {
            self.sample_steps[i] = step;
            self.samples[i] = v;
        }
    }

    fn sample(&self, step: u64) -> Option<Vector2<f64>> {
        let i = (step % SLOTS as u64) as usize;
        (self.sample_steps[i] == step as u32).then(|| Vector2::from(self.samples[i]))
    }

    /// Processes step `s` with this robot's own velocity of that step. `fit` says whether the
    /// identification is still on (the sample then feeds the fit of d_ij). `omega_rad_s`: the
    /// robot's least-squares ω over all its pairs at the step before, if any (see below).
    /// `noise_std_m_s`: the robot's estimate of its velocity noise per component.
    #[allow(clippy::too_many_arguments)]
    pub fn process(
        &mut self,
        s: u64,
        v_own: &Vector2<f64>,
        fit: bool,
        g: &PairGains,
        lls: &LlsGains,
        omega_rad_s: Option<f64>,
        noise_std_m_s: f64,
    ) {
        let steps = if self.axis.is_some() {
            s.saturating_sub(self.at).max(1)
        } else {
            1
        };
        let h = steps as f64 * g.dt_s;
        self.at = s;
        let Some(v_j) = self.sample(s) else {
            self.rel_vel = None;
            if self.axis.is_some() {
                self.angle_rad += self.rate_rad_s * h;
                self.axis = Some(Vector2::new(self.angle_rad.cos(), self.angle_rad.sin()));
            }
            // The fit's filters need every sample: restart them after a gap.
            self.lls.restart();
            self.prev_angle = None;
            self.prev_tangential = None;
            return;
        };
        let zdot = v_own - v_j;
        self.rel_vel = Some(zdot);
        let speed = zdot.norm();
        // The gate: the user's floor, or the relative velocity's own noise (√2 σ̂ per component)
        // times ACQUIRE_SNR, whichever is higher — a sample below it has no usable direction.
        // Exact velocities leave only the floor: every turn, however slow, has a direction.
        let gate = g
            .min_rel_speed_m_s
            .max(ACQUIRE_SNR * std::f64::consts::SQRT_2 * noise_std_m_s);
        let predicted = self.axis.map(|_| self.angle_rad + self.rate_rad_s * h);
        // The measured (unwrapped) angle of u_ij this step, when the sample has a direction.
        let mut measured = None;
        // A direction is trusted only after ACQUIRE consecutive samples above the gate: one
        // noise spike over the gate would otherwise start the tracker on a random axis.
        self.above = if speed >= gate {
            self.above.saturating_add(1)
        } else {
            0
        };
        // Once identification is over, whether a sample can carry a direction is judged from
        // the signal expected, not from the sample: |ω| d̂ against the relative velocity's
        // noise (√2 σ̂ per component). A measured ‖ż‖ above a fixed gate is, when the load
        // barely turns, mostly noise that passed it (at σ = 0.02 m/s and a 0.05 m/s gate, one
        // sample in five): each such sample kicked the axis by a random angle, a random walk
        // of tens of degrees over a tracking phase.
        let expected_ok = fit
            || match (self.d_m, omega_rad_s) {
                (Some(d), Some(w)) => {
                    let expected = w.abs() * d;
                    expected >= gate
                        && expected >= SNR_GATE * std::f64::consts::SQRT_2 * noise_std_m_s
                }
                _ => true,
            };
        if expected_ok && speed >= gate && (predicted.is_some() || self.above >= ACQUIRE) {
            // ȳ_ij = ż^⊥/‖ż‖, and u_ij = ±ȳ_ij.
            let y_bar = perp(&zdot) / speed;
            match predicted {
                None => {
                    let u = -g.spin_sign * y_bar;
                    self.angle_rad = u.y.atan2(u.x);
                    self.rate_rad_s = 0.0;
                    measured = Some(self.angle_rad);
                }
                Some(a) => {
                    let p = Vector2::new(a.cos(), a.sin());
                    let meas = if p.dot(&y_bar) >= 0.0 { y_bar } else { -y_bar };
                    let residual = p.perp(&meas).atan2(p.dot(&meas));
                    measured = Some(a + residual);
                    self.angle_rad = a + g.alpha * residual;
                    self.rate_rad_s += g.beta * residual / h;
                }
            }
            self.excited_steps = self.excited_steps.saturating_add(1);
        } else if let Some(a) = predicted {
            // No direction in the sample: the axis turns with the body. The robot's ω over all
            // its pairs is the rate (the pair's own ż·u^⊥/d is that of one short baseline: its
            // noise, integrated step after step, is a random walk of the axis); without it, the
            // pair's own once d is known. Either is taken as is: a low-passed rate would keep
            // turning the axis after the body stopped.
            self.angle_rad = a;
            if let Some(w) = omega_rad_s {
                self.rate_rad_s = w;
            } else if let Some(d) = self.d_m {
                let u_perp = Vector2::new(-a.sin(), a.cos());
                self.rate_rad_s = u_perp.dot(&zdot) / d;
            }
        }
        let axis = if predicted.is_some() || measured.is_some() {
            let (sin, cos) = self.angle_rad.sin_cos();
            let u = Vector2::new(cos, sin);
            self.axis = Some(u);
            Some(u)
        } else {
            self.axis
        };
        // The fit: the axis angle φ_ij turns at ω = ż_ij·u_ij^⊥ / d_ij (the slides' ż = d ẏ,
        // projected on the tangent, where the noise of the unit vector ȳ does not enter), so
        // y = φ_ij (measured, unwrapped) and regressor ż·u^⊥ give θ = 1/d_ij. The trapezoid of
        // the regressor over [t_{s−1}, t_s] keeps the identity exact to second order in dt
        // while ω changes through the step.
        let tangential = axis.map(|u| perp(&u).dot(&zdot));
        let prev_y = std::mem::replace(&mut self.prev_angle, measured.or(predicted));
        let prev_t = std::mem::replace(&mut self.prev_tangential, tangential);
        if fit && self.excited_steps > g.warmup_steps {
            if let (Some(y), Some(t0), Some(t1)) = (prev_y, prev_t, tangential) {
                self.lls
                    .update(lls, &Vector1::new(y), &Matrix1::new(0.5 * (t0 + t1)));
                if let Some(theta) = self.lls.estimate(lls) {
                    if theta.x > 0.0 {
                        self.d_m = Some(1.0 / theta.x);
                    }
                }
            }
        }
    }

    /// ẑ_ij at the last processed step, once its length is known.
    #[must_use]
    pub fn z_ij(&self) -> Option<Vector2<f64>> {
        if self.excluded {
            return None;
        }
        Some(self.axis? * self.d_m?)
    }

    /// Leaves this pair out of the kinematics for good.
    pub fn exclude(&mut self) {
        self.excluded = true;
    }

    /// Takes the pair back into the kinematics (a link that came back): it has z_ij again once
    /// it has a length.
    pub fn include_again(&mut self) {
        self.excluded = false;
    }

    #[must_use]
    pub fn is_excluded(&self) -> bool {
        self.excluded
    }

    /// The step the estimates refer to.
    #[must_use]
    pub fn at(&self) -> u64 {
        self.at
    }

    /// This pair's measurement of ω at the last processed step: the slides'
    /// ω = −z_ijᵀ ż_ij^⊥ / ‖z_ij‖² (= z_ij^⊥ᵀ ż_ij / ‖z_ij‖²), as (numerator, denominator)
    /// so that a robot can combine its pairs by least squares.
    #[must_use]
    pub fn omega_terms(&self) -> Option<(f64, f64)> {
        let z = self.z_ij()?;
        let zdot = self.rel_vel?;
        Some((perp(&z).dot(&zdot), z.norm_squared()))
    }

    /// The relative velocity ż_ij measured at the last processed step ([`PairTracker::at`]),
    /// if that step's sample of the neighbour was in.
    #[must_use]
    pub fn rel_vel(&self) -> Option<Vector2<f64>> {
        self.rel_vel
    }

    #[must_use]
    pub fn rate_rad_s(&self) -> f64 {
        self.rate_rad_s
    }

    #[must_use]
    pub fn d_m(&self) -> Option<f64> {
        self.d_m
    }

    #[must_use]
    pub fn was_excited(&self) -> bool {
        self.excited_steps > 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation2;

    fn gains(dt: f64) -> PairGains {
        PairGains {
            alpha: 1.0,
            beta: 1.0,
            min_rel_speed_m_s: 1e-3,
            warmup_steps: 10,
            spin_sign: 1.0,
            dt_s: dt,
        }
    }

    /// A rigid body spun up and then wobbling (ω ramping through each step), sampled: the
    /// tracker recovers z_ij, its length and ω.
    #[test]
    fn recovers_the_relative_position_from_velocities() {
        for dt in [0.01, 0.005] {
            let g = gains(dt);
            let lls = LlsGains::new(2.0, dt, 1.0, 0.0).unwrap();
            let mut p = PairTracker::new(1);
            let r_i = Vector2::new(0.4, 0.1);
            let r_j = Vector2::new(-0.2, 0.3);
            let (mut th, mut w) = (0.3f64, 0.2f64);
            let mut worst = 0.0f64;
            for k in 0..4000u64 {
                let rot = Rotation2::new(th);
                let v = |r: &Vector2<f64>| w * perp(&(rot * r));
                p.store(k, v(&r_j).into());
                p.process(k, &v(&r_i), true, &g, &lls, None, 0.0);
                if k > 2000 {
                    let z = rot * (r_i - r_j);
                    worst = worst.max((p.z_ij().unwrap() - z).norm());
                    let (num, den) = p.omega_terms().unwrap();
                    // ω = z^⊥ᵀż/‖z‖² inherits d̂'s relative error (≈ 1e-6).
                    assert!((num / den - w).abs() < 1e-5 * w);
                }
                let t = (k + 1) as f64 * dt;
                let w_next = 0.3 / (1.0 + 5.0 * (-1.5 * t).exp()) + 0.05 * t.sin();
                // ω ramps through the step: the body turns by the trapezoid.
                th += 0.5 * dt * (w + w_next);
                w = w_next;
            }
            let d = (r_i - r_j).norm();
            assert!((p.d_m().unwrap() - d).abs() < 1e-5 * d);
            assert!(worst < 1e-5);
        }
    }
}
