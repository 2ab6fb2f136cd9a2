//! Who is still on the team, and the phase schedule that follows from it.
//!
//! The slides' pipeline assumes a fixed team: the push-sum averages (the count n among them),
//! the centroid iteration's Σ x_i = 0 and every fit that uses the team's forces break when a
//! robot stops. A `franchi` robot therefore watches its links: a neighbour that has sent
//! nothing for `silence_steps` steps (a bound that lost messages alone reach with probability
//! ≤ 10⁻¹², see `FranchiEstimator::silence_for`) is taken as gone and its link dropped at this
//! end. The robot that notices declares a membership change, a [`FaultKey`], which every
//! message carries; a robot adopts any key larger than its own (a flood: after at most the
//! graph's diameter in rounds every survivor holds the same key, and with simultaneous
//! declarations the largest wins everywhere). Adopting a key
//!
//! - restarts the push-sum averages among the survivors (mass y_i = r_i, w_i = 1, running sums
//!   from zero; totals of other keys are ignored), which is the re-initialisation of ratio
//!   consensus after a topology change (Kempe, Dobra & Gehrke, FOCS 2003; Hadjicostis et al.,
//!   IEEE TAC 2016: the sums are exact only for a fixed set of nodes); the count's anchor is
//!   then the smallest id heard in the key (flooded with it), no longer robot 0, who may be the
//!   one that crashed;
//! - restarts the centroid iteration from x_i = 0 on the surviving edges (Aragüés et al.: the
//!   iteration keeps Σ x_i, so it must start from a zero sum over the new team);
//! - re-schedules identification on the common clock, identically at every survivor because it
//!   is a function of the key alone: a `Settle` window of `settle_s` (no excitation, no fit)
//!   while the above re-converge, then the phase given by [`super::phase::Phase::repeat_from`]
//!   from its start, and every later one after it. A change during the spin phase only
//!   lengthens the spin until the window is over.

use super::phase::Phase;
use super::spec::FranchiPhases;
use serde::{Deserialize, Serialize};

/// A change of the team's membership: the count of changes, the step at which the robot that
/// noticed it declared it, and the phase identification repeats from. Ordered by (epoch, step,
/// phase): every survivor ends up holding the largest key any of them declared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default, Serialize, Deserialize)]
pub struct FaultKey {
    pub epoch: u32,
    pub at_step: u32,
    pub repeat: u8,
}

impl FaultKey {
    #[must_use]
    pub fn repeat_phase(&self) -> Phase {
        match self.repeat {
            0 => Phase::Spin,
            1 => Phase::Inertia,
            _ => Phase::Observe,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Segment {
    /// From step `from` on, the phase of step s is the unshifted schedule's at
    /// t = (s − base_step) dt + base_t_s.
    Normal {
        from: u64,
        base_step: u64,
        base_t_s: f64,
    },
    /// From step `from` on: settling, before `repeat` starts again.
    Settle { from: u64 },
}

impl Segment {
    fn from(&self) -> u64 {
        match *self {
            Segment::Normal { from, .. } | Segment::Settle { from } => from,
        }
    }
}

/// How many schedule changes are kept: older ones only describe steps no robot looks back to.
const KEPT: usize = 4;

/// The phase of any recent step, on the common clock, after the membership changes adopted so
/// far (none: the scenario's schedule unchanged).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    segs: [Segment; KEPT],
    len: u8,
}

impl Default for Schedule {
    fn default() -> Self {
        Self::new()
    }
}

impl Schedule {
    #[must_use]
    pub fn new() -> Self {
        let first = Segment::Normal {
            from: 0,
            base_step: 0,
            base_t_s: 0.0,
        };
        Self {
            segs: [first; KEPT],
            len: 1,
        }
    }

    fn segment(&self, step: u64) -> &Segment {
        let live = &self.segs[..usize::from(self.len)];
        live.iter()
            .rev()
            .find(|s| s.from() <= step)
            .unwrap_or(&live[0])
    }

    /// The phase at step `step` and the time since it began (s).
    #[must_use]
    pub fn at(&self, p: &FranchiPhases, dt_s: f64, step: u64) -> (Phase, f64) {
        match *self.segment(step) {
            Segment::Normal {
                base_step,
                base_t_s,
                ..
            } => Phase::at(p, step.saturating_sub(base_step) as f64 * dt_s + base_t_s),
            Segment::Settle { from } => (Phase::Settle, step.saturating_sub(from) as f64 * dt_s),
        }
    }

    /// The first step of the phase after the one step `step` is in, on the current schedule
    /// (`None` while settling or tracking).
    #[must_use]
    pub fn phase_end(&self, p: &FranchiPhases, dt_s: f64, step: u64) -> Option<u64> {
        let Segment::Normal {
            base_step,
            base_t_s,
            ..
        } = *self.segment(step)
        else {
            return None;
        };
        let (phase, _) = self.at(p, dt_s, step);
        if !phase.is_identification() || phase == Phase::Settle {
            return None;
        }
        let t_end = Phase::start_s(p, phase) + p.duration_s(phase);
        // The first step whose time on this segment reaches t_end (as `Phase::at` rounds).
        let mut k = base_step + ((t_end - base_t_s) / dt_s).floor().max(0.0) as u64;
        while self.at(p, dt_s, k).0 == phase {
            k += 1;
        }
        while k > step + 1 && self.at(p, dt_s, k - 1).0 != phase {
            k -= 1;
        }
        Some(k)
    }

    /// Extends the phase that ends at step `end` by `chunk_s` (at most its duration): from `end`
    /// on, the same phase runs again over its last `chunk_s`, so that an excitation periodic
    /// in `chunk_s` goes on without a jump.
    pub fn extend(&mut self, p: &FranchiPhases, dt_s: f64, end: u64, chunk_s: f64) {
        let (phase, _) = self.at(p, dt_s, end.saturating_sub(1));
        let t_end = Phase::start_s(p, phase) + p.duration_s(phase);
        let chunk = chunk_s.min(p.duration_s(phase));
        self.push(Segment::Normal {
            from: end,
            base_step: end,
            base_t_s: t_end - chunk,
        });
    }

    fn push(&mut self, s: Segment) {
        if usize::from(self.len) == KEPT {
            self.segs.copy_within(1.., 0);
            self.len -= 1;
        }
        self.segs[usize::from(self.len)] = s;
        self.len += 1;
    }

    /// Applies the membership change `key`: from its step on, `settle_steps` of settling and
    /// the repeat of its phase (see the module). Returns the step identification resumes at.
    pub fn adopt(
        &mut self,
        key: &FaultKey,
        p: &FranchiPhases,
        dt_s: f64,
        settle_steps: u64,
    ) -> u64 {
        let at = u64::from(key.at_step);
        let resume = at + settle_steps;
        // The spin's clock where the change was declared, before it replaces what follows.
        let t_at = match *self.segment(at) {
            Segment::Normal {
                base_step,
                base_t_s,
                ..
            } => at.saturating_sub(base_step) as f64 * dt_s + base_t_s,
            Segment::Settle { .. } => p.spin_s,
        };
        while self.len > 1 && self.segs[usize::from(self.len) - 1].from() >= at {
            self.len -= 1;
        }
        match key.repeat_phase() {
            // After the spin phase (a link came back: the kinematics are the whole team's to
            // learn again), a whole spin after the window.
            Phase::Spin if t_at >= p.spin_s => {
                self.push(Segment::Settle { from: at });
                self.push(Segment::Normal {
                    from: resume,
                    base_step: resume,
                    base_t_s: 0.25 * dt_s,
                });
            }
            Phase::Spin => {
                // Spin on until the window is over (never shorter than planned).
                let latest = p.spin_s - settle_steps as f64 * dt_s;
                self.push(Segment::Normal {
                    from: at,
                    base_step: at,
                    base_t_s: t_at.min(latest),
                });
            }
            repeat => {
                self.push(Segment::Settle { from: at });
                // A quarter step into the phase, so that rounding cannot land on the one before.
                self.push(Segment::Normal {
                    from: resume,
                    base_step: resume,
                    base_t_s: Phase::start_s(p, repeat) + 0.25 * dt_s,
                });
            }
        }
        resume
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn phases() -> FranchiPhases {
        FranchiPhases {
            spin_s: 2.0,
            inertia_s: 1.0,
            observe_s: 1.0,
            mass_s: 1.0,
            max_extensions: 0,
        }
    }

    #[test]
    fn without_changes_the_schedule_is_the_scenarios() {
        let s = Schedule::new();
        let p = phases();
        for step in 0..700u64 {
            assert_eq!(s.at(&p, 0.01, step), Phase::at(&p, step as f64 * 0.01));
        }
    }

    #[test]
    fn a_change_in_the_inertia_phase_settles_then_repeats_it() {
        let (p, dt) = (phases(), 0.01);
        let mut s = Schedule::new();
        let key = FaultKey {
            epoch: 1,
            at_step: 250,
            repeat: Phase::Inertia as u8,
        };
        let resume = s.adopt(&key, &p, dt, 50);
        assert_eq!(resume, 300);
        assert_eq!(s.at(&p, dt, 249).0, Phase::Inertia);
        assert_eq!(s.at(&p, dt, 250).0, Phase::Settle);
        assert_eq!(s.at(&p, dt, 299).0, Phase::Settle);
        let (ph, t_in) = s.at(&p, dt, 300);
        assert_eq!(ph, Phase::Inertia);
        assert!(t_in < dt);
        // The whole inertia phase again, then the rest in order.
        assert_eq!(s.at(&p, dt, 399).0, Phase::Inertia);
        assert_eq!(s.at(&p, dt, 401).0, Phase::Observe);
        assert_eq!(s.at(&p, dt, 601).0, Phase::Track);
    }

    #[test]
    fn a_change_in_the_spin_phase_only_lengthens_it() {
        let (p, dt) = (phases(), 0.01);
        let mut late = Schedule::new();
        late.adopt(
            &FaultKey {
                epoch: 1,
                at_step: 190,
                repeat: 0,
            },
            &p,
            dt,
            50,
        );
        assert_eq!(late.at(&p, dt, 239).0, Phase::Spin);
        assert_eq!(late.at(&p, dt, 241).0, Phase::Inertia);
        let mut early = Schedule::new();
        early.adopt(
            &FaultKey {
                epoch: 1,
                at_step: 20,
                repeat: 0,
            },
            &p,
            dt,
            50,
        );
        for step in 0..700u64 {
            assert_eq!(early.at(&p, dt, step).0, Phase::at(&p, step as f64 * dt).0);
        }
    }

    #[test]
    fn a_merge_after_the_spin_settles_then_spins_again_from_the_start() {
        let (p, dt) = (phases(), 0.01);
        let mut s = Schedule::new();
        let resume = s.adopt(
            &FaultKey {
                epoch: 1,
                at_step: 450,
                repeat: Phase::Spin as u8,
            },
            &p,
            dt,
            50,
        );
        assert_eq!(s.at(&p, dt, 449).0, Phase::Mass);
        assert_eq!(s.at(&p, dt, 450).0, Phase::Settle);
        assert_eq!(s.at(&p, dt, resume).0, Phase::Spin);
        // A whole spin (2 s), then the rest.
        assert_eq!(s.at(&p, dt, resume + 199).0, Phase::Spin);
        assert_eq!(s.at(&p, dt, resume + 201).0, Phase::Inertia);
        assert_eq!(s.at(&p, dt, resume + 501).0, Phase::Track);
    }

    #[test]
    fn an_extended_phase_runs_its_last_chunk_again_then_goes_on() {
        let (p, dt) = (phases(), 0.01);
        let mut s = Schedule::new();
        // The inertia phase: steps 200..300.
        assert_eq!(s.phase_end(&p, dt, 250), Some(300));
        s.extend(&p, dt, 300, 0.5);
        assert_eq!(s.at(&p, dt, 299).0, Phase::Inertia);
        let (ph, t_in) = s.at(&p, dt, 300);
        assert_eq!(ph, Phase::Inertia);
        assert!((t_in - 0.5).abs() < 1e-9, "{t_in}");
        assert_eq!(s.phase_end(&p, dt, 320), Some(350));
        assert_eq!(s.at(&p, dt, 349).0, Phase::Inertia);
        assert_eq!(s.at(&p, dt, 350).0, Phase::Observe);
        assert_eq!(s.phase_end(&p, dt, 600), None);
    }

    #[test]
    fn a_later_change_replaces_what_followed_an_earlier_one() {
        let (p, dt) = (phases(), 0.01);
        let mut s = Schedule::new();
        for (epoch, at) in [(1, 350u32), (2, 352), (3, 351)] {
            s.adopt(
                &FaultKey {
                    epoch,
                    at_step: at,
                    repeat: Phase::Observe as u8,
                },
                &p,
                dt,
                50,
            );
        }
        assert_eq!(s.at(&p, dt, 349).0, Phase::Observe);
        assert_eq!(s.at(&p, dt, 351).0, Phase::Settle);
        assert_eq!(s.at(&p, dt, 400).0, Phase::Settle);
        assert_eq!(s.at(&p, dt, 401).0, Phase::Observe);
        assert!(usize::from(s.len) <= KEPT);
    }
}
