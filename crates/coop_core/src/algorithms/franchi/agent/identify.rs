//! The identification at step s = k − D, once the neighbours' samples of step s are in: the
//! kinematics (every pair's z_ij, then ω̂(s)) and the dynamic part (the J⁻¹ fit, the z_C
//! observer, the m⁻¹ fit), as `act` runs them in turn.

use super::*;

/// The adaptive observer gain k_e = factor · ‖f̄‖: fast while its transient lasts (the error
/// exchanges energy between z_C and ω at ‖f̄‖ and loses it only through k_e; ≈ 2‖f̄‖ drains it
/// fastest)…
const FAST_GAIN: f64 = 2.0;
/// …then quiet once the certified bound is within the accuracy: the z_C error's bandwidth is
/// then ≈ ‖f̄‖/8, averaging the measurement noise over ≈ 8/‖f̄‖ seconds (at σ = 0.01 m/s,
/// n = 20: z_C 12 → 3.7 mm at the end of the mass phase; 16 gave 2.8 mm but a slower recovery
/// of the transient after a change).
const QUIET_GAIN: f64 = 8.0;
/// The predicted noise of ẑ_C, as a share of `accuracy_z_m`, above which the quiet gain is used.
const NOISY_SHARE: f64 = 0.02;

impl FranchiAgent {
    /// Kinematics of step s: every pair, then the slides' ω = z_ij^⊥ᵀ ż_ij / ‖z_ij‖² combined
    /// over the pairs by least squares, ω̂(s) = Σ_j z_ij^⊥ᵀ ż_ij / Σ_j ‖z_ij‖² (longer baselines
    /// weigh more: they measure ω more precisely); before any d̂_ij is known, the mean of the
    /// pairs' axis rates.
    pub(super) fn kinematics(&mut self, edges: &mut [FranchiEdge], s: u64) {
        let Some(v) = self.own_v.get(s) else {
            return;
        };
        let fit = self.phase(s).0.is_identification();
        let (mut num, mut den, mut raw, mut count) = (0.0, 0.0, 0.0, 0usize);
        // The robot's ω of the step before, for pairs whose sample this step has no direction.
        let omega_before = self
            .omega_raw
            .filter(|_| self.s_done == Some(s.wrapping_sub(1)));
        for p in edges.iter_mut().map(|e| &mut e.pair) {
            p.process(
                s,
                &v,
                fit,
                &self.sh.gains,
                &self.sh.pair_lls,
                omega_before,
                self.noise_for_gates(),
            );
            if !p.was_excited() {
                continue;
            }
            match p.omega_terms() {
                Some((a, b)) => {
                    num += a;
                    den += b;
                }
                None => {
                    raw += p.rate_rad_s();
                    count += 1;
                }
            }
        }
        // The least-squares ω's noise: the relative velocity's (2σ̂² per component), projected
        // on the tangent of each pair and combined: Var = 2σ̂² / Σ‖ẑ_ij‖².
        let var_rel = 2.0 * self.noise.std().powi(2);
        self.omega_var = if den > 0.0 { var_rel / den } else { var_rel };
        let measured = if den > 0.0 {
            Some(num / den)
        } else if count > 0 && fit {
            Some(raw / count as f64)
        } else {
            None
        };
        self.omega_raw_prev = self.omega_raw;
        self.omega_raw = measured;
        if let Some(m) = measured {
            self.omega = Some(self.omega_filter.update(&self.sh.omega_gains, m));
        }
        self.s_done = Some(s);
    }

    /// The dynamic part at step s: J⁻¹, z_C, m⁻¹.
    pub(super) fn dynamics(&mut self, s: u64) {
        let (phase, _) = self.phase(s);
        let (before, _) = self.phase(s.saturating_sub(1));
        if before != phase {
            self.decide_at_phase_end(before, phase);
        }
        let Some(w) = self.omega else {
            return;
        };
        if let (Phase::Inertia, Some(tau), Some(w_raw)) =
            (phase, self.torque_cmd.get(s), self.omega_raw)
        {
            // ω̇ = J⁻¹ τ, τ = k_z Σ‖z_i‖² the torque the team applied over [t_s, t_s+1).
            self.j_lls
                .update(&self.sh.lls, &Vector1::new(w_raw), &Matrix1::new(tau));
            self.j_inv = self
                .j_lls
                .estimate(&self.sh.lls)
                .map(|t| t.x)
                .filter(|t| *t > 0.0);
        }
        let (prev_phase, _) = self.phase(s.saturating_sub(1));
        let observing = matches!(prev_phase, Phase::Observe | Phase::Mass) && s >= 1;
        if observing && self.zc_frozen_body.is_none() {
            if let (Some(j_inv), Some(n), Some(avg)) = (
                self.team_average(self.j_inv, TEAM_J_INV),
                self.n_hat,
                self.force_avg.get(s - 1),
            ) {
                // (□): ω̇ = z_C^⊥ᵀ f̄ + η, f̄ = J⁻¹ n f_mean, η = J⁻¹ Σ z_i^⊥ᵀ (f_i − f_mean);
                // the consensus carries what the robots do not know in closed form, the
                // commanded zero-sum torque is added back.
                let tau = self.torque_cmd.get(s - 1).unwrap_or(0.0);
                let u = [
                    j_inv * n * avg[0],
                    j_inv * n * avg[1],
                    j_inv * (n * avg[2] + tau),
                ];
                let y = self.omega_raw.unwrap_or(w);
                if self.sh.spec.estimator.observer_k_e.is_none() {
                    // Fast until the transient is certified over, then quiet (see
                    // `FranchiEstimator::observer_k_e`).
                    let e = &self.sh.spec.estimator;
                    let certified = self.observer.error_bound(e.com_prior_m) <= e.accuracy_z_m;
                    // Quiet only where there is noise to average: without it a quiet gain only
                    // slows the observer, and the sampled plant's O(dt) residual grows with k_e.
                    let noisy = self.observer.noise_std() > NOISY_SHARE * e.accuracy_z_m;
                    let factor = if certified && noisy {
                        QUIET_GAIN
                    } else {
                        FAST_GAIN
                    };
                    self.observer
                        .set_gain((factor * u[0].hypot(u[1])).max(MIN_OBSERVER_GAIN));
                }
                self.observer.step_sampled_noisy(
                    self.omega_raw_prev.unwrap_or(y),
                    y,
                    u,
                    self.sh.dt_s,
                    self.omega_var,
                );
                self.observer_steps += 1;
            }
        }
        // Frozen when tracking starts; not in the steps still processed as tracking after a
        // membership change was adopted (the team identifies again: nothing is frozen).
        if phase == Phase::Track && s >= self.settled_k && self.phase(self.k).0 == Phase::Track {
            if self.zc_frozen_body.is_none() && self.observer_steps > 0 {
                self.zc_frozen_body = Some(self.to_body(s, Vector2::from(self.observer.z_c())));
            }
            if self.zi_frozen_body.is_none() {
                // ẑ_i is kept at the current step k.
                self.zi_frozen_body = Some(self.body_turn.inverse() * self.z_i());
            }
        }
        self.zc_at_s = self.z_c();
        if phase == Phase::Mass {
            if let (Some(n), Some(avg), Some(zc), Some(v)) = (
                self.n_hat,
                self.force_avg.get(s),
                self.zc_at_s,
                self.own_v.get(s),
            ) {
                // v_C = v_Ci − ω (z_i + z_C)^⊥, then v̇_C = m⁻¹ n f_mean.
                let z_i = Rotation2::new(self.turn(self.k, s)) * self.z_i();
                let v_c = v - self.omega_raw.unwrap_or(w) * perp(&(z_i + zc));
                let phi = Matrix2x1::new(n * avg[0], n * avg[1]);
                self.m_lls.update(&self.sh.lls, &v_c, &phi);
                self.m_inv = self
                    .m_lls
                    .estimate(&self.sh.lls)
                    .map(|t| t.x)
                    .filter(|t| *t > 0.0);
            }
        }
    }
}
