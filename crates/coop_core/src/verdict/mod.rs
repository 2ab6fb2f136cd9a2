//! A verdict from the truth, for the user (never for the agents): every estimate a robot
//! reports as valid is compared with the plant's value of it at every recorded sample, and the
//! task with its goal.
//!
//! An algorithm declares through its seam ([`crate::algorithms::Algorithm::judging`]) what is
//! judged: each estimate's probe, its truth column, how its error is measured, its default
//! tolerance and the `valid` bit that says when the robot vouches for it ([`Check`]); the task's
//! goals ([`Goal`]); and how long its robots take to notice a fault (the detection delay).
//! Tolerances are settable per run (the scenario's `verdict.tolerances`, or
//! `coop.Result.verdict(tolerances=…)` after the run). The agents never see any of it: the
//! verdict is computed from the recording, after the run ([`judge`]).
//!
//! A robot's estimate is *wrong while valid* at a sample where its valid bit is set and its error
//! exceeds the tolerance (a NaN estimate with the bit set is wrong). Samples within the
//! detection delay after a scheduled fault (a crash, a link going down or coming back) are
//! counted apart (`in_detection`): no decentralized robot can know of a fault before it has had
//! the time to notice it. The rest are reported as `valid_but_wrong` warnings; a goal not met as
//! `goal_missed`.

mod judge;
mod report;

pub use judge::{Recorded, TruthView, judge};
pub use report::warnings;

use crate::check::{Checked, positive};
use crate::net::ChannelModel;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// How an estimate's error against its truth is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Measure {
    /// |x̂ / x − 1| of a scalar (m, J, Σ‖z_i‖²).
    Relative,
    /// ‖x̂ − x‖ of a vector or |x̂ − x| of a scalar, in the estimate's unit (z_C in m, n).
    Distance,
}

/// One estimate the verdict judges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Check {
    /// The probe (`res.estimates[name]`) and the tolerance's key.
    pub name: &'static str,
    /// The truth column it is compared with (`res.truth[truth]`).
    pub truth: &'static str,
    pub measure: Measure,
    pub tolerance: f64,
    /// The unit of the error (`"1"` for a relative one).
    pub unit: &'static str,
    /// The bit of the robot's `valid` probe that says it vouches for the estimate; `None`: it
    /// does wherever the estimate is finite.
    pub valid_bit: Option<u32>,
}

/// Where on the load a position goal is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadPoint {
    /// The centre of mass (`payload.com`).
    Com,
    /// The body frame's origin, the geometric centre (`payload.pose`).
    Origin,
}

/// What a goal measures at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum GoalMeasure {
    /// ‖v_C − v_des‖ (m/s), or relative to ‖v_des‖.
    Velocity { v_des_m_s: [f64; 2], relative: bool },
    /// |ω − ω_des| (rad/s).
    Spin { omega_des_rad_s: f64 },
    /// ‖p − to‖ of the point's position (m).
    Position { point: LoadPoint, to_m: [f64; 2] },
    /// How far the point has passed `to` along the move from `from` (m, 0 while short of it).
    Overshoot {
        point: LoadPoint,
        from_m: [f64; 2],
        to_m: [f64; 2],
    },
}

/// One goal of the task: the largest error over the samples in
/// [max(`from_s`, t_end − `window_s`), t_end] must be within the tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// The tolerance's key is `task_<name>`.
    pub name: &'static str,
    /// What it is, in words, for the warning and the docs.
    pub what: String,
    pub measure: GoalMeasure,
    pub tolerance: f64,
    pub unit: &'static str,
    /// Before this the task is not expected to be reached; a run that ends before it is not
    /// judged.
    pub from_s: f64,
    /// The span at the end of the run over which it must hold (∞: from `from_s` on).
    pub window_s: f64,
    /// When the task starts is the robots' to say (phases that last as long as they need): the
    /// goal is due `after_s` after every live robot's probe `probe` last took the value `value`
    /// for good; a run past `from_s` in which that never happened missed it.
    pub due: Option<GoalDue>,
}

/// The robots' own account of when a task starts ([`Goal::due`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GoalDue {
    pub probe: &'static str,
    pub value: f64,
    pub after_s: f64,
}

/// What an algorithm has judged, for one scenario.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Judging {
    pub checks: Vec<Check>,
    pub goals: Vec<Goal>,
    /// How long after a fault its robots may still vouch for estimates the fault made wrong
    /// (s): the time they need to notice it (e.g. a neighbour's silence bound, plus the delay
    /// of the samples they process).
    pub detection_s: f64,
}

impl Judging {
    /// The tolerance keys this judging knows: every check's name and `task_<goal>`.
    pub fn keys(&self) -> impl Iterator<Item = String> + '_ {
        self.checks
            .iter()
            .map(|c| c.name.to_string())
            .chain(self.goals.iter().map(|g| format!("task_{}", g.name)))
    }

    /// The same with `tolerances` in place of the defaults.
    ///
    /// # Errors
    /// A key that names no estimate or goal, or a tolerance that is not a finite number > 0,
    /// naming `field.<key>`.
    pub fn with_tolerances(
        mut self,
        field: &str,
        tolerances: &BTreeMap<String, f64>,
    ) -> Result<Self, crate::ScenarioError> {
        for (key, &tol) in tolerances {
            let path = format!("{field}.{key}");
            positive(&path, tol)?;
            if let Some(c) = self.checks.iter_mut().find(|c| c.name == key) {
                c.tolerance = tol;
            } else if let Some(g) = self
                .goals
                .iter_mut()
                .find(|g| key.strip_prefix("task_") == Some(g.name))
            {
                g.tolerance = tol;
            } else {
                let known: Vec<String> = self.keys().collect();
                return Err(crate::ScenarioError::new(
                    path,
                    if known.is_empty() {
                        "this algorithm has nothing the verdict judges".to_string()
                    } else {
                        format!(
                            "names no estimate or goal of this algorithm (known: {})",
                            known.join(", ")
                        )
                    },
                ));
            }
        }
        Ok(self)
    }
}

/// The scenario's `verdict` section: the tolerances that differ from the algorithm's defaults.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct VerdictSpec {
    /// By estimate (its probe's name: `m`, `J`, `z_c`, …) or goal (`task_velocity`, …): the
    /// largest error that still counts as right, in the error's unit (relative for m, J and
    /// Σ‖z_i‖²; metres for z_C).
    pub tolerances: BTreeMap<String, f64>,
}

impl VerdictSpec {
    /// Whether it leaves every default as it is (a normalised scenario then omits it).
    #[must_use]
    pub fn is_default(&self) -> bool {
        self.tolerances.is_empty()
    }

    /// Checks the keys against what the algorithm judges.
    ///
    /// # Errors
    /// The first unknown key or bad tolerance, naming `verdict.tolerances.<key>`.
    pub fn validate(&self, judging: &Judging) -> Checked {
        judging
            .clone()
            .with_tolerances("verdict.tolerances", &self.tolerances)
            .map(|_| ())
    }
}

/// The scheduled faults' times (s), after which robots may vouch for what the fault made
/// wrong for up to the detection delay: crashes, and each link failure's start and end.
#[must_use]
pub fn fault_times_s(channel: &ChannelModel) -> Vec<f64> {
    let mut t: Vec<f64> = channel
        .crashes
        .iter()
        .map(|c| c.t_s)
        .chain(channel.link_failures.iter().flat_map(|f| [f.t0_s, f.t1_s]))
        .collect();
    t.sort_by(f64::total_cmp);
    t
}

/// One robot's estimate, judged.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EstimateVerdict {
    pub robot: u32,
    /// When the robot first vouched for it (s); `None`: never.
    pub first_valid_s: Option<f64>,
    /// Samples at which it vouched for it.
    pub valid_samples: u64,
    /// Of those, wrong outside the detection windows after faults…
    pub wrong_samples: u64,
    /// …and wrong inside them.
    pub in_detection_samples: u64,
    /// The first wrong sample outside the detection windows (s).
    pub first_wrong_s: Option<f64>,
    /// The longest run of consecutive wrong samples inside a detection window (s).
    pub longest_in_detection_s: f64,
    /// The largest error while valid (outside the detection windows; NaN: never valid).
    pub worst_error: f64,
    /// Its error at the last sample at which it was valid (NaN: never valid).
    pub last_valid_error: f64,
}

/// One estimate across the team.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckVerdict {
    pub name: &'static str,
    pub truth: &'static str,
    pub measure: Measure,
    pub tolerance: f64,
    pub unit: &'static str,
    /// One per robot, in id order.
    pub robots: Vec<EstimateVerdict>,
}

/// One goal, judged.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GoalVerdict {
    pub name: &'static str,
    pub what: String,
    pub measure: GoalMeasure,
    pub tolerance: f64,
    pub unit: &'static str,
    /// `None`: not judged (the run ended before the task was due, or the channel it needs was
    /// not recorded — `why` says which).
    pub reached: Option<bool>,
    /// The largest error over the window (NaN when not judged).
    pub error: f64,
    /// The window judged (s).
    pub from_s: f64,
    pub to_s: f64,
    pub why: Option<String>,
}

/// The whole verdict of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Verdict {
    pub checks: Vec<CheckVerdict>,
    pub goals: Vec<GoalVerdict>,
    pub detection_s: f64,
    /// Why the estimates could not be judged (the channels `estimates` or `truth` were not
    /// recorded), if they could not.
    pub estimates_not_judged: Option<String>,
}

impl Verdict {
    /// Robot-estimates that were wrong while valid outside the detection windows.
    #[must_use]
    pub fn valid_but_wrong(&self) -> usize {
        self.checks
            .iter()
            .flat_map(|c| &c.robots)
            .filter(|r| r.wrong_samples > 0)
            .count()
    }

    /// Goals judged and not reached.
    #[must_use]
    pub fn goals_missed(&self) -> usize {
        self.goals
            .iter()
            .filter(|g| g.reached == Some(false))
            .count()
    }

    /// The longest stretch of wrong-while-valid samples inside a detection window (s).
    #[must_use]
    pub fn longest_in_detection_s(&self) -> f64 {
        self.checks
            .iter()
            .flat_map(|c| &c.robots)
            .map(|r| r.longest_in_detection_s)
            .fold(0.0, f64::max)
    }
}
