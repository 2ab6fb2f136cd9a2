//! Membership changes at one robot: a neighbour that falls silent, the change it declares,
//! and what adopting a change (declared here or heard of) restarts and re-schedules (see
//! `franchi::membership` for the schedule and the keys).

use super::*;

impl FranchiAgent {
    /// Adopts the membership change `key` (declared here or heard of): the team's averages and
    /// its centroid start again over the survivors, n̂ and Σ‖ẑ_i‖² are to be frozen again, the
    /// fits that saw a robot stop are cleared, and identification is re-scheduled (see
    /// `membership`).
    pub(super) fn adopt(&mut self, edges: &mut [FranchiEdge], key: FaultKey) {
        let sh = Arc::clone(&self.sh);
        self.fault = key;
        self.settled_k = self
            .schedule
            .adopt(&key, &sh.spec.phases, sh.dt_s, sh.settle_steps);
        self.min_id = self.id;
        if let Some(d) = self.dynamic.as_mut() {
            d.restart();
        }
        for e in edges.iter_mut() {
            e.link = PushSumLink::default();
        }
        // Push-sum may restart at once (what a neighbour offered before it restarted is
        // taken whole when it does); the centroid iteration may not: a robot that restarts a
        // round before its neighbour would apply an exchange its neighbour skips, and Σ x_i
        // would drift. It restarts at a common step instead, half-way through the window (the
        // key has flooded the team by then), as the spin phase's own restart does.
        let at = u64::from(key.at_step);
        let restart = at + sh.settle_steps / 2;
        self.centroid_restart_k = Some(restart.max(self.k + 1));
        self.n_hat = None;
        self.s_hat = None;
        self.omega_ref = None;
        self.geometry_refused = None;
        self.unfit = false;
        self.unfit_at = None;
        self.geometry_snap = None;
        self.geometry_last = None;
        self.geometry_acc = (0.0, 0.0, 0);
        if key.repeat_phase() <= Phase::Inertia {
            self.j_lls = ScalarLls::new();
            self.j_inv = None;
            self.vouch.inertia = None;
            self.vouch.j_inv.restart();
        }
        // n̂ and Σ‖ẑ_i‖² are frozen again, z_C and m fitted again: decided again.
        self.vouch.kinematics = None;
        self.vouch.geometry = None;
        self.vouch.z_c = None;
        self.vouch.mass = None;
        self.vouch.z_c_body.restart();
        self.vouch.z_c_certified = None;
        self.vouch.m_inv.restart();
        self.vouch.zsq.restart();
        self.observer = ZcObserver::new(sh.spec.estimator.observer_k_e.unwrap_or(MIN_OBSERVER_GAIN), [0.0, 0.0]);
        self.observer_steps = 0;
        self.zc_in_pair_frame = None;
        self.zi_in_pair_frame = None;
        self.zc_at_s = None;
        self.m_lls = ScalarLls::new();
        self.m_inv = None;
    }

    /// Marks the neighbours not heard from for `silence` steps as gone, and returns the
    /// membership change to declare if any was.
    pub(super) fn watch_links(&mut self, edges: &mut [FranchiEdge]) -> Option<FaultKey> {
        let k = self.k;
        let mut gone = false;
        for e in edges.iter_mut().filter(|e| e.silent_at == LIVE) {
            if k.saturating_sub(e.heard_k) > self.sh.silence {
                e.silent_at = k;
                e.pair.exclude();
                self.degree -= 1;
                gone = true;
            }
        }
        if !gone {
            return None;
        }
        if self.degree == 0 {
            self.isolated_at.get_or_insert(k);
        }
        // The neighbour stopped at least `silence` steps ago; what the robot processed since
        // (up to `delay` steps behind) saw it gone: repeat from the earliest phase affected.
        let stopped = k.saturating_sub(self.sh.silence + self.sh.delay + 1);
        let repeat_of = |ph: Phase| match ph {
            // Still settling after an earlier change: what that one repeats.
            Phase::Settle => self.fault.repeat_phase(),
            ph => ph.repeat_from(),
        };
        let repeat = repeat_of(self.phase(stopped).0).min(repeat_of(self.phase(k).0));
        Some(FaultKey {
            epoch: self.fault.epoch + 1,
            at_step: u32::try_from(k).unwrap_or(u32::MAX),
            repeat: repeat as u8,
        })
    }

    /// Restarts centroid estimation from x_i = 0 at a common instant (the middle of the spin
    /// phase). Σ x_i = 0 is what makes the estimates relative to the centroid, and the
    /// iteration preserves it only while every robot rotates its estimate by the same angle; the
    /// spin-up breaks that (robots' ω̂ become available at different steps), so the early sum
    /// is discarded once the kinematics have settled. Messages sent before the restart are
    /// ignored by everyone, which keeps the restart symmetric.
    pub(super) fn restart_centroid(&mut self) {
        self.centroid = CentroidEstimator::new(self.degree);
        self.body_turn = Rotation2::identity();
        self.centroid_epoch = self.k + 1;
        self.vouch.z_i.restart();
    }

    /// When tracking starts on the current schedule (s).
    pub(super) fn track_start_s(&self) -> f64 {
        let dt = self.sh.dt_s;
        let mut k = self.k;
        // The schedule is piecewise: step ahead by whole phases (at most five of them).
        for _ in 0..8 {
            let (p, t_in) = self.phase(k);
            if p == Phase::Track {
                return (k as f64 * dt - t_in).max(0.0);
            }
            let phases = &self.sh.spec.phases;
            let left_s = match p {
                Phase::Settle => self.settled_k.saturating_sub(k) as f64 * dt,
                p => {
                    let next = [
                        Phase::Spin,
                        Phase::Inertia,
                        Phase::Observe,
                        Phase::Mass,
                        Phase::Track,
                    ]
                    .into_iter()
                    .find(|q| *q > p)
                    .unwrap_or(Phase::Track);
                    Phase::start_s(phases, next) - Phase::start_s(phases, p) - t_in
                }
            };
            k += (left_s / dt).ceil().max(1.0) as u64;
        }
        k as f64 * dt
    }
}
