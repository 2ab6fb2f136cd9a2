//! Payload shapes, their mass properties, and static obstacles.

use crate::check::{Checked, err, finite, finite_all, positive};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

crate::tagged::tagged_enum! {
    /// The payload's outline in its body frame, centred on the geometric centre (the body-frame
    /// origin). Used for collisions and for default mass properties from a density.
    #[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
    #[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
    pub enum Shape {
        Disc {
            radius_m: f64,
        },
        /// An annulus of outer radius `radius_m` and radial thickness `width_m` (a thin hoop when
        /// `width_m` is small: I = m r²).
        Ring {
            radius_m: f64,
            width_m: f64,
        },
        Box {
            half_extents_m: [f64; 2],
        },
        /// A convex polygon, vertices counter-clockwise around the origin.
        Polygon {
            vertices_m: Vec<[f64; 2]>,
        },
    }
}

/// Area (m²) and polar second moment of area about the geometric centre (m⁴).
#[must_use]
pub fn area_and_polar_moment(shape: &Shape) -> (f64, f64) {
    use std::f64::consts::PI;
    match shape {
        Shape::Disc { radius_m: r } => (PI * r * r, PI * r.powi(4) / 2.0),
        Shape::Ring {
            radius_m: ro,
            width_m: w,
        } => {
            let ri = (ro - w).max(0.0);
            (
                PI * (ro * ro - ri * ri),
                PI * (ro.powi(4) - ri.powi(4)) / 2.0,
            )
        }
        Shape::Box {
            half_extents_m: [hx, hy],
        } => {
            let a = 4.0 * hx * hy;
            (a, a * (hx * hx + hy * hy) / 3.0)
        }
        Shape::Polygon { vertices_m: v } => {
            // Shoelace sums for area and polar moment about the origin.
            let (mut a2, mut j12) = (0.0, 0.0);
            for k in 0..v.len() {
                let [x0, y0] = v[k];
                let [x1, y1] = v[(k + 1) % v.len()];
                let c = x0 * y1 - x1 * y0;
                a2 += c;
                j12 += c * (x0 * x0 + x0 * x1 + x1 * x1 + y0 * y0 + y0 * y1 + y1 * y1);
            }
            (a2 / 2.0, j12 / 12.0)
        }
    }
}

/// Centroid of the shape's area in the body frame (zero for the symmetric shapes).
#[must_use]
pub fn centroid(shape: &Shape) -> Vector2<f64> {
    match shape {
        Shape::Polygon { vertices_m: v } => {
            let (mut a2, mut cx, mut cy) = (0.0, 0.0, 0.0);
            for k in 0..v.len() {
                let [x0, y0] = v[k];
                let [x1, y1] = v[(k + 1) % v.len()];
                let c = x0 * y1 - x1 * y0;
                a2 += c;
                cx += (x0 + x1) * c;
                cy += (y0 + y1) * c;
            }
            Vector2::new(cx / (3.0 * a2), cy / (3.0 * a2))
        }
        _ => Vector2::zeros(),
    }
}

/// How the payload's mass is given. Either `mass_kg` (with `inertia_kg_m2` about the load's own
/// centre of mass, or else the uniform-density value for the shape) or `density_kg_m2`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct MassSpec {
    pub mass_kg: Option<f64>,
    pub inertia_kg_m2: Option<f64>,
    pub density_kg_m2: Option<f64>,
}

impl MassSpec {
    /// (mass, inertia about the load's centre of mass). Assumes a validated spec. A uniform
    /// lamina's inertia about its centroid, shifted to a centre of mass elsewhere, would not be
    /// uniform any more; when only a mass is given the uniform value about the centroid is used.
    #[must_use]
    pub fn resolve(&self, shape: &Shape) -> (f64, f64) {
        let (area, j0) = area_and_polar_moment(shape);
        let c = centroid(shape);
        let j_centroid = j0 - area * c.norm_squared();
        let mass = self
            .mass_kg
            .unwrap_or_else(|| self.density_kg_m2.unwrap_or(1.0) * area);
        let inertia = self.inertia_kg_m2.unwrap_or(mass * j_centroid / area);
        (mass, inertia)
    }
}

crate::tagged::tagged_enum! {
    /// A static obstacle in the world frame.
    #[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
    #[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
    pub enum Obstacle {
        /// A wall from one point to another, `thickness_m` thick.
        Wall {
            from_m: [f64; 2],
            to_m: [f64; 2],
            thickness_m: f64,
        },
        Box {
            center_m: [f64; 2],
            half_extents_m: [f64; 2],
            angle_rad: f64,
        },
    }
}

impl Shape {
    /// The outline's own rules, its fields named under `path`: positive sizes, a ring no wider
    /// than its radius, a polygon convex, counter-clockwise and going round once.
    ///
    /// # Errors
    /// The first field that breaks one.
    pub fn validate(&self, path: &str) -> Checked {
        match self {
            Self::Disc { radius_m } => positive(&format!("{path}.radius_m"), *radius_m)?,
            Self::Ring { radius_m, width_m } => {
                positive(&format!("{path}.radius_m"), *radius_m)?;
                positive(&format!("{path}.width_m"), *width_m)?;
                if width_m > radius_m {
                    return err(format!("{path}.width_m"), "must not exceed radius_m");
                }
            }
            Self::Box { half_extents_m } => {
                positive(&format!("{path}.half_extents_m[0]"), half_extents_m[0])?;
                positive(&format!("{path}.half_extents_m[1]"), half_extents_m[1])?;
            }
            Self::Polygon { vertices_m } => {
                validate_polygon(vertices_m, &format!("{path}.vertices_m"))?
            }
        }
        Ok(())
    }
}

impl Obstacle {
    /// The obstacle's own rules, its fields named under `path`.
    ///
    /// # Errors
    /// The first field that breaks one.
    pub fn validate(&self, p: &str) -> Checked {
        match self {
            Self::Wall {
                from_m,
                to_m,
                thickness_m,
            } => {
                finite_all(&format!("{p}.from_m"), from_m)?;
                finite_all(&format!("{p}.to_m"), to_m)?;
                positive(&format!("{p}.thickness_m"), *thickness_m)?;
                if from_m == to_m {
                    return err(format!("{p}.to_m"), "a wall needs two distinct end points");
                }
            }
            Self::Box {
                center_m,
                half_extents_m,
                angle_rad,
            } => {
                finite_all(&format!("{p}.center_m"), center_m)?;
                positive(&format!("{p}.half_extents_m[0]"), half_extents_m[0])?;
                positive(&format!("{p}.half_extents_m[1]"), half_extents_m[1])?;
                finite(&format!("{p}.angle_rad"), *angle_rad)?;
            }
        }
        Ok(())
    }
}

/// A convex polygon's outline: at least 3 distinct vertices, listed counter-clockwise, every
/// turn a left turn, going round exactly once (a pentagram turns left at every vertex too, but
/// goes round twice and crosses itself: its shoelace "area" and so its mass would be wrong),
/// and a non-zero area.
fn validate_polygon(v: &[[f64; 2]], field: &str) -> Checked {
    let k = v.len();
    if k < 3 {
        return err(
            field,
            format!("a polygon needs at least 3 vertices, got {k}"),
        );
    }
    for (i, p) in v.iter().enumerate() {
        finite_all(&format!("{field}[{i}]"), p)?;
    }
    // Sizes for the tolerances: the outline's extent.
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in v {
        for c in 0..2 {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    let size = (hi[0] - lo[0]).hypot(hi[1] - lo[1]);
    for i in 0..k {
        let (a, b) = (v[i], v[(i + 1) % k]);
        if (a[0] - b[0]).hypot(a[1] - b[1]) <= 1e-12 * size.max(f64::MIN_POSITIVE) {
            return err(
                field,
                format!(
                    "vertices {i} and {} coincide ({a:?}): list each corner once",
                    (i + 1) % k
                ),
            );
        }
    }
    let area2: f64 = (0..k)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % k]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum();
    if area2.abs() <= 1e-12 * size * size {
        return err(
            field,
            "the polygon has no area (its vertices are on one line)",
        );
    }
    // The turn at each vertex, and the total: 2π for a convex outline gone round once.
    let mut total = 0.0;
    let mut right = None;
    let mut left = None;
    for i in 0..k {
        let [ax, ay] = v[i];
        let [bx, by] = v[(i + 1) % k];
        let [cx, cy] = v[(i + 2) % k];
        let (ux, uy, wx, wy) = (bx - ax, by - ay, cx - bx, cy - by);
        let cross = ux * wy - uy * wx;
        total += cross.atan2(ux * wx + uy * wy);
        if cross <= 0.0 {
            right.get_or_insert((i + 1) % k);
        } else {
            left.get_or_insert((i + 1) % k);
        }
    }
    match (left, right) {
        (None, Some(_)) => err(
            field,
            "the vertices go clockwise: list them counter-clockwise (reverse the list)",
        ),
        (Some(_), Some(j)) => err(
            field,
            format!(
                "must be convex: the outline turns right (or goes straight on) at vertex {j} \
                 (vertices counter-clockwise; a concave load is not supported)"
            ),
        ),
        _ if (total - std::f64::consts::TAU).abs() > 1e-6 => err(
            field,
            format!(
                "the outline crosses itself (it winds {:.0} times round): a convex polygon goes \
                 round once, its vertices in counter-clockwise order",
                total / std::f64::consts::TAU
            ),
        ),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygon_matches_box() {
        let b = Shape::Box {
            half_extents_m: [0.3, 0.2],
        };
        let p = Shape::Polygon {
            vertices_m: vec![[-0.3, -0.2], [0.3, -0.2], [0.3, 0.2], [-0.3, 0.2]],
        };
        let (a1, j1) = area_and_polar_moment(&b);
        let (a2, j2) = area_and_polar_moment(&p);
        assert!((a1 - a2).abs() < 1e-12 && (j1 - j2).abs() < 1e-12);
    }

    #[test]
    fn thin_ring_inertia_is_m_r_squared() {
        let s = Shape::Ring {
            radius_m: 0.5,
            width_m: 1e-4,
        };
        let (m, i) = MassSpec {
            mass_kg: Some(2.0),
            ..Default::default()
        }
        .resolve(&s);
        assert!((i - m * 0.25).abs() < 1e-3 * m * 0.25);
    }
}
