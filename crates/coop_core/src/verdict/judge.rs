//! The verdict computed from a recording: each check over every robot and recorded sample, each
//! goal over its window. Works on borrowed arrays, so that the run's own recording and a saved
//! result's arrays (through the binding) are judged by the same code.

use super::{
    Check, CheckVerdict, EstimateVerdict, Goal, GoalMeasure, GoalVerdict, Judging, LoadPoint,
    Measure, Verdict,
};
use crate::record::TruthColumn;

/// One truth column's values, shaped by its [`TruthColumn`].
#[derive(Debug, Clone, Copy)]
pub struct TruthView<'a> {
    pub column: TruthColumn,
    pub data: &'a [f64],
}

/// What the verdict reads of a run: times, liveness, the probes, the truth and the payload's
/// columns, each row-major as the recorder wrote them (`None` / absent: not recorded).
#[derive(Debug, Clone, Default)]
pub struct Recorded<'a> {
    pub n: usize,
    /// (T,)
    pub t_s: &'a [f64],
    /// (T, n) of 0/1.
    pub alive: &'a [u8],
    /// (name, width, (T, n, width) data).
    pub estimates: Vec<(&'a str, usize, &'a [f64])>,
    pub truth: Vec<TruthView<'a>>,
    /// (T, 3), (T, 2), (T, 3).
    pub payload_pose: Option<&'a [f64]>,
    pub payload_com: Option<&'a [f64]>,
    pub payload_twist: Option<&'a [f64]>,
}

impl<'a> Recorded<'a> {
    fn estimate(&self, name: &str) -> Option<(usize, &'a [f64])> {
        self.estimates
            .iter()
            .find(|(n, _, _)| *n == name)
            .map(|&(_, w, d)| (w, d))
    }

    fn truth(&self, name: &str) -> Option<TruthView<'a>> {
        self.truth.iter().find(|t| t.column.name == name).copied()
    }

    fn samples(&self) -> usize {
        self.t_s.len()
    }

    fn alive(&self, k: usize, i: usize) -> bool {
        self.alive.get(k * self.n + i).is_none_or(|&a| a != 0)
    }
}

impl TruthView<'_> {
    /// The truth of robot `i` at sample `k` (width values).
    fn at(&self, k: usize, i: usize, n: usize) -> Option<&[f64]> {
        let c = &self.column;
        let row = c.len(n);
        let k = if c.constant { 0 } else { k };
        let at = k * row + if c.per_robot { i * c.width } else { 0 };
        self.data.get(at..at + c.width)
    }
}

/// The verdict of `judging` on a recording, with the detection windows after `fault_times_s`.
#[must_use]
pub fn judge(judging: &Judging, fault_times_s: &[f64], rec: &Recorded<'_>) -> Verdict {
    let t = rec.t_s;
    // Which samples lie within the detection delay after a fault.
    let in_window: Vec<bool> = t
        .iter()
        .map(|&tk| {
            fault_times_s
                .iter()
                .any(|&tf| tk >= tf && tk <= tf + judging.detection_s)
        })
        .collect();
    let mut verdict = Verdict {
        detection_s: judging.detection_s,
        ..Verdict::default()
    };
    let mut missing = Vec::new();
    for check in &judging.checks {
        match judge_check(check, rec, &in_window) {
            Some(v) => verdict.checks.push(v),
            None => missing.push(check.name),
        }
    }
    if !missing.is_empty() {
        verdict.estimates_not_judged = Some(format!(
            "{} not judged: the channels `estimates` and `truth` must both be recorded",
            missing.join(", ")
        ));
    }
    verdict.goals = judging.goals.iter().map(|g| judge_goal(g, rec)).collect();
    verdict
}

fn error_of(measure: Measure, est: &[f64], truth: &[f64]) -> f64 {
    match measure {
        Measure::Relative => (est[0] / truth[0] - 1.0).abs(),
        Measure::Distance => est
            .iter()
            .zip(truth)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt(),
    }
}

fn judge_check(check: &Check, rec: &Recorded<'_>, in_window: &[bool]) -> Option<CheckVerdict> {
    let (width, est) = rec.estimate(check.name)?;
    let truth = rec.truth(check.truth)?;
    let valid = match check.valid_bit {
        Some(_) => Some(rec.estimate("valid")?.1),
        None => None,
    };
    let (n, t) = (rec.n, rec.t_s);
    let samples = rec.samples();
    let robots = (0..n)
        .map(|i| {
            let mut v = EstimateVerdict {
                robot: i as u32,
                first_valid_s: None,
                valid_samples: 0,
                wrong_samples: 0,
                in_detection_samples: 0,
                first_wrong_s: None,
                longest_in_detection_s: 0.0,
                worst_error: f64::NAN,
                last_valid_error: f64::NAN,
            };
            // The current streak of wrong samples inside a detection window (first sample).
            let mut streak: Option<usize> = None;
            for k in 0..samples {
                let row = &est[(k * n + i) * width..(k * n + i + 1) * width];
                let vouched = rec.alive(k, i)
                    && match (check.valid_bit, valid) {
                        (Some(bit), Some(vs)) => {
                            let b = vs[k * n + i];
                            b.is_finite() && b >= 0.0 && (b as u64) & u64::from(bit) != 0
                        }
                        _ => row.iter().all(|x| x.is_finite()),
                    };
                let mut wrong_in_window = false;
                if vouched {
                    let err = truth
                        .at(k, i, n)
                        .map_or(f64::NAN, |tr| error_of(check.measure, row, tr));
                    v.valid_samples += 1;
                    v.first_valid_s.get_or_insert(t[k]);
                    v.last_valid_error = err;
                    // NaN is wrong: it is no number within the tolerance.
                    let wrong = err.is_nan() || err > check.tolerance;
                    if wrong && in_window[k] {
                        v.in_detection_samples += 1;
                        wrong_in_window = true;
                    } else {
                        if wrong {
                            v.wrong_samples += 1;
                            v.first_wrong_s.get_or_insert(t[k]);
                        }
                        // NaN (an estimate vouched for that is not a number) is the worst.
                        let e = if err.is_nan() { f64::INFINITY } else { err };
                        if v.worst_error.is_nan() || e > v.worst_error {
                            v.worst_error = e;
                        }
                    }
                }
                match (wrong_in_window, streak) {
                    (true, None) => streak = Some(k),
                    (false, Some(k0)) => {
                        v.longest_in_detection_s = v.longest_in_detection_s.max(t[k] - t[k0]);
                        streak = None;
                    }
                    _ => {}
                }
            }
            if let Some(k0) = streak {
                let end = t.last().copied().unwrap_or(0.0);
                v.longest_in_detection_s = v.longest_in_detection_s.max(end - t[k0]);
            }
            v
        })
        .collect();
    Some(CheckVerdict {
        name: check.name,
        truth: check.truth,
        measure: check.measure,
        tolerance: check.tolerance,
        unit: check.unit,
        robots,
    })
}

fn point_at(rec: &Recorded<'_>, point: LoadPoint, k: usize) -> Option<[f64; 2]> {
    match point {
        LoadPoint::Com => rec.payload_com.map(|c| [c[2 * k], c[2 * k + 1]]),
        LoadPoint::Origin => rec.payload_pose.map(|p| [p[3 * k], p[3 * k + 1]]),
    }
}

/// A goal's error at sample `k`; `None` when its channel was not recorded.
fn goal_error(m: &GoalMeasure, rec: &Recorded<'_>, k: usize) -> Option<f64> {
    let twist = |j: usize| rec.payload_twist.map(|tw| tw[3 * k + j]);
    Some(match *m {
        GoalMeasure::Velocity {
            v_des_m_s,
            relative,
        } => {
            let e = (twist(0)? - v_des_m_s[0]).hypot(twist(1)? - v_des_m_s[1]);
            if relative {
                e / v_des_m_s[0].hypot(v_des_m_s[1])
            } else {
                e
            }
        }
        GoalMeasure::Spin { omega_des_rad_s } => (twist(2)? - omega_des_rad_s).abs(),
        GoalMeasure::Position { point, to_m } => {
            let p = point_at(rec, point, k)?;
            (p[0] - to_m[0]).hypot(p[1] - to_m[1])
        }
        GoalMeasure::Overshoot {
            point,
            from_m,
            to_m,
        } => {
            let p = point_at(rec, point, k)?;
            let (dx, dy) = (to_m[0] - from_m[0], to_m[1] - from_m[1]);
            let len = dx.hypot(dy);
            let (ex, ey) = (p[0] - to_m[0], p[1] - to_m[1]);
            if len > 0.0 {
                ((ex * dx + ey * dy) / len).max(0.0)
            } else {
                ex.hypot(ey)
            }
        }
    })
}

/// The time from which every live robot's probe has held `due.value` to the end (`None`: not
/// at the end; `Some(None)`: the probe was not recorded).
fn due_since(due: &super::GoalDue, rec: &Recorded<'_>) -> Option<Option<f64>> {
    let Some((width, data)) = rec.estimate(due.probe) else {
        return Some(None);
    };
    let (n, t) = (rec.n, rec.t_s);
    let holds = |k: usize| {
        (0..n).all(|i| !rec.alive(k, i) || data[(k * n + i) * width] == due.value)
            && (0..n).any(|i| rec.alive(k, i))
    };
    let mut since = None;
    for k in (0..t.len()).rev() {
        if !holds(k) {
            break;
        }
        since = Some(t[k]);
    }
    since.map(Some)
}

fn judge_goal(goal: &Goal, rec: &Recorded<'_>) -> GoalVerdict {
    let t = rec.t_s;
    let end = t.last().copied().unwrap_or(0.0);
    let mut from = goal.from_s.max(end - goal.window_s);
    let mut out = GoalVerdict {
        name: goal.name,
        what: goal.what.clone(),
        measure: goal.measure,
        tolerance: goal.tolerance,
        unit: goal.unit,
        reached: None,
        error: f64::NAN,
        from_s: from,
        to_s: end,
        why: None,
    };
    if end < goal.from_s {
        out.why = Some(format!(
            "the run ended at t = {end} s, before the task was due (from t = {} s)",
            goal.from_s
        ));
        return out;
    }
    if let Some(due) = &goal.due {
        match due_since(due, rec) {
            // Not recorded: the plan's time stands.
            Some(None) => {}
            Some(Some(since)) if since + due.after_s <= end => {
                from = from.max(since + due.after_s);
                out.from_s = from;
            }
            Some(Some(since)) => {
                out.reached = Some(false);
                out.error = f64::INFINITY;
                out.why = Some(format!(
                    "the task started at t = {since:.2} s, too late to be judged {} s into it \
                     before the run ended at {end:.2} s",
                    due.after_s
                ));
                return out;
            }
            None => {
                out.reached = Some(false);
                out.error = f64::INFINITY;
                out.why = Some(format!(
                    "the task never started (the robots' `{}` was not {} at the end of the run)",
                    due.probe, due.value
                ));
                return out;
            }
        }
    }
    let mut worst = 0.0f64;
    for k in (0..t.len()).filter(|&k| t[k] >= from) {
        let Some(e) = goal_error(&goal.measure, rec, k) else {
            out.why = Some("the channel `payload` was not recorded".into());
            return out;
        };
        // A NaN state never meets a goal.
        worst = if e.is_nan() {
            f64::INFINITY
        } else {
            worst.max(e)
        };
    }
    out.error = worst;
    out.reached = Some(worst <= goal.tolerance);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::verdict::Check;

    fn check() -> Check {
        Check {
            name: "m",
            truth: "m",
            measure: Measure::Relative,
            tolerance: 0.05,
            unit: "1",
            valid_bit: Some(16),
        }
    }

    /// Two robots, four samples: robot 0 vouches from sample 1 and is wrong at sample 3 (10 %
    /// off); robot 1 never vouches. A fault at t = 2.5 with a 1 s detection delay puts sample 3
    /// in its window.
    #[test]
    fn counts_wrong_samples_inside_and_outside_the_windows() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let alive = [1u8; 8];
        let m = [f64::NAN, 9.0, 2.0, 2.0, 2.0, 9.0, 2.2, 9.0];
        let valid = [0.0, 0.0, 16.0, 0.0, 16.0, 0.0, 16.0, 0.0];
        let truth_m = [2.0];
        let rec = Recorded {
            n: 2,
            t_s: &t,
            alive: &alive,
            estimates: vec![("m", 1, &m), ("valid", 1, &valid)],
            truth: vec![TruthView {
                column: TruthColumn::team("m", 1).constant(),
                data: &truth_m,
            }],
            ..Recorded::default()
        };
        let judging = Judging {
            checks: vec![check()],
            goals: vec![],
            detection_s: 1.0,
        };
        let outside = judge(&judging, &[], &rec);
        let r0 = &outside.checks[0].robots[0];
        assert_eq!((r0.valid_samples, r0.wrong_samples), (3, 1));
        assert_eq!(r0.first_valid_s, Some(1.0));
        assert_eq!(r0.first_wrong_s, Some(3.0));
        assert!((r0.worst_error - 0.1).abs() < 1e-12);
        assert_eq!(outside.checks[0].robots[1].valid_samples, 0);
        assert_eq!(outside.valid_but_wrong(), 1);
        let inside = judge(&judging, &[2.5], &rec);
        let r0 = &inside.checks[0].robots[0];
        assert_eq!((r0.wrong_samples, r0.in_detection_samples), (0, 1));
        assert_eq!(inside.valid_but_wrong(), 0);
        // A crashed robot is not judged; a NaN vouched for is wrong.
        let nan_m = [2.0, f64::NAN, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0];
        let rec = Recorded {
            estimates: vec![("m", 1, &nan_m), ("valid", 1, &[16.0; 8])],
            ..rec
        };
        let v = judge(&judging, &[], &rec);
        assert_eq!(v.checks[0].robots[1].wrong_samples, 1);
        assert!(v.checks[0].robots[1].worst_error.is_infinite());
    }

    #[test]
    fn goals_are_judged_over_their_window_and_not_before_they_are_due() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let twist = [0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.19, 0.0, 0.0, 0.2, 0.0, 0.0];
        let com = [0.0, 0.0, 1.0, 0.0, 3.1, 0.0, 3.0, 0.0];
        let rec = Recorded {
            n: 0,
            t_s: &t,
            payload_twist: Some(&twist),
            payload_com: Some(&com),
            ..Recorded::default()
        };
        let goal = |measure, tolerance, from_s, window_s| Goal {
            name: "g",
            what: String::new(),
            measure,
            tolerance,
            unit: "m/s",
            from_s,
            window_s,
            due: None,
        };
        let v = GoalMeasure::Velocity {
            v_des_m_s: [0.2, 0.0],
            relative: true,
        };
        let judged = |g: Goal| {
            judge(
                &Judging {
                    goals: vec![g],
                    ..Judging::default()
                },
                &[],
                &rec,
            )
            .goals
            .remove(0)
        };
        // The last 1.5 s: samples 2 and 3, 5 % and 0 % off.
        let g = judged(goal(v, 0.06, 0.0, 1.5));
        assert_eq!(g.reached, Some(true));
        assert!((g.error - 0.05).abs() < 1e-12);
        assert_eq!(judged(goal(v, 0.04, 0.0, 1.5)).reached, Some(false));
        assert_eq!(judged(goal(v, 0.04, 5.0, 1.5)).reached, None);
        let over = GoalMeasure::Overshoot {
            point: LoadPoint::Com,
            from_m: [0.0, 0.0],
            to_m: [3.0, 0.0],
        };
        let g = judged(goal(over, 0.05, 0.0, f64::INFINITY));
        assert_eq!(g.reached, Some(false));
        assert!((g.error - 0.1).abs() < 1e-12);
    }
}
