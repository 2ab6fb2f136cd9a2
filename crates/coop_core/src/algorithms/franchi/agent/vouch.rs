//! What a robot vouches for, and why not: each estimate is judged once, when the phase that
//! learns it ends, from what the robot can check itself, and its `valid` bit is set only if it
//! passed. Until then the estimate exists (it is recorded) but is not vouched for, so its
//! transient never reaches the `valid` bits.
//!
//! The checks, in the order the pipeline builds on them (each needs the ones before):
//! - n, Σ‖z_i‖² (end of the spin): the team's ⟨‖ẑ‖²⟩ moved by at most `accuracy_rel` (relative)
//!   over each of the last two windows;
//! - z_i and ω, the robot's own (end of the spin): ẑ_i, in the body frame, moved by at most
//!   [`Z_I_SHARE`] `accuracy_z_m` (one robot's estimate from its own baselines, noisier than the
//!   team's z_C by construction; nothing else is built on it: the fits use the team's);
//! - J (end of the inertia phase, needs n and Σ‖z_i‖²): the team's Ĵ⁻¹ moved by at most `accuracy_rel`/2 over each of
//!   the last two windows;
//! - z_C: when the observe phase ends, the observer's certified error bound
//!   ([`crate::blocks::zc_observer::ZcObserver::error_bound`], from the prior `com_prior_m`) is
//!   at most `accuracy_z_m` (the transient is over; the bound assumes exact inputs); when the
//!   mass phase ends and z_C is frozen, the bound plus three times the noise the observer's
//!   covariance predicts (from the robot's own noise estimate) is at most `accuracy_z_m`;
//! - m (end of the mass phase): the team's m̂⁻¹ moved by at most `accuracy_rel`/2.
//!
//! "Moved over each of the last two windows" is the settled test: a converging estimate moves
//! less in each window than in the one before, and one still converging moves more than its
//! remaining error allows. Windows are [`super::GEOMETRY_WINDOW_S`] long.

use super::Phase;
use nalgebra::Vector2;

/// z_i's limit of motion, in units of `accuracy_z_m` (the verdict's default tolerance of z_i is
/// twice this, 3 cm, as z_C's 1 cm is twice its 5 mm).
pub(crate) const Z_I_SHARE: f64 = 3.0;

/// Why an estimate was not vouched for (numbers kept for the report; no allocation while running).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Refusal {
    /// An estimate it builds on was not vouched for.
    Upstream,
    /// It still moved by this much (m, or relative) over the last windows, against the limit.
    Moving { moved: f64, limit: f64 },
    /// The z_C observer's certified bound (m) against the limit.
    Unconverged { bound_m: f64, limit_m: f64 },
    /// It did not exist when its phase ended.
    Missing,
    /// Its transient bound plus three times its predicted noise (standard deviation `se_m`, m)
    /// exceed the limit.
    Noisy { se_m: f64, limit_m: f64 },
}

/// `None`: not decided yet (its phase has not ended); `Some(Ok)`: vouched for.
pub(crate) type Decision = Option<Result<(), Refusal>>;

/// Whether a decision vouches.
pub(crate) fn vouched(d: Decision) -> bool {
    matches!(d, Some(Ok(())))
}

/// How far a value's window average moved from one window to the next, over the last two
/// windows (a scalar's relative move, a vector's distance). Averages, not samples: under noise
/// a sample moves by its noise from one window to the next whatever it converged to, an
/// average by that over the square root of the samples it holds.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Moving<T> {
    /// The current window's sum, sum of squared norms and count; `broken`: some step of it had
    /// no value.
    sum: Option<T>,
    sq_sum: f64,
    count: u32,
    broken: bool,
    /// The rms distance of the last whole window's samples from their average.
    spread: f64,
    last: Option<T>,
    moves: [f64; 2],
    marks: u8,
}

pub(crate) trait Distance:
    Copy + std::ops::Add<Output = Self> + std::ops::Mul<f64, Output = Self>
{
    fn moved(a: &Self, b: &Self) -> f64;
    fn norm2(&self) -> f64;
}

impl Distance for f64 {
    /// Relative to the newer value.
    fn moved(a: &Self, b: &Self) -> f64 {
        ((a - b) / a).abs()
    }
    fn norm2(&self) -> f64 {
        self * self
    }
}

impl Distance for Vector2<f64> {
    fn moved(a: &Self, b: &Self) -> f64 {
        (a - b).norm()
    }
    fn norm2(&self) -> f64 {
        self.norm_squared()
    }
}

impl<T: Distance> Moving<T> {
    /// Adds this step's value to the current window (`None`: it has none, which spoils the
    /// window).
    pub(crate) fn add(&mut self, v: Option<T>) {
        match v {
            Some(v) => {
                self.sum = Some(self.sum.map_or(v, |s| s + v));
                self.sq_sum += v.norm2();
                self.count += 1;
            }
            None => self.broken = true,
        }
    }

    /// Ends the current window: its average is compared with the window before.
    pub(crate) fn close(&mut self) {
        let mean = match (self.sum, self.broken) {
            (Some(s), false) if self.count > 0 => Some(s * (1.0 / f64::from(self.count))),
            _ => None,
        };
        self.spread = mean.map_or(f64::INFINITY, |m| {
            (self.sq_sum / f64::from(self.count) - m.norm2())
                .max(0.0)
                .sqrt()
        });
        (self.sum, self.sq_sum, self.count, self.broken) = (None, 0.0, 0, false);
        match (mean, self.last) {
            (Some(now), Some(then)) => {
                self.moves = [self.moves[1], T::moved(&now, &then)];
                self.marks = self.marks.saturating_add(1);
            }
            _ => self.marks = 0,
        }
        self.last = mean;
    }

    /// The larger of the last two windows' moves (∞ until three windows were seen).
    pub(crate) fn moved(&self) -> f64 {
        if self.marks >= 2 {
            self.moves[0].max(self.moves[1])
        } else {
            f64::INFINITY
        }
    }

    /// `Ok` if it moved at most `limit` over each of the last two windows.
    pub(crate) fn settled(&self, limit: f64) -> Result<(), Refusal> {
        let moved = self.moved();
        if moved <= limit {
            Ok(())
        } else {
            Err(Refusal::Moving { moved, limit })
        }
    }

    /// The last whole window's average.
    pub(crate) fn last(&self) -> Option<T> {
        self.last
    }

    /// The rms distance of the last whole window's samples from their average (∞: none).
    pub(crate) fn spread(&self) -> f64 {
        self.spread
    }

    pub(crate) fn restart(&mut self) {
        *self = Self {
            sum: None,
            sq_sum: 0.0,
            count: 0,
            broken: false,
            spread: f64::INFINITY,
            last: None,
            moves: [0.0; 2],
            marks: 0,
        };
    }
}

/// z_i's test, at the end of the spin and at every window of the phases after it until
/// tracking freezes it: its window averages moved by at most L = [`Z_I_SHARE`] `accuracy_z_m`,
/// and that move plus three times the spread of its samples about their average (its noise,
/// which an average hides) is at most 2L.
pub(crate) fn z_i_check(z: &Moving<Vector2<f64>>, accuracy_z_m: f64) -> Result<(), Refusal> {
    let limit = Z_I_SHARE * accuracy_z_m;
    z.settled(limit)?;
    let worst = z.moved() + 3.0 * z.spread();
    if worst <= 2.0 * limit {
        Ok(())
    } else {
        Err(Refusal::Moving {
            moved: worst,
            limit: 2.0 * limit,
        })
    }
}

/// Every decision of a robot, and the motions they are taken from.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Vouching {
    /// n̂ and Σ‖ẑ_i‖².
    pub(crate) geometry: Decision,
    /// The robot's own ẑ_i and ω̂.
    pub(crate) kinematics: Decision,
    pub(crate) inertia: Decision,
    pub(crate) z_c: Decision,
    pub(crate) mass: Decision,
    /// ẑ_i in the body frame of the last centroid restart.
    pub(crate) z_i: Moving<Vector2<f64>>,
    /// The team's ⟨‖ẑ‖²⟩.
    pub(crate) zsq: Moving<f64>,
    pub(crate) j_inv: Moving<f64>,
    /// ẑ_C in the frame of the robot's first pair axis (fixed in the body).
    pub(crate) z_c_body: Moving<Vector2<f64>>,
    pub(crate) m_inv: Moving<f64>,
    /// Whether the observer's certified bound was within the accuracy when the observe phase
    /// ended.
    pub(crate) z_c_certified: Decision,
}

impl super::FranchiAgent {
    /// ẑ_C in the body frame (it is fixed in the body).
    pub(super) fn z_c_in_body(&self) -> Option<Vector2<f64>> {
        Some(self.to_body(self.s_done?, self.zc_at_s?))
    }

    /// Adds where each estimate stands this step to its window; `close` ends the windows.
    pub(super) fn track_estimates(&mut self, close: bool) {
        let restarted = self.centroid_epoch > 0;
        let z_i =
            (restarted && self.omega.is_some()).then(|| self.body_turn.inverse() * self.z_i());
        let m = self.mean();
        let zsq = (m[3].is_finite() && m[3] > 0.0).then_some(m[3]);
        let j = self.team_average(self.j_inv, super::TEAM_J_INV);
        let m_inv = self.team_average(self.m_inv, super::TEAM_M_INV);
        let zc = self.z_c_in_body();
        let v = &mut self.vouch;
        v.z_i.add(z_i);
        v.zsq.add(zsq);
        v.j_inv.add(j);
        v.m_inv.add(m_inv);
        v.z_c_body.add(zc);
        if close {
            v.z_i.close();
            // Its own z_i is checked again at every window until tracking freezes it.
            if v.kinematics.is_some() && self.zi_frozen_body.is_none() {
                v.kinematics = Some(z_i_check(&v.z_i, self.sh.spec.estimator.accuracy_z_m));
            }
            v.zsq.close();
            v.j_inv.close();
            v.m_inv.close();
            v.z_c_body.close();
        }
    }

    /// Whether ẑ_i now is within the z_i limit of its last window's average (checked at every
    /// step while it moves, so that a burst within a window is not vouched for until the window
    /// ends).
    pub(super) fn z_i_near_its_average(&self) -> bool {
        if self.zi_frozen_body.is_some() {
            return true;
        }
        let limit = Z_I_SHARE * self.sh.spec.estimator.accuracy_z_m;
        self.vouch
            .z_i
            .last()
            .is_some_and(|avg| (self.body_turn.inverse() * self.z_i() - avg).norm() <= limit)
    }

    /// The kinematics' decision, when n̂ and Σ‖ẑ_i‖² are frozen.
    pub(super) fn decide_kinematics(&mut self) {
        let acc = self.sh.spec.estimator;
        let v = &mut self.vouch;
        v.geometry = Some(v.zsq.settled(acc.accuracy_rel));
        v.kinematics = Some(z_i_check(&v.z_i, acc.accuracy_z_m));
    }

    /// J⁻¹ of the inertia phase: fitted, and its window averages settled within half the
    /// accuracy. The same test decides, at the phase's end, whether it is vouched for and,
    /// shortly before, whether the phase may end (`extend.rs`); so for the tests below.
    pub(super) fn inertia_test(&self) -> Result<(), Refusal> {
        if self.j_inv.is_none() {
            return Err(Refusal::Missing);
        }
        self.vouch
            .j_inv
            .settled(0.5 * self.sh.spec.estimator.accuracy_rel)
    }

    /// z_C of the observe phase: the observer's certified transient bound within the accuracy.
    pub(super) fn z_c_certificate_test(&self) -> Result<(), Refusal> {
        let acc = self.sh.spec.estimator;
        let bound_m = self.observer.error_bound(acc.com_prior_m);
        if self.observer_steps == 0 {
            Err(Refusal::Missing)
        } else if bound_m > acc.accuracy_z_m {
            Err(Refusal::Unconverged {
                bound_m,
                limit_m: acc.accuracy_z_m,
            })
        } else {
            Ok(())
        }
    }

    /// z_C when it is frozen (the mass phase's end): its transient bound and three times the
    /// noise the observer's covariance predicts must fit in the accuracy.
    pub(super) fn z_c_noise_test(&self) -> Result<(), Refusal> {
        let acc = self.sh.spec.estimator;
        let bound_m = self.observer.error_bound(acc.com_prior_m);
        let se = self.observer.noise_std();
        if bound_m + 3.0 * se <= acc.accuracy_z_m {
            Ok(())
        } else {
            Err(Refusal::Noisy {
                se_m: se,
                limit_m: acc.accuracy_z_m,
            })
        }
    }

    /// m⁻¹ of the mass phase: fitted, and settled within half the accuracy.
    pub(super) fn mass_test(&self) -> Result<(), Refusal> {
        if self.m_inv.is_none() {
            return Err(Refusal::Missing);
        }
        self.vouch
            .m_inv
            .settled(0.5 * self.sh.spec.estimator.accuracy_rel)
    }

    /// The decisions due when step `s` is the first of `phase` after `prev`.
    pub(super) fn decide_at_phase_end(&mut self, prev: Phase, phase: Phase) {
        // A decision holds only if the one it builds on does.
        let after = |d: Decision, test: Result<(), Refusal>| -> Decision {
            Some(if vouched(d) {
                test
            } else {
                Err(Refusal::Upstream)
            })
        };
        match (prev, phase) {
            (Phase::Inertia, Phase::Observe) => {
                let t = self.inertia_test();
                self.vouch.inertia = after(self.vouch.geometry, t);
            }
            (Phase::Observe, Phase::Mass) => {
                let t = self.z_c_certificate_test();
                self.vouch.z_c_certified = after(self.vouch.inertia, t);
            }
            (Phase::Mass, Phase::Track) => {
                let t = self.z_c_noise_test();
                self.vouch.z_c = after(self.vouch.z_c_certified, t);
                let t = self.mass_test();
                self.vouch.mass = after(self.vouch.z_c, t);
            }
            _ => {}
        }
    }
}

fn refusal_text(r: Refusal, dt_note: &str) -> Option<String> {
    Some(match r {
        Refusal::Moving { moved, limit } => format!(
            "it still moved by {moved:.3e} over a {dt_note} window, more than the {limit:.3e} it may"
        ),
        Refusal::Unconverged { bound_m, limit_m } => format!(
            "the observer's certified error bound was {bound_m:.3e} m, above accuracy_z_m = {limit_m:e}"
        ),
        Refusal::Missing => "it had no estimate".to_string(),
        Refusal::Noisy { se_m, limit_m } => format!(
            "its certified bound plus three times the noise its observer predicts (σ = {se_m:.3e} m) exceeds accuracy_z_m = {limit_m:e}"
        ),
        Refusal::Upstream => return None,
    })
}

/// The warnings of the decisions that refused, each once, naming the estimate and the numbers
/// (`Upstream` refusals are not repeated: the first refusal says it).
pub(super) fn reports(v: &Vouching, dt_note: &str, out: &mut Vec<crate::warning::Report>) {
    if let Some(Err(r)) = v.kinematics {
        if let Some(why) = refusal_text(r, dt_note) {
            out.push(crate::warning::Report::new(
                "z_i_unsettled",
                format!(
                    "its z_i not vouched for at the end of the spin phase: {why}; its z_i and ω stay \
                     invalid (the team's estimates do not depend on it)"
                ),
            ));
        }
    }
    let items = [
        (
            "geometry_unsettled",
            "n and Σ‖z_i‖²",
            "the spin phase",
            "phases.spin_s",
            v.geometry,
        ),
        (
            "j_unsettled",
            "J",
            "the inertia phase",
            "phases.inertia_s",
            v.inertia,
        ),
        (
            "z_c_unconverged",
            "z_C",
            "the observe phase",
            "phases.observe_s",
            v.z_c_certified,
        ),
        ("z_c_noisy", "z_C", "the mass phase", "phases.mass_s", v.z_c),
        (
            "m_unsettled",
            "m",
            "the mass phase",
            "phases.mass_s",
            v.mass,
        ),
    ];
    for (code, what, phase, field, d) in items {
        let Some(why) = d
            .and_then(|d| d.err())
            .and_then(|r| refusal_text(r, dt_note))
        else {
            continue;
        };
        out.push(crate::warning::Report::new(
            code,
            format!(
                "{what} not vouched for at the end of {phase}: {why}; it and every estimate built on it \
                 stay invalid (lengthen {field}, or loosen estimator.accuracy_rel / accuracy_z_m)"
            ),
        ));
        return;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn window(m: &mut Moving<f64>, values: &[Option<f64>]) {
        for v in values {
            m.add(*v);
        }
        m.close();
    }

    #[test]
    fn settled_needs_two_small_moves_of_the_window_averages_in_a_row() {
        let mut m = Moving::<f64>::default();
        window(&mut m, &[Some(0.9), Some(1.1)]);
        assert!(m.settled(0.1).is_err());
        // Noisy samples, steady averages.
        window(&mut m, &[Some(1.2), Some(0.9)]);
        assert!(m.settled(0.1).is_err(), "one window is not two");
        window(&mut m, &[Some(0.8), Some(1.26)]);
        assert!(m.settled(0.1).is_ok());
        window(&mut m, &[Some(2.0), Some(2.0)]);
        assert!(matches!(m.settled(0.1), Err(Refusal::Moving { .. })));
        window(&mut m, &[Some(2.0), None]);
        window(&mut m, &[Some(2.0)]);
        window(&mut m, &[Some(2.0)]);
        assert!(
            m.settled(0.1).is_err(),
            "a spoilt window restarts the count"
        );
        window(&mut m, &[Some(2.0)]);
        assert!(m.settled(0.1).is_ok());
    }
}
