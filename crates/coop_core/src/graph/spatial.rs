//! Nearest-neighbour queries over planar points, on a kiddo k-d tree: k-nearest and disk graphs
//! of a million robots build in about a second, whatever the layout (a uniform grid degrades
//! when points sit on a circle).
//!
//! Results are exactly those of the brute-force definitions: distances are recomputed here as
//! `(p_j − p_i).norm_squared()` and ties are broken by id (lower first). kiddo only promises
//! that no point it left out is nearer than the farthest one it returned; it may cut a tie at
//! its result limit anywhere, so a k-nearest query whose k-th distance reaches that limit is
//! repeated with a larger count. The tests compare against brute force on random points and on
//! lattices and circles full of exact ties.

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::Vector2;
use std::num::NonZero;

/// Relative slack between kiddo's squared distances and ours. Today both compute
/// `dx² + dy²` the same way (bit-identical); the slack keeps the completeness checks sound
/// if that ever changes by a rounding step.
const REL_SLACK: f64 = 1e-12;

/// Extra neighbours asked for beyond k + 1 (self), so that a tie at the k-th distance is
/// usually seen whole in the first query (a square lattice has 4 robots at each of the
/// first two distances).
const EXTRA: usize = 2;

pub struct Index<'a> {
    points: &'a [Vector2<f64>],
    tree: ImmutableKdTree<f64, 2>,
}

impl<'a> Index<'a> {
    /// Builds the tree. Callers check that `points` is non-empty, finite and fits u32 ids.
    #[must_use]
    pub fn new(points: &'a [Vector2<f64>]) -> Self {
        let coords: Vec<[f64; 2]> = points.iter().map(|p| [p.x, p.y]).collect();
        let tree = ImmutableKdTree::new_from_slice(&coords)
            .expect("ids fit u32: the caller checks the point count");
        Self { points, tree }
    }

    /// All point ids, in the tree's leaf order: consecutive queries then touch nearby
    /// leaves, which on random points runs 1.5–2× faster than id order.
    #[must_use]
    pub fn query_order(&self) -> Vec<u32> {
        self.tree.iter().map(|(id, _)| id).collect()
    }

    fn dist2(&self, i: usize, j: u32) -> f64 {
        (self.points[j as usize] - self.points[i]).norm_squared()
    }

    /// Appends to `out` the `k` points nearest to point `i` (other than `i`), by
    /// (distance, id). `k` must be below the point count.
    pub fn k_nearest(&self, i: usize, k: usize, out: &mut Vec<u32>) {
        let n = self.points.len();
        debug_assert!(k < n);
        let q = [self.points[i].x, self.points[i].y];
        let mut want = (k + 1 + EXTRA).min(n);
        let mut best: Vec<(f64, u32)> = Vec::with_capacity(want);
        loop {
            let found = self
                .tree
                .query(&q)
                .nearest_n::<SquaredEuclidean<f64>>(NonZero::new(want).expect("want ≥ 1"))
                .unsorted()
                .execute();
            // Every point not returned is at least this far (in kiddo's distances).
            let reach = found.iter().map(|r| r.distance).fold(0.0, f64::max);
            best.clear();
            best.extend(
                found
                    .iter()
                    .filter(|r| r.item as usize != i)
                    .map(|r| (self.dist2(i, r.item), r.item)),
            );
            best.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let kth = best[k - 1].0;
            // Complete if kiddo returned everything, or if every point it left out is
            // strictly farther than the k-th: then no tie at the k-th was cut.
            if found.len() < want || want == n || kth < reach * (1.0 - 2.0 * REL_SLACK) {
                break;
            }
            want = (want * 2).min(n);
        }
        out.extend(best[..k].iter().map(|&(_, j)| j));
    }

    /// Calls `f(j)` for every point `j ≠ i` with `|p_j − p_i|² ≤ radius_m²`, in no particular
    /// order. `radius_m` must be ≥ 0 (it may be infinite).
    pub fn within(&self, i: usize, radius_m: f64, mut f: impl FnMut(u32)) {
        let r2 = radius_m * radius_m;
        // Ask a little wider than needed and filter with our own distances.
        let ask = r2 * (1.0 + 2.0 * REL_SLACK) + f64::MIN_POSITIVE;
        let q = [self.points[i].x, self.points[i].y];
        let found = self
            .tree
            .query(&q)
            .within::<SquaredEuclidean<f64>>(ask)
            .unsorted()
            .execute();
        for r in found {
            if r.item as usize != i && self.dist2(i, r.item) <= r2 {
                f(r.item);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ids::{Stream, rng_for};
    use rand::RngExt;

    fn random_points(n: usize, seed: u64) -> Vec<Vector2<f64>> {
        let mut rng = rng_for(seed, Stream::GraphBuild, 0);
        (0..n)
            .map(|_| Vector2::new(rng.random::<f64>() * 3.0, rng.random::<f64>()))
            .collect()
    }

    /// A regular polygon: every robot has its neighbours in exactly tied pairs (up to the
    /// rounding of cos and sin, which the brute force sees too).
    fn circle(n: usize, center: Vector2<f64>, radius_m: f64) -> Vec<Vector2<f64>> {
        (0..n)
            .map(|j| {
                let a = std::f64::consts::TAU * j as f64 / n as f64;
                center + radius_m * Vector2::new(a.cos(), a.sin())
            })
            .collect()
    }

    /// A w × h lattice of spacing `step_m`: exact ties in fours and eights at every distance.
    fn lattice(w: usize, h: usize, step_m: f64) -> Vec<Vector2<f64>> {
        (0..w * h)
            .map(|j| Vector2::new((j % w) as f64 * step_m, (j / w) as f64 * step_m))
            .collect()
    }

    /// All other points of `pts`, nearest first, ties by id: the definition.
    fn brute_order(pts: &[Vector2<f64>], i: usize) -> Vec<u32> {
        let mut o: Vec<usize> = (0..pts.len()).filter(|&j| j != i).collect();
        o.sort_by(|&a, &b| {
            (pts[a] - pts[i])
                .norm_squared()
                .total_cmp(&(pts[b] - pts[i]).norm_squared())
                .then(a.cmp(&b))
        });
        o.into_iter().map(|j| j as u32).collect()
    }

    fn knn(index: &Index, i: usize, k: usize) -> Vec<u32> {
        let mut out = Vec::new();
        index.k_nearest(i, k, &mut out);
        out
    }

    fn brute_within(pts: &[Vector2<f64>], i: usize, radius_m: f64) -> Vec<u32> {
        (0..pts.len() as u32)
            .filter(|&j| {
                j as usize != i && (pts[j as usize] - pts[i]).norm_squared() <= radius_m * radius_m
            })
            .collect()
    }

    fn within(index: &Index, i: usize, radius_m: f64) -> Vec<u32> {
        let mut got = Vec::new();
        index.within(i, radius_m, |j| got.push(j));
        got.sort_unstable();
        got
    }

    #[test]
    fn knn_matches_brute_force() {
        for (n, seed) in [(50, 1), (400, 2), (1000, 3)] {
            let mut pts = random_points(n, seed);
            // Include a circle and exact ties.
            pts.extend(circle(40, Vector2::new(5.0, 0.0), 1.0));
            let index = Index::new(&pts);
            for i in (0..pts.len()).step_by(7) {
                let order = brute_order(&pts, i);
                for k in [1, 3, 8] {
                    assert_eq!(knn(&index, i, k), order[..k], "n {n} i {i} k {k}");
                }
            }
        }
    }

    #[test]
    fn knn_matches_brute_force_on_exact_ties() {
        // Lattices (integer and binary-fraction spacings keep every distance exact), circles,
        // and coincident points, where the k-th distance is shared by many robots.
        let mut sets = vec![
            lattice(30, 30, 1.0),
            lattice(17, 40, 0.25),
            lattice(1, 200, 1.0),
            circle(64, Vector2::zeros(), 1.0),
            circle(1000, Vector2::new(2.0, -1.0), 3.0),
        ];
        let mut mixed = lattice(12, 12, 0.5);
        mixed.extend(circle(48, Vector2::new(2.75, 2.75), 1.0));
        mixed.extend(lattice(6, 6, 0.5)); // every point of this copy coincides with one above
        mixed.extend(std::iter::repeat_n(Vector2::new(1.0, 1.0), 40));
        sets.push(mixed);
        for (s, pts) in sets.iter().enumerate() {
            let index = Index::new(pts);
            for i in (0..pts.len()).step_by(1 + pts.len() / 250) {
                let order = brute_order(pts, i);
                for k in [1, 2, 3, 4, 5, 8, 9, 12, 13, 20, 41] {
                    assert_eq!(knn(&index, i, k), order[..k], "set {s} i {i} k {k}");
                }
            }
        }
    }

    #[test]
    fn knn_with_k_near_n_and_everything_tied() {
        let pts = vec![Vector2::new(0.5, 0.5); 30];
        let index = Index::new(&pts);
        for i in 0..30 {
            let order = brute_order(&pts, i);
            for k in [1, 7, 29] {
                assert_eq!(knn(&index, i, k), order[..k]);
            }
        }
    }

    #[test]
    fn within_matches_brute_force() {
        let pts = random_points(500, 9);
        let index = Index::new(&pts);
        for i in (0..500).step_by(11) {
            assert_eq!(within(&index, i, 0.2), brute_within(&pts, i, 0.2));
        }
    }

    #[test]
    fn within_keeps_points_exactly_on_the_radius() {
        let mut pts = lattice(20, 20, 0.5);
        pts.push(Vector2::new(1.0, 1.0)); // coincides with a lattice point
        let index = Index::new(&pts);
        for i in 0..pts.len() {
            for r in [0.0, 0.5, 1.0, 1.25, 1.5, f64::INFINITY] {
                assert_eq!(
                    within(&index, i, r),
                    brute_within(&pts, i, r),
                    "i {i} r {r}"
                );
            }
        }
    }
}
