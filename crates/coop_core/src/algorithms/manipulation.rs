//! What the manipulator algorithms' sections share: the reference move, the desired internal
//! wrenches, the model error and the object model, each checked once.

use crate::algorithms::Setup;
use crate::algorithms::el_observer::MoveSpec;
use crate::check::{Checked, err, finite, finite_all, non_negative, positive};
use crate::model::MAX_PARAMS;
use crate::record::{TruthColumn, TruthSource, WorldTruth};

/// A manipulator algorithm's `reference` move.
pub(crate) fn validate_move(r: &MoveSpec) -> Checked {
    finite_all("algorithm.reference.from", &r.from)?;
    finite_all("algorithm.reference.to", &r.to)?;
    non_negative("algorithm.reference.t0_s", r.t0_s)?;
    positive("algorithm.reference.duration_s", r.duration_s)
}

/// One desired internal wrench per robot (or none), finite, summing to zero: internal wrenches
/// do no work on the load. `note` says about which point the moments are.
pub(crate) fn validate_internal_wrenches(hs: &[[f64; 3]], n: u32, note: &str) -> Checked {
    let field = "algorithm.internal_wrench_desired";
    if !hs.is_empty() && hs.len() != n as usize {
        return err(
            field,
            format!("needs one entry per robot ({n}) or none, got {}", hs.len()),
        );
    }
    let mut sum = [0.0; 3];
    let mut scale = 0.0;
    for (i, h) in hs.iter().enumerate() {
        finite_all(&format!("{field}[{i}]"), h)?;
        for c in 0..3 {
            sum[c] += h[c];
            scale += h[c].abs();
        }
    }
    if sum.iter().any(|s| s.abs() > 1e-9 * (1.0 + scale)) {
        return err(
            field,
            format!(
                "internal wrenches{note} must sum to zero (they would move the load otherwise): the sum is {sum:?}"
            ),
        );
    }
    Ok(())
}

/// The relative model error of a manipulator algorithm.
pub(crate) fn validate_model_error(v: f64) -> Checked {
    finite("algorithm.model_error", v)?;
    if !(0.0..0.9).contains(&v) {
        return err(
            "algorithm.model_error",
            format!("must be in [0, 0.9), got {v}"),
        );
    }
    Ok(())
}

/// The object model a section may give instead of the scenario's load (both optional).
pub(crate) fn validate_object_model(mass_kg: Option<f64>, inertia_kg_m2: Option<f64>) -> Checked {
    if let Some(m) = mass_kg {
        positive("algorithm.object_mass_kg", m)?;
    }
    if let Some(i) = inertia_kg_m2 {
        positive("algorithm.object_inertia_kg_m2", i)?;
    }
    Ok(())
}

/// The manipulator algorithms' truth columns: each arm's π as [`crate::model::ArmModel::params`]
/// lays it out (NaN past the arm's count), the truth of `pi_hat`; and the reference σ_d(t),
/// σ̇_d, σ̈_d of the `reference` move at each sample, as the robots are given it.
pub(crate) const TRUTH: &[TruthColumn] = &[
    TruthColumn::per_robot("pi", MAX_PARAMS).constant(),
    TruthColumn::team("ref_pos", 3),
    TruthColumn::team("ref_vel", 3),
    TruthColumn::team("ref_acc", 3),
];

/// The manipulator algorithms' [`crate::algorithms::Algorithm::truth`]: [`TRUTH`] for the
/// placed arms and the section's reference move.
pub(crate) fn truth(setup: &Setup<'_>, reference: &MoveSpec) -> Option<Box<dyn TruthSource>> {
    Some(Box::new(ManipulatorTruth::new(setup, reference)))
}

/// Computes [`TRUTH`] for a team of arms and its reference move.
pub(crate) struct ManipulatorTruth {
    pi: Vec<f64>,
    reference: MoveSpec,
}

impl ManipulatorTruth {
    pub(crate) fn new(setup: &Setup<'_>, reference: &MoveSpec) -> Self {
        let arms = setup.arms.unwrap_or(&[]);
        let mut pi = vec![f64::NAN; arms.len() * MAX_PARAMS];
        for (row, m) in pi.chunks_exact_mut(MAX_PARAMS).zip(arms) {
            m.arm.params_into(&mut row[..m.arm.n_params()]);
        }
        Self {
            pi,
            reference: *reference,
        }
    }
}

impl TruthSource for ManipulatorTruth {
    fn sample(&mut self, w: &WorldTruth<'_>, first: bool, out: &mut [Vec<f64>]) {
        let [pi, pos, vel, acc] = out else {
            unreachable!("one vector per column")
        };
        if first {
            pi.extend_from_slice(&self.pi);
        }
        let r = self.reference.at(w.t_s);
        pos.extend(r.pos);
        vel.extend(r.vel);
        acc.extend(r.acc);
    }
}

/// Steps without a message after which a manipulator takes a neighbour to have crashed: the
/// rule of franchi's `silence_for` — a live neighbour is silent for r rounds with probability
/// p^r (p the drop probability), r chosen so that p^r ≤ 10⁻¹², plus the latency and one step
/// of margin; without drops the latency and three steps.
#[must_use]
pub fn silence_steps(rounds_per_step: u32, channel: &crate::net::ChannelModel) -> u64 {
    let r = f64::from(rounds_per_step.max(1));
    let p = channel.drop_prob;
    let quiet_rounds = if p > 0.0 && p < 1.0 {
        ((1e-12f64).ln() / p.ln()).ceil()
    } else {
        2.0 * r
    };
    let steps = ((quiet_rounds + f64::from(channel.latency_rounds)) / r).ceil() + 1.0;
    steps.clamp(3.0, 1e9) as u64
}

/// The goals of a rest-to-rest move of the load point `point` (what both manipulator methods
/// are asked): within 5 cm of the move's end from [`SETTLE_S`] after it ends to the end of the
/// run, and never past the end by more than 5 cm along the move.
#[must_use]
pub fn move_goals(
    r: &super::el_observer::MoveSpec,
    point: crate::verdict::LoadPoint,
) -> Vec<crate::verdict::Goal> {
    use crate::verdict::{Goal, GoalMeasure};
    let to = [r.to[0], r.to[1]];
    vec![
        Goal {
            name: "position",
            what: format!(
                "the load point within 5 cm of ({}, {}) m once the move has ended",
                to[0], to[1]
            ),
            measure: GoalMeasure::Position { point, to_m: to },
            tolerance: 0.05,
            unit: "m",
            from_s: r.t0_s + r.duration_s + SETTLE_S,
            window_s: f64::INFINITY,
            due: None,
        },
        Goal {
            name: "overshoot",
            what: format!(
                "the load point never more than 5 cm past ({}, {}) m along the move",
                to[0], to[1]
            ),
            measure: GoalMeasure::Overshoot {
                point,
                from_m: [r.from[0], r.from[1]],
                to_m: to,
            },
            tolerance: 0.05,
            unit: "m",
            from_s: 0.0,
            window_s: f64::INFINITY,
            due: None,
        },
    ]
}

/// The load point is judged at its goal from this long after the move ends (s): the
/// reproductions' arms settle within 1 s of the septic law's end.
pub const SETTLE_S: f64 = 2.0;
