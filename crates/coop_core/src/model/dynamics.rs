//! Joint-space dynamics M(q) q̈ + C(q, q̇) q̇ + F_v q̇ = τ (+ Jᵀ h from the grasp, added by the
//! caller), and the Slotine–Li regressor.
//!
//! **Kinetic energy (planar Euler–Lagrange, no gravity).** With p_j the position of joint j,
//! u_j, n_j the axis and normal of link j and φ̇_j its absolute rate (see
//! [`super::kinematics`]), link j's centre of mass moves at ṗ_j + c_j φ̇_j n_j, so
//!
//! T_j = ½ m_j |ṗ_j|² + (m_j c_j) φ̇_j (n_j · ṗ_j) + ½ (I_j + m_j c_j²) φ̇_j²,
//!
//! linear in π_j = (m_j, m_j c_j, I_j + m_j c_j²). Writing ṗ_j = P_j q̇ and φ̇_j n_j = E_j q̇:
//!
//! M = m_b BᵀB + Σ_j [ m_j P_jᵀP_j + (m_j c_j)(P_jᵀE_j + E_jᵀP_j) + (I_j + m_j c_j²) s_jᵀs_j ].
//!
//! **Coriolis matrix by Christoffel symbols.** C_ij = Σ_k Γ_ijk q̇_k with
//! Γ_ijk = ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i). For a term M = PᵀQ + QᵀP in which P and Q
//! are Jacobians of point functions of q (so ∂P_{·i}/∂q_k is symmetric in i, k), expanding the
//! three derivatives leaves Γ_ijk = P_i·∂Q_j/∂q_k + Q_i·∂P_j/∂q_k, i.e. exactly
//! C = PᵀQ̇ + QᵀṖ — the point-mass rule C = JᵀJ̇ generalised. P_j, E_j and s_j are all such
//! Jacobians (of p_j, u_j and φ_j), so C below *is* the Christoffel C, and with it Ṁ − 2C is
//! skew-symmetric (the passivity property adaptive controllers rely on). The s_jᵀs_j and BᵀB
//! terms are constant and contribute nothing; E_jᵀĖ_j = 0 because n_j ⟂ u_j.
//!
//! **Regressor (Slotine & Li 1987).** Because M and C are linear in π, so is
//! M q̈_r + C q̇_r + F_v q̇_r = Y(q, q̇, q̇_r, q̈_r) π. [`ArmModel::regressor`] builds Y column by
//! column with an outward recursion on reference accelerations of the joints — a different
//! computation from [`ArmModel::mass_matrix`] and [`ArmModel::coriolis`], which the tests
//! compare against each other.

use nalgebra::{DMatrix, DVector, SMatrix, Vector2};

use super::arm::{ArmModel, BaseKind, MAX_DOF, MAX_PARAMS};
use super::kinematics::{Frames, PointJac, axis_jacobian, axis_jacobian_dot, link_rates, selector};

type Square = SMatrix<f64, MAX_DOF, MAX_DOF>;

impl ArmModel {
    /// Index in π of the first friction coefficient (the rest follow in the order of q).
    fn friction_offset(&self) -> usize {
        3 * self.n_links() + usize::from(self.base == BaseKind::Free)
    }

    /// This model's own π on the stack, so the true-parameter functions need no allocation.
    fn own_params(&self) -> [f64; MAX_PARAMS] {
        let mut buf = [0.0; MAX_PARAMS];
        self.params_into(&mut buf[..self.n_params()]);
        buf
    }

    /// The mass (inertia) matrix M(q), dof × dof, symmetric positive definite, from this
    /// model's parameters.
    #[must_use]
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(self.dof(), self.dof());
        self.mass_matrix_into(q, &self.own_params()[..self.n_params()], &mut m);
        m
    }

    /// M(q) for an arbitrary parameter vector π (e.g. an adaptive estimate π̂; layout as in
    /// [`ArmModel::params`]) into a caller-owned matrix, resized only if its shape is wrong.
    ///
    /// # Panics
    /// If `q` or `params` have the wrong length.
    pub fn mass_matrix_into(&self, q: &[f64], params: &[f64], out: &mut DMatrix<f64>) {
        assert_eq!(params.len(), self.n_params(), "parameter vector length");
        let f = self.frames(q);
        let m = self.mass_matrix_static(&f, params);
        copy_square(&m, self.dof(), out);
    }

    fn mass_matrix_static(&self, f: &Frames, pi: &[f64]) -> Square {
        let mut m = Square::zeros();
        if self.base == BaseKind::Free {
            let mb = pi[3 * f.n_links];
            m[(0, 0)] += mb;
            m[(1, 1)] += mb;
        }
        for j in 0..f.n_links {
            let (mj, hj, jj) = (pi[3 * j], pi[3 * j + 1], pi[3 * j + 2]);
            let p = self.point_jacobian(f, j);
            let e = axis_jacobian(f, j);
            let s = selector(f, j);
            // Each bracket is symmetric to the last bit (same products, same order), so M is too.
            let pte = p.transpose() * e;
            m += mj * (p.transpose() * p) + hj * (pte + pte.transpose()) + jj * (s.transpose() * s);
        }
        m
    }

    /// The Coriolis/centrifugal matrix C(q, q̇) defined by the Christoffel symbols of M (see the
    /// module doc), from this model's parameters: C q̇ are the velocity forces, and Ṁ − 2C is
    /// skew-symmetric.
    #[must_use]
    pub fn coriolis(&self, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
        let mut c = DMatrix::zeros(self.dof(), self.dof());
        self.coriolis_into(q, qd, &self.own_params()[..self.n_params()], &mut c);
        c
    }

    /// C(q, q̇) for an arbitrary π into a caller-owned matrix, resized only if needed.
    ///
    /// # Panics
    /// If `q`, `qd` or `params` have the wrong length.
    pub fn coriolis_into(&self, q: &[f64], qd: &[f64], params: &[f64], out: &mut DMatrix<f64>) {
        assert_eq!(params.len(), self.n_params(), "parameter vector length");
        assert_eq!(qd.len(), self.dof(), "q̇ length");
        let f = self.frames(q);
        let c = self.coriolis_static(&f, qd, params);
        copy_square(&c, self.dof(), out);
    }

    fn coriolis_static(&self, f: &Frames, qd: &[f64], pi: &[f64]) -> Square {
        let rate = link_rates(f, qd);
        let mut c = Square::zeros();
        // Ṗ_j = Σ_{i<j} l_i Ė_i, accumulated as j walks outwards.
        let mut p_dot = PointJac::zeros();
        for j in 0..f.n_links {
            let (mj, hj) = (pi[3 * j], pi[3 * j + 1]);
            let p = self.point_jacobian(f, j);
            let e = axis_jacobian(f, j);
            let e_dot = axis_jacobian_dot(f, j, rate[j]);
            c += mj * p.transpose() * p_dot + hj * (p.transpose() * e_dot + e.transpose() * p_dot);
            p_dot += self.links[j].length_m * e_dot;
        }
        c
    }

    /// τ = M(q) q̈ + C(q, q̇) q̇ + F_v q̇ with this model's parameters: the joint forces that
    /// produce q̈ when no external wrench acts (with a tool wrench h the plant obeys
    /// M q̈ + C q̇ + F_v q̇ = τ + Jᵀ h; adding Jᵀ h is the caller's job).
    #[must_use]
    pub fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> DVector<f64> {
        assert_eq!(qdd.len(), self.dof(), "q̈ length");
        let dof = self.dof();
        let pi = self.own_params();
        let f = self.frames(q);
        let m = self.mass_matrix_static(&f, &pi);
        let c = self.coriolis_static(&f, qd, &pi);
        let fo = self.friction_offset();
        DVector::from_fn(dof, |i, _| {
            let mut t = pi[fo + i] * qd[i];
            for k in 0..dof {
                t += m[(i, k)] * qdd[k] + c[(i, k)] * qd[k];
            }
            t
        })
    }

    /// The Slotine–Li regressor Y(q, q̇, q̇_r, q̈_r), dof × n_params, with
    /// Y π = M(q) q̈_r + C(q, q̇) q̇_r + F_v q̇_r for every π (layout of [`ArmModel::params`]).
    /// Passing q̇_r = q̇, q̈_r = q̈ gives the plain inverse dynamics; an adaptive law uses a
    /// reference velocity q̇_r = q̇_d − Λ q̃ and updates π̂ along −Γ Yᵀ s (Slotine & Li 1987).
    #[must_use]
    pub fn regressor(&self, q: &[f64], qd: &[f64], qd_r: &[f64], qdd_r: &[f64]) -> DMatrix<f64> {
        let mut y = DMatrix::zeros(self.dof(), self.n_params());
        self.regressor_into(q, qd, qd_r, qdd_r, &mut y);
        y
    }

    /// [`ArmModel::regressor`] into a caller-owned matrix, resized only if its shape is wrong.
    ///
    /// Per link, with a_j = P_j q̈_r + Ṗ_j q̇_r (a "reference acceleration" of joint j) and
    /// b_j = E_j q̈_r + Ė_j q̇_r = φ̈_rj n_j − φ̇_j φ̇_rj u_j, the columns are
    /// m_j → P_jᵀ a_j, m_j c_j → P_jᵀ b_j + E_jᵀ a_j, I_j + m_j c_j² → s_jᵀ φ̈_rj, and
    /// a_{j+1} = a_j + l_j b_j. The base-mass column is the base part of q̈_r, and friction
    /// column i holds q̇_r,i in row i.
    ///
    /// # Panics
    /// If any input has the wrong length.
    pub fn regressor_into(
        &self,
        q: &[f64],
        qd: &[f64],
        qd_r: &[f64],
        qdd_r: &[f64],
        out: &mut DMatrix<f64>,
    ) {
        let dof = self.dof();
        for (name, v) in [("q̇", qd), ("q̇_r", qd_r), ("q̈_r", qdd_r)] {
            assert_eq!(v.len(), dof, "{name} length");
        }
        let np = self.n_params();
        if out.shape() != (dof, np) {
            *out = DMatrix::zeros(dof, np);
        } else {
            out.fill(0.0);
        }
        let f = self.frames(q);
        let nb = f.n_base;
        let rate = link_rates(&f, qd);
        let rate_r = link_rates(&f, qd_r);
        let acc_r = link_rates(&f, qdd_r);
        let mut a = if self.base == BaseKind::Free {
            Vector2::new(qdd_r[0], qdd_r[1])
        } else {
            Vector2::zeros()
        };
        for j in 0..f.n_links {
            let b = acc_r[j] * f.normal[j] - rate[j] * rate_r[j] * f.axis[j];
            self.add_point_jacobian_t(&f, j, a, out, 3 * j);
            self.add_point_jacobian_t(&f, j, b, out, 3 * j + 1);
            let na = f.normal[j].dot(&a);
            for i in 0..=j {
                out[(nb + i, 3 * j + 1)] += na;
                out[(nb + i, 3 * j + 2)] = acc_r[j];
            }
            a += self.links[j].length_m * b;
        }
        if self.base == BaseKind::Free {
            let col = 3 * f.n_links;
            out[(0, col)] = qdd_r[0];
            out[(1, col)] = qdd_r[1];
        }
        let fo = self.friction_offset();
        for (i, v) in qd_r.iter().enumerate() {
            out[(i, fo + i)] = *v;
        }
    }

    /// Adds P_jᵀ v to column `col` of `out`: the base rows get v; joint row i (i < j) gets
    /// Σ_{i ≤ i' < j} l_{i'} (n_{i'} · v), because P_j = B + Σ_{i'<j} l_{i'} n_{i'} s_{i'}.
    fn add_point_jacobian_t(
        &self,
        f: &Frames,
        j: usize,
        v: Vector2<f64>,
        out: &mut DMatrix<f64>,
        col: usize,
    ) {
        if f.n_base == 2 {
            out[(0, col)] += v.x;
            out[(1, col)] += v.y;
        }
        let mut acc = 0.0;
        for i in (0..j).rev() {
            acc += self.links[i].length_m * f.normal[i].dot(&v);
            out[(f.n_base + i, col)] += acc;
        }
    }
}

fn copy_square(m: &Square, dof: usize, out: &mut DMatrix<f64>) {
    if out.shape() != (dof, dof) {
        *out = DMatrix::zeros(dof, dof);
    }
    out.copy_from(&m.view((0, 0), (dof, dof)));
}

#[cfg(test)]
mod tests {
    use super::super::arm::tests::{all_arms, axpy, random_vec, unit};
    use super::*;
    use nalgebra::{Complex, ComplexField};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn dv(v: &[f64]) -> DVector<f64> {
        DVector::from_column_slice(v)
    }

    /// Largest |a − b| relative to max(1, |b|∞): the error measure of every test below.
    fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
        (a - b).amax() / b.amax().max(1.0)
    }

    /// (x, y, angle) of every body's centre of mass — the base if free, then each link —
    /// written straight from the geometry with cumulative angles. Shares no code with the
    /// model, and is generic so that it can be evaluated at complex q.
    fn bodies_ref<T: ComplexField<RealField = f64> + Copy>(arm: &ArmModel, q: &[T]) -> Vec<[T; 3]> {
        let r = |v: f64| T::from_real(v);
        let nb = arm.n_base();
        let (mut x, mut y) = if nb == 2 {
            (q[0], q[1])
        } else {
            (r(arm.base_pos_in_world_m.x), r(arm.base_pos_in_world_m.y))
        };
        let mut out = Vec::new();
        if nb == 2 {
            out.push([x, y, r(arm.base_angle_rad)]);
        }
        let mut phi = r(arm.base_angle_rad);
        for (j, l) in arm.links.iter().enumerate() {
            phi += q[nb + j];
            let (c, s) = (phi.cos(), phi.sin());
            out.push([x + c * r(l.com_m), y + s * r(l.com_m), phi]);
            x += c * r(l.length_m);
            y += s * r(l.length_m);
        }
        out
    }

    /// T(q, q̇) = Σ ½ m |v_com|² + ½ I φ̇² over the bodies, with body velocities from the
    /// complex-step derivative Im f(q + i h q̇) / h of [`bodies_ref`]: no subtraction, so it is
    /// exact to rounding (≈ 1e-16 relative) for any tiny h.
    fn kinetic_energy_ref(arm: &ArmModel, q: &[f64], qd: &[f64]) -> f64 {
        let h = 1e-30;
        let qc: Vec<Complex<f64>> = q
            .iter()
            .zip(qd)
            .map(|(a, b)| Complex::new(*a, h * b))
            .collect();
        let mut inertia = Vec::new();
        if arm.base == BaseKind::Free {
            inertia.push((arm.base_mass_kg, 0.0));
        }
        inertia.extend(arm.links.iter().map(|l| (l.mass_kg, l.inertia_kg_m2)));
        bodies_ref(arm, &qc)
            .iter()
            .zip(inertia)
            .map(|(b, (m, i))| {
                let (vx, vy, w) = (b[0].im / h, b[1].im / h, b[2].im / h);
                0.5 * m * (vx * vx + vy * vy) + 0.5 * i * w * w
            })
            .sum()
    }

    #[test]
    fn mass_matrix_is_symmetric_positive_definite() {
        let mut rng = ChaCha8Rng::seed_from_u64(20);
        for arm in all_arms(20) {
            for _ in 0..50 {
                let q = random_vec(arm.dof(), 4.0, &mut rng);
                let m = arm.mass_matrix(&q);
                // Built from PᵀP and X + Xᵀ terms, so symmetric to the last bit.
                assert_eq!(m, m.transpose());
                let lmin = m.clone().symmetric_eigenvalues().min();
                assert!(lmin > 0.0, "λ_min = {lmin}");
                assert!(m.cholesky().is_some());
            }
        }
    }

    #[test]
    fn mass_matrix_matches_independent_kinetic_energy() {
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut worst: f64 = 0.0;
        for arm in all_arms(21) {
            let n = arm.dof();
            for _ in 0..20 {
                let q = random_vec(n, 4.0, &mut rng);
                // T is exactly quadratic in q̇, so polarization recovers M entry by entry:
                // M_ii = 2 T(e_i), M_ij = T(e_i + e_j) − T(e_i) − T(e_j).
                let t = |v: &[f64]| kinetic_energy_ref(&arm, &q, v);
                let m_ref = DMatrix::from_fn(n, n, |i, j| {
                    if i == j {
                        2.0 * t(&unit(n, i))
                    } else {
                        let eij = axpy(&unit(n, i), 1.0, &unit(n, j));
                        t(&eij) - t(&unit(n, i)) - t(&unit(n, j))
                    }
                });
                worst = worst.max(rel_err(&arm.mass_matrix(&q), &m_ref));
                let qd = dv(&random_vec(n, 2.0, &mut rng));
                let t_model = 0.5 * qd.dot(&(arm.mass_matrix(&q) * &qd));
                let t_ref = t(qd.as_slice());
                worst = worst.max((t_model - t_ref).abs() / t_ref.max(1.0));
            }
        }
        // Both sides exact up to rounding of O(10) sums of O(10) terms: ~1e-14; assert 1e-12.
        eprintln!("M vs kinetic energy: max rel error {worst:.2e}");
        assert!(worst < 1e-12, "max rel error {worst}");
    }

    #[test]
    fn m_dot_minus_two_c_is_skew_symmetric() {
        let mut rng = ChaCha8Rng::seed_from_u64(22);
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for arm in all_arms(22) {
            for _ in 0..20 {
                let q = random_vec(arm.dof(), 4.0, &mut rng);
                let qd = random_vec(arm.dof(), 2.0, &mut rng);
                let m_dot = (arm.mass_matrix(&axpy(&q, h, &qd))
                    - arm.mass_matrix(&axpy(&q, -h, &qd)))
                    / (2.0 * h);
                let n = m_dot - 2.0 * arm.coriolis(&q, &qd);
                let scale = arm.mass_matrix(&q).amax();
                worst = worst.max((&n + n.transpose()).amax() / scale);
            }
        }
        // Ṁ by central differences: rounding ε |M| / h ≈ 2e-10 relative, truncation
        // h² |q̇|³ ≈ 1e-10; assert 1e-7.
        eprintln!("Ṁ − 2C skew: max rel error {worst:.2e}");
        assert!(worst < 1e-7, "max rel error {worst}");
    }

    #[test]
    fn coriolis_equals_christoffel_symbols_of_finite_difference_mass_matrix() {
        let mut rng = ChaCha8Rng::seed_from_u64(23);
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for arm in all_arms(23) {
            let n = arm.dof();
            for _ in 0..10 {
                let q = random_vec(n, 4.0, &mut rng);
                let qd = random_vec(n, 2.0, &mut rng);
                let dm: Vec<DMatrix<f64>> = (0..n)
                    .map(|k| {
                        let e = unit(n, k);
                        (arm.mass_matrix(&axpy(&q, h, &e)) - arm.mass_matrix(&axpy(&q, -h, &e)))
                            / (2.0 * h)
                    })
                    .collect();
                // Γ_ijk = ½(∂_k M_ij + ∂_j M_ik − ∂_i M_jk), C_ij = Σ_k Γ_ijk q̇_k.
                let c_ref = DMatrix::from_fn(n, n, |i, j| {
                    (0..n)
                        .map(|k| 0.5 * (dm[k][(i, j)] + dm[j][(i, k)] - dm[i][(j, k)]) * qd[k])
                        .sum()
                });
                worst = worst.max(rel_err(&arm.coriolis(&q, &qd), &c_ref));
            }
        }
        // Same finite-difference budget as the skew test; assert 1e-7.
        eprintln!("C vs Christoffel(FD M): max rel error {worst:.2e}");
        assert!(worst < 1e-7, "max rel error {worst}");
    }

    #[test]
    fn regressor_times_params_is_the_dynamics_for_any_params() {
        let mut rng = ChaCha8Rng::seed_from_u64(24);
        let mut worst: f64 = 0.0;
        for arm in all_arms(24) {
            let (n, np) = (arm.dof(), arm.n_params());
            for trial in 0..50 {
                let q = random_vec(n, 4.0, &mut rng);
                let qd = random_vec(n, 2.0, &mut rng);
                let qd_r = random_vec(n, 2.0, &mut rng);
                let qdd_r = random_vec(n, 5.0, &mut rng);
                // The true π first, then arbitrary ones: Y must be right for every π, not
                // just for the one the model was built from (that is what adaptation needs).
                let pi = if trial == 0 {
                    arm.params()
                } else {
                    dv(&random_vec(np, 3.0, &mut rng))
                };
                let (mut m, mut c) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
                arm.mass_matrix_into(&q, pi.as_slice(), &mut m);
                arm.coriolis_into(&q, &qd, pi.as_slice(), &mut c);
                let fo = np - n;
                let friction = DVector::from_fn(n, |i, _| pi[fo + i] * qd_r[i]);
                let rhs = m * dv(&qdd_r) + c * dv(&qd_r) + friction;
                let lhs = arm.regressor(&q, &qd, &qd_r, &qdd_r) * &pi;
                worst = worst.max((&lhs - &rhs).amax() / rhs.amax().max(1.0));
            }
        }
        // Two different computations of the same sums of O(100) terms: ~1e-15; the brief
        // asks 1e-10.
        eprintln!("Yπ vs Mq̈_r + Cq̇_r + Fq̇_r: max rel error {worst:.2e}");
        assert!(worst < 1e-10, "max rel error {worst}");
    }

    #[test]
    fn euler_lagrange_of_independent_kinetic_energy_is_m_qdd_plus_c_qd() {
        let mut rng = ChaCha8Rng::seed_from_u64(25);
        let h = 1e-5;
        let mut worst: f64 = 0.0;
        for arm in all_arms(25) {
            let n = arm.dof();
            for _ in 0..10 {
                let q = random_vec(n, 4.0, &mut rng);
                let qd = random_vec(n, 2.0, &mut rng);
                let qdd = random_vec(n, 5.0, &mut rng);
                let t = |q: &[f64], qd: &[f64]| kinetic_energy_ref(&arm, q, qd);
                // ∂T/∂q̇_i: T is quadratic in q̇, so a unit central difference is exact.
                let dt_dqd = |q: &[f64], qd: &[f64], i: usize| {
                    let e = unit(n, i);
                    0.5 * (t(q, &axpy(qd, 1.0, &e)) - t(q, &axpy(qd, -1.0, &e)))
                };
                let tau_ref = DVector::from_fn(n, |i, _| {
                    // d/dt ∂T/∂q̇ along q(s) = q + s q̇ + ½ s² q̈, q̇(s) = q̇ + s q̈.
                    let at = |s: f64| {
                        let qs = axpy(&axpy(&q, s, &qd), 0.5 * s * s, &qdd);
                        dt_dqd(&qs, &axpy(&qd, s, &qdd), i)
                    };
                    let ddt = (at(h) - at(-h)) / (2.0 * h);
                    let e = unit(n, i);
                    let dt_dq = (t(&axpy(&q, h, &e), &qd) - t(&axpy(&q, -h, &e), &qd)) / (2.0 * h);
                    ddt - dt_dq
                });
                let tau = arm.mass_matrix(&q) * dv(&qdd) + arm.coriolis(&q, &qd) * dv(&qd);
                worst = worst.max((&tau - &tau_ref).amax() / tau_ref.amax().max(1.0));
            }
        }
        // Central differences with h = 1e-5 of O(10..100) quantities: rounding ε·100/h ≈ 2e-9,
        // truncation h²·O(100) ≈ 1e-8; assert 1e-6.
        eprintln!("Euler–Lagrange vs Mq̈ + Cq̇: max rel error {worst:.2e}");
        assert!(worst < 1e-6, "max rel error {worst}");
    }

    #[test]
    fn inverse_dynamics_is_the_regressor_at_the_actual_motion() {
        let mut rng = ChaCha8Rng::seed_from_u64(26);
        for arm in all_arms(26) {
            let n = arm.dof();
            let q = random_vec(n, 4.0, &mut rng);
            let qd = random_vec(n, 2.0, &mut rng);
            let qdd = random_vec(n, 5.0, &mut rng);
            let tau = arm.inverse_dynamics(&q, &qd, &qdd);
            let y = arm.regressor(&q, &qd, &qd, &qdd) * arm.params();
            // Same sums, different order: rounding only.
            assert!((&tau - &y).amax() / y.amax().max(1.0) < 1e-12);
        }
    }

    #[test]
    fn a_fixed_base_is_a_free_base_held_still() {
        let mut rng = ChaCha8Rng::seed_from_u64(27);
        for free in all_arms(27)
            .into_iter()
            .filter(|a| a.base == BaseKind::Free)
        {
            let n = free.dof();
            let mut q = random_vec(n, 4.0, &mut rng);
            let mut qd = random_vec(n, 2.0, &mut rng);
            qd[0] = 0.0;
            qd[1] = 0.0;
            q[0] = 0.3;
            q[1] = -0.7;
            let fixed = ArmModel {
                base: BaseKind::Fixed,
                base_pos_in_world_m: Vector2::new(q[0], q[1]),
                ..free.clone()
            };
            let (qa, qda) = (&q[2..], &qd[2..]);
            assert_eq!(free.tool_pose(&q), fixed.tool_pose(qa));
            let arm_block = |m: DMatrix<f64>| m.view((2, 2), (n - 2, n - 2)).into_owned();
            // Identical arithmetic on the arm block (the base adds only exact zeros there).
            let tol = 1e-14;
            let dm = arm_block(free.mass_matrix(&q)) - fixed.mass_matrix(qa);
            assert!(dm.amax() < tol);
            let dc = arm_block(free.coriolis(&q, &qd)) - fixed.coriolis(qa, qda);
            assert!(dc.amax() < tol);
            let dj = free.jacobian(&q).columns(2, n - 2).into_owned() - fixed.jacobian(qa);
            assert!(dj.amax() < tol);
        }
    }

    #[test]
    fn into_variants_resize_once_and_agree() {
        let mut rng = ChaCha8Rng::seed_from_u64(28);
        for arm in all_arms(28) {
            let n = arm.dof();
            let q = random_vec(n, 4.0, &mut rng);
            let qd = random_vec(n, 2.0, &mut rng);
            let pi = arm.params();
            let (mut m, mut c, mut y) = (
                DMatrix::zeros(1, 1),
                DMatrix::zeros(1, 1),
                DMatrix::zeros(1, 1),
            );
            let mut j = nalgebra::Matrix3xX::zeros(1);
            for _ in 0..2 {
                arm.mass_matrix_into(&q, pi.as_slice(), &mut m);
                arm.coriolis_into(&q, &qd, pi.as_slice(), &mut c);
                arm.regressor_into(&q, &qd, &qd, &qd, &mut y);
                arm.jacobian_into(&q, &mut j);
            }
            assert_eq!(m, arm.mass_matrix(&q));
            assert_eq!(c, arm.coriolis(&q, &qd));
            assert_eq!(y, arm.regressor(&q, &qd, &qd, &qd));
            assert_eq!(j, arm.jacobian(&q));
        }
    }

    #[test]
    fn regressor_rank_is_the_base_parameter_count() {
        // π is not identifiable as a whole: with joint 1 at the base origin, m_1 (and for a
        // fixed base also m_1 c_1) never reach the joints, and masses further out enter only
        // in fixed combinations with inertias and first moments nearer the base. The
        // identifiable (base-parameter) count is 2k − 1 inertial (fixed) or 2k + 1 (free: the
        // total mass, then per link one first moment and one inertia) plus one friction per
        // coordinate. Least-squares estimators of π must regularize or reduce accordingly.
        let mut rng = ChaCha8Rng::seed_from_u64(29);
        for arm in all_arms(29) {
            let (n, np, k) = (arm.dof(), arm.n_params(), arm.n_links());
            let mut stacked = DMatrix::zeros(40 * n, np);
            for s in 0..40 {
                let v: Vec<Vec<f64>> = (0..4).map(|_| random_vec(n, 3.0, &mut rng)).collect();
                let y = arm.regressor(&v[0], &v[1], &v[2], &v[3]);
                stacked.rows_mut(s * n, n).copy_from(&y);
            }
            let sv = stacked.svd(false, false).singular_values;
            // Rank gap: the dependent directions are exact (measured ≤ 1e-16 · σ_max), the others are
            // ≥ 0.1 σ_max (measured) for these well-spread samples; 1e-9 · σ_max separates them.
            let rank = sv.iter().filter(|s| **s > 1e-9 * sv.max()).count();
            let inertial = if arm.base == BaseKind::Free {
                2 * k + 1
            } else {
                2 * k - 1
            };
            assert_eq!(rank, inertial + n, "{:?} base, {k} links", arm.base);
        }
    }
}
