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
        self.reach = [self.id; 2];
        self.reach_last = None;
        self.ext = Extension::default();
        self.amplitude.restart();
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
        self.observer = ZcObserver::new(
            sh.spec.estimator.observer_k_e.unwrap_or(MIN_OBSERVER_GAIN),
            [0.0, 0.0],
        );
        self.observer_steps = 0;
        self.zc_frozen_body = None;
        self.zi_frozen_body = None;
        self.zi_smooth_body = None;
        self.zc_at_s = None;
        self.m_lls = ScalarLls::new();
        self.m_inv = None;
    }

    /// The membership change to adopt after this round's messages: the latest any neighbour
    /// knows of, or a new one declared here when a neighbour fell silent, when one says it no
    /// longer hears this robot (the link is dropped at both ends: a one-way silence must not
    /// leave a link one end uses and the other does not), or when a gone neighbour is heard
    /// again (the link comes back; the components it joins merge and identify again from the
    /// spin: their centroids, n, Σ‖z_i‖², z_C and m were each half's).
    pub(super) fn watch_membership(
        &mut self,
        edges: &mut [FranchiEdge],
        inbox: &Inbox<'_, FranchiMsg>,
    ) -> FaultKey {
        let (k, me) = (self.k, self.id);
        let mut newest = self.fault;
        let (mut dropped, mut back) = (false, false);
        for (slot, _, m) in inbox.iter_indexed() {
            let edge = &mut edges[slot];
            let drops_me = m.dropped.contains(&super::Fixed::of(me));
            if edge.silent_at == LIVE {
                if drops_me {
                    edge.silent_at = k;
                    edge.active_drop = false;
                    edge.pair.exclude();
                    self.degree -= 1;
                    dropped = true;
                } else {
                    edge.heard_k = k;
                    edge.nbr_degree = m.degree;
                    newest = newest.max(m.fault);
                }
            } else if edge.active_drop {
                // Heard again: stop telling it it is not heard; the link is back once it has
                // stopped saying the same (both ends may have dropped it).
                edge.active_drop = false;
            } else if !drops_me {
                // Back: it hears this robot, and this robot hears it.
                edge.silent_at = LIVE;
                edge.active_drop = false;
                edge.heard_k = k;
                edge.nbr_degree = m.degree;
                edge.pair.include_again();
                self.degree += 1;
                self.isolated_at = None;
                back = true;
                newest = newest.max(m.fault);
            }
        }
        let silent = self.watch_links(edges);
        if self.degree == 0 && (dropped || silent.is_some()) {
            self.isolated_at.get_or_insert(k);
        }
        if back {
            newest = FaultKey {
                epoch: newest.epoch + 1,
                at_step: u32::try_from(k).unwrap_or(u32::MAX),
                repeat: Phase::Spin as u8,
            };
        } else if let Some(declared) = silent.or_else(|| dropped.then(|| self.change_key())) {
            newest = FaultKey {
                epoch: newest.epoch + 1,
                ..declared
            };
        }
        newest
    }

    /// The ids of the neighbours this robot stopped hearing (for its messages).
    pub(super) fn dropped_ids(
        &self,
        edges: &[FranchiEdge],
    ) -> [super::Fixed; crate::algorithms::franchi::msg::DROPPED] {
        let mut out = [super::Fixed::of(u32::MAX); crate::algorithms::franchi::msg::DROPPED];
        let gone = edges
            .iter()
            .filter(|e| e.silent_at != LIVE && e.active_drop)
            .map(|e| e.pair.neighbor);
        for (slot, id) in out.iter_mut().zip(gone) {
            *slot = super::Fixed::of(id);
        }
        out
    }

    /// Marks the neighbours not heard from for `silence` steps as gone, and returns the
    /// membership change to declare if any was.
    pub(super) fn watch_links(&mut self, edges: &mut [FranchiEdge]) -> Option<FaultKey> {
        let k = self.k;
        let mut gone = false;
        for e in edges.iter_mut().filter(|e| e.silent_at == LIVE) {
            if k.saturating_sub(e.heard_k) > self.sh.silence {
                e.silent_at = k;
                e.active_drop = true;
                e.pair.exclude();
                self.degree -= 1;
                gone = true;
            }
        }
        if !gone {
            return None;
        }
        Some(self.change_key())
    }

    /// The change this robot declares when a neighbour stopped at least `silence` steps ago.
    fn change_key(&self) -> FaultKey {
        let k = self.k;
        // The neighbour stopped at least `silence` steps ago; what the robot processed since
        // (up to `delay` steps behind) saw it gone: repeat from the earliest phase affected.
        let stopped = k.saturating_sub(self.sh.silence + self.sh.delay + 1);
        let repeat_of = |ph: Phase| match ph {
            // Still settling after an earlier change: what that one repeats.
            Phase::Settle => self.fault.repeat_phase(),
            ph => ph.repeat_from(),
        };
        let repeat = repeat_of(self.phase(stopped).0).min(repeat_of(self.phase(k).0));
        FaultKey {
            epoch: self.fault.epoch + 1,
            at_step: u32::try_from(k).unwrap_or(u32::MAX),
            repeat: repeat as u8,
        }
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
        self.zi_smooth_body = None;
    }

    /// When tracking starts on the current schedule (s): the phases as planned from now, with
    /// the extensions applied so far.
    pub(super) fn track_start_s(&self) -> f64 {
        let (p, dt) = (&self.sh.spec.phases, self.sh.dt_s);
        let mut k = self.k;
        for _ in 0..16 {
            let (phase, t_in) = self.phase(k);
            match phase {
                Phase::Track => return (k as f64 * dt - t_in).max(0.0),
                Phase::Settle => k = self.settled_k.max(k + 1),
                _ => match self.schedule.phase_end(p, dt, k) {
                    Some(end) => k = end,
                    None => break,
                },
            }
        }
        k as f64 * dt
    }
}
