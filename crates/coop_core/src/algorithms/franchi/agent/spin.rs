//! The spin-up's gain and the spin hold's: what the robots agree on so that the relative spin
//! law (`control::spin_force_relative`) and the hold torque (`control::hold_torque_n_m`) spin
//! the load up to its target and keep it there, whatever its J.

use super::*;

/// The contacts' rms distance to their centroid the spin-up assumes before the team has
/// estimated it (m).
pub const SPIN_RADIUS_GUESS_M: f64 = 0.5;
/// The spin-up gain doubles at most this many times (2¹⁴ × its start).
pub const MAX_SPIN_DOUBLINGS: f64 = 14.0;
/// The spin-up gain is also held once ω grows faster than this (1/s): a time constant of 2 s,
/// long beside ω̂'s lag (its filter and the channel's delay, ≲ 0.3 s), so the spin's regulation
/// at the target overshoots by at most e^(0.5 · 0.3) ≈ 16 %. (Held only at half the target, a
/// gain that had doubled while a light J's ω was still small grew ω 7-fold within ω̂'s lag.)
const SPIN_GROWTH_MAX_PER_S: f64 = 0.5;
/// The window over which the spin's growth rate is measured (s).
const SPIN_GROWTH_WINDOW_S: f64 = 1.0;
/// The spin hold's loop gain c/Ĵ times ω̂'s lag stays under this: c/J · lag ≳ 1 oscillates
/// (at J = 0.08 kg·m², c = 2 N·m·s, a 0.2 s filter: ω swung ±7 rad/s).
const HOLD_LOOP_MAX: f64 = 0.25;

impl FranchiAgent {
    /// The spin rate the spin-up holds, |ω_t| = c / [`SPIN_RADIUS_GUESS_M`]: the same at every
    /// robot, so their gain factors agree.
    pub(super) fn spin_target_rad_s(&self) -> f64 {
        self.sh.spec.excitation.spin_speed_m_s / SPIN_RADIUS_GUESS_M
    }

    /// The spin-up gain now: doubling on the common clock until the held step, then held.
    pub(super) fn spin_gain(&self) -> f64 {
        let x = &self.sh.spec.excitation;
        if x.spin_gain_doubling_s <= 0.0 {
            return x.spin_gain_n_s_m;
        }
        let k = self.spin_frozen_k.map_or(self.k, |f| f.min(self.k));
        let doublings = (k as f64 * self.sh.dt_s / x.spin_gain_doubling_s).min(MAX_SPIN_DOUBLINGS);
        x.spin_gain_n_s_m * doublings.exp2()
    }

    /// Holds the spin-up gain once the spin has reached half its target or grows faster than
    /// [`SPIN_GROWTH_MAX_PER_S`].
    pub(super) fn watch_spin(&mut self) {
        let spinning_up = self.phase(self.k).0 == Phase::Spin;
        let window = (SPIN_GROWTH_WINDOW_S / self.sh.dt_s).round().max(1.0) as u64;
        if spinning_up && self.spin_frozen_k.is_none() && self.k % window == 0 {
            // ω along the spin's sign, and whether it stands clear of its noise.
            let sign = self.sh.spec.excitation.spin_sign;
            // Clear of its noise, and past a tenth of the target (where a gain that doubled too
            // far shows its growth; below, the ratio of two small ω̂ is mostly their noise).
            let floor = (4.0 * self.omega_var.sqrt()).max(0.1 * self.spin_target_rad_s());
            let now = self.omega.map(|w| w * sign).filter(|w| *w > floor);
            if let (Some(a), Some(b)) = (self.spin_growth_ref, now) {
                if (b / a).ln() / SPIN_GROWTH_WINDOW_S > SPIN_GROWTH_MAX_PER_S {
                    self.spin_frozen_k = Some(self.k);
                }
            }
            self.spin_growth_ref = now;
        }
        if self.spin_frozen_k.is_none()
            && spinning_up
            && self
                .omega
                .is_some_and(|w| w.abs() >= 0.5 * self.spin_target_rad_s())
        {
            self.spin_frozen_k = Some(self.k);
        }
    }

    /// The spin hold's gain: the scenario's, lowered so that its loop c/Ĵ · lag stays under
    /// [`HOLD_LOOP_MAX`] (lag: ω̂'s filter time and the delay, one step more).
    pub(super) fn hold_gain(&self) -> f64 {
        let c = self.sh.spec.excitation.spin_hold_n_m_s;
        let Some(j_inv) = self.team_average(self.j_inv, TEAM_J_INV) else {
            return c;
        };
        let lag = self.sh.spec.estimator.omega_time_s + (self.sh.delay + 1) as f64 * self.sh.dt_s;
        c.min(HOLD_LOOP_MAX / (j_inv * lag))
    }
}
