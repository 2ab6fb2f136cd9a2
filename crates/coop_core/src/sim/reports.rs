//! What agents tell the user at the end of a run, grouped by message.

use crate::agent::Agent;

/// The agents' reports (`agents` in id order), each distinct message once with the robots
/// that gave it.
pub(crate) fn collect_reports<A: Agent>(agents: &[(&A, &[A::Edge])]) -> Vec<String> {
    let mut by_msg: Vec<(String, Vec<usize>)> = Vec::new();
    let mut buf = Vec::new();
    for (i, (a, edges)) in agents.iter().enumerate() {
        buf.clear();
        a.report(edges, &mut buf);
        for m in buf.drain(..) {
            match by_msg.iter_mut().find(|(k, _)| *k == m) {
                Some((_, ids)) => ids.push(i),
                None => by_msg.push((m, vec![i])),
            }
        }
    }
    by_msg
        .into_iter()
        .map(|(m, ids)| {
            let who = if ids.len() == agents.len() {
                "every robot".to_string()
            } else if ids.len() <= 8 {
                let list: Vec<String> = ids.iter().map(ToString::to_string).collect();
                format!(
                    "robot{} {}",
                    if ids.len() > 1 { "s" } else { "" },
                    list.join(", ")
                )
            } else {
                format!(
                    "{} of {} robots (first: {})",
                    ids.len(),
                    agents.len(),
                    ids[0]
                )
            };
            format!("{who}: {m}")
        })
        .collect()
}
