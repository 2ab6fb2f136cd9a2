//! Memory orders of a team for locality: where the runtime stores each robot so that a robot's
//! neighbours — whose messages it reads every round — sit near it in memory.
//!
//! The order is reverse Cuthill–McKee (Cuthill & McKee 1969; George 1971): a breadth-first
//! sweep from a robot of least degree, neighbours taken in increasing degree (ties by id),
//! reversed. It keeps every edge within the sweep's frontier, so a ring whose neighbours are
//! n/3 ids apart (as in the franchi benchmark, or any team numbered without regard to its
//! graph) comes out with neighbours two positions apart. Results never depend on the order
//! (the runtime keeps every sum in id order); only speed does.

use super::CommGraph;
use crate::ids::RobotId;
use std::collections::VecDeque;

/// Reverse Cuthill–McKee order: `order[position]` is the robot stored there. Every component is
/// swept in turn, from its robot of least degree (lowest id among those).
#[must_use]
pub fn reverse_cuthill_mckee(graph: &CommGraph) -> Vec<RobotId> {
    let n = graph.n() as usize;
    let mut seen = vec![false; n];
    let mut order = Vec::with_capacity(n);
    // Component starts: robots by (degree, id).
    let mut starts: Vec<RobotId> = (0..n as RobotId).collect();
    starts.sort_by_key(|&i| (graph.degree(i), i));
    let mut queue = VecDeque::new();
    let mut next: Vec<RobotId> = Vec::new();
    for s in starts {
        if seen[s as usize] {
            continue;
        }
        seen[s as usize] = true;
        queue.push_back(s);
        while let Some(i) = queue.pop_front() {
            order.push(i);
            next.clear();
            next.extend(
                graph
                    .neighbors(i)
                    .iter()
                    .copied()
                    .filter(|&j| !seen[j as usize]),
            );
            next.sort_by_key(|&j| (graph.degree(j), j));
            for &j in &next {
                seen[j as usize] = true;
                queue.push_back(j);
            }
        }
    }
    order.reverse();
    order
}

/// The median over directed edges of |position(i) − position(j)|: how far, in robots, a robot's
/// neighbours are stored from it under `pos_of`.
#[must_use]
pub fn median_edge_span(graph: &CommGraph, pos_of: impl Fn(RobotId) -> usize) -> usize {
    let mut spans: Vec<usize> = (0..graph.n())
        .flat_map(|i| graph.neighbors(i).iter().map(move |&j| (i, j)))
        .map(|(i, j)| pos_of(i).abs_diff(pos_of(j)))
        .collect();
    if spans.is_empty() {
        return 0;
    }
    let mid = spans.len() / 2;
    *spans.select_nth_unstable(mid).1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn positions(order: &[RobotId]) -> Vec<usize> {
        let mut pos = vec![usize::MAX; order.len()];
        for (p, &i) in order.iter().enumerate() {
            pos[i as usize] = p;
        }
        pos
    }

    #[test]
    fn is_a_permutation_and_brings_far_ring_neighbours_together() {
        let n = 10_000u32;
        let g = CommGraph::circulant(n, &[3331]).unwrap();
        assert!(g.is_connected());
        let order = reverse_cuthill_mckee(&g);
        let pos = positions(&order);
        assert!(
            pos.iter().all(|&p| p < n as usize),
            "every robot placed once"
        );
        let identity = median_edge_span(&g, |i| i as usize);
        let rcm = median_edge_span(&g, |i| pos[i as usize]);
        assert!(identity > 3000, "{identity}");
        assert!(rcm <= 2, "{rcm}");
    }

    #[test]
    fn covers_every_component() {
        let g = CommGraph::from_edges(7, &[(0, 1), (2, 3), (3, 4)]).unwrap();
        let order = reverse_cuthill_mckee(&g);
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..7).collect::<Vec<_>>());
    }
}
