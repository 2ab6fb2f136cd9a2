//! The phase schedule: which excitation is applied and which estimate learns, at time t.
//!
//! Every robot evaluates the same schedule on the common clock, so the phases switch together
//! without a message. The order follows the observability conditions of the slides:
//! the kinematic part needs ω ≠ 0 (spin); J⁻¹ needs a known torque with Σ f = 0 (inertia);
//! z_C needs ω ≢ 0 and Σ f ≢ 0 (observe); m⁻¹ needs Σ f ≢ 0 and a good v_C, hence z_C (mass).

use super::spec::{FranchiExcitation, FranchiPhases};
use nalgebra::Vector2;
use std::f64::consts::TAU;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Phase {
    Spin = 0,
    Inertia = 1,
    Observe = 2,
    Mass = 3,
    Track = 4,
    /// After a change of the team's membership: no excitation, no fit, while the team's
    /// averages and centroid re-converge among the survivors (see `membership`).
    Settle = 5,
}

impl Phase {
    /// The phase at time `t_s`, and the time since it began.
    #[must_use]
    pub fn at(p: &FranchiPhases, t_s: f64) -> (Phase, f64) {
        let ends = [
            (Phase::Spin, p.spin_s),
            (Phase::Inertia, p.inertia_s),
            (Phase::Observe, p.observe_s),
            (Phase::Mass, p.mass_s),
        ];
        let mut start = 0.0;
        for (phase, d) in ends {
            if t_s < start + d {
                return (phase, t_s - start);
            }
            start += d;
        }
        (Phase::Track, t_s - start)
    }

    #[must_use]
    pub fn is_identification(self) -> bool {
        self != Phase::Track
    }

    /// Whether the phase excites the load and fits what comes after the kinematics (inertia,
    /// observe, mass, track): n̂ and Σ‖ẑ_i‖² are frozen by then.
    #[must_use]
    pub fn after_spin(self) -> bool {
        matches!(
            self,
            Phase::Inertia | Phase::Observe | Phase::Mass | Phase::Track
        )
    }

    /// The phase a team repeats from when its membership changed during this one: the fits of
    /// that phase (and of the later ones, which use it) saw forces from a robot that had stopped.
    /// A change in the spin phase needs no repeat (the spin only has to last until the
    /// survivors' averages re-converge); one in the inertia phase repeats it; a later one
    /// repeats observe and mass (J is of the load and unchanged: a crashed robot stays attached).
    /// For `Settle` the caller knows what the team is settling for; `Observe` is the default.
    #[must_use]
    pub fn repeat_from(self) -> Phase {
        match self {
            Phase::Spin => Phase::Spin,
            Phase::Inertia => Phase::Inertia,
            Phase::Observe | Phase::Mass | Phase::Track | Phase::Settle => Phase::Observe,
        }
    }

    /// Start of phase `p` on the unshifted clock (s).
    #[must_use]
    pub fn start_s(p: &FranchiPhases, phase: Phase) -> f64 {
        match phase {
            Phase::Spin | Phase::Settle => 0.0,
            Phase::Inertia => p.spin_s,
            Phase::Observe => p.spin_s + p.inertia_s,
            Phase::Mass => p.spin_s + p.inertia_s + p.observe_s,
            Phase::Track => p.identification_s(),
        }
    }
}

/// k_z(t) Σ‖z_i‖² of the inertia phase: the known torque τ₀ sin(2πt/T), zero-mean so that ω
/// oscillates about the spin rate instead of running away.
#[must_use]
pub fn inertia_torque_n_m(x: &FranchiExcitation, t_in_phase_s: f64) -> f64 {
    x.inertia_torque_n_m * (TAU * t_in_phase_s / x.inertia_period_s).sin()
}

/// The team's total force of the observe and mass phases: F (cos 2πt/T, sin 2πt/T). Its
/// mean over a period is zero, so the load circles instead of leaving.
#[must_use]
pub fn common_force_n(x: &FranchiExcitation, t_in_phase_s: f64) -> Vector2<f64> {
    let a = TAU * t_in_phase_s / x.force_period_s;
    x.force_n * Vector2::new(a.cos(), a.sin())
}
