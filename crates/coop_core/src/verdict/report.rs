//! The verdict in words: one `valid_but_wrong` warning per estimate that some robot vouched for
//! while it was wrong (outside the detection windows), one `goal_missed` per goal not reached.

use super::{CheckVerdict, GoalVerdict, Measure, Verdict};
use crate::warning::{Warning, robots_phrase};

/// An error in its unit: percent for a relative one.
fn amount(measure: Measure, unit: &str, x: f64) -> String {
    match measure {
        Measure::Relative => format!("{:.3} %", 100.0 * x),
        Measure::Distance if unit.is_empty() || unit == "1" => format!("{x:.4}"),
        Measure::Distance => format!("{x:.4} {unit}"),
    }
}

fn check_warning(c: &CheckVerdict, n: usize) -> Option<Warning> {
    let bad: Vec<_> = c.robots.iter().filter(|r| r.wrong_samples > 0).collect();
    if bad.is_empty() {
        return None;
    }
    let ids: Vec<u32> = bad.iter().map(|r| r.robot).collect();
    let worst = bad.iter().map(|r| r.worst_error).fold(0.0, f64::max);
    let first = bad
        .iter()
        .filter_map(|r| r.first_wrong_s)
        .fold(f64::INFINITY, f64::min);
    let (wrong, valid) = bad.iter().fold((0u64, 0u64), |(w, v), r| {
        (w + r.wrong_samples, v + r.valid_samples)
    });
    Some(Warning {
        code: "valid_but_wrong",
        text: format!(
            "{}: {} was reported valid while off its truth by up to {} (tolerance {}), first at \
             t = {first:.2} s, in {:.1} % of the samples it was valid",
            robots_phrase(&ids, n),
            c.name,
            amount(c.measure, c.unit, worst),
            amount(c.measure, c.unit, c.tolerance),
            100.0 * wrong as f64 / valid.max(1) as f64,
        ),
        robots: ids,
    })
}

fn goal_warning(g: &GoalVerdict) -> Option<Warning> {
    (g.reached == Some(false)).then(|| {
        let how = match &g.why {
            Some(why) => why.clone(),
            None => format!(
                "off by up to {:.4} {} over t = {:.2}…{:.2} s (tolerance {} {})",
                g.error, g.unit, g.from_s, g.to_s, g.tolerance, g.unit
            ),
        };
        Warning::new(
            "goal_missed",
            format!("the task was not reached: {} — {how}", g.what),
        )
    })
}

/// The warnings a verdict gives a team of `n`.
#[must_use]
pub fn warnings(v: &Verdict, n: usize) -> Vec<Warning> {
    v.checks
        .iter()
        .filter_map(|c| check_warning(c, n))
        .chain(v.goals.iter().filter_map(goal_warning))
        .collect()
}
