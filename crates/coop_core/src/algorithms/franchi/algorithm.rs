//! `franchi` behind the runtime's seam: its section is [`FranchiSpec`]; its mode picks the
//! agent (estimated: [`FranchiAgent`]; ideal: the true-value baseline [`FranchiIdealAgent`]).

use super::{
    FranchiAgent, FranchiEstimator, FranchiIdealAgent, FranchiMode, FranchiShared, FranchiSpec,
};
use crate::agent::{Agent, ProbeSpec};
use crate::algorithms::{Algorithm, Footprint, Launch, Launched, Robots, Setup, Team};
use crate::check::{Checked, err, finite, finite_all, non_negative, positive};
use crate::error::CoreError;
use crate::record::{TruthColumn, TruthSource};
use crate::verdict::{Check, Goal, GoalDue, GoalMeasure, Judging, Measure};
use crate::warning::Warning;

impl Algorithm for FranchiSpec {
    fn robots(&self) -> Robots {
        Robots::Force
    }

    /// The ideal baseline is handed the truth and needs no messages.
    fn communicates(&self) -> bool {
        self.mode == FranchiMode::Estimated
    }

    fn validate(&self, team: &Team<'_>) -> Checked {
        validate(self, team)
    }

    fn warnings(&self, setup: &Setup<'_>) -> Vec<Warning> {
        warnings(self, setup)
    }

    fn probes(&self, n: usize) -> Vec<ProbeSpec> {
        match self.mode {
            FranchiMode::Estimated => FranchiAgent::probe_specs(n),
            FranchiMode::Ideal => FranchiIdealAgent::probe_specs(n),
        }
    }

    fn truth_columns(&self) -> &'static [TruthColumn] {
        super::truth::COLUMNS
    }

    fn truth(&self, _setup: &Setup<'_>) -> Option<Box<dyn TruthSource>> {
        Some(Box::new(super::truth::FranchiTruth))
    }

    fn judging(&self, team: &Team<'_>) -> Judging {
        judging(self, team)
    }

    fn footprint(&self, _setup: &Setup<'_>) -> Footprint {
        match self.mode {
            FranchiMode::Estimated => Footprint::of::<FranchiAgent>(),
            FranchiMode::Ideal => Footprint::of::<FranchiIdealAgent>(),
        }
    }

    fn launch(&self, setup: &Setup<'_>, launch: Launch<'_>) -> Result<Launched, CoreError> {
        match self.mode {
            FranchiMode::Estimated => {
                let c = setup.channel;
                let shared = FranchiShared::new(
                    self,
                    setup.dt_s,
                    c.latency_rounds,
                    setup.rounds_per_step,
                    c.drop_prob,
                );
                launch.agents(|i| FranchiAgent::new(&setup.context(i), &shared))
            }
            FranchiMode::Ideal => {
                launch.agents(|i| FranchiIdealAgent::new(&setup.context(i), self))
            }
        }
    }
}

/// The `franchi` section: every gain and duration, and the delay against the channel.
fn validate(f: &FranchiSpec, team: &Team<'_>) -> Checked {
    let a = "algorithm";
    let p = &f.phases;
    for (name, v) in [
        ("spin_s", p.spin_s),
        ("inertia_s", p.inertia_s),
        ("observe_s", p.observe_s),
        ("mass_s", p.mass_s),
    ] {
        non_negative(&format!("{a}.phases.{name}"), v)?;
    }
    let x = &f.excitation;
    if x.spin_sign != 1.0 && x.spin_sign != -1.0 {
        return err(
            format!("{a}.excitation.spin_sign"),
            format!(
                "must be +1 (counter-clockwise) or −1 (clockwise), got {}",
                x.spin_sign
            ),
        );
    }
    non_negative(
        &format!("{a}.excitation.spin_gain_n_s_m"),
        x.spin_gain_n_s_m,
    )?;
    positive(&format!("{a}.excitation.spin_speed_m_s"), x.spin_speed_m_s)?;
    non_negative(
        &format!("{a}.excitation.spin_gain_doubling_s"),
        x.spin_gain_doubling_s,
    )?;
    finite(
        &format!("{a}.excitation.inertia_torque_n_m"),
        x.inertia_torque_n_m,
    )?;
    positive(
        &format!("{a}.excitation.inertia_period_s"),
        x.inertia_period_s,
    )?;
    finite(&format!("{a}.excitation.force_n"), x.force_n)?;
    non_negative(
        &format!("{a}.excitation.spin_hold_n_m_s"),
        x.spin_hold_n_m_s,
    )?;
    positive(&format!("{a}.excitation.force_period_s"), x.force_period_s)?;
    non_negative(&format!("{a}.excitation.max_speed_m_s"), x.max_speed_m_s)?;
    let e = &f.estimator;
    // The filters' gains are k_f·dt per sample (dt > 0 is checked before the section).
    for (name, k_f) in [("lls_k_f", e.lls_k_f), ("pair_k_f", e.pair_k_f)] {
        positive(&format!("{a}.estimator.{name}"), k_f)?;
        let alpha = k_f * team.dt_s;
        if !(alpha > 0.0 && alpha <= 1.0) {
            return err(
                format!("{a}.estimator.{name}"),
                format!("k_f·dt must be in (0, 1] for the sampled filter, got {alpha:e}"),
            );
        }
    }
    non_negative(
        &format!("{a}.estimator.min_rel_speed_m_s"),
        e.min_rel_speed_m_s,
    )?;
    for (name, tau) in [
        ("axis_time_s", e.axis_time_s),
        ("omega_time_s", e.omega_time_s),
    ] {
        non_negative(&format!("{a}.estimator.{name}"), tau)?;
    }
    non_negative(&format!("{a}.estimator.warmup_s"), e.warmup_s)?;
    if let Some(k_e) = e.observer_k_e {
        positive(&format!("{a}.estimator.observer_k_e"), k_e)?;
    }
    // A sample must have arrived when it is used; a pair tracker holds only so many.
    let (l, r) = (team.channel.latency_rounds, team.rounds_per_step.max(1));
    let need = FranchiEstimator::min_delay(l, r);
    let most = FranchiEstimator::max_delay();
    if need > most {
        return err(
            format!("{a}.estimator.delay_steps"),
            format!(
                "latency_rounds = {l} with rounds_per_step = {r} delays a sample by {need} steps, more \
                 than a pair tracker holds ({most}); raise rounds_per_step or lower the latency"
            ),
        );
    }
    if let Some(d) = e.delay_steps {
        if d < need || d > most {
            return err(
                format!("{a}.estimator.delay_steps"),
                format!(
                    "must be in [{need}, {most}] for latency_rounds = {l} and rounds_per_step = {r}, got {d} \
                     (leave it out to have it derived from the channel)"
                ),
            );
        }
    }
    if let Some(q) = e.silence_steps {
        if q < 2 {
            return err(
                format!("{a}.estimator.silence_steps"),
                format!(
                    "must be at least 2 (a neighbour is taken as gone after that many silent steps), got {q}"
                ),
            );
        }
    }
    positive(&format!("{a}.estimator.settle_s"), e.settle_s)?;
    positive(&format!("{a}.estimator.accuracy_rel"), e.accuracy_rel)?;
    positive(&format!("{a}.estimator.accuracy_z_m"), e.accuracy_z_m)?;
    positive(&format!("{a}.estimator.com_prior_m"), e.com_prior_m)?;
    let c = &f.control;
    non_negative(&format!("{a}.control.k_v"), c.k_v)?;
    non_negative(&format!("{a}.control.k_w"), c.k_w)?;
    finite_all(&format!("{a}.control.v_des_m_s"), &c.v_des_m_s)?;
    finite(&format!("{a}.control.omega_des_rad_s"), c.omega_des_rad_s)
}

/// What the scenario (not the robots) can tell about a `franchi` run before looking at it.
fn warnings(f: &FranchiSpec, setup: &Setup<'_>) -> Vec<Warning> {
    let mut w = Vec::new();
    let id = f.phases.identification_s();
    if setup.duration_s <= id {
        w.push(Warning::new(
"no_tracking_phase", format!(
            "the run ends (duration_s = {}) before identification does ({id} s): there is no tracking phase",
            setup.duration_s
        )));
    }
    let w0 = setup.initial_twist[2];
    if w0 * f.excitation.spin_sign < 0.0 {
        w.push(Warning::new(
"spin_against_sign", format!(
            "the load starts spinning at ω = {w0} rad/s against excitation.spin_sign = {}: velocity data \
             cannot tell this from the load turned by π, so every z estimate is mirrored (z → −z, ω → −ω)",
            f.excitation.spin_sign
        )));
    }
    if !setup.graph.is_connected() {
        w.push(Warning::new("not_connected", "the communication graph is not connected: n, Σ‖z_i‖² and z_i are estimated per component, and are wrong"));
    }
    w
}

/// What the verdict judges (`docs/algorithms/franchi.md`, "The verdict"): the constants of the
/// load (m, J: 5 %; Σ‖z_i‖²: 5 %; n: the right whole number), z_C (1 cm) and each robot's z_i
/// (3 cm: one robot's estimate from its own baselines, 1–2.6 cm off at σ = 0.01 m/s in the
/// reproduction's team of 20), each when its `valid` bit is set; and the task: the load at v_C^d within 5 mm/s and at
/// ω^d within 0.01 rad/s over the last 5 s, from 10 s into tracking (the law's k_v = 1/s
/// transient decays by e⁻¹⁰ by then). A robot notices a crash or a silent link within its silence
/// bound and the delay of the samples it processes; the news crosses the team in at most n − 1
/// rounds.
fn judging(f: &FranchiSpec, team: &Team<'_>) -> Judging {
    use super::probes::valid;
    let check = |name, measure, tolerance, unit, bit| Check {
        name,
        truth: name,
        measure,
        tolerance,
        unit,
        valid_bit: Some(bit),
    };
    let c = &f.control;
    let from_s = f.phases.identification_s() + TRACK_SETTLE_S;
    // Tracking starts when the robots say so (phases extend as the team needs).
    let tracking = GoalDue {
        probe: "phase",
        value: f64::from(super::phase::Phase::Track as u8),
        after_s: TRACK_SETTLE_S,
    };
    let e = &f.estimator;
    let ch = team.channel;
    let r = team.rounds_per_step.max(1);
    let steps = u64::from(e.silence_for(ch.latency_rounds, r, ch.drop_prob))
        + u64::from(e.delay_for(ch.latency_rounds, r, ch.drop_prob))
        + u64::from(team.n.saturating_sub(1) + ch.latency_rounds).div_ceil(u64::from(r))
        + 1;
    Judging {
        checks: vec![
            check("m", Measure::Relative, 0.05, "1", valid::MASS),
            check("J", Measure::Relative, 0.05, "1", valid::INERTIA),
            check("z_c", Measure::Distance, 0.01, "m", valid::Z_C),
            check("S", Measure::Relative, 0.05, "1", valid::SUM_Z2),
            check("n", Measure::Distance, 0.5, "robots", valid::SUM_Z2),
            check("z_i", Measure::Distance, 0.03, "m", valid::KINEMATICS),
        ],
        goals: vec![
            Goal {
                name: "velocity",
                what: format!(
                    "the load's centre of mass at v_C^d = ({}, {}) m/s",
                    c.v_des_m_s[0], c.v_des_m_s[1]
                ),
                measure: GoalMeasure::Velocity {
                    v_des_m_s: c.v_des_m_s,
                    relative: false,
                },
                tolerance: 0.005,
                unit: "m/s",
                from_s,
                window_s: TRACK_WINDOW_S,
                due: Some(tracking),
            },
            Goal {
                name: "spin",
                what: format!("the load spinning at ω^d = {} rad/s", c.omega_des_rad_s),
                measure: GoalMeasure::Spin {
                    omega_des_rad_s: c.omega_des_rad_s,
                },
                tolerance: 0.01,
                unit: "rad/s",
                from_s,
                window_s: TRACK_WINDOW_S,
                due: Some(tracking),
            },
        ],
        detection_s: steps as f64 * team.dt_s,
    }
}

/// Tracking is judged from this long after it starts (s)…
const TRACK_SETTLE_S: f64 = 10.0;
/// …over the last this long of the run (s).
const TRACK_WINDOW_S: f64 = 5.0;
