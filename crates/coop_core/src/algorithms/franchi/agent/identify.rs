//! The identification at step s = k − D, once the neighbours' samples of step s are in: the
//! kinematics (every pair's z_ij, then ω̂(s)) and the dynamic part (the J⁻¹ fit, the z_C
//! observer, the m⁻¹ fit), as `act` runs them in turn.

use super::*;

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
            p.process(s, &v, fit, &self.sh.gains, &self.sh.pair_lls, omega_before);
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
    pub(super) fn dynamics(&mut self, edges: &[FranchiEdge], s: u64) {
        let (phase, _) = self.phase(s);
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
        if observing && self.zc_in_pair_frame.is_none() {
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
                self.observer
                    .step_sampled(self.omega_raw_prev.unwrap_or(y), y, u, self.sh.dt_s);
                self.observer_steps += 1;
            }
        }
        if phase == Phase::Track && self.zc_in_pair_frame.is_none() && self.observer_steps > 0 {
            if let Some(u) = pairs(edges).find_map(PairTracker::z_ij) {
                let u = u.normalize();
                let z = Vector2::from(self.observer.z_c());
                self.zc_in_pair_frame = Some((z.dot(&u), perp(&u).dot(&z)));
            }
        }
        self.zc_at_s = self.z_c(edges);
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
