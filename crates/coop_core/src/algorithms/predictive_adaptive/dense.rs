//! Small dense products on nalgebra's column-major storage with plain loops.
//!
//! Why not nalgebra's operators: this crate's generic instances are compiled at the caller's
//! optimisation level, and in the unoptimised test builds a 5 × 5 by 5 × 15 product through
//! them costs ≈ 20 µs (≈ 45 ns per multiply–add), which made a 20 s, four-robot run take a
//! minute (now ≈ 25 s). Indexing a slice is built into the language, so these loops cost a few
//! ns per multiply–add in any build; in release the run takes the same ≈ 3.5 s either way.

use nalgebra::{DMatrix, DVector};

/// A B.
#[must_use]
pub fn mul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let (m, k, n) = (a.nrows(), a.ncols(), b.ncols());
    assert_eq!(b.nrows(), k, "inner dimensions");
    let (a, b) = (a.as_slice(), b.as_slice());
    let mut c = vec![0.0; m * n];
    for j in 0..n {
        for l in 0..k {
            let blj = b[j * k + l];
            if blj != 0.0 {
                let col = &a[l * m..l * m + m];
                for (o, v) in c[j * m..j * m + m].iter_mut().zip(col) {
                    *o += v * blj;
                }
            }
        }
    }
    DMatrix::from_vec(m, n, c)
}

/// A Bᵀ.
#[must_use]
pub fn mul_tr(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let (m, k, n) = (a.nrows(), a.ncols(), b.nrows());
    assert_eq!(b.ncols(), k, "inner dimensions");
    let (a, b) = (a.as_slice(), b.as_slice());
    let mut c = vec![0.0; m * n];
    for l in 0..k {
        let col = &a[l * m..l * m + m];
        for j in 0..n {
            let bjl = b[l * n + j];
            if bjl != 0.0 {
                for (o, v) in c[j * m..j * m + m].iter_mut().zip(col) {
                    *o += v * bjl;
                }
            }
        }
    }
    DMatrix::from_vec(m, n, c)
}

/// Aᵀ B.
#[must_use]
pub fn tr_mul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let (k, m, n) = (a.nrows(), a.ncols(), b.ncols());
    assert_eq!(b.nrows(), k, "inner dimensions");
    let (a, b) = (a.as_slice(), b.as_slice());
    let mut c = vec![0.0; m * n];
    for j in 0..n {
        let bc = &b[j * k..j * k + k];
        for (i, o) in c[j * m..j * m + m].iter_mut().enumerate() {
            *o = a[i * k..i * k + k].iter().zip(bc).map(|(p, q)| p * q).sum();
        }
    }
    DMatrix::from_vec(m, n, c)
}

/// A x.
#[must_use]
pub fn mul_vec(a: &DMatrix<f64>, x: &DVector<f64>) -> DVector<f64> {
    let (m, k) = (a.nrows(), a.ncols());
    assert_eq!(x.len(), k, "inner dimensions");
    let (a, x) = (a.as_slice(), x.as_slice());
    let mut y = vec![0.0; m];
    for l in 0..k {
        let xl = x[l];
        if xl != 0.0 {
            for (o, v) in y.iter_mut().zip(&a[l * m..l * m + m]) {
                *o += v * xl;
            }
        }
    }
    DVector::from_vec(y)
}

/// Aᵀ x.
#[must_use]
pub fn tr_mul_vec(a: &DMatrix<f64>, x: &DVector<f64>) -> DVector<f64> {
    let (k, m) = (a.nrows(), a.ncols());
    assert_eq!(x.len(), k, "inner dimensions");
    let (a, x) = (a.as_slice(), x.as_slice());
    DVector::from_fn(m, |i, _| {
        a[i * k..i * k + k].iter().zip(x).map(|(p, q)| p * q).sum()
    })
}

/// y ← y + s x, elementwise over equal shapes.
pub fn axpy(y: &mut DMatrix<f64>, s: f64, x: &DMatrix<f64>) {
    assert_eq!(y.shape(), x.shape(), "shapes");
    for (a, b) in y.as_mut_slice().iter_mut().zip(x.as_slice()) {
        *a += s * b;
    }
}

/// y ← a y + b x, elementwise over equal shapes.
pub fn blend(y: &mut DMatrix<f64>, a: f64, b: f64, x: &DMatrix<f64>) {
    assert_eq!(y.shape(), x.shape(), "shapes");
    for (p, q) in y.as_mut_slice().iter_mut().zip(x.as_slice()) {
        *p = a * *p + b * q;
    }
}

/// The lower Cholesky factor of a small symmetric matrix (row-major, L[i][j] at i·n + j), or
/// `None` if it is not positive definite.
fn cholesky(a: &DMatrix<f64>) -> Option<Vec<f64>> {
    let n = a.nrows();
    let s = a.as_slice();
    let mut l = vec![0.0; n * n];
    for j in 0..n {
        let row_j: f64 = l[j * n..j * n + j].iter().map(|v| v * v).sum();
        let d = s[j * n + j] - row_j;
        if d.is_nan() || d <= 0.0 || d.is_infinite() {
            return None;
        }
        let d = d.sqrt();
        l[j * n + j] = d;
        for i in j + 1..n {
            let dot: f64 = l[i * n..i * n + j]
                .iter()
                .zip(&l[j * n..j * n + j])
                .map(|(p, q)| p * q)
                .sum();
            l[i * n + j] = (s[j * n + i] - dot) / d;
        }
    }
    Some(l)
}

/// The inverse of a small symmetric positive definite matrix by Cholesky, or `None` if it is
/// not positive definite.
#[must_use]
pub fn spd_inverse(a: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let l = cholesky(a)?;
    // A⁻¹ column by column: L y = e_c, Lᵀ x = y.
    let mut inv = vec![0.0; n * n];
    let mut y = vec![0.0; n];
    for c in 0..n {
        for i in 0..n {
            let dot: f64 = l[i * n..i * n + i].iter().zip(&y).map(|(p, q)| p * q).sum();
            let e = if i == c { 1.0 } else { 0.0 };
            y[i] = (e - dot) / l[i * n + i];
        }
        for i in (0..n).rev() {
            let dot: f64 = (i + 1..n).map(|k| l[k * n + i] * inv[c * n + k]).sum();
            inv[c * n + i] = (y[i] - dot) / l[i * n + i];
        }
    }
    Some(DMatrix::from_vec(n, n, inv))
}

/// Whether a small symmetric matrix is positive definite (its Cholesky factor exists).
#[must_use]
pub fn is_positive_definite(a: &DMatrix<f64>) -> bool {
    cholesky(a).is_some()
}

/// A 3 × 3 in column-major order (nalgebra's `Matrix3::as_slice`).
pub type M3 = [f64; 9];

#[must_use]
pub fn m3(m: &nalgebra::Matrix3<f64>) -> M3 {
    let mut a = [0.0; 9];
    a.copy_from_slice(m.as_slice());
    a
}

/// A B for 3 × 3.
#[must_use]
pub fn m3_mul(a: &M3, b: &M3) -> M3 {
    let mut c = [0.0; 9];
    for j in 0..3 {
        for k in 0..3 {
            let bkj = b[3 * j + k];
            for i in 0..3 {
                c[3 * j + i] += a[3 * k + i] * bkj;
            }
        }
    }
    c
}

/// A Bᵀ for 3 × 3.
#[must_use]
pub fn m3_mul_tr(a: &M3, b: &M3) -> M3 {
    let mut c = [0.0; 9];
    for j in 0..3 {
        for k in 0..3 {
            let bjk = b[3 * k + j];
            for i in 0..3 {
                c[3 * j + i] += a[3 * k + i] * bjk;
            }
        }
    }
    c
}

/// y ← y + s x for 3 × 3.
pub fn m3_axpy(y: &mut M3, s: f64, x: &M3) {
    for (a, b) in y.iter_mut().zip(x) {
        *a += s * b;
    }
}

/// A v for 3 × 3.
#[must_use]
pub fn m3_vec(a: &M3, v: &[f64; 3]) -> [f64; 3] {
    let mut y = [0.0; 3];
    for k in 0..3 {
        for i in 0..3 {
            y[i] += a[3 * k + i] * v[k];
        }
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::arm::tests::random_vec;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Every kernel against nalgebra's operators, to rounding.
    #[test]
    fn kernels_match_nalgebra() {
        let mut rng = ChaCha8Rng::seed_from_u64(50);
        let mut r = |m: usize, n: usize| DMatrix::from_vec(m, n, random_vec(m * n, 1.0, &mut rng));
        let (a, b, c) = (r(3, 5), r(5, 4), r(4, 5));
        let x = DVector::from_vec(vec![0.3, -1.0, 0.0, 2.0, 0.5]);
        let tol = 1e-14;
        assert!((mul(&a, &b) - &a * &b).amax() < tol);
        assert!((mul_tr(&a, &c) - &a * c.transpose()).amax() < tol);
        assert!((tr_mul(&b, &c.transpose()) - b.transpose() * c.transpose()).amax() < tol);
        assert!((mul_vec(&a, &x) - &a * &x).amax() < tol);
        let y = DVector::from_vec(vec![1.0, 2.0, -0.5]);
        assert!((tr_mul_vec(&a, &y) - a.transpose() * &y).amax() < tol);
        let spd = &c * c.transpose() + DMatrix::identity(4, 4);
        let inv = spd_inverse(&spd).unwrap();
        assert!((&inv * &spd - DMatrix::identity(4, 4)).amax() < 1e-12);
        assert!(is_positive_definite(&spd));
        assert!(!is_positive_definite(&(-spd.clone())));
        assert!(spd_inverse(&(&spd - DMatrix::identity(4, 4) * 100.0)).is_none());
        let p = nalgebra::Matrix3::from_column_slice(&random_vec(9, 1.0, &mut rng));
        let q = nalgebra::Matrix3::from_column_slice(&random_vec(9, 1.0, &mut rng));
        let v = [0.5, -1.0, 2.0];
        assert!(
            (nalgebra::Matrix3::from_column_slice(&m3_mul(&m3(&p), &m3(&q))) - p * q).amax() < tol
        );
        assert!(
            (nalgebra::Matrix3::from_column_slice(&m3_mul_tr(&m3(&p), &m3(&q)))
                - p * q.transpose())
            .amax()
                < tol
        );
        let pv = p * nalgebra::Vector3::from(v);
        assert!((nalgebra::Vector3::from(m3_vec(&m3(&p), &v)) - pv).amax() < tol);
    }
}
