//! The task functions of Section VII in the plane, with option V of the equations page (every
//! robot's x_i is the pose of the same load point, so G_i = I₃): the absolute task
//! σ₁ = (1/N) Σ x_i (46) and the relative task σ₂ = (x₂ − x₁, …, x_N − x_{N−1}) (47)–(48).
//! J_σ and its (pseudo-)inverse are applied in closed form, O(N) per call.

use super::spec::ElObserverMode;

/// Task dimension m: 3N for the kinematic case σ = [σ₁; σ₂] (49), 3 for σ₁ alone.
#[must_use]
pub fn task_dim(mode: ElObserverMode, n: usize) -> usize {
    match mode {
        ElObserverMode::Kinematic => 3 * n,
        ElObserverMode::Interaction => 3,
    }
}

/// σ = J_σ x for a stacked x ∈ ℝ^{3N}.
pub fn apply(mode: ElObserverMode, x: &[f64], out: &mut [f64]) {
    let n = x.len() / 3;
    out[..3].fill(0.0);
    for i in 0..n {
        for c in 0..3 {
            out[c] += x[3 * i + c] / n as f64;
        }
    }
    if mode == ElObserverMode::Kinematic {
        for k in 0..n - 1 {
            for c in 0..3 {
                out[3 + 3 * k + c] = x[3 * (k + 1) + c] - x[3 * k + c];
            }
        }
    }
}

/// Block i (3 numbers) of J_σ† s: for σ₁ alone J_σ† = 1_N ⊗ I₃ (every block is s); for
/// [σ₁; σ₂], J_σ is square and x_i = σ₁ + Σ_k (𝟙[k < i] − (N − k)/N) d_k with 1-based i, k.
pub fn inverse_block(mode: ElObserverMode, n: usize, s: &[f64], i: usize, out: &mut [f64; 3]) {
    out.copy_from_slice(&s[..3]);
    if mode == ElObserverMode::Kinematic {
        let i1 = i + 1;
        for k1 in 1..n {
            let c_ik = f64::from(u8::from(k1 < i1)) - (n - k1) as f64 / n as f64;
            for c in 0..3 {
                out[c] += c_ik * s[3 + 3 * (k1 - 1) + c];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// J_σ followed by its inverse is the identity (kinematic case), and J_σ J_σ† = I for σ₁.
    #[test]
    fn closed_forms_invert_the_task_map() {
        for n in [2, 3, 4, 7] {
            let x: Vec<f64> = (0..3 * n).map(|k| ((k * 37 % 11) as f64).sin()).collect();
            let mut s = vec![0.0; 3 * n];
            apply(ElObserverMode::Kinematic, &x, &mut s);
            for i in 0..n {
                let mut b = [0.0; 3];
                inverse_block(ElObserverMode::Kinematic, n, &s, i, &mut b);
                for c in 0..3 {
                    assert!((b[c] - x[3 * i + c]).abs() < 1e-12);
                }
            }
            let g = [0.3, -0.2, 0.1];
            let stacked: Vec<f64> = (0..n)
                .flat_map(|i| {
                    let mut b = [0.0; 3];
                    inverse_block(ElObserverMode::Interaction, n, &g, i, &mut b);
                    b
                })
                .collect();
            let mut s1 = [0.0; 3];
            apply(ElObserverMode::Interaction, &stacked, &mut s1);
            for c in 0..3 {
                assert!((s1[c] - g[c]).abs() < 1e-15);
            }
        }
    }
}
