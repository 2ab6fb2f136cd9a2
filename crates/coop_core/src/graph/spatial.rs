//! A uniform grid over planar points, so that k-nearest and disk graphs cost O(n) per query
//! ring instead of O(n²) overall: big teams build their graphs in milliseconds.
//!
//! Results are exactly those of the brute-force definitions (ties broken by id); a test
//! compares both on random points.

use nalgebra::Vector2;

pub struct Grid<'a> {
    points: &'a [Vector2<f64>],
    origin: Vector2<f64>,
    cell_m: f64,
    nx: usize,
    ny: usize,
    /// Point ids sorted by cell; `starts[c]..starts[c + 1]` are the points of cell c.
    ids: Vec<u32>,
    starts: Vec<u32>,
}

impl<'a> Grid<'a> {
    /// About two points per cell over the bounding box.
    #[must_use]
    pub fn new(points: &'a [Vector2<f64>]) -> Self {
        let n = points.len().max(1);
        let (mut lo, mut hi) = (
            Vector2::repeat(f64::INFINITY),
            Vector2::repeat(f64::NEG_INFINITY),
        );
        for p in points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        if points.is_empty() {
            lo = Vector2::zeros();
            hi = Vector2::zeros();
        }
        let ext = hi - lo;
        let area = (ext.x.max(1e-12)) * (ext.y.max(1e-12));
        let mut cell_m = (2.0 * area / n as f64).sqrt();
        // Points on a line or a circle: keep the cell count near n either way.
        cell_m = cell_m.max(ext.x.max(ext.y) / n as f64).max(1e-9);
        let nx = ((ext.x / cell_m).floor() as usize + 1).min(1 << 20);
        let ny = ((ext.y / cell_m).floor() as usize + 1).min(1 << 20);
        let mut grid = Self {
            points,
            origin: lo,
            cell_m,
            nx,
            ny,
            ids: Vec::new(),
            starts: Vec::new(),
        };
        let cells: Vec<usize> = points
            .iter()
            .map(|p| grid.cell_index(grid.cell_of(p)))
            .collect();
        let mut counts = vec![0u32; nx * ny + 1];
        for &c in &cells {
            counts[c + 1] += 1;
        }
        for c in 0..nx * ny {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        let mut ids = vec![0u32; points.len()];
        for (i, &c) in cells.iter().enumerate() {
            ids[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        grid.ids = ids;
        grid.starts = counts;
        grid
    }

    fn cell_of(&self, p: &Vector2<f64>) -> (usize, usize) {
        let q = (p - self.origin) / self.cell_m;
        (
            (q.x.max(0.0) as usize).min(self.nx - 1),
            (q.y.max(0.0) as usize).min(self.ny - 1),
        )
    }

    fn cell_index(&self, (cx, cy): (usize, usize)) -> usize {
        cy * self.nx + cx
    }

    /// Calls `f(j)` for every point in the cells at Chebyshev distance exactly `r` from cell `c`.
    fn for_ring(&self, (cx, cy): (usize, usize), r: usize, mut f: impl FnMut(u32)) {
        let (cx, cy, r) = (cx as isize, cy as isize, r as isize);
        for y in cy - r..=cy + r {
            if y < 0 || y >= self.ny as isize {
                continue;
            }
            let on_edge = y == cy - r || y == cy + r;
            let step = if on_edge || r == 0 {
                1
            } else {
                (2 * r) as usize
            };
            let mut x = cx - r;
            while x <= cx + r {
                if x >= 0 && x < self.nx as isize {
                    let c = self.cell_index((x as usize, y as usize));
                    for &j in &self.ids[self.starts[c] as usize..self.starts[c + 1] as usize] {
                        f(j);
                    }
                }
                x += step as isize;
            }
        }
    }

    /// The `k` points nearest to point `i` (other than `i`), by (distance, id).
    #[must_use]
    pub fn k_nearest(&self, i: usize, k: usize) -> Vec<u32> {
        let p = self.points[i];
        let c = self.cell_of(&p);
        let max_r = self.nx.max(self.ny);
        let mut best: Vec<(f64, u32)> = Vec::with_capacity(4 * k + 8);
        for r in 0..=max_r {
            self.for_ring(c, r, |j| {
                if j as usize != i {
                    best.push(((self.points[j as usize] - p).norm_squared(), j));
                }
            });
            if best.len() >= k {
                best.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                best.truncate(k);
                // Every point not yet visited is at least r · cell away.
                let reach = r as f64 * self.cell_m;
                if best[k - 1].0 < reach * reach {
                    break;
                }
            }
        }
        best.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        best.truncate(k);
        best.into_iter().map(|(_, j)| j).collect()
    }

    /// Points within `radius_m` of point `i` (other than `i`), any order.
    pub fn within(&self, i: usize, radius_m: f64, mut f: impl FnMut(u32)) {
        let p = self.points[i];
        let c = self.cell_of(&p);
        let rings = ((radius_m / self.cell_m).ceil() as usize + 1).min(self.nx.max(self.ny));
        let r2 = radius_m * radius_m;
        for r in 0..=rings {
            self.for_ring(c, r, |j| {
                if j as usize != i && (self.points[j as usize] - p).norm_squared() <= r2 {
                    f(j);
                }
            });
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

    fn brute_knn(pts: &[Vector2<f64>], i: usize, k: usize) -> Vec<u32> {
        let mut o: Vec<usize> = (0..pts.len()).filter(|&j| j != i).collect();
        o.sort_by(|&a, &b| {
            (pts[a] - pts[i])
                .norm_squared()
                .total_cmp(&(pts[b] - pts[i]).norm_squared())
                .then(a.cmp(&b))
        });
        o.into_iter().take(k).map(|j| j as u32).collect()
    }

    #[test]
    fn knn_matches_brute_force() {
        for (n, seed) in [(50, 1), (400, 2), (1000, 3)] {
            let mut pts = random_points(n, seed);
            // Include a circle and exact ties.
            pts.extend((0..40).map(|j| {
                let a = std::f64::consts::TAU * j as f64 / 40.0;
                Vector2::new(5.0 + a.cos(), a.sin())
            }));
            let g = Grid::new(&pts);
            for i in (0..pts.len()).step_by(7) {
                for k in [1, 3, 8] {
                    assert_eq!(
                        g.k_nearest(i, k),
                        brute_knn(&pts, i, k),
                        "n {n} i {i} k {k}"
                    );
                }
            }
        }
    }

    #[test]
    fn within_matches_brute_force() {
        let pts = random_points(500, 9);
        let g = Grid::new(&pts);
        for i in (0..500).step_by(11) {
            let mut got = Vec::new();
            g.within(i, 0.2, |j| got.push(j));
            got.sort_unstable();
            let want: Vec<u32> = (0..500u32)
                .filter(|&j| j as usize != i && (pts[j as usize] - pts[i]).norm_squared() <= 0.04)
                .collect();
            assert_eq!(got, want);
        }
    }
}
