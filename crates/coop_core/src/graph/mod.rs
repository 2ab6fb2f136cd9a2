//! The communication graph: undirected, stored as CSR adjacency with sorted neighbour lists.
//!
//! Robots are `0..n`. A graph is validated when built (no self-loops, no duplicate edges, no
//! unknown robots) and knows whether it is connected. Agents never see it: each is handed only
//! its own neighbour list.

mod spatial;

use crate::error::GraphError;
use crate::ids::{RobotId, Stream, rng_for};
use nalgebra::Vector2;
use rand::RngExt;
use std::collections::BTreeSet;

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CommGraph {
    offsets: Vec<u32>,
    neighbors: Vec<RobotId>,
}

impl CommGraph {
    /// Builds a graph from an undirected edge list. Each edge is listed once, in either order.
    pub fn from_edges(n: u32, edges: &[(RobotId, RobotId)]) -> Result<Self, GraphError> {
        if n == 0 {
            return Err(GraphError::Empty);
        }
        let mut seen = BTreeSet::new();
        let mut degree = vec![0u32; n as usize];
        for &(a, b) in edges {
            for bad in [a, b] {
                if bad >= n {
                    return Err(GraphError::UnknownRobot { a, b, bad, n });
                }
            }
            if a == b {
                return Err(GraphError::SelfLoop { a });
            }
            if !seen.insert((a.min(b), a.max(b))) {
                return Err(GraphError::DuplicateEdge { a, b });
            }
            degree[a as usize] += 1;
            degree[b as usize] += 1;
        }
        let mut offsets = Vec::with_capacity(n as usize + 1);
        offsets.push(0u32);
        for d in &degree {
            offsets.push(offsets.last().copied().unwrap_or(0) + d);
        }
        let mut fill = offsets[..n as usize].to_vec();
        let mut neighbors = vec![0; *offsets.last().unwrap_or(&0) as usize];
        // `seen` is ordered, so each neighbour list comes out sorted.
        for &(a, b) in &seen {
            neighbors[fill[a as usize] as usize] = b;
            fill[a as usize] += 1;
            neighbors[fill[b as usize] as usize] = a;
            fill[b as usize] += 1;
        }
        for i in 0..n as usize {
            neighbors[offsets[i] as usize..offsets[i + 1] as usize].sort_unstable();
        }
        Ok(Self { offsets, neighbors })
    }

    /// A cycle 0–1–…–(n−1)–0. For n = 2 this is the single edge.
    pub fn ring(n: u32) -> Result<Self, GraphError> {
        let edges: Vec<_> = match n {
            0 | 1 => vec![],
            2 => vec![(0, 1)],
            _ => (0..n).map(|i| (i, (i + 1) % n)).collect(),
        };
        Self::from_edges(n, &edges)
    }

    /// A circulant graph (ring lattice): robot i linked to i ± o (mod n) for each offset o.
    /// Offsets {1} is the ring; {2, 3} skips the nearest neighbours around a load, whose
    /// contact points are closest. Offsets that coincide mod n (o and n − o) give one edge.
    pub fn circulant(n: u32, offsets: &[u32]) -> Result<Self, GraphError> {
        let mut edges = BTreeSet::new();
        for &o in offsets {
            for i in 0..n {
                let j = (i + o) % n;
                if i != j {
                    edges.insert((i.min(j), i.max(j)));
                }
            }
        }
        let edges: Vec<_> = edges.into_iter().collect();
        Self::from_edges(n, &edges)
    }

    /// A path 0–1–…–(n−1).
    pub fn line(n: u32) -> Result<Self, GraphError> {
        let edges: Vec<_> = (1..n).map(|i| (i - 1, i)).collect();
        Self::from_edges(n, &edges)
    }

    /// Every pair connected.
    pub fn complete(n: u32) -> Result<Self, GraphError> {
        let mut edges = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                edges.push((a, b));
            }
        }
        Self::from_edges(n, &edges)
    }

    /// Robot `center` connected to every other robot (the coordinator topology).
    pub fn star(n: u32, center: RobotId) -> Result<Self, GraphError> {
        if center >= n {
            return Err(GraphError::Invalid {
                reason: format!("star centre {center} is not a robot of 0..{n}"),
            });
        }
        let edges: Vec<_> = (0..n)
            .filter(|&i| i != center)
            .map(|i| (center, i))
            .collect();
        Self::from_edges(n, &edges)
    }

    /// Each robot linked to its `k` nearest others by Euclidean distance between points (ties
    /// broken by id), symmetrised: an edge exists if either end chose the other.
    pub fn k_nearest(points: &[Vector2<f64>], k: u32) -> Result<Self, GraphError> {
        let n = points.len();
        if k == 0 || k as usize >= n.max(1) {
            return Err(GraphError::Invalid {
                reason: format!("k = {k} must be in 1..{n} for {n} robots"),
            });
        }
        let grid = spatial::Grid::new(points);
        let mut edges = BTreeSet::new();
        for i in 0..n {
            for j in grid.k_nearest(i, k as usize) {
                let (i, j) = (i as u32, j);
                edges.insert((i.min(j), i.max(j)));
            }
        }
        let edges: Vec<_> = edges.into_iter().collect();
        Self::from_edges(n as u32, &edges)
    }

    /// Robots linked when their points are within `radius_m` of each other (a disk graph).
    pub fn disk(points: &[Vector2<f64>], radius_m: f64) -> Result<Self, GraphError> {
        let n = points.len();
        let grid = spatial::Grid::new(points);
        let mut edges = Vec::new();
        for a in 0..n {
            grid.within(a, radius_m, |b| {
                if b as usize > a {
                    edges.push((a as u32, b));
                }
            });
        }
        edges.sort_unstable();
        Self::from_edges(n as u32, &edges)
    }

    /// A random geometric graph: n points uniform in the unit square (drawn from `seed`),
    /// linked within `radius`. Says nothing about where robots sit on the payload.
    pub fn random_geometric(n: u32, radius: f64, seed: u64) -> Result<Self, GraphError> {
        let mut rng = rng_for(seed, Stream::GraphBuild, 0);
        let points: Vec<_> = (0..n)
            .map(|_| Vector2::new(rng.random::<f64>(), rng.random::<f64>()))
            .collect();
        Self::disk(&points, radius)
    }

    #[must_use]
    pub fn n(&self) -> u32 {
        (self.offsets.len() - 1) as u32
    }

    /// Number of undirected edges.
    #[must_use]
    pub fn edge_count(&self) -> usize {
        self.neighbors.len() / 2
    }

    /// Sorted neighbour ids of robot `i`.
    #[must_use]
    pub fn neighbors(&self, i: RobotId) -> &[RobotId] {
        let (a, b) = (
            self.offsets[i as usize] as usize,
            self.offsets[i as usize + 1] as usize,
        );
        &self.neighbors[a..b]
    }

    /// CSR index of robot `i`'s first outgoing edge: directed edges are numbered by sender,
    /// then by neighbour slot.
    #[must_use]
    pub fn edge_base(&self, i: RobotId) -> usize {
        self.offsets[i as usize] as usize
    }

    #[must_use]
    pub fn degree(&self, i: RobotId) -> usize {
        self.neighbors(i).len()
    }

    /// The undirected edges, each once with a < b, in order.
    #[must_use]
    pub fn edges(&self) -> Vec<(RobotId, RobotId)> {
        (0..self.n())
            .flat_map(|a| {
                self.neighbors(a)
                    .iter()
                    .filter(move |&&b| b > a)
                    .map(move |&b| (a, b))
            })
            .collect()
    }

    /// Slot of `j` in `i`'s sorted neighbour list, if `j` is a neighbour.
    #[must_use]
    pub fn slot_of(&self, i: RobotId, j: RobotId) -> Option<usize> {
        self.neighbors(i).binary_search(&j).ok()
    }

    /// Breadth-first search from robot 0.
    #[must_use]
    pub fn is_connected(&self) -> bool {
        let n = self.n() as usize;
        let mut seen = vec![false; n];
        let mut stack = vec![0u32];
        seen[0] = true;
        let mut count = 1;
        while let Some(i) = stack.pop() {
            for &j in self.neighbors(i) {
                if !seen[j as usize] {
                    seen[j as usize] = true;
                    count += 1;
                    stack.push(j);
                }
            }
        }
        count == n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circulant_links_the_offsets_and_merges_opposite_ones() {
        let g = CommGraph::circulant(20, &[2, 3]).unwrap();
        assert!((0..20).all(|i| g.degree(i) == 4));
        assert_eq!(g.neighbors(0), &[2, 3, 17, 18]);
        assert!(g.is_connected());
        // 6 robots: i + 3 ≡ i − 3, so offsets {2, 3} give degree 3.
        let g = CommGraph::circulant(6, &[2, 3]).unwrap();
        assert!((0..6).all(|i| g.degree(i) == 3));
        assert_eq!(
            CommGraph::circulant(7, &[1]).unwrap(),
            CommGraph::ring(7).unwrap()
        );
    }

    #[test]
    fn ring_has_degree_two_and_is_connected() {
        let g = CommGraph::ring(6).unwrap();
        assert!((0..6).all(|i| g.degree(i) == 2));
        assert_eq!(g.neighbors(0), &[1, 5]);
        assert!(g.is_connected());
        assert_eq!(g.edge_count(), 6);
    }

    #[test]
    fn rejects_bad_edges() {
        assert_eq!(
            CommGraph::from_edges(3, &[(0, 0)]),
            Err(GraphError::SelfLoop { a: 0 })
        );
        assert_eq!(
            CommGraph::from_edges(3, &[(0, 1), (1, 0)]),
            Err(GraphError::DuplicateEdge { a: 1, b: 0 })
        );
        assert!(matches!(
            CommGraph::from_edges(3, &[(0, 7)]),
            Err(GraphError::UnknownRobot { bad: 7, .. })
        ));
    }

    #[test]
    fn disconnected_is_detected() {
        let g = CommGraph::from_edges(4, &[(0, 1), (2, 3)]).unwrap();
        assert!(!g.is_connected());
    }

    #[test]
    fn k_nearest_is_symmetric_and_covers_each_robot() {
        let pts: Vec<_> = (0..10)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 10.0;
                Vector2::new(a.cos(), a.sin())
            })
            .collect();
        let g = CommGraph::k_nearest(&pts, 2).unwrap();
        for i in 0..10 {
            assert!(g.degree(i) >= 2);
            for &j in g.neighbors(i) {
                assert!(g.neighbors(j).contains(&i));
            }
        }
        assert!(g.is_connected());
    }

    #[test]
    fn random_geometric_is_seeded() {
        let a = CommGraph::random_geometric(50, 0.3, 7).unwrap();
        let b = CommGraph::random_geometric(50, 0.3, 7).unwrap();
        let c = CommGraph::random_geometric(50, 0.3, 8).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn complete_and_line_and_star() {
        assert_eq!(CommGraph::complete(5).unwrap().edge_count(), 10);
        assert_eq!(CommGraph::line(5).unwrap().edge_count(), 4);
        let s = CommGraph::star(5, 2).unwrap();
        assert_eq!(s.degree(2), 4);
        assert!(s.is_connected());
    }
}
