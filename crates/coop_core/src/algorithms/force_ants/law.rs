//! The Force-ANTS laws, as pure functions of what one robot measures.
//!
//! **Derived, not transcribed** (the papers' equations were not available; see
//! `docs/reproductions/force-ants.md`). What the papers state, and these laws reproduce: the
//! followers sense the load's motion at their own attachment points and "correct their own
//! force through a feedback law" that makes "all robots' forces align to the same direction
//! exponentially fast", at a rate that "increases linearly with the number of robots"; the
//! consensus uses "velocity and acceleration measurements" (DARS 2014); a kinematic variant
//! applies each follower's force "along the direction of the movement of the object" (ICRA
//! 2016).
//!
//! **Consensus.** A translating load of mass M on viscous ground c obeys M a = Σ_j f_j − c v:
//! its motion at any attachment point shows every robot the team's total force,
//! S = M a + c v. A follower that takes its peers to push as it does reads the leader's force
//! off it, f̂_L = S − (N − 1) f_i, and moves its own force towards that:
//!
//! ```text
//! ḟ_i = γ (f̂_L − f_i) = γ (M a_i + c v_i − N f_i) = γ Σ_j (f_j − f_i)
//! ```
//!
//! — consensus on the complete graph, with the load as the channel. Every disagreement mode of
//! the complete graph's Laplacian has eigenvalue N, so any two robots' forces converge as
//! e^(−γ N t): linear in N. The leader runs the same law and steers the synchronised team
//! ("a leader robot then steers the forces of the synchronized group"): it adds
//! u = k_s (v_des − v_L) to the rate of its force, the team's total force changes at exactly u,
//! and every robot carries 1/N of it — the leader's push amplified N times. Sampled (forces
//! held over a step, the load's velocity read at its start, explicit viscous friction as in the
//! plant): S_i is exactly the last step's total force and the disagreement shrinks by
//! (1 − γ N dt) per step, so γ N dt < 1.
//!
//! **Kinematic.** ḟ_i = (u_i − f_i)/τ with u_i = F̄ v_i / max(‖v_i‖, v₀): each follower turns
//! and scales its force towards F̄ along the velocity it measures (below v₀, linearly less).
//! Followers that measure the same velocity agree at the rate 1/τ, whatever N.

use nalgebra::Vector2;

/// The team's total force over the last step as robot i's own velocity readings show it:
/// S_i = M (v_i[k] − v_i[k−1]) / dt + c v_i[k−1] (exact for a translating load under explicit
/// viscous friction; a rotating load adds its point's centripetal and tangential terms).
#[must_use]
pub fn total_force_seen(
    mass_kg: f64,
    viscous_n_s_per_m: f64,
    v_now_m_s: &Vector2<f64>,
    v_prev_m_s: &Vector2<f64>,
    dt_s: f64,
) -> Vector2<f64> {
    (v_now_m_s - v_prev_m_s) * (mass_kg / dt_s) + v_prev_m_s * viscous_n_s_per_m
}

/// One sampled consensus step: f_i[k] = f_i[k−1] + γ dt (S_i − N f_i[k−1]).
#[must_use]
pub fn consensus_step(
    f_prev_n: &Vector2<f64>,
    total_seen_n: &Vector2<f64>,
    n: usize,
    gain_per_s: f64,
    dt_s: f64,
) -> Vector2<f64> {
    f_prev_n + (total_seen_n - f_prev_n * n as f64) * (gain_per_s * dt_s)
}

/// How much of the team's force vanished in the last step, as robot i's readings show it (N):
/// D = −(ΔS_k − ΔS_{k−1})·Ŝ_{k−1}, ΔS_k = S_i[k] − S_i[k−1], along the previous total.
///
/// Whatever the forces (synchronised or not), a translating team whose robots all run the law
/// with the right count changes its total force each step by the leader's steering only
/// (Σ_j Δf_j = γ dt (n S − N Σ_j f_j) + u dt = u dt when N = n), which moves smoothly: the change
/// of that change is second order in dt. A robot that crash-stops takes its whole force out of
/// the total within one step, an impulse of −Σ f_crashed; in a synchronised team every robot
/// pushes the mean share ‖S‖/N̂ along S, so D N̂ / ‖S_{k−1}‖ counts the crashed robots — the
/// same count at every robot, the leader included (its own force sits off the share while it
/// steers). Zero while the total is zero.
///
/// Why a count is needed at all: summed over the live robots, the consensus moves the total by
/// γ (n S − N̂ Σ f_j) = γ (n − N̂) S — zero while every robot counts the team right (N̂ = n), a
/// leak of γ (N̂ − n) S once N̂ is stale, and the total, which integrates the leader's steering,
/// no longer does: the speed settles at k_s v_des / (k_s + γ (N̂ − n) c) (half the goal for one
/// robot of seven at γ = 0.5 s⁻¹, k_s = M/2, c = M·1 s⁻¹). In the steady state no follower can
/// tell: it sees S and f_i, and "N̂ robots at S/N̂ each" reads the same to it as "n < N̂ robots,
/// the leader carrying the rest". Only the crash itself shows, as this impulse. With every
/// survivor counting it, N̂ = n again, the synchronised forces hold (S − N̂ f_i = 0), the total
/// integrates the steering again and the speed returns to v_des; the law in a run without a
/// crash is the law without the count (d never reaches half a share).
#[must_use]
pub fn total_drop(
    total_now_n: &Vector2<f64>,
    total_prev_n: &Vector2<f64>,
    change_prev_n: &Vector2<f64>,
) -> f64 {
    let norm = total_prev_n.norm();
    if norm > 0.0 {
        -((total_now_n - total_prev_n) - change_prev_n).dot(total_prev_n) / norm
    } else {
        0.0
    }
}

/// The signed angle (rad) from one velocity reading to the next, or 0 when either is slower
/// than `min_speed_m_s` (its direction is then noise). Summed, it is the net angle the
/// robot's point velocity has turned (exact unwrapping while a step turns it less than π).
#[must_use]
pub fn turn(v_prev_m_s: &Vector2<f64>, v_m_s: &Vector2<f64>, min_speed_m_s: f64) -> f64 {
    let floor = min_speed_m_s.max(f64::MIN_POSITIVE);
    if v_prev_m_s.norm() < floor || v_m_s.norm() < floor {
        return 0.0;
    }
    let cross = v_prev_m_s.x * v_m_s.y - v_prev_m_s.y * v_m_s.x;
    cross.atan2(v_prev_m_s.dot(v_m_s))
}

/// The kinematic target u = F̄ v / max(‖v‖, v₀).
#[must_use]
pub fn kinematic_target(v_m_s: &Vector2<f64>, force_n: f64, min_speed_m_s: f64) -> Vector2<f64> {
    let speed = v_m_s.norm().max(min_speed_m_s);
    if speed > 0.0 {
        v_m_s * (force_n / speed)
    } else {
        Vector2::zeros()
    }
}

/// One sampled kinematic step, exact for the first-order lag over a held target:
/// f[k] = f[k−1] + (1 − e^(−dt/τ)) (u − f[k−1]).
#[must_use]
pub fn kinematic_step(
    f_prev_n: &Vector2<f64>,
    target_n: &Vector2<f64>,
    time_s: f64,
    dt_s: f64,
) -> Vector2<f64> {
    let g = if time_s > 0.0 {
        -(-dt_s / time_s).exp_m1()
    } else {
        1.0
    };
    f_prev_n + (target_n - f_prev_n) * g
}

/// The consensus leader's steering, added to the rate of its force: k_s (v_des − v_L). Every
/// robot's force is pulled to the team's mean at the rate γ N, and the team's total force
/// moves only by what the leader adds (Σ_j ḟ_j = γ Σ_j (S − N f_j) + u = u for a translating
/// load), so the total force integrates the leader's velocity error: M v̈ + c v̇ + k_s v = k_s v_des.
#[must_use]
pub fn steer(v_des_m_s: &Vector2<f64>, v_m_s: &Vector2<f64>, gain_n_per_m: f64) -> Vector2<f64> {
    (v_des_m_s - v_m_s) * gain_n_per_m
}

/// The kinematic leader's force: velocity feedback towards its goal, f_L = k_L (v_des − v_L), at most
/// `max_n` long.
#[must_use]
pub fn leader_force(
    v_des_m_s: &Vector2<f64>,
    v_m_s: &Vector2<f64>,
    gain_n_s_m: f64,
    max_n: Option<f64>,
) -> Vector2<f64> {
    let f = (v_des_m_s - v_m_s) * gain_n_s_m;
    match max_n {
        Some(m) if f.norm() > m => f * (m / f.norm()),
        _ => f,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sampled consensus through the load is exactly complete-graph consensus: with the
    /// total force read from the load's exact motion, every follower-follower difference
    /// shrinks by (1 − γ N dt) per step and the followers' mean approaches the leader's force.
    #[test]
    fn the_load_carries_a_complete_graph_consensus() {
        let (m, c, dt, gamma) = (20.0, 5.0, 0.01, 0.5);
        let n = 10;
        let f_leader = Vector2::new(1.0, 0.5);
        let mut f: Vec<Vector2<f64>> = (0..n - 1)
            .map(|i| Vector2::new((i as f64).sin(), (i as f64 * 0.7).cos()))
            .collect();
        let mut v = Vector2::new(0.05, -0.02);
        let spread = |f: &[Vector2<f64>]| (f[0] - f[1]).norm();
        let s0 = spread(&f);
        let steps = 40;
        for _ in 0..steps {
            // The plant: forces held over the step, explicit viscous friction.
            let total: Vector2<f64> = f.iter().sum::<Vector2<f64>>() + f_leader;
            let v_next = v + (total - v * c) * (dt / m);
            let seen = total_force_seen(m, c, &v_next, &v, dt);
            assert!((seen - total).norm() < 1e-12 * total.norm().max(1.0));
            for fi in &mut f {
                *fi = consensus_step(fi, &seen, n, gamma, dt);
            }
            v = v_next;
        }
        let rate = 1.0 - gamma * n as f64 * dt;
        let expected = s0 * rate.powi(steps);
        assert!(
            (spread(&f) - expected).abs() < 1e-9 * s0,
            "{} vs {expected}",
            spread(&f)
        );
        // The mean's error shrinks by (1 − γ dt) per step only.
        let mean: Vector2<f64> = f.iter().sum::<Vector2<f64>>() / (n - 1) as f64;
        assert!((mean - f_leader).norm() < (1.0 - gamma * dt).powi(steps) * 3.0);
    }

    /// With the leader running the law and steering, the team's total force moves by exactly
    /// the leader's u·dt per step, and every follower-follower difference still shrinks by
    /// (1 − γ N dt).
    #[test]
    fn the_leader_steers_the_total_and_the_team_stays_synchronised() {
        let (m, c, dt, gamma, k_s) = (10.0, 10.0, 0.01, 1.0, 5.0);
        let n = 8;
        let v_des = Vector2::new(0.2, 0.0);
        let mut f: Vec<Vector2<f64>> = (0..n)
            .map(|i| Vector2::new((i as f64 * 1.3).cos(), (i as f64 * 0.4).sin()))
            .collect();
        let mut v = Vector2::zeros();
        let s0 = (f[1] - f[2]).norm();
        for _ in 0..30 {
            let total: Vector2<f64> = f.iter().sum();
            let v_next = v + (total - v * c) * (dt / m);
            let seen = total_force_seen(m, c, &v_next, &v, dt);
            let u = steer(&v_des, &v_next, k_s);
            for (i, fi) in f.iter_mut().enumerate() {
                *fi = consensus_step(fi, &seen, n, gamma, dt);
                if i == 0 {
                    *fi += u * dt;
                }
            }
            let after: Vector2<f64> = f.iter().sum();
            assert!((after - total - u * dt).norm() < 1e-12);
            v = v_next;
        }
        let expected = s0 * (1.0 - gamma * n as f64 * dt).powi(30);
        assert!(((f[1] - f[2]).norm() - expected).abs() < 1e-9 * s0);
    }

    /// A steered, synchronised team of 8: without a crash the impulse reads (almost) zero at
    /// every step; when two robots stop pushing it reads 2 shares exactly at the step their
    /// force leaves the total, and, once the survivors count 6, the speed returns to v_des
    /// (with N = 8 kept, it would settle at k_s v_des / (k_s + 2 γ c)).
    #[test]
    fn a_crash_shows_as_whole_shares_and_the_recount_restores_the_goal() {
        let (m, c, dt, gamma, k_s) = (10.0, 10.0, 0.01, 1.0, 5.0);
        let v_des = Vector2::new(0.2, 0.0);
        for recount in [true, false] {
            let mut f = [Vector2::zeros(); 8];
            let mut alive = [true; 8];
            let mut count = 8;
            let mut v = Vector2::zeros();
            let (mut prev, mut change): (Option<Vector2<f64>>, Option<Vector2<f64>>) = (None, None);
            for step in 0..6000 {
                if step == 2000 {
                    alive[3] = false;
                    alive[5] = false;
                }
                let total: Vector2<f64> = f
                    .iter()
                    .zip(alive)
                    .filter(|(_, a)| *a)
                    .map(|(f, _)| f)
                    .sum();
                let v_next = v + (total - v * c) * (dt / m);
                let seen = total_force_seen(m, c, &v_next, &v, dt);
                if let (Some(p), Some(ch)) = (prev, change) {
                    let d = total_drop(&seen, &p, &ch) * count as f64 / p.norm();
                    if step == 2000 {
                        assert!((d - 2.0).abs() < 1e-4, "{d}"); // the crashed pair sat 4e-6 of a share off the mean (the steering)
                        if recount {
                            count = 6;
                        }
                    } else if step > 100 && step != 2001 {
                        assert!(d.abs() < 0.05, "step {step}: {d}");
                    }
                }
                change = prev.map(|p| seen - p);
                prev = Some(seen);
                let u = steer(&v_des, &v_next, k_s);
                for (i, fi) in f.iter_mut().enumerate() {
                    *fi = consensus_step(fi, &seen, count, gamma, dt);
                    if i == 0 {
                        *fi += u * dt;
                    }
                }
                v = v_next;
            }
            let stale = k_s * v_des.x / (k_s + 2.0 * gamma * c);
            let want = if recount { v_des.x } else { stale };
            assert!(
                (v.x - want).abs() < 1e-3 * want,
                "recount {recount}: {} vs {want}",
                v.x
            );
        }
    }

    #[test]
    fn the_turn_is_the_signed_angle_between_readings_and_nothing_near_rest() {
        let a = turn(&Vector2::new(1.0, 0.0), &Vector2::new(0.0, 2.0), 0.01);
        assert!((a - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let b = turn(&Vector2::new(1.0, 0.0), &Vector2::new(1.0, -1.0), 0.01);
        assert!((b + std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        assert_eq!(
            turn(&Vector2::new(0.001, 0.0), &Vector2::new(0.0, 1.0), 0.01),
            0.0
        );
    }

    #[test]
    fn the_kinematic_target_points_along_the_velocity_and_fades_at_rest() {
        let u = kinematic_target(&Vector2::new(3.0, 4.0), 2.0, 0.1);
        assert!((u - Vector2::new(1.2, 1.6)).norm() < 1e-12);
        let slow = kinematic_target(&Vector2::new(0.01, 0.0), 2.0, 0.1);
        assert!((slow - Vector2::new(0.2, 0.0)).norm() < 1e-12);
        assert_eq!(
            kinematic_target(&Vector2::zeros(), 2.0, 0.0),
            Vector2::zeros()
        );
        let f = kinematic_step(&Vector2::zeros(), &Vector2::new(1.0, 0.0), 0.5, 0.5);
        assert!((f.x - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
    }

    #[test]
    fn the_leader_saturates() {
        let f = leader_force(&Vector2::new(1.0, 0.0), &Vector2::zeros(), 10.0, Some(2.0));
        assert!((f - Vector2::new(2.0, 0.0)).norm() < 1e-12);
        let g = leader_force(&Vector2::new(1.0, 0.0), &Vector2::new(0.5, 0.0), 2.0, None);
        assert!((g - Vector2::new(1.0, 0.0)).norm() < 1e-12);
    }
}
