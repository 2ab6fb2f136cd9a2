//! Every estimate predicted to the current step: ẑ_i (the centroid iteration less its drift,
//! smoothed and then frozen in the body frame), the body's turn between steps, ω̂ and ẑ_C.

use super::*;

impl FranchiAgent {
    /// ẑ_i: the centroid iteration's x_i less the team's mean of x_i. The iteration keeps
    /// Σ x_i = 0 only while every exchange is applied at both ends with exactly opposite
    /// z_ij = −z_ji: a message lost in one direction, or two ends' slightly different ẑ_ij,
    /// moves Σ x_i, and every x_i carries the common drift. Its mean is a team average like
    /// the others, by push-sum with running sums (drop-proof), taken in the body frame of the
    /// last restart (where the drift barely moves) and turned to now.
    ///
    /// Once tracking starts it is frozen in the body frame (the robot's own turn since its last
    /// centroid restart), as ẑ_C is: with ω^d = 0 the axes are no longer measured, every robot
    /// turns its own by its own ω̂, and the iteration, fed with ẑ_ij and ẑ_ji that no longer agree,
    /// drifts (at σ = 0.01 m/s, 1.5 → 5 cm over 20 s of tracking); frozen, ẑ_i turns with the
    /// integral of the robot's unfiltered ω (a random walk of its noise), and no pair's axis
    /// noise reaches it while ω falls to zero.
    ///
    /// Between the spin and tracking it is the iteration's value averaged in the body frame over
    /// [`Z_I_SMOOTH_S`] (z_i is fixed in the body): the iteration passes on the noise of every
    /// ẑ_ij it is fed, and the average keeps a third of it, at the cost of the body frame's
    /// own drift over that time (the integral of the unfiltered ω's noise: ≈ 2 mm at σ = 0.01
    /// m/s).
    pub(super) fn z_i(&self) -> Vector2<f64> {
        if let Some(z) = self.zi_frozen_body.or(self.zi_smooth_body) {
            return self.body_turn * z;
        }
        self.z_i_raw()
    }

    /// The centroid iteration's ẑ_i less its drift, unaveraged.
    pub(super) fn z_i_raw(&self) -> Vector2<f64> {
        self.centroid.estimate() - self.drift_in_world
    }

    /// Averages ẑ_i in the body frame once n̂ and Σ‖ẑ_i‖² are frozen (see [`FranchiAgent::z_i`]).
    pub(super) fn smooth_z_i(&mut self) {
        if self.s_hat.is_none() || self.zi_frozen_body.is_some() {
            self.zi_smooth_body = None;
            return;
        }
        let raw = self.body_turn.inverse() * self.z_i_raw();
        let a = self.sh.zi_smooth_gain;
        self.zi_smooth_body = Some(self.zi_smooth_body.map_or(raw, |z| z + a * (raw - z)));
    }

    /// A vector of step s, in the body frame of the last centroid restart (the body's turn from s
    /// to now, then back by the robot's summed turn).
    pub(super) fn to_body(&self, s: u64, v: Vector2<f64>) -> Vector2<f64> {
        self.body_turn.inverse() * (Rotation2::new(self.turn(s, self.k)) * v)
    }

    /// How the robot turns its estimates from one step to another: by the step's unfiltered
    /// least-squares ω where it has one (its noise integrates to a random walk of the heading,
    /// a tracker's lag to a bias: while ω falls from the spin to zero as tracking starts, a
    /// 0.2 s tracker left every ẑ_i 1.5 cm behind at σ = 0.01 m/s), and the tracker's rate for
    /// the steps ahead of the last one processed.
    pub(super) fn turner(&self) -> Turner {
        Turner {
            omega: self
                .omega_raw
                .filter(|_| self.s_done.is_some())
                .or(self.omega),
            rate: self.omega_filter.rate(),
            at: self.s_done,
            dt_s: self.sh.dt_s,
        }
    }

    pub(super) fn turn(&self, from: u64, to: u64) -> f64 {
        self.turner().turn(from, to)
    }

    /// ω̂ extrapolated from step s_done to the current step.
    pub(super) fn omega_now(&self) -> Option<f64> {
        let ahead = (self.k - self.s_done?) as f64 * self.sh.dt_s;
        Some(self.omega? + self.omega_filter.rate() * ahead)
    }

    /// z_C at step s (= `s_done`): the observer while identifying; afterwards its frozen
    /// body-frame value, turned as ẑ_i is (z_C is fixed in the body).
    pub(super) fn z_c(&self) -> Option<Vector2<f64>> {
        if let (Some(z), Some(s)) = (self.zc_frozen_body, self.s_done) {
            return Some(Rotation2::new(self.turn(self.k, s)) * (self.body_turn * z));
        }
        (self.observer_steps > 0).then(|| Vector2::from(self.observer.z_c()))
    }
}
