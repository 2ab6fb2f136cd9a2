//! What a robot applies, phase by phase: the spin-up, the known torque and force of the
//! identification phases (scaled by `amplitude.rs`), nothing while settling, and the tracking law
//! fed with everything the robot knows.

use super::*;

impl FranchiAgent {
    /// Everything the law needs, predicted to the current step; `None` while any is unknown.
    pub(super) fn knowledge(&self) -> Option<Knowledge> {
        let w = self.omega_now()?;
        let z_i = self.z_i();
        let z_c = Rotation2::new(self.turn(self.s_done?, self.k)) * self.zc_at_s?;
        Some(Knowledge {
            mass_kg: 1.0 / self.team_average(self.m_inv, TEAM_M_INV)?,
            inertia_kg_m2: 1.0 / self.team_average(self.j_inv, TEAM_J_INV)?,
            n: self.n_hat?,
            sum_z2_m2: self.s_hat?,
            v_com_in_world: self.v_now - w * perp(&(z_i + z_c)),
            omega_rad_s: w,
            z_i_in_world: z_i,
            z_c_in_world: z_c,
        })
    }

    pub(super) fn force(&mut self, edges: &[FranchiEdge]) -> Option<Vector2<f64>> {
        let (phase, t_in) = self.phase(self.k);
        let x = self.sh.spec.excitation;
        self.zero_sum_force = Vector2::zeros();
        self.common_force = Vector2::zeros();
        self.z_i_used = self.z_i();
        self.torque_cmd.put(self.k, 0.0);
        match phase {
            Phase::Spin => {
                // The relative law (`control::spin_force_relative`) on the pairs' samples of the
                // step just processed, which both ends of every link use alike.
                let sum = edges
                    .iter()
                    .filter(|e| {
                        e.silent_at == LIVE && e.pair.at() == self.s_done.unwrap_or(u64::MAX)
                    })
                    .filter_map(|e| {
                        e.pair
                            .rel_vel()
                            .map(|z| metropolis_weight(self.degree, e.nbr_degree) * z)
                    })
                    .sum::<Vector2<f64>>();
                let g = spin_gain_factor(self.omega, self.spin_target_rad_s());
                Some(spin_force_relative(self.spin_gain(), g, &sum))
            }
            Phase::Inertia | Phase::Observe | Phase::Mass => {
                let s = self.s_hat?;
                let hold = hold_torque_n_m(self.hold_gain(), self.omega_ref?, self.omega?);
                // No hold while J is fitted: it would feed ω̂'s noise into the regressor.
                let (tau, common) = if phase == Phase::Inertia {
                    let scale = self.excitation_scale(Excited::Torque);
                    (scale * inertia_torque_n_m(&x, t_in), Vector2::zeros())
                } else {
                    let scale = self.excitation_scale(Excited::Force);
                    (hold, scale * common_force_n(&x, t_in) / self.n_hat?)
                };
                self.torque_cmd.put(self.k, tau);
                self.zero_sum_force = tau / s * perp(&self.z_i_used);
                self.common_force = common;
                Some(common + self.zero_sum_force)
            }
            // The team re-converges after a membership change: nothing is excited.
            Phase::Settle => Some(Vector2::zeros()),
            Phase::Track => {
                let k = self.knowledge()?;
                let f = tracking_force(&self.sh.spec.control, &k);
                self.common_force = k.mass_kg / k.n * references(&self.sh.spec.control, &k).0;
                Some(f)
            }
        }
    }
}
