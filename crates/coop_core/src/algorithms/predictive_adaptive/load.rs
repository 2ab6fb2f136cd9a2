//! The load in the plane about its reference point O (the equations page, §2 and §4): pose
//! z = (x_O, y_O, φ), twist ż = (ẋ_O, ẏ_O, ω), parameters P_2 = (m, h_x, h_y, I_O) with
//! h = m c^b the first moment of the centre of mass about O in the load frame and I_O the
//! inertia about O.
//!
//! [planar choice of the page] The paper puts its reference point at the centre of mass and
//! estimates (m, I); here the coordinator does not know where the centre of mass is, so it is a
//! parameter. Newton–Euler about O (no gravity, the plane is horizontal):
//! Σ f_i = m ẍ_O + (αE − ω²I₂) R h, Σ(τ_i^c + r_i × f_i) = I_O α + (E R h)ᵀ ẍ_O, i.e.
//! S(φ) z̈ + N_2 = G F (6) with S = [[m I₂, E R h], [(E R h)ᵀ, I_O]] and N_2 = [−ω² R h; 0].

use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Vector2, Vector3};

/// E = [[0, −1], [1, 0]]: v^⊥ = E v.
pub fn perp(v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-v.y, v.x)
}

pub fn rot(phi: f64) -> Matrix2<f64> {
    let (s, c) = phi.sin_cos();
    Matrix2::new(c, -s, s, c)
}

/// Y_2p(z, ż) with Y_2p P_2 = S ż, the load's momentum (3 × 4; rows f_x, f_y, τ).
#[must_use]
pub fn momentum_regressor(phi: f64, v: Vector2<f64>, omega: f64) -> DMatrix<f64> {
    let er = Matrix2::new(0.0, -1.0, 1.0, 0.0) * rot(phi);
    let mut y = DMatrix::zeros(3, 4);
    y[(0, 0)] = v.x;
    y[(1, 0)] = v.y;
    for r in 0..2 {
        for c in 0..2 {
            y[(r, 1 + c)] = omega * er[(r, c)];
        }
    }
    let vt_er = v.transpose() * er;
    y[(2, 1)] = vt_er[0];
    y[(2, 2)] = vt_er[1];
    y[(2, 3)] = omega;
    y
}

/// Y_2r(z, ż) with Y_2r P_2 = N_2 − Ṡ ż = [0; ω ẋ_Oᵀ R h]: what d/dt(S ż) leaves of the
/// Newton–Euler equations.
#[must_use]
pub fn rest_regressor(phi: f64, v: Vector2<f64>, omega: f64) -> DMatrix<f64> {
    let vt_r = v.transpose() * rot(phi);
    let mut y = DMatrix::zeros(3, 4);
    y[(2, 1)] = omega * vt_r[0];
    y[(2, 2)] = omega * vt_r[1];
    y
}

/// Y_2(z, ż, z̈) of (19), with accelerations (tests only: the controller never has z̈); it
/// depends on ż through ω only.
#[must_use]
pub fn regressor(phi: f64, omega: f64, a: Vector2<f64>, alpha: f64) -> DMatrix<f64> {
    let r = rot(phi);
    let e = Matrix2::new(0.0, -1.0, 1.0, 0.0);
    let lin = (alpha * e - omega * omega * Matrix2::identity()) * r;
    let at_er = a.transpose() * e * r;
    let mut y = DMatrix::zeros(3, 4);
    y[(0, 0)] = a.x;
    y[(1, 0)] = a.y;
    for i in 0..2 {
        for j in 0..2 {
            y[(i, 1 + j)] = lin[(i, j)];
        }
    }
    y[(2, 1)] = at_er[0];
    y[(2, 2)] = at_er[1];
    y[(2, 3)] = alpha;
    y
}

/// Ŝ(φ), N̂_2 and dŜ/dt (with the estimates' rate p̂̇) of a parameter vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadModel {
    pub s: Matrix3<f64>,
    pub n2: Vector3<f64>,
    pub s_dot: Matrix3<f64>,
}

impl LoadModel {
    /// S = [[m I₂, E R h], [(E R h)ᵀ, I_O]], N_2 = [−ω² R h; 0], and
    /// Ṡ = [[ṁ I₂, d], [dᵀ, İ_O]] with d = d/dt(E R h) = −ω R h + E R ḣ.
    #[must_use]
    pub fn new(p: &DVector<f64>, p_dot: &DVector<f64>, phi: f64, omega: f64) -> Self {
        let r = rot(phi);
        let h = Vector2::new(p[1], p[2]);
        let h_dot = Vector2::new(p_dot[1], p_dot[2]);
        let erh = perp(r * h);
        let rh = r * h;
        let d = -omega * rh + perp(r * h_dot);
        let s = Matrix3::new(p[0], 0.0, erh.x, 0.0, p[0], erh.y, erh.x, erh.y, p[3]);
        let s_dot = Matrix3::new(p_dot[0], 0.0, d.x, 0.0, p_dot[0], d.y, d.x, d.y, p_dot[3]);
        let n2 = Vector3::new(-omega * omega * rh.x, -omega * omega * rh.y, 0.0);
        Self { s, n2, s_dot }
    }
}

/// The region C_r for the load (the equations page, §6) with the robots' margin
/// ([`super::robot::INERTIA_MARGIN`], κ): Ŝ ⪰ κ Ŝ(P̂_2(0)). Without the margin this is
/// Ŝ > 0 ⇔ m̂ > 0 and m̂ Î_O − |ĥ|² > 0 (= m̂ Î_c: a positive inertia about the estimated centre
/// of mass). Ŝ(φ) is Ŝ(0) turned by diag(R(φ), 1), so φ = 0 decides for every φ.
#[must_use]
pub fn admissible(p: &DVector<f64>, p0: &DVector<f64>) -> bool {
    let zero = DVector::zeros(4);
    let s = LoadModel::new(p, &zero, 0.0, 0.0).s;
    let s0 = LoadModel::new(p0, &zero, 0.0, 0.0).s;
    (s - super::robot::INERTIA_MARGIN * s0).cholesky().is_some()
}

/// T_i = [[I₂, 0], [r_i^⊥ᵀ, 1]]: robot i's wrench at its grasp point (moment about it) to the
/// wrench at O, and (as T_iᵀ) O's twist to the grasp point's.
#[must_use]
pub fn grasp_block(r: Vector2<f64>) -> Matrix3<f64> {
    let rp = perp(r);
    Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, rp.x, rp.y, 1.0)
}

/// dT_i/dt = [[0, 0], [−ω r_iᵀ, 0]] (ṙ_i = ω r_i^⊥, and (r^⊥)^⊥ = −r).
#[must_use]
pub fn grasp_block_dot(r: Vector2<f64>, omega: f64) -> Matrix3<f64> {
    Matrix3::new(
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        -omega * r.x,
        -omega * r.y,
        0.0,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// d/dt(Y_2p P) + Y_2r P = Y_2 P = Newton–Euler, along an arbitrary smooth motion, and
    /// Y_2 P against an independent Newton–Euler about the centre of mass.
    #[test]
    fn momentum_split_is_newton_euler() {
        let p = DVector::from_vec(vec![3.0, 0.12, -0.05, 0.25]);
        let (m, c) = (p[0], Vector2::new(p[1], p[2]) / p[0]);
        let i_c = p[3] - m * c.norm_squared();
        let motion = |t: f64| -> (Vector2<f64>, f64) {
            (
                Vector2::new(0.3 * t.sin(), 0.2 * (1.3 * t).cos()),
                0.7 * (0.9 * t).sin(),
            )
        };
        let h = 1e-4;
        let mut worst: f64 = 0.0;
        for k in 0..20 {
            let t = 0.37 * k as f64;
            let d = |f: &dyn Fn(f64) -> Vector3<f64>| (f(t + h) - f(t - h)) / (2.0 * h);
            let x = |t: f64| {
                let (x, phi) = motion(t);
                Vector3::new(x.x, x.y, phi)
            };
            let v = |t: f64| d_at(&x, t, h);
            let (z, zd, zdd) = (x(t), v(t), d(&v));
            let (vv, om) = (Vector2::new(zd.x, zd.y), zd.z);
            let mom = |t: f64| {
                let (z, zd) = (x(t), v(t));
                momentum_regressor(z.z, Vector2::new(zd.x, zd.y), zd.z) * &p
            };
            let lhs = d_at_dv(&mom, t, h) + rest_regressor(z.z, vv, om) * &p;
            let y2 = regressor(z.z, om, Vector2::new(zdd.x, zdd.y), zdd.z) * &p;
            worst = worst.max((&lhs - &y2).amax());
            // Newton–Euler at the centre of mass g = x_O + R c: f = m g̈, τ_g = I_c α; the
            // moment about O is τ_g + (g − x_O) × f.
            let rc = rot(z.z) * c;
            let a = Vector2::new(zdd.x, zdd.y);
            let g_dd = a + zdd.z * perp(rc) - om * om * rc;
            let f = m * g_dd;
            let tau_o = i_c * zdd.z + (rc.x * f.y - rc.y * f.x);
            let ne = Vector3::new(f.x, f.y, tau_o);
            worst = worst.max((DVector::from_column_slice(ne.as_slice()) - &y2).amax());
            // S z̈ + N_2 is the same thing.
            let lm = LoadModel::new(&p, &DVector::zeros(4), z.z, om);
            worst = worst.max((lm.s * zdd + lm.n2 - ne).amax());
        }
        // Nested central differences with h = 1e-4: truncation ~h², rounding ~ε/h²; 1e-6.
        assert!(worst < 1e-6, "{worst:e}");
    }

    fn d_at(f: &dyn Fn(f64) -> Vector3<f64>, t: f64, h: f64) -> Vector3<f64> {
        (f(t + h) - f(t - h)) / (2.0 * h)
    }

    fn d_at_dv(f: &dyn Fn(f64) -> DVector<f64>, t: f64, h: f64) -> DVector<f64> {
        (f(t + h) - f(t - h)) / (2.0 * h)
    }

    /// T_iᵀ ż is the grasp point's twist, and Ṫ_iᵀ ż its centripetal acceleration −ω² r_i.
    #[test]
    fn grasp_blocks_map_twists_and_wrenches() {
        let r = Vector2::new(0.2, -0.1);
        let zd = Vector3::new(0.3, -0.4, 0.8);
        let t = grasp_block(r);
        let v = t.transpose() * zd;
        let expect = Vector2::new(zd.x, zd.y) + zd.z * perp(r);
        assert!((Vector2::new(v.x, v.y) - expect).norm() < 1e-15 && v.z == zd.z);
        let c = grasp_block_dot(r, zd.z).transpose() * zd;
        let expect = -zd.z * zd.z * r;
        assert!((Vector2::new(c.x, c.y) - expect).norm() < 1e-15 && c.z == 0.0);
        // A wrench (f, τ^c) at the grasp point is (f, τ^c + r × f) at O.
        let w = t * Vector3::new(1.0, 2.0, 0.5);
        assert!((w.z - (0.5 + r.x * 2.0 - r.y * 1.0)).abs() < 1e-15);
    }
}
