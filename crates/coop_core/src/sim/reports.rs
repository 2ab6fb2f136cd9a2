//! What agents tell the user at the end of a run, grouped by message into [`Warning`]s that
//! name their robots, and what the scenario itself warns about.

use crate::agent::Agent;
use crate::warning::Warning;

/// The agents' reports (`agents` in id order), each distinct message once with the robots
/// that gave it.
pub(crate) fn collect_reports<A: Agent>(agents: &[(&A, &[A::Edge])]) -> Vec<Warning> {
    let mut by_msg: Vec<(crate::warning::Report, Vec<u32>)> = Vec::new();
    let mut buf = Vec::new();
    for (i, (a, edges)) in agents.iter().enumerate() {
        buf.clear();
        a.report(edges, &mut buf);
        for m in buf.drain(..) {
            match by_msg.iter_mut().find(|(k, _)| *k == m) {
                Some((_, ids)) => ids.push(i as u32),
                None => by_msg.push((m, vec![i as u32])),
            }
        }
    }
    by_msg
        .into_iter()
        .map(|(m, ids)| {
            let who = crate::warning::robots_phrase(&ids, agents.len());
            Warning {
                code: m.code,
                text: format!("{who}: {}", m.text),
                robots: ids,
            }
        })
        .collect()
}

/// Relative tolerance of "a whole number of steps": 0.3 / 0.1 is 2.9999999999999996 in
/// floating point, and must not warn.
const WHOLE_STEPS_TOL: f64 = 1e-9;

/// `x` with at most 9 decimals, trailing zeros dropped (0.11000000000000001 → 0.11).
fn short(x: f64) -> String {
    let s = format!("{x:.9}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// What the scenario itself tells about any run, before it runs: input that is legal but does
/// not do what it seems to.
pub(crate) fn scenario_warnings(plan: &crate::scenario::Plan) -> Vec<Warning> {
    let s = &plan.spec;
    let mut w = Vec::new();
    let exact = s.duration_s / s.dt_s;
    let simulated = plan.steps as f64 * s.dt_s;
    if (simulated - s.duration_s).abs() > WHOLE_STEPS_TOL * s.duration_s {
        w.push(Warning::new(
            "duration_not_whole",
            format!(
                "duration_s = {} is {} steps of dt_s = {}, not a whole number: {} steps were run, \
             simulating {} s",
                s.duration_s,
                short(exact),
                s.dt_s,
                plan.steps,
                short(simulated)
            ),
        ));
    }
    if s.rounds_per_step == 0 && s.algorithm.algorithm().communicates() {
        w.push(Warning::new(
"no_rounds", format!(
            "rounds_per_step = 0: no communication round is played, so no message is ever sent or \
             delivered, and `{}` works from each robot's own measurements only (give \
             rounds_per_step ≥ 1)",
            s.algorithm.kind()
        )));
    }
    w
}

#[cfg(test)]
mod tests {
    use super::short;

    #[test]
    fn short_numbers_drop_float_noise_and_trailing_zeros() {
        assert_eq!(short(11.0 * 0.01), "0.11");
        assert_eq!(short(10.5), "10.5");
        assert_eq!(short(3.0), "3");
        assert_eq!(short(0.0), "0");
    }
}
