//! Phases that last as long as the team needs: a phase ends at its planned step unless some
//! robot is not ready shortly before it, in which case every robot extends it at the same step.
//!
//! At `margin` steps before the phase's end (the same step at every robot: the schedule is
//! common), each robot checks whether what the phase learns is ready (the same tests it vouches
//! with, `vouch.rs`; [`FranchiAgent::phase_ready`]). One that is not asks for one more extension;
//! the ask travels in every message as (phase, count) and each robot keeps the largest count
//! heard for its phase. At the last step of the phase every robot that holds a count above the
//! extensions applied extends the phase by its last chunk (`Schedule::extend`), so all extend
//! together — the margin is four times the time a flood takes to cross a team of n̂ robots at
//! the delay of the channel, at least 1 s, at most half the phase. At most
//! `phases.max_extensions` times a phase; then it ends, and what is not ready is not vouched for
//! (the phase's decision says why).

use super::*;

/// The extension state of the phase a robot is in.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Extension {
    /// The phase (its code), the extensions asked for it, and those applied.
    pub(super) phase: u8,
    pub(super) asked: u8,
    pub(super) applied: u8,
}

impl FranchiAgent {
    /// Whether the estimate the phase learns is ready to be vouched for.
    pub(super) fn phase_ready(&self, phase: Phase) -> bool {
        let acc = self.sh.spec.estimator;
        let v = &self.vouch;
        match phase {
            Phase::Spin => {
                let count = self.mean()[7];
                let n = 1.0 / count;
                let whole = count > 0.0 && (n - n.round()).abs() <= 0.05;
                let connected = self.reach_last.is_some_and(|[a, k]| a == k);
                whole && connected && v.zsq.settled(acc.accuracy_rel).is_ok()
            }
            Phase::Inertia => self.inertia_test().is_ok(),
            Phase::Observe => self.z_c_certificate_test().is_ok(),
            Phase::Mass => self.mass_test().is_ok() && self.z_c_noise_test().is_ok(),
            Phase::Track | Phase::Settle => true,
        }
    }

    /// Steps before a phase's end at which the robots decide whether to extend it.
    fn extension_margin(&self, phase: Phase) -> u64 {
        let n = (1.0 / self.mean()[7]).round();
        let n = if n.is_finite() && n >= 1.0 {
            n as u64
        } else {
            2
        };
        let per_hop = self.sh.delay + 1;
        let half = (0.5 * self.sh.spec.phases.duration_s(phase) / self.sh.dt_s) as u64;
        let second = (1.0 / self.sh.dt_s).ceil() as u64;
        (4 * (n + 2) * per_hop).max(second).min(half.max(1))
    }

    /// The chunk a phase is extended by: its last whole excitation periods (so that the periodic
    /// excitation goes on without a jump), half the spin.
    fn extension_chunk_s(&self, phase: Phase) -> f64 {
        let p = &self.sh.spec.phases;
        let x = &self.sh.spec.excitation;
        let whole = |d: f64, period: f64| {
            let k = (d / period).floor();
            if k >= 1.0 { k * period } else { d }
        };
        match phase {
            Phase::Spin => 0.5 * p.spin_s,
            Phase::Inertia => whole(p.inertia_s, x.inertia_period_s),
            Phase::Observe => whole(p.observe_s, x.force_period_s),
            Phase::Mass => whole(p.mass_s, x.force_period_s),
            Phase::Track | Phase::Settle => 0.0,
        }
    }

    /// Asks for an extension at the phase's decision step, and extends at its last step (after
    /// the step's estimates are updated).
    pub(super) fn plan_extension(&mut self) {
        let max = self.sh.spec.phases.max_extensions.min(u32::from(u8::MAX)) as u8;
        if max == 0 || self.unfit || self.isolated_at.is_some() {
            return;
        }
        let (phase, _) = self.phase(self.k);
        if self.ext.phase != phase as u8 {
            self.ext = Extension {
                phase: phase as u8,
                ..Extension::default()
            };
        }
        let sh = Arc::clone(&self.sh);
        let Some(end) = self.schedule.phase_end(&sh.spec.phases, sh.dt_s, self.k) else {
            return;
        };
        let e = self.ext;
        if self.k + self.extension_margin(phase) == end
            && e.applied < max
            && e.asked <= e.applied
            && !self.phase_ready(phase)
        {
            self.ext.asked = e.applied + 1;
        }
        if self.k + 1 == end && self.ext.asked > self.ext.applied {
            let chunk = self.extension_chunk_s(phase);
            self.schedule.extend(&sh.spec.phases, sh.dt_s, end, chunk);
            self.ext.applied += 1;
        }
    }
}

/// Takes a neighbour's (phase, count) into this robot's ask.
pub(super) fn hear(own: &mut Extension, ext: [u8; 2]) {
    if ext[0] == own.phase && ext[1] > own.asked {
        own.asked = ext[1];
    }
}
