//! What the coordinating robot adds (variant B of the equations page, §10): from every robot's
//! uplink, the load's pose and twist, the load's filtered dynamics and least squares (28)–(31),
//! (34)–(35), Â (47) and its rate, the internal-force split (49) and integral (43), and the
//! load-level part of (44)–(45); it answers each robot with (ā_i, μ_i).
//!
//! It knows only the grasp geometry of each robot (r_i^b, ψ_i in the load frame), the
//! reference, the desired internal wrenches and its first guess of the load — never a robot's
//! model. Its memory, computation and traffic are O(N): centralized, and measured as such.

use super::dense;
use super::filter::{FilteredRegression, LeastSquares, prior_gamma};
use super::load::{self, LoadModel, grasp_block, grasp_block_dot, perp, rot};
use super::msg::Uplink;
use super::robot::unpack_sym;
use super::spec::{LeastSquaresPrior, PredictiveAdaptiveGains};
use crate::algorithms::el_observer::spec::MoveSpec;
use nalgebra::{DVector, Matrix3, Vector2, Vector3};

/// Where robot i holds the load: its grasp point r_i^b relative to O and the angle ψ_i of its
/// tool's x axis, both in the load's body frame (the scenario's `attach_m`, `grasp_angle_rad`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspGeometry {
    pub r_body_m: Vector2<f64>,
    pub psi_rad: f64,
}

/// What the coordinator is built from besides its own robot's config.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinatorConfig {
    /// One entry per robot, by id.
    pub grasps: Vec<GraspGeometry>,
    /// F_I,d per robot: body frame, moment about O (sums to zero).
    pub internal_wrench_desired: Vec<Vector3<f64>>,
    pub reference: MoveSpec,
    pub gains: PredictiveAdaptiveGains,
    pub prior: LeastSquaresPrior,
    pub adapt: bool,
    /// P̂_2(0) = (m, h_x, h_y, I_O).
    pub load_guess: [f64; 4],
    /// Rounds per control step: the last one is when the coordinator answers with whatever
    /// uplinks it has (the scenario's `rounds_per_step`).
    pub rounds_per_step: u32,
}

/// The coordinator's estimator and load-level controller.
pub struct Coordinator {
    pub(super) cfg: CoordinatorConfig,
    dt_s: f64,
    filt: FilteredRegression,
    ls: LeastSquares,
    /// P̂_2(0), the reference of C_r's margin.
    p0: DVector<f64>,
    /// ∫e_f in the load frame (block i: (Rᵀf, τ^c)), kept in 𝒩(G_b).
    xi_body: Vec<Vector3<f64>>,
    /// F_I,d per robot in the load frame with the moment about the grasp point.
    f_int_d_grasp_body: Vec<Vector3<f64>>,
    /// (G_b G_bᵀ)⁻¹ of the body-frame grasp matrix, for the projection onto 𝒩(G_b).
    ggt_body_inv: Matrix3<f64>,
    phi_last: Option<f64>,
    // This step's results (probes).
    pub(super) z: Vector3<f64>,
    pub(super) e: Vector3<f64>,
    pub(super) e_dot: Vector3<f64>,
    pub(super) e_p2: Vector3<f64>,
    /// F_I,i of every robot as split by (49), world frame, moment about O.
    pub(super) f_int_at_o: Vec<Vector3<f64>>,
    /// P̂_2 updates refused because P̂_2 would have left C_r.
    pub(super) rejected: u64,
}

/// One robot's answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    pub accel: Vector3<f64>,
    pub wrench: Vector3<f64>,
}

fn wrap(a: f64) -> f64 {
    a.sin().atan2(a.cos())
}

impl Coordinator {
    #[must_use]
    pub fn new(cfg: CoordinatorConfig, dt_s: f64) -> Self {
        let n = cfg.grasps.len();
        let p0 = DVector::from_column_slice(&cfg.load_guess);
        let mut gamma0 = prior_gamma(&p0, cfg.prior.rel, cfg.prior.load_weight);
        // ĥ(0) = 0 has no magnitude to scale: expect the centre of mass within the grasp
        // polygon, δh = rel · m̂(0) · max |r_i^b|.
        let reach = cfg
            .grasps
            .iter()
            .map(|g| g.r_body_m.norm())
            .fold(0.0, f64::max);
        for k in 1..3 {
            if cfg.load_guess[k] == 0.0 {
                let d = cfg.prior.rel * cfg.load_guess[0] * reach;
                gamma0[(k, k)] = gamma0[(k, k)].max(d * d / cfg.prior.load_weight);
            }
        }
        let f_int_d_grasp_body = cfg
            .internal_wrench_desired
            .iter()
            .zip(&cfg.grasps)
            .map(|(w, g)| {
                // τ^c = τ^O − r × f: rotation-invariant, so in the body frame too.
                let r = g.r_body_m;
                Vector3::new(w.x, w.y, w.z - (r.x * w.y - r.y * w.x))
            })
            .collect();
        let ggt_body: Matrix3<f64> = cfg
            .grasps
            .iter()
            .map(|g| {
                let t = grasp_block(g.r_body_m);
                t * t.transpose()
            })
            .sum();
        Self {
            filt: FilteredRegression::new(cfg.gains.lambda_f, dt_s, 3, 4),
            ls: LeastSquares::new(p0.clone(), gamma0),
            p0,
            xi_body: vec![Vector3::zeros(); n],
            f_int_d_grasp_body,
            // GGᵀ = [[N I, Σr^⊥], [Σr^⊥ᵀ, N + Σ|r|²]], det ≥ N³ > 0 (the page, §3).
            ggt_body_inv: ggt_body.try_inverse().unwrap_or_else(Matrix3::zeros),
            phi_last: None,
            z: Vector3::zeros(),
            e: Vector3::zeros(),
            e_dot: Vector3::zeros(),
            e_p2: Vector3::zeros(),
            f_int_at_o: vec![Vector3::zeros(); n],
            rejected: 0,
            dt_s,
            cfg,
        }
    }

    #[must_use]
    pub fn n(&self) -> usize {
        self.cfg.grasps.len()
    }

    /// P̂_2.
    #[must_use]
    pub fn p2_hat(&self) -> &DVector<f64> {
        &self.ls.theta
    }

    #[must_use]
    pub fn gamma_trace(&self) -> f64 {
        self.ls.gamma.trace()
    }

    /// The load's pose and twist from the robots' tool poses and twists [planar choice]:
    /// φ = circular mean of φ_i − ψ_i, x_O = mean(p_i − R(φ) r_i^b), and their derivative,
    /// ω = mean ω_i, ẋ_O = mean(v_i − ω (R r_i^b)^⊥), so that ė is the derivative of e. With the
    /// grasp points' mean at O (the tests' grasps) x_O is the tools' centroid, and the wrists'
    /// deflections under internal forces (which sum to zero) cancel from it.
    fn load_state(&mut self, ups: &[Uplink]) -> (Vector3<f64>, Vector3<f64>) {
        let n = ups.len() as f64;
        let (mut s, mut c) = (0.0, 0.0);
        for (u, g) in ups.iter().zip(&self.cfg.grasps) {
            let a = u.pose[2] - g.psi_rad;
            s += a.sin();
            c += a.cos();
        }
        let mean = s.atan2(c);
        let near = self.phi_last.unwrap_or(0.0);
        let phi = near + wrap(mean - near);
        self.phi_last = Some(phi);
        let r = rot(phi);
        let mut x = Vector2::zeros();
        let mut omega = 0.0;
        for u in ups {
            omega += u.twist[2] / n;
        }
        let mut v = Vector2::zeros();
        for (u, g) in ups.iter().zip(&self.cfg.grasps) {
            let rb = r * g.r_body_m;
            x += (Vector2::new(u.pose[0], u.pose[1]) - rb) / n;
            v += (Vector2::new(u.twist[0], u.twist[1]) - omega * perp(rb)) / n;
        }
        (Vector3::new(x.x, x.y, phi), Vector3::new(v.x, v.y, omega))
    }

    /// One step at time `t_s` from every robot's uplink (in id order): the answers, in id order.
    pub fn compute(&mut self, t_s: f64, ups: &[Uplink]) -> Vec<Command> {
        let n = self.n();
        let g = self.cfg.gains;
        let dt = self.dt_s;
        let (z, zd) = self.load_state(ups);
        self.z = z;
        let (phi, v, omega) = (z.z, Vector2::new(zd.x, zd.y), zd.z);
        let rq = rot(phi);
        let r: Vec<Vector2<f64>> = self.cfg.grasps.iter().map(|gr| rq * gr.r_body_m).collect();
        let t: Vec<Matrix3<f64>> = r.iter().map(|r| grasp_block(*r)).collect();
        let t_dot: Vec<Matrix3<f64>> = r.iter().map(|r| grasp_block_dot(*r, omega)).collect();
        let f: Vec<Vector3<f64>> = ups.iter().map(|u| Vector3::from(u.wrench)).collect();
        // W = G F (12) and (GGᵀ)⁻¹. F_i is the wrist's mean over [t_{k−1}, t_k]; T_i is taken
        // at t_k, which moves r_i × f_i by O(ω dt) relative to mid-interval (≤ 2e-3 here).
        let w_load: Vector3<f64> = t.iter().zip(&f).map(|(t, f)| t * f).sum();
        let ggt: Matrix3<f64> = t.iter().map(|t| t * t.transpose()).sum();
        let ggt_inv = ggt.try_inverse().unwrap_or_else(Matrix3::zeros);
        // (28)–(31) and (34)–(35), refused if P̂_2 would leave C_r.
        let yp = load::momentum_regressor(phi, v, omega);
        let yr = load::rest_regressor(phi, v, omega);
        self.filt
            .step(&yp, &yr, &DVector::from_column_slice(w_load.as_slice()));
        let e_p2 = self.filt.prediction_error(&self.ls.theta);
        self.e_p2 = Vector3::new(e_p2[0], e_p2[1], e_p2[2]);
        let mut p2_dot = DVector::zeros(4);
        let proposal = if self.cfg.adapt {
            self.ls.propose(self.filt.y_f(), &e_p2, dt)
        } else {
            None
        };
        if let Some(up) = proposal {
            if load::admissible(&up.theta, &self.p0) {
                p2_dot = (&up.theta - &self.ls.theta) / dt;
                self.ls.commit(up);
            } else {
                self.rejected += 1;
            }
        }
        let lm = LoadModel::new(&self.ls.theta, &p2_dot, phi, omega);
        // Â = Σ T_i Λ̂_i T_iᵀ + Ŝ (47), its rate, w = G J⁻ᵀ e_p1 + e_p2 and σ_G = Ġ J⁻ᵀ e_p1.
        let mut a_hat = dense::m3(&lm.s);
        let mut a_hat_dot = dense::m3(&lm.s_dot);
        let mut w = self.e_p2;
        let mut sigma_g = Vector3::zeros();
        for i in 0..n {
            let (ti, ti_dot) = (dense::m3(&t[i]), dense::m3(&t_dot[i]));
            let lam = dense::m3(&unpack_sym(&ups[i].lambda));
            let lam_dot = dense::m3(&unpack_sym(&ups[i].lambda_dot));
            let tl = dense::m3_mul(&ti, &lam);
            dense::m3_axpy(&mut a_hat, 1.0, &dense::m3_mul_tr(&tl, &ti));
            let parts = [
                dense::m3_mul_tr(&dense::m3_mul(&ti_dot, &lam), &ti),
                dense::m3_mul_tr(&dense::m3_mul(&ti, &lam_dot), &ti),
                dense::m3_mul_tr(&tl, &ti_dot),
            ];
            for p in &parts {
                dense::m3_axpy(&mut a_hat_dot, 1.0, p);
            }
            w += Vector3::from(dense::m3_vec(&ti, &ups[i].s));
            sigma_g += Vector3::from(dense::m3_vec(&ti_dot, &ups[i].s));
        }
        let a_hat = Matrix3::from_column_slice(&a_hat);
        let a_hat_dot = Matrix3::from_column_slice(&a_hat_dot);
        let a_inv_w = a_hat.try_inverse().map_or_else(Vector3::zeros, |a| a * w);
        // (16), z̈* = z̈_d − K_v ė − K_p e.
        let rf = self.cfg.reference.at(t_s);
        let (zd_ref, zdd_ref) = (Vector3::from(rf.vel), Vector3::from(rf.acc));
        let mut e = z - Vector3::from(rf.pos);
        e.z = wrap(e.z);
        let e_dot = zd - zd_ref;
        self.e = e;
        self.e_dot = e_dot;
        let kp = Vector3::new(g.k_p, g.k_p, g.k_p_phi);
        let kv = Vector3::new(g.k_v, g.k_v, g.k_v_phi);
        let z_star = zdd_ref - kv.component_mul(&e_dot) - kp.component_mul(&e);
        // (49): F_I,i = F_i − T_iᵀ (GGᵀ)⁻¹ W, e_f,i = F_I,i − F_I,d,i; the integral of (43) in
        // the load frame (the page, §7, missing (57)), projected onto 𝒩(G_b).
        let y = ggt_inv * w_load;
        let qrot = |v: &Vector3<f64>| {
            let f = rq * Vector2::new(v.x, v.y);
            Vector3::new(f.x, f.y, v.z)
        };
        let qrot_t = |v: &Vector3<f64>| {
            let f = rq.transpose() * Vector2::new(v.x, v.y);
            Vector3::new(f.x, f.y, v.z)
        };
        let mut f_int_d = Vec::with_capacity(n);
        for i in 0..n {
            let f_int = f[i] - t[i].transpose() * y;
            let fd = qrot(&self.f_int_d_grasp_body[i]);
            self.xi_body[i] += dt * qrot_t(&(f_int - fd));
            self.f_int_at_o[i] = t[i] * f_int;
            f_int_d.push(fd);
        }
        self.project_integral();
        // β = (GGᵀ)⁻¹[Ŝ z̈* + N̂_2 + (1/λ_f)(Y_2f P̂̇_2 + Ȧ̂ Â⁻¹ w − σ_G)] (44)–(45a).
        let y2f_pdot = self.filt.y_f() * &p2_dot;
        let corr =
            Vector3::new(y2f_pdot[0], y2f_pdot[1], y2f_pdot[2]) + a_hat_dot * a_inv_w - sigma_g;
        let beta = ggt_inv * (lm.s * z_star + lm.n2 + corr / g.lambda_f);
        (0..n)
            .map(|i| {
                let centripetal = t_dot[i].transpose() * zd;
                Command {
                    accel: t[i].transpose() * z_star + centripetal,
                    wrench: f_int_d[i] - g.k_i * qrot(&self.xi_body[i]) + t[i].transpose() * beta,
                }
            })
            .collect()
    }

    /// ξ ← ξ − G_bᵀ(G_bG_bᵀ)⁻¹G_b ξ: removes the part of the integral that would move the
    /// load (rounding, and e_f split with a slightly wrong φ).
    fn project_integral(&mut self) {
        let gx: Vector3<f64> = self
            .cfg
            .grasps
            .iter()
            .zip(&self.xi_body)
            .map(|(g, x)| grasp_block(g.r_body_m) * x)
            .sum();
        let y = self.ggt_body_inv * gx;
        for (g, x) in self.cfg.grasps.iter().zip(self.xi_body.iter_mut()) {
            *x -= grasp_block(g.r_body_m).transpose() * y;
        }
    }
}
