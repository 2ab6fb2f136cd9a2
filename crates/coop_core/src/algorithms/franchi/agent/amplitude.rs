//! Excitation that adapts to the load [not in the slides, whose amplitudes are fixed]: the
//! inertia torque and the common rotating force are scaled, by a power of 2^(1/4) the whole
//! team agrees on, so that the load's response stays near a target whatever its m and J.
//!
//! Why: the response to a fixed amplitude is inversely proportional to the load — a rotating
//! force F at ω_f moves the centroid on a circle of radius F/(m ω_f) (1 N, 5 s, 0.3 kg: 2.7 m/s);
//! a torque τ₀ at ω_f swings ω by τ₀/(J ω_f) — so one amplitude flings light loads and barely
//! moves heavy ones (whose estimates then drown in the noise).
//!
//! How, per excitation cycle (one period of the phase's excitation, the same steps at every
//! robot since the schedule is common):
//! - At the middle of a cycle each robot proposes a level L' for the next: from the peak
//!   response it measured since the cycle began (`peak`), which is linear in the amplitude,
//!   the largest L' whose predicted peak stays under the target — the centroid's speed under
//!   ½ `excitation.max_speed_m_s` for the force (it adds to the spin's own contact speed), and
//!   the swing of ω under half the spin and under ½ `max_speed_m_s`/‖ẑ_i‖ for the torque. A
//!   response within the noise floor only allows ×8.
//! - Proposals travel as (round, min) in every message; at the next cycle's start every robot
//!   takes the smallest heard. Half a cycle is far longer than a flood takes to cross the team,
//!   so all take the same one; the forces then agree exactly, as the fits and the dynamic
//!   consensus need.
//! - The first half of every cycle runs at the mean of the old and the new amplitude, the second
//!   at the new one. A rotating force switched on at rest moves the load on a circle through the
//!   rest point, i.e. centred one radius away (a peak of twice the radius); the half-amplitude
//!   half-cycle instead lands it on the circle centred at zero, and a change of amplitude made
//!   in two equal halves half a period apart shifts the centre by Δ/2 (u(0) + u(π)) = 0.
//! - The force's first level is guessed from Ĵ before the observe phase: J = m r_g² and r_g is
//!   below the load's size, taken as twice the contacts' rms distance to their centroid, so
//!   m ≥ Ĵ / (4 Σ‖ẑ_i‖²/n) and the circle's radius F/(m ω_f) is at most the target; and at
//!   most 1/8 of `force_n` (the guess's assumption need not hold).
//!
//! `excitation.max_speed_m_s = 0` keeps the amplitudes of the scenario (the slides').

use super::*;
use crate::algorithms::franchi::spec::FranchiExcitation;

/// Levels per doubling: the amplitude is the scenario's × 2^(level/4), so the one chosen is within
/// 19 % under the target (a whole doubling would leave up to half the signal unused).
const PER_OCTAVE: f64 = 4.0;
/// The levels' range: amplitudes from 2⁻¹² to 2⁶ times the scenario's.
const LEVEL_MIN: i8 = -48;
const LEVEL_MAX: i8 = 24;
/// The torque's first level: a swing of ω of 0.1 rad/s for J = 0.01 kg·m² at the default
/// τ₀ = 0.05 N·m, 4 s (the swing of the first cycle, from rest, is τ₀ 2^(L/4)/(J ω_f)).
const TORQUE_START: i8 = -20;
/// The force's level before any guess (when Ĵ is never known): 1/8.
const FORCE_START: i8 = -12;
/// How far a level may rise in one cycle when the response is within the noise floor (×8).
const NOISY_RISE: i8 = 12;
/// The response filter's time constant, as a share of the excitation period.
const FILTER_SHARE: f64 = 0.05;
/// The noise floor of the filtered response, in its standard deviations.
const FLOOR_SIGMAS: f64 = 4.0;

/// Which amplitude: the inertia torque or the common force.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Excited {
    Torque = 0,
    Force = 1,
}

impl Excited {
    fn of(phase: Phase) -> Option<Self> {
        match phase {
            Phase::Inertia => Some(Self::Torque),
            Phase::Observe | Phase::Mass => Some(Self::Force),
            _ => None,
        }
    }

    fn period_s(self, x: &FranchiExcitation) -> f64 {
        match self {
            Self::Torque => x.inertia_period_s,
            Self::Force => x.force_period_s,
        }
    }
}

/// A robot's amplitude state.
#[derive(Debug, Clone, Copy)]
pub(super) struct Amplitude {
    /// The levels in force: amplitude = the scenario's × 2^level ([torque, force]).
    level: [i8; 2],
    /// The scale of the previous cycle's second half (0 entering an excitation phase).
    prev_scale: [f64; 2],
    /// The current proposal round's tag (the low byte of its step), and the smallest proposal
    /// heard in it; `open` while it has not been taken.
    round: u8,
    proposal: [i8; 2],
    open: bool,
    /// Where the last step was: (phase, cycle, in its second half).
    at: Option<(Phase, i64, bool)>,
    /// The filtered response (the centroid's velocity, or ω − ω_ref) and its peak since the
    /// cycle began.
    filtered_v: Vector2<f64>,
    filtered_w: f64,
    peak: f64,
    /// The noise floor of the filtered response at the peak's time.
    floor: f64,
    /// The steps filtered since the cycle began (0: the filter restarts from the next sample).
    samples: u32,
}

impl Default for Amplitude {
    fn default() -> Self {
        Self {
            level: [TORQUE_START, FORCE_START],
            prev_scale: [0.0; 2],
            round: 0,
            proposal: [TORQUE_START, FORCE_START],
            open: false,
            at: None,
            filtered_v: Vector2::zeros(),
            filtered_w: 0.0,
            peak: 0.0,
            floor: 0.0,
            samples: 0,
        }
    }
}

impl Amplitude {
    /// What a message carries: the round's tag and the proposals (levels as bytes; the tag
    /// 0 with `open == false` is never taken, as a round is only taken while open).
    pub(super) fn wire(&self) -> [u8; 3] {
        [self.round, self.proposal[0] as u8, self.proposal[1] as u8]
    }

    /// Takes a neighbour's proposals of the same round into this robot's.
    pub(super) fn hear(&mut self, wire: [u8; 3]) {
        if self.open && wire[0] == self.round {
            for e in 0..2 {
                self.proposal[e] = self.proposal[e].min(wire[e + 1] as i8);
            }
        }
    }

    /// A membership change: the round in flight may mix two teams' proposals, so it is
    /// dropped; the levels (of the load, which is unchanged) are kept.
    pub(super) fn restart(&mut self) {
        self.open = false;
        self.proposal = self.level;
        self.at = None;
    }
}

/// The factor on the scenario's amplitude at `level`.
fn scale_of(level: i8) -> f64 {
    (f64::from(level) / PER_OCTAVE).exp2()
}

impl FranchiAgent {
    fn adaptive(&self) -> bool {
        self.sh.spec.excitation.max_speed_m_s > 0.0
    }

    /// The factor on the scenario's amplitude of `which` at step k (1 when fixed).
    pub(super) fn excitation_scale(&self, which: Excited) -> f64 {
        if !self.adaptive() {
            return 1.0;
        }
        let a = &self.amplitude;
        let e = which as usize;
        let new = scale_of(a.level[e]);
        match a.at {
            Some((_, _, false)) => 0.5 * (a.prev_scale[e] + new),
            _ => new,
        }
    }

    /// Once per step, before the force: the cycle's events (a new cycle takes the agreed
    /// levels; its middle proposes the next ones) and the response measured.
    pub(super) fn pace_excitation(&mut self) {
        if !self.adaptive() {
            return;
        }
        let (phase, t_in) = self.phase(self.k);
        let x = self.sh.spec.excitation;
        let Some(which) = Excited::of(phase) else {
            self.amplitude.at = None;
            return;
        };
        let period = which.period_s(&x);
        let cycle = (t_in / period).floor() as i64;
        let second = t_in - cycle as f64 * period >= 0.5 * period;
        let was = self.amplitude.at;
        let now = Some((phase, cycle, second));
        if was != now {
            let new_cycle = was.is_none_or(|(p, c, _)| p != phase || c != cycle);
            if new_cycle {
                self.start_cycle(which, was.map(|(p, _, _)| p));
            } else if second {
                self.propose(which);
            }
            self.amplitude.at = now;
        }
        self.measure(which, period);
    }

    fn start_cycle(&mut self, which: Excited, from: Option<Phase>) {
        let a = &mut self.amplitude;
        let e = which as usize;
        let old = scale_of(a.level[e]);
        if a.open {
            a.level = a.proposal;
            a.open = false;
        }
        // Entering the excitation (from another phase, a settle, a repeat): from rest.
        let continuing = from.and_then(Excited::of) == Some(which);
        a.prev_scale[e] = if continuing { old } else { 0.0 };
        a.peak = 0.0;
        a.floor = 0.0;
        a.samples = 0;
    }

    /// The middle of a cycle: this robot's proposals for the next.
    fn propose(&mut self, which: Excited) {
        let x = self.sh.spec.excitation;
        let e = which as usize;
        let a = self.amplitude;
        let level = a.level[e];
        // The peak was measured at (up to) the larger of the old and the new amplitude.
        let at_scale = a.prev_scale[e].max(scale_of(level));
        let target = match which {
            Excited::Force => 0.5 * x.max_speed_m_s,
            Excited::Torque => {
                let r = self.z_i().norm();
                let w = self.omega_ref.map_or(f64::INFINITY, f64::abs);
                0.5 * w.min(if r > 0.0 {
                    x.max_speed_m_s / r
                } else {
                    f64::INFINITY
                })
            }
        };
        let mut next = [a.level[0], a.level[1]];
        next[e] = if a.samples == 0 || !target.is_finite() {
            level
        } else if a.peak <= a.floor {
            level.saturating_add(NOISY_RISE)
        } else {
            // peak · 2^((L' − L)/4) · (2^(L/4) / at_scale) ≤ target.
            let steps =
                (PER_OCTAVE * (target / a.peak * scale_of(level) / at_scale).log2()).floor();
            (f64::from(level) + steps).clamp(f64::from(LEVEL_MIN), f64::from(LEVEL_MAX)) as i8
        };
        if which == Excited::Torque {
            if let Some(l) = self.force_first_level() {
                // Never above the start: the bound assumes a body no larger than twice its
                // contacts' spread, and J and m drawn apart need not make one (m 0.3 kg with
                // J 3 kg·m² on a 0.6 m load); the first period's measurement raises it.
                next[1] = l.min(FORCE_START);
            }
        }
        let a = &mut self.amplitude;
        a.proposal = next.map(|l| l.clamp(LEVEL_MIN, LEVEL_MAX));
        a.round = self.k as u8;
        a.open = true;
    }

    /// The force's level guessed from Ĵ, n̂ and Σ‖ẑ_i‖² (see the module): F/(m ω_f) ≤ target
    /// for any m ≥ Ĵ / (4 Σ‖ẑ_i‖²/n̂).
    fn force_first_level(&self) -> Option<i8> {
        let x = self.sh.spec.excitation;
        let j = 1.0 / self.team_average(self.j_inv, TEAM_J_INV)?;
        let rms2 = self.s_hat? / self.n_hat?;
        let m_min = j / (4.0 * rms2);
        let omega_f = std::f64::consts::TAU / x.force_period_s;
        let f = 0.5 * x.max_speed_m_s * m_min * omega_f;
        let l = (PER_OCTAVE * (f / x.force_n.abs()).log2()).floor();
        l.is_finite()
            .then(|| l.clamp(f64::from(LEVEL_MIN), f64::from(LEVEL_MAX)) as i8)
    }

    /// The response at the last processed step: the centroid's velocity v_Ci − ω ẑ_i^⊥ (force),
    /// or ω − ω_ref (torque), filtered over a twentieth of the period; its peak and noise floor.
    fn measure(&mut self, which: Excited, period_s: f64) {
        let Some(s) = self.s_done else { return };
        let (Some(v), Some(w)) = (self.own_v.get(s), self.omega_raw) else {
            return;
        };
        let alpha = (self.sh.dt_s / (FILTER_SHARE * period_s)).min(1.0);
        let sigma = self.noise.std();
        let z_i = Rotation2::new(self.turn(self.k, s)) * self.z_i();
        let a = &mut self.amplitude;
        let (value, floor) = match which {
            Excited::Force => {
                let v_c = v - w * perp(&z_i);
                a.filtered_v = if a.samples == 0 {
                    v_c
                } else {
                    a.filtered_v + alpha * (v_c - a.filtered_v)
                };
                // The filtered noise of v_Ci (σ̂ per axis) and of ω̂ ẑ_i^⊥.
                let var = (sigma * sigma + self.omega_var * z_i.norm_squared()) * 2.0;
                (a.filtered_v.norm(), var.sqrt())
            }
            Excited::Torque => {
                let Some(w_ref) = self.omega_ref else { return };
                a.filtered_w = if a.samples == 0 {
                    w - w_ref
                } else {
                    a.filtered_w + alpha * ((w - w_ref) - a.filtered_w)
                };
                (a.filtered_w.abs(), self.omega_var.sqrt())
            }
        };
        // An exponential filter passes α/(2 − α) of white noise's variance.
        let floor = FLOOR_SIGMAS * floor * (alpha / (2.0 - alpha)).sqrt();
        if a.samples > 0 && value > a.peak {
            a.peak = value;
            a.floor = floor;
        }
        a.samples = a.samples.saturating_add(1);
    }
}
