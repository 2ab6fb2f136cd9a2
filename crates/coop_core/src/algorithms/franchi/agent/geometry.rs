//! Freezing the team's geometry (n̂, Σ‖ẑ_i‖²) when the spin ends, only if it is plausible, and
//! the team's averages of the fitted constants.

use super::*;

/// The windows over which the team's ⟨‖ẑ_i‖²⟩ and 1/n are averaged to be checked and frozen
/// (s): long enough to average the noise of a few tracker time constants (0.2 s in
/// `FRANCHI_NOISY`), short enough that the last two fit in the half of the settle window after
/// a membership change that follows the centroid's restart (2.5 s of the default 5 s): the
/// window before last must not reach back into the restart's transient.
pub(super) const GEOMETRY_WINDOW_S: f64 = 0.5;

/// How far the team's ⟨‖ẑ_i‖²⟩, averaged over a window, may move from one window to the next at
/// the end of the spin and still count as settled. Velocity noise moves it: each ‖ẑ_i‖²
/// fluctuates by 2‖z_i‖·δz (δz ≈ 1 cm at σ = 0.01 m/s), and a one-round-per-step consensus
/// averages a moving input only partly (values at single steps moved by up to 5.5 % on a
/// 20-robot circulant {2, 3} at σ = 0.01, and more at 0.02). A centroid that has not converged
/// moves it by tens of percent.
const MOVED_ZSQ: f64 = 0.15;

impl FranchiAgent {
    /// Freezes n̂ and Σ‖ẑ_i‖² when the spin phase ends (both are constants).
    pub(super) fn freeze_geometry(&mut self, edges: &mut [FranchiEdge]) {
        if !self.pairs_fixed {
            // A pair whose relative velocity never carried a direction (a short baseline on a
            // slow spin, or below the noise gate) is dropped for good. Both ends see the same
            // ż_ij = −ż_ji, so both drop it at this same step: the centroid iteration stays
            // symmetric on the remaining edges.
            self.pairs_fixed = true;
            for p in edges.iter_mut().map(|e| &mut e.pair) {
                if p.d_m().is_none() {
                    p.exclude();
                }
            }
        }
        if self.s_hat.is_some() || self.omega.is_none() {
            return;
        }
        if self.geometry_refused.is_some() {
            return;
        }
        let mean = self.mean();
        let c = mean[7];
        if c <= 0.0 || !pairs(edges).any(|p| p.z_ij().is_some()) {
            // The spin is over and this robot has nothing to freeze: it will excite nothing,
            // and the team must know.
            self.mark_unfit();
            return;
        }
        {
            let n = 1.0 / c;
            // The last whole window's average (see `geometry_snap`); the instant's before one.
            let s_hat = n * self.geometry_last.map_or(mean[3], |(_, m3, _)| m3);
            if let Some(why) = self.implausible_geometry(n, s_hat) {
                // Frozen once, used by every later phase: a wrong n̂ or Σ‖ẑ_i‖² would scale
                // every force (a Σ̂ far too small spins the load up without bound). The robot
                // says so and excites nothing.
                self.geometry_refused = Some(why);
                self.mark_unfit();
                return;
            }
            self.n_hat = Some(n);
            self.s_hat = Some(s_hat);
            self.omega_ref = self.omega;
            self.decide_kinematics();
        }
    }

    pub(super) fn mark_unfit(&mut self) {
        self.unfit = true;
        self.unfit_at.get_or_insert(self.k);
    }

    /// Why n̂ and Σ̂ = n̂ ⟨‖ẑ‖²⟩ cannot be the team's, if they cannot: n is a whole number of
    /// robots, at least this one and its live neighbours; the sum holds this robot's own
    /// ‖ẑ_i‖²; and both team averages have settled over the last two windows (they
    /// still move when the kinematics have not converged).
    pub(super) fn implausible_geometry(&self, n: f64, s_hat: f64) -> Option<String> {
        let own = self.z_i().norm_squared();
        let moved = |now: f64, then: f64| (now - then).abs() / now.abs().max(1e-12);
        if let Some([all, kin]) = self.reach_last {
            if all != kin {
                return Some(format!(
                    "the links whose relative velocity carried a direction do not connect the team \
                     (through them this robot reaches robot {kin} at the least, through every link robot \
                     {all}): z_i and Σ‖z_i‖² would be each part's"
                ));
            }
        }
        if (n - n.round()).abs() > 0.05 || n.round() < f64::from(self.degree + 1) {
            return Some(format!(
                "n̂ = {n:.3} is not a whole team of at least {} robots",
                self.degree + 1
            ));
        }
        if s_hat < 0.95 * own {
            return Some(format!(
                "Σ‖ẑ_i‖² = {s_hat:.4} m² is below this robot's own ‖ẑ_i‖² = {own:.4} m²"
            ));
        }
        match (self.geometry_snap, self.geometry_last) {
            (Some((_, m3, m7)), Some((_, l3, l7)))
                if moved(l3, m3) > MOVED_ZSQ || moved(l7, m7) > 0.01 =>
            {
                Some(format!(
                    "the team averages were still moving (⟨‖ẑ‖²⟩ {m3:.4} → {l3:.4}, 1/n {m7:.4} → {l7:.4} over the last {GEOMETRY_WINDOW_S} s)"
                ))
            }
            _ => None,
        }
    }

    /// The team's average of a fitted constant (J⁻¹ at `at` = [`TEAM_J_INV`], m⁻¹ at
    /// [`TEAM_M_INV`]) over the robots that have fitted it, for a robot that has its own.
    ///
    /// Each robot fits J⁻¹ and m⁻¹ from its own measurements (ω̂, and v̂_C = v_Ci − ω(ẑ_i +
    /// ẑ_C)^⊥), so its noise and its own ẑ_i's error are in its fit: the error of ẑ_i turns
    /// with the body and leaks into the fit of the rotating excitation, a bias linear in
    /// δz_i. The team's mean cancels that to first order (Σ δz_i = 0: the ẑ_i are relative to
    /// their own centroid) and averages the noise over n robots: the local least squares
    /// combined by consensus (the average of the local estimates; with equal excitation at
    /// every robot it is the team's least squares to first order).
    pub(super) fn team_average(&self, local: Option<f64>, at: usize) -> Option<f64> {
        let local = local?;
        let m = self.mean();
        let (sum, count) = (m[at], m[at + 1]);
        let avg = sum / count;
        Some(if count > 0.0 && avg.is_finite() && avg > 0.0 {
            avg
        } else {
            local
        })
    }
}
