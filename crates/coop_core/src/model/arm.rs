//! Geometry and inertial parameters of one planar mobile manipulator, and its dynamic parameter
//! vector π.
//!
//! The controller never sees the plant's rapier bodies: it carries its own [`ArmModel`], which
//! may be deliberately wrong ([`ArmModel::perturbed`]) so that adaptive laws have something to
//! learn. Kinematic parameters (link lengths, base angle) are assumed known, as in both adaptive
//! papers; only the dynamic parameters are uncertain.

use nalgebra::{DVector, Vector2};
use serde::{Deserialize, Serialize};

use crate::error::ScenarioError;

/// Most revolute links an arm may have. Fixing it lets the hot functions work on stack arrays.
pub const MAX_LINKS: usize = 3;
/// Most generalized coordinates: a free base (x, y) plus [`MAX_LINKS`] joints.
pub const MAX_DOF: usize = 2 + MAX_LINKS;
/// Longest parameter vector: three per link, the base mass, one friction per coordinate.
pub const MAX_PARAMS: usize = 3 * MAX_LINKS + 1 + MAX_DOF;

/// How the arm is mounted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum BaseKind {
    /// Bolted at [`ArmModel::base_pos_in_world_m`]: q = [θ_1, …, θ_k].
    Fixed,
    /// A holonomic base that translates but never rotates: q = [x_b, y_b, θ_1, …, θ_k].
    Free,
}

/// One rigid link. Its centre of mass lies on the link axis (no lateral offset).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LinkParams {
    /// Joint j to joint j+1 (or to the tool tip for the last link).
    pub length_m: f64,
    pub mass_kg: f64,
    /// Distance from joint j to the centre of mass, along the link axis.
    pub com_m: f64,
    /// Moment of inertia about the link's own centre of mass.
    pub inertia_kg_m2: f64,
    /// Viscous friction of joint j: τ_friction = −b θ̇.
    #[serde(default)]
    pub friction_n_m_s: f64,
}

/// A planar mobile manipulator as its own controller models it (no gravity: the motion is in
/// the horizontal plane).
///
/// Joint 1 sits at the base origin. Link angles: φ_1 = ψ_b + θ_1, φ_j = φ_{j−1} + θ_j; the tool
/// frame is at the tip of the last link with orientation φ_k.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmModel {
    pub base: BaseKind,
    /// Base origin in the world; used only by a [`BaseKind::Fixed`] base (a free base reads
    /// its position from q).
    #[serde(default = "zero2")]
    pub base_pos_in_world_m: Vector2<f64>,
    /// Constant base orientation ψ_b.
    #[serde(default)]
    pub base_angle_rad: f64,
    /// Used only by a [`BaseKind::Free`] base.
    #[serde(default)]
    pub base_mass_kg: f64,
    /// Viscous friction of each base translation (same for x and y); free base only.
    #[serde(default)]
    pub base_friction_n_s_m: f64,
    /// 1..=[`MAX_LINKS`] links, from the base outwards.
    pub links: Vec<LinkParams>,
}

fn zero2() -> Vector2<f64> {
    Vector2::zeros()
}

impl ArmModel {
    /// Checks what the model functions rely on: 1..=3 links, finite numbers, positive lengths
    /// and masses, non-negative inertias and frictions, and a positive inertia about every joint
    /// (I_j + m_j c_j² > 0) so that M(q) is positive definite. Field names are relative to the
    /// arm (`links[1].mass_kg`); callers prefix their own path.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let n = self.links.len();
        if n == 0 || n > MAX_LINKS {
            return Err(ScenarioError::new(
                "links",
                format!("an arm needs 1..={MAX_LINKS} links, got {n}"),
            ));
        }
        let finite = [
            ("base_pos_in_world_m", self.base_pos_in_world_m.x),
            ("base_pos_in_world_m", self.base_pos_in_world_m.y),
            ("base_angle_rad", self.base_angle_rad),
        ];
        for (field, v) in finite {
            if !v.is_finite() {
                return Err(ScenarioError::new(field, "must be finite"));
            }
        }
        let nonneg = |field: String, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(ScenarioError::new(
                    field,
                    format!("must be finite and ≥ 0, got {v}"),
                ))
            }
        };
        nonneg("base_mass_kg".into(), self.base_mass_kg)?;
        nonneg("base_friction_n_s_m".into(), self.base_friction_n_s_m)?;
        for (j, l) in self.links.iter().enumerate() {
            let f = |name: &str| format!("links[{j}].{name}");
            for (name, v) in [("length_m", l.length_m), ("mass_kg", l.mass_kg)] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(ScenarioError::new(f(name), format!("must be > 0, got {v}")));
                }
            }
            if !l.com_m.is_finite() {
                return Err(ScenarioError::new(f("com_m"), "must be finite"));
            }
            nonneg(f("inertia_kg_m2"), l.inertia_kg_m2)?;
            nonneg(f("friction_n_m_s"), l.friction_n_m_s)?;
            if l.inertia_kg_m2 + l.mass_kg * l.com_m * l.com_m <= 0.0 {
                return Err(ScenarioError::new(
                    f("inertia_kg_m2"),
                    "the inertia about the joint (I + m c²) must be > 0",
                ));
            }
        }
        Ok(())
    }

    /// Number of arm links k.
    #[must_use]
    pub fn n_links(&self) -> usize {
        self.links.len()
    }

    /// Number of base coordinates in q: 2 for a free base, 0 for a fixed one.
    #[must_use]
    pub fn n_base(&self) -> usize {
        match self.base {
            BaseKind::Fixed => 0,
            BaseKind::Free => 2,
        }
    }

    /// Length of q, q̇ and τ.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.n_base() + self.n_links()
    }

    /// Length of π, see [`ArmModel::params`].
    #[must_use]
    pub fn n_params(&self) -> usize {
        3 * self.n_links() + usize::from(self.base == BaseKind::Free) + self.dof()
    }

    /// The dynamic parameters π, in which the dynamics are linear (Slotine & Li 1987):
    ///
    /// `[m_1, m_1 c_1, I_1 + m_1 c_1², …, m_k, m_k c_k, I_k + m_k c_k², (m_b if free),
    ///   F_1, …, F_dof]`
    ///
    /// i.e. per link its mass, first moment about its joint and inertia about its joint; then
    /// the base mass; then one viscous friction per coordinate in the order of q (for a free
    /// base, x_b and y_b both get `base_friction_n_s_m`). Physically m c and m c² are tied to m,
    /// but as π they are treated as independent, as is standard, so that the parameterization is
    /// linear.
    #[must_use]
    pub fn params(&self) -> DVector<f64> {
        let mut p = DVector::zeros(self.n_params());
        self.params_into(p.as_mut_slice());
        p
    }

    /// [`ArmModel::params`] without allocation; `out` must hold [`ArmModel::n_params`] values.
    ///
    /// # Panics
    /// If `out` has the wrong length.
    pub fn params_into(&self, out: &mut [f64]) {
        assert_eq!(out.len(), self.n_params(), "parameter vector length");
        let n = self.n_links();
        for (j, l) in self.links.iter().enumerate() {
            out[3 * j] = l.mass_kg;
            out[3 * j + 1] = l.mass_kg * l.com_m;
            out[3 * j + 2] = l.inertia_kg_m2 + l.mass_kg * l.com_m * l.com_m;
        }
        let mut k = 3 * n;
        if self.base == BaseKind::Free {
            out[k] = self.base_mass_kg;
            out[k + 1] = self.base_friction_n_s_m;
            out[k + 2] = self.base_friction_n_s_m;
            k += 3;
        }
        for (j, l) in self.links.iter().enumerate() {
            out[k + j] = l.friction_n_m_s;
        }
    }

    /// A deliberately wrong copy of this model, as the controller of an adaptive experiment
    /// starts from (the papers use 15 % errors). Deterministic: link j (0-based) has every
    /// dynamic quantity — mass, centre-of-mass distance, inertia, joint friction — multiplied by
    /// `1 + σ_j rel` with σ_j = +1, −1, +1 for links 0, 1, 2; the base mass and base friction
    /// by `1 − rel`. Lengths and the base pose are kinematics, assumed known, and are kept.
    ///
    /// In π this means: m_j, F_j and m_b change by exactly `rel` (relative); m_j c_j by the
    /// factor (1 ± rel)²; I_j + m_j c_j² by a factor between (1 ± rel) and (1 ± rel)³.
    #[must_use]
    pub fn perturbed(&self, rel: f64) -> ArmModel {
        let mut m = self.clone();
        for (j, l) in m.links.iter_mut().enumerate() {
            let f = if j % 2 == 0 { 1.0 + rel } else { 1.0 - rel };
            l.mass_kg *= f;
            l.com_m *= f;
            l.inertia_kg_m2 *= f;
            l.friction_n_m_s *= f;
        }
        m.base_mass_kg *= 1.0 - rel;
        m.base_friction_n_s_m *= 1.0 - rel;
        m
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A random but well-conditioned arm: lengths 0.3..1.3 m, masses 0.5..2.5 kg, com inside
    /// the link, inertias 0.01..0.21 kg m², frictions 0..0.5.
    pub(crate) fn random_arm(base: BaseKind, n_links: usize, rng: &mut ChaCha8Rng) -> ArmModel {
        let links = (0..n_links)
            .map(|_| {
                let length_m = 0.3 + rng.random::<f64>();
                LinkParams {
                    length_m,
                    mass_kg: 0.5 + 2.0 * rng.random::<f64>(),
                    com_m: length_m * (0.2 + 0.6 * rng.random::<f64>()),
                    inertia_kg_m2: 0.01 + 0.2 * rng.random::<f64>(),
                    friction_n_m_s: 0.5 * rng.random::<f64>(),
                }
            })
            .collect();
        ArmModel {
            base,
            base_pos_in_world_m: Vector2::new(rng.random::<f64>() - 0.5, rng.random::<f64>()),
            base_angle_rad: 6.0 * rng.random::<f64>() - 3.0,
            base_mass_kg: 1.0 + 4.0 * rng.random::<f64>(),
            base_friction_n_s_m: rng.random::<f64>(),
            links,
        }
    }

    /// `n` uniform numbers in [−scale, scale].
    pub(crate) fn random_vec(n: usize, scale: f64, rng: &mut ChaCha8Rng) -> Vec<f64> {
        (0..n)
            .map(|_| scale * (2.0 * rng.random::<f64>() - 1.0))
            .collect()
    }

    /// q + h v.
    pub(crate) fn axpy(q: &[f64], h: f64, v: &[f64]) -> Vec<f64> {
        q.iter().zip(v).map(|(a, b)| a + h * b).collect()
    }

    /// The i-th unit vector of length n.
    pub(crate) fn unit(n: usize, i: usize) -> Vec<f64> {
        let mut e = vec![0.0; n];
        e[i] = 1.0;
        e
    }

    /// All six mountings the brief names: fixed and free bases, 1, 2 and 3 links.
    pub(crate) fn all_arms(seed: u64) -> Vec<ArmModel> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut out = Vec::new();
        for base in [BaseKind::Fixed, BaseKind::Free] {
            for n in 1..=MAX_LINKS {
                out.push(random_arm(base, n, &mut rng));
            }
        }
        out
    }

    #[test]
    fn sizes_and_param_layout() {
        for arm in all_arms(1) {
            arm.validate().unwrap();
            let k = arm.n_links();
            let free = arm.base == BaseKind::Free;
            assert_eq!(arm.dof(), k + if free { 2 } else { 0 });
            assert_eq!(arm.n_params(), 3 * k + usize::from(free) + arm.dof());
            assert!(arm.n_params() <= MAX_PARAMS);
            let p = arm.params();
            let l = arm.links[k - 1];
            assert_eq!(p[3 * (k - 1)], l.mass_kg);
            assert_eq!(p[3 * (k - 1) + 1], l.mass_kg * l.com_m);
            assert_eq!(p[arm.n_params() - 1], l.friction_n_m_s);
            if free {
                assert_eq!(p[3 * k], arm.base_mass_kg);
            }
        }
    }

    #[test]
    fn perturbed_changes_params_by_the_stated_amount() {
        let rel = 0.15;
        for arm in all_arms(2) {
            let p = arm.params();
            let q = arm.perturbed(rel).params();
            assert_ne!(p, q);
            let k = arm.n_links();
            // Ratios are products of (1 ± rel) factors: exact to a few ulps (1e-14 is loose).
            let tol = 1e-14;
            for j in 0..k {
                let f: f64 = if j % 2 == 0 { 1.0 + rel } else { 1.0 - rel };
                assert!((q[3 * j] / p[3 * j] - f).abs() < tol);
                assert!((q[3 * j + 1] / p[3 * j + 1] - f * f).abs() < tol);
                let r = q[3 * j + 2] / p[3 * j + 2];
                let (lo, hi) = if f > 1.0 {
                    (f, f.powi(3))
                } else {
                    (f.powi(3), f)
                };
                assert!(r > lo && r < hi, "J ratio {r} not in ({lo}, {hi})");
                let fi = arm.n_params() - k + j;
                assert!((q[fi] / p[fi] - f).abs() < tol);
            }
            if arm.base == BaseKind::Free {
                for i in 3 * k..3 * k + 3 {
                    assert!((q[i] / p[i] - (1.0 - rel)).abs() < tol);
                }
            }
            // Kinematics untouched.
            let pert = arm.perturbed(rel);
            for (a, b) in arm.links.iter().zip(&pert.links) {
                assert_eq!(a.length_m, b.length_m);
            }
        }
    }

    #[test]
    fn validate_rejects_bad_arms() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let good = random_arm(BaseKind::Free, 2, &mut rng);
        let mut a = good.clone();
        a.links.clear();
        assert_eq!(a.validate().unwrap_err().field, "links");
        let mut a = good.clone();
        a.links = vec![a.links[0]; 4];
        assert_eq!(a.validate().unwrap_err().field, "links");
        let mut a = good.clone();
        a.links[1].mass_kg = 0.0;
        assert_eq!(a.validate().unwrap_err().field, "links[1].mass_kg");
        let mut a = good.clone();
        a.links[0].length_m = f64::NAN;
        assert_eq!(a.validate().unwrap_err().field, "links[0].length_m");
        let mut a = good.clone();
        a.links[1].com_m = 0.0;
        a.links[1].inertia_kg_m2 = 0.0;
        assert_eq!(a.validate().unwrap_err().field, "links[1].inertia_kg_m2");
        let mut a = good;
        a.base_friction_n_s_m = -1.0;
        assert_eq!(a.validate().unwrap_err().field, "base_friction_n_s_m");
    }
}
