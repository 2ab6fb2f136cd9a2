//! What a robot tells the user: its probe row each recorded step, and its warnings at the end.

use super::*;
use crate::warning::Report;

impl FranchiAgent {
    /// The probes of the step just acted.
    pub(super) fn probe_row(&self, edges: &[FranchiEdge]) -> ProbeRow {
        let (phase, _) = self.phase(self.k);
        let k = self.knowledge();
        let w = self.omega_now();
        let nan2 = Vector2::repeat(f64::NAN);
        // Nothing is trusted while the team re-converges after a membership change, nor by a
        // robot left alone.
        let settled = self.k >= self.settled_k && self.isolated_at.is_none() && !self.unfit;
        let kin = settled
            && w.is_some()
            && pairs(edges).any(|p| p.z_ij().is_some())
            && pairs(edges).all(|p| p.d_m().is_some() || p.is_excluded());
        let v = &self.vouch;
        let mut bits = 0u32;
        for (on, b) in [
            (
                kin && vouched(v.kinematics) && self.z_i_near_its_average(),
                valid::KINEMATICS,
            ),
            (
                settled && self.s_hat.is_some() && vouched(v.geometry),
                valid::SUM_Z2,
            ),
            (
                settled && self.j_inv.is_some() && vouched(v.inertia),
                valid::INERTIA,
            ),
            (
                settled && self.zc_at_s.is_some() && vouched(v.z_c),
                valid::Z_C,
            ),
            (
                settled && self.m_inv.is_some() && vouched(v.mass),
                valid::MASS,
            ),
            (
                settled && phase == Phase::Track && k.is_some() && vouched(v.mass),
                valid::TRACKING,
            ),
        ] {
            if on {
                bits |= b;
            }
        }
        let turn = self.s_done.map_or(0.0, |s| self.turn(s, self.k));
        let z_c = self.zc_at_s.map_or(nan2, |z| Rotation2::new(turn) * z);
        ProbeRow {
            phase: phase as u8 as f64,
            omega: w.unwrap_or(f64::NAN),
            z_i: if kin { self.z_i() } else { nan2 },
            z_c,
            v_c: w.map_or(nan2, |w| self.v_now - w * perp(&(self.z_i() + z_c))),
            m: self
                .team_average(self.m_inv, TEAM_M_INV)
                .map_or(f64::NAN, |t| 1.0 / t),
            j: self
                .team_average(self.j_inv, TEAM_J_INV)
                .map_or(f64::NAN, |t| 1.0 / t),
            s: self.s_hat.unwrap_or(f64::NAN),
            n: self.n_hat.unwrap_or(f64::NAN),
            valid: f64::from(bits),
            zc_excitation: self.observer.excitation(),
            zc_bound: if self.observer_steps > 0 {
                self.observer
                    .error_bound(self.sh.spec.estimator.com_prior_m)
            } else {
                f64::NAN
            },
            noise_std: self.noise.std(),
        }
    }

    /// What went wrong or was decided on the way, in words (the result's warnings).
    pub(super) fn report_lines(&self, edges: &[FranchiEdge], out: &mut Vec<Report>) {
        let dt = self.sh.dt_s;
        let gone: Vec<String> = edges
            .iter()
            .filter(|e| e.silent_at != LIVE)
            .map(|e| {
                format!(
                    "{} (at t = {:.2} s)",
                    e.pair.neighbor,
                    e.silent_at as f64 * dt
                )
            })
            .collect();
        if !gone.is_empty() {
            out.push(Report::new(
"neighbours_silent", format!(
                "neighbour(s) {} went silent for {} steps (crashed, or the link failed): the link was \
                 dropped at this end",
                gone.join(", "),
                self.sh.silence
            )));
        }
        if let Some(k) = self.isolated_at {
            out.push(Report::new(
"alone", format!(
                "lost every neighbour at t = {:.2} s: alone it can estimate nothing of the team, so it \
                 stopped (no force, no valid estimate) from then on",
                k as f64 * dt
            )));
            return;
        }
        if self.fault.epoch > 0 {
            let at = f64::from(self.fault.at_step) * dt;
            let resumed = self.settled_k as f64 * dt;
            let what = match self.fault.repeat_phase() {
                Phase::Spin => "lengthened the spin phase".to_string(),
                p => format!("repeated identification from the {} phase", phase_name(p)),
            };
            out.push(Report::new(
"membership_changed", format!(
                "the team's membership changed {} time(s), last at t = {at:.2} s: the survivors re-estimated \
                 n, Σ‖z_i‖² and their centroid over {:.2} s and {what}, from t = {resumed:.2} s",
                self.fault.epoch,
                self.sh.settle_steps as f64 * dt,
            )));
            let track_s = self.track_start_s();
            if self.k as f64 * dt < track_s {
                out.push(Report::new(
"reidentification_unfinished", format!(
                    "the identification repeated after the membership change did not finish before the run \
                     ended (tracking would start at t = {track_s:.2} s): its estimates are not valid; \
                     lengthen duration_s"
                )));
                return;
            }
        }
        // Phases extended past the run's end (the scenario's own check knows only the plan).
        let planned_s = self.sh.spec.phases.identification_s();
        if self.fault.epoch == 0
            && self.phase(self.k).0 != Phase::Track
            && self.sh.spec.phases.max_extensions > 0
        {
            let track_s = self.track_start_s();
            let now_s = self.k as f64 * dt;
            if now_s >= planned_s && now_s < track_s {
                out.push(Report::new(
                    "identification_unfinished",
                    format!(
                        "the team extended its identification past the run's end (the {} phase, \
                         tracking would start at t = {track_s:.2} s, planned at {planned_s:.2} s): \
                         what that phase learns is not valid; lengthen duration_s",
                        phase_name(self.phase(self.k).0)
                    ),
                ));
            }
        }
        // A phase's estimate is judged only once that phase is over: a run that ends early is
        // warned about by the scenario check instead.
        let reached = match self.phase(self.k).0 {
            Phase::Settle => Phase::Spin,
            p => p,
        };
        // A phase extended past its plan is judged as if it had ended (its estimate was due).
        let planned = if self.fault.epoch == 0 {
            Phase::at(&self.sh.spec.phases, self.k as f64 * dt).0
        } else {
            Phase::Spin
        };
        let reached = reached.max(planned);
        if reached >= Phase::Inertia && pairs(edges).all(|p| !p.was_excited()) {
            out.push(Report::new(
"load_never_turned", format!(
                "the load never turned (every ‖ż_ij‖ < min_rel_speed_m_s = {}): ω, z_ij and z_i are \
                 not observable, and nothing after them can be estimated; give the load an initial \
                 spin (initial.twist) or raise excitation.spin_gain_n_s_m",
                self.sh.spec.estimator.min_rel_speed_m_s
            )));
        } else if reached >= Phase::Inertia
            && self.s_hat.is_none()
            && self.geometry_refused.is_none()
        {
            out.push(Report::new(
                "kinematics_not_converged",
                "the kinematic part did not converge during the spin phase (some d_ij never \
                 became valid): n and Σ‖z_i‖² are unknown; lengthen phases.spin_s"
                    .to_string(),
            ));
        }
        if let (Some(at), None) = (self.unfit_at, &self.geometry_refused) {
            out.push(Report::new(
"identification_abandoned", format!(
                "identification was abandoned at t = {:.2} s: a robot of the team could not freeze n and \
                 Σ‖z_i‖² (its kinematics had not converged), so every fit would miss its forces; the robot \
                 stopped and reports no valid estimate",
                at as f64 * dt
            )));
        }
        vouch::reports(&self.vouch, &format!("{GEOMETRY_WINDOW_S} s"), out);
        if let Some(why) = &self.geometry_refused {
            out.push(Report::new(
"kinematics_untrusted", format!(
                "n and Σ‖z_i‖² were not trusted at the end of the spin phase ({why}): the kinematics had not \
                 converged, so the robot excited nothing and estimated nothing after them"
            )));
        }
        if reached >= Phase::Observe && self.s_hat.is_some() && self.j_inv.is_none() {
            out.push(Report::new("never_valid_j", "J was never identified: lengthen phases.inertia_s or raise excitation.inertia_torque_n_m"));
        }
        if reached >= Phase::Track
            && self.j_inv.is_some()
            && self.observer.excitation() < MIN_OBSERVABILITY
        {
            out.push(Report::new(
"z_c_unobservable", format!(
                "z_C was not observable: ∫ω²‖f̄‖² dt = {:.3e} < {MIN_OBSERVABILITY:e} over the observe and \
                 mass phases (it needs ω ≢ 0 and Σ f ≢ 0); z_C, v_C and m are not trustworthy",
                self.observer.excitation()
            )));
        }
        if reached >= Phase::Track && self.j_inv.is_some() && self.m_inv.is_none() {
            out.push(Report::new(
                "never_valid_m",
                "m was never identified: lengthen phases.mass_s or raise excitation.force_n",
            ));
        }
        if self.idle_track_steps > 0 {
            out.push(Report::new(
                "tracking_without_estimates",
                format!(
                    "{} tracking steps without valid estimates: the robot applied no force then",
                    self.idle_track_steps
                ),
            ));
        }
        let dropped: Vec<String> = edges
            .iter()
            .filter(|e| e.pair.is_excluded() && e.silent_at == LIVE)
            .map(|e| e.pair.neighbor.to_string())
            .collect();
        if !dropped.is_empty() && self.s_hat.is_some() {
            out.push(Report::new(
"links_without_direction", format!(
                "the relative velocity to neighbour(s) {} never carried a direction during the spin \
                 phase (below min_rel_speed_m_s): those links are left out of the kinematics",
                dropped.join(", ")
            )));
        }
    }
}

fn phase_name(p: Phase) -> &'static str {
    match p {
        Phase::Spin => "spin",
        Phase::Inertia => "inertia",
        Phase::Observe => "observe",
        Phase::Mass => "mass",
        Phase::Track => "track",
        Phase::Settle => "settle",
    }
}
