//! What every robot does on its own (variant B of the equations page, §10): its filtered
//! dynamics and prediction error (22)–(27), its block of the least squares (32)–(33), its
//! operational-space inertia Λ̂_i and rate, and — once the coordinator has answered — its block
//! of the control law (42)–(47).
//!
//! Since Y_1 = diag(Y_1i) and Γ_1(0) is block-diagonal, (32)–(33) are exactly N independent
//! least squares, one per robot (the page, §6): no robot's model ever leaves it.
//!
//! **Redundant arms** [reconstruction, §9; the arms have a free base and three links,
//! n_i = 5 > 3]: J_i⁻¹ becomes the Ĥ-weighted right inverse J̄ = Ĥ⁻¹Jᵀ Λ̂, Λ̂ = (J Ĥ⁻¹ Jᵀ)⁻¹,
//! and J_i^{−T} becomes J̄ᵀ (= J^{−T} when J is square). Then J̄ᵀĤ = Λ̂J, so the robot's
//! dynamics give exactly F_i = J̄ᵀ(τ_i − N̂_1i − ε_1i) − Λ̂ J q̈_i (ε_1i its unfiltered
//! prediction residual), and the derivation of (56)–(63) goes through with
//!
//!   τ_i = J_iᵀ[Λ̂_i(ā_i − J̇_i q̇_i) + μ_i − ρ_i/λ_f] + N̂_1i + τ_N,i + Y_1f,i π̂̇_i/λ_f,
//!
//! ρ_i = d(J̄_iᵀ)/dt e_p1,i (the redundant form of the page's (1/λ_f) J̇ᵀ s term: for square J,
//! −Jᵀρ = J̇ᵀ s), and the null-space term τ_N = (Ĥ − JᵀΛ̂J) q̈_N, which J̄ᵀ annihilates, so the
//! task equation never sees it.

use super::dense;
use super::filter::{FilteredRegression, LeastSquares, prior_gamma};
use super::msg::Uplink;
use super::spec::{LeastSquaresPrior, PredictiveAdaptiveGains};
use crate::agent::ArmSense;
use crate::model::{ArmModel, MAX_DOF};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// The rate k_b (s⁻¹) at which a braking robot drives its tool twist to rest ([`Robot::brake`]).
/// The tool's computed torque brakes only its own operational inertia Λ̂_i, and the load, with
/// a crashed arm limp on it, is about as heavy again along the move (a 26 kg arm behind or in
/// front of a 3 kg load, against the survivors' Λ̂ of ≈ 26 kg for the arm along the move and a
/// few kg across): the load then decelerates at ≈ k_b ΣΛ̂/(ΣΛ̂ + m_load + m_limp) ≈ k_b/2.
/// 40 s⁻¹ = 2 × the PD's k_v brings that to ≈ 20 s⁻¹: from 0.55 m/s the load goes on 3.1 cm
/// after a leaf's crash (5.8 cm at 20 s⁻¹; measured, `tests/predictive_adaptive.rs`). An
/// acceleration gain: stable for k_b·dt < 2 whatever the arm (0.04 at dt = 1 ms), and half the
/// wrists' lowest contact mode (≈ 80 rad/s).
pub const BRAKE_RATE: f64 = 40.0;

/// What a robot is built from: its own model (exact kinematics, wrong dynamics), the gains,
/// the prior of its least squares.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotConfig {
    pub model: ArmModel,
    pub gains: PredictiveAdaptiveGains,
    pub prior: LeastSquaresPrior,
    pub adapt: bool,
}

/// The region C_r with a margin [planar choice]: an estimate is admissible at q iff
/// Ĥ(q; π̂) ⪰ κ M(q; π̂(0)), i.e. it claims at least this fraction of the initial model's inertia
/// in every direction. Positive definiteness alone (the paper's C_r) admits Ĥ as close to
/// singular as rounding allows, and Ĥ⁻¹, Λ̂ with it.
pub const INERTIA_MARGIN: f64 = 0.1;

/// Step of the central difference along q̇ of the Ṁ q̇ regressor: Y is a smooth trigonometric
/// polynomial in q, so the O(h²) truncation is ~1e-12 and the rounding ε|Y|/h ~ 1e-9.
const FD_STEP: f64 = 1e-6;

/// One robot's own estimator and controller.
pub struct Robot {
    cfg: RobotConfig,
    dt_s: f64,
    dof: usize,
    filt: FilteredRegression,
    ls: LeastSquares,
    /// π̂(0): always admissible, the model used when π̂ is not at this q.
    pi0: DVector<f64>,
    /// J at the previous sample (the wrench of [t_{k−1}, t_k] acts through ½(J_{k−1} + J_k)).
    j_last: Option<DMatrix<f64>>,
    /// θ₀: the arm joints' first reading, the null-space posture.
    q_rest: Option<Vec<f64>>,
    /// This step's reading and results.
    pub(super) q: Vec<f64>,
    pub(super) qd: Vec<f64>,
    /// J_i (3 × dof).
    j: DMatrix<f64>,
    jdot_qd: Vector3<f64>,
    h_hat: DMatrix<f64>,
    lambda: Matrix3<f64>,
    n_hat: DVector<f64>,
    pub(super) e_p1: DVector<f64>,
    pi_dot: DVector<f64>,
    rho: Vector3<f64>,
    pub(super) uplink: Uplink,
    /// Updates refused because π̂ would have left C_r at the current q.
    pub(super) rejected: u64,
    /// Steps at which π̂ (admissible where it was learned) was not at the current q, so the
    /// control matrices used π̂(0) instead.
    pub(super) fallbacks: u64,
}

/// The upper triangle (00, 01, 02, 11, 12, 22) of a symmetric 3 × 3.
#[must_use]
pub fn pack_sym(m: &Matrix3<f64>) -> [f64; 6] {
    [
        m[(0, 0)],
        0.5 * (m[(0, 1)] + m[(1, 0)]),
        0.5 * (m[(0, 2)] + m[(2, 0)]),
        m[(1, 1)],
        0.5 * (m[(1, 2)] + m[(2, 1)]),
        m[(2, 2)],
    ]
}

#[must_use]
pub fn unpack_sym(v: &[f64; 6]) -> Matrix3<f64> {
    Matrix3::new(v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5])
}

impl Robot {
    #[must_use]
    pub fn new(cfg: RobotConfig, dt_s: f64) -> Self {
        let dof = cfg.model.dof();
        let np = cfg.model.n_params();
        let pi0 = cfg.model.params();
        let gamma0 = prior_gamma(&pi0, cfg.prior.rel, cfg.prior.robot_weight);
        Self {
            filt: FilteredRegression::new(cfg.gains.lambda_f, dt_s, dof, np),
            ls: LeastSquares::new(pi0.clone(), gamma0),
            pi0,
            j_last: None,
            q_rest: None,
            q: vec![0.0; dof],
            qd: vec![0.0; dof],
            j: DMatrix::zeros(3, dof),
            jdot_qd: Vector3::zeros(),
            h_hat: DMatrix::identity(dof, dof),
            lambda: Matrix3::identity(),
            n_hat: DVector::zeros(dof),
            e_p1: DVector::zeros(dof),
            pi_dot: DVector::zeros(np),
            rho: Vector3::zeros(),
            uplink: Uplink {
                step: 0,
                pose: [0.0; 3],
                twist: [0.0; 3],
                wrench: [0.0; 3],
                lambda: [0.0; 6],
                lambda_dot: [0.0; 6],
                s: [0.0; 3],
            },
            rejected: 0,
            fallbacks: 0,
            dof,
            dt_s,
            cfg,
        }
    }

    /// π̂_i.
    #[must_use]
    pub fn pi_hat(&self) -> &DVector<f64> {
        &self.ls.theta
    }

    /// tr Γ_1i: shrinks as information accumulates.
    #[must_use]
    pub fn gamma_trace(&self) -> f64 {
        self.ls.gamma.trace()
    }

    /// The regressors of one reading, all from [`ArmModel::regressor`], which is linear in its
    /// last two arguments:
    /// - Y_k = Y(q, 0, 0, e_k), so that M(q; π) e_k = Y_k π for any π: every Ĥ below (π̂,
    ///   π̂(0), a proposed π̂, π̂̇) costs matrix–vector products only;
    /// - Z_k = Y(q, q̇, e_k, 0), so that (C(q, q̇; π) + F_v) e_k = Z_k π;
    /// - Y_p = Σ_k q̇_k Y_k (Y_p π = M q̇, the momentum) and Y_n = Σ_k q̇_k Z_k (Y_n π = C q̇ +
    ///   F_v q̇ = N_1);
    /// - Y_r = Y_n − Y_Ṁ with Y_Ṁ π = Ṁ q̇ by a central difference of Y(·, 0, 0, q̇) along q̇,
    ///
    /// so that Y_1 π = d/dt(Y_p π) + Y_r π (the page, §4).
    fn regressors(&self, q: &[f64], qd: &[f64]) -> Regressors {
        let m = &self.cfg.model;
        let dof = self.dof;
        let zero = [0.0; MAX_DOF];
        let zero = &zero[..dof];
        let mut e = [0.0; MAX_DOF];
        let mut basis = Vec::with_capacity(dof);
        let mut coriolis = Vec::with_capacity(dof);
        for k in 0..dof {
            e.fill(0.0);
            e[k] = 1.0;
            basis.push(m.regressor(q, zero, zero, &e[..dof]));
            coriolis.push(m.regressor(q, qd, &e[..dof], zero));
        }
        let np = m.n_params();
        let (mut yp, mut yn) = (DMatrix::zeros(dof, np), DMatrix::zeros(dof, np));
        for ((b, c), v) in basis.iter().zip(&coriolis).zip(qd) {
            dense::axpy(&mut yp, *v, b);
            dense::axpy(&mut yn, *v, c);
        }
        let qp: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + FD_STEP * b).collect();
        let qm: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a - FD_STEP * b).collect();
        let mut yr = yn.clone();
        dense::axpy(&mut yr, -0.5 / FD_STEP, &m.regressor(&qp, zero, zero, qd));
        dense::axpy(&mut yr, 0.5 / FD_STEP, &m.regressor(&qm, zero, zero, qd));
        Regressors {
            basis,
            coriolis,
            yp,
            yn,
            yr,
        }
    }

    /// One sensor reading at step `step`: (22)–(27), (32)–(33), Λ̂_i, dΛ̂_i/dt, s_i, ρ_i, and
    /// the uplink. `sense.tau_applied` is τ over [t_{k−1}, t_k], `sense.wrench_on_load` F_i over
    /// the same interval.
    pub fn sense(&mut self, sense: &ArmSense, step: u8) {
        let dof = self.dof;
        self.q.copy_from_slice(&sense.q[..dof]);
        self.qd.copy_from_slice(&sense.qd[..dof]);
        let (q, qd) = (self.q.clone(), self.qd.clone());
        if self.q_rest.is_none() {
            self.q_rest = Some(q.clone());
        }
        let model = &self.cfg.model;
        self.j = DMatrix::from_column_slice(3, dof, model.jacobian(&q).as_slice());
        let f = DVector::from_column_slice(&sense.wrench_on_load);
        // (22)–(26): the generalized force of the last interval, τ − JᵀF with J at mid-interval.
        let mut j_mid = self.j.clone();
        if let Some(jl) = &self.j_last {
            dense::blend(&mut j_mid, 0.5, 0.5, jl);
        }
        let u =
            DVector::from_column_slice(&sense.tau_applied[..dof]) - dense::tr_mul_vec(&j_mid, &f);
        self.j_last = Some(self.j.clone());
        let reg = self.regressors(&q, &qd);
        self.filt.step(&reg.yp, &reg.yr, &u);
        // (27): e_p1 = τ_f − (JᵀF)_f − Y_1f π̂.
        self.e_p1 = self.filt.prediction_error(&self.ls.theta);
        // (32)–(33), refused if π̂ would leave C_r at this q.
        self.pi_dot.fill(0.0);
        let h0 = reg.mass(&self.pi0);
        let admissible = |theta: &DVector<f64>| {
            let mut h = reg.mass(theta);
            dense::axpy(&mut h, -INERTIA_MARGIN, &h0);
            dense::is_positive_definite(&h)
        };
        let proposal = if self.cfg.adapt {
            self.ls.propose(self.filt.y_f(), &self.e_p1, self.dt_s)
        } else {
            None
        };
        let mut checked = false;
        if let Some(up) = proposal {
            if admissible(&up.theta) {
                self.pi_dot = (&up.theta - &self.ls.theta) / self.dt_s;
                self.ls.commit(up);
                checked = true;
            } else {
                self.rejected += 1;
            }
        }
        // The reading goes up whatever happens to the model below.
        let pose = model.tool_pose(&q);
        let twist = dense::mul_vec(&self.j, &DVector::from_column_slice(&qd));
        self.uplink.step = step;
        self.uplink.pose = pose;
        self.uplink.twist = [twist[0], twist[1], twist[2]];
        self.uplink.wrench = sense.wrench_on_load;
        // The control model: π̂, or π̂(0) where π̂ (admissible where it was learned) is not.
        let pi_ctrl = if checked || admissible(&self.ls.theta) {
            self.ls.theta.clone()
        } else {
            self.fallbacks += 1;
            self.pi_dot.fill(0.0);
            self.pi0.clone()
        };
        self.h_hat = reg.mass(&pi_ctrl);
        self.n_hat = dense::mul_vec(&reg.yn, &pi_ctrl);
        let Some(h_inv) = dense::spd_inverse(&self.h_hat) else {
            return;
        };
        // Λ̂ = (J Ĥ⁻¹ Jᵀ)⁻¹ (the tool's inertia) and J̄ᵀ = Λ̂ J Ĥ⁻¹.
        let jh = dense::mul(&self.j, &h_inv);
        let Some(lambda) = dense::spd_inverse(&dense::mul_tr(&jh, &self.j)) else {
            return;
        };
        let jbar_t = dense::mul(&lambda, &jh);
        let s = dense::mul_vec(&jbar_t, &self.e_p1);
        // J̇ and Ĥ̇ = C + Cᵀ + M(q; π̂̇) (Ṁ = C + Cᵀ for the Christoffel C; F_v cancels in
        // (C + F_v) + (C + F_v)ᵀ − 2F_v).
        let j_dot = jacobian_dot(model, &q, &qd);
        self.jdot_qd = model.jacobian_dot_qdot(&q, &qd);
        let mut c = reg.mass_like(&reg.coriolis, &pi_ctrl);
        let fo = model.n_params() - dof;
        for i in 0..dof {
            c[(i, i)] -= pi_ctrl[fo + i];
        }
        let mut h_dot = reg.mass(&self.pi_dot);
        dense::axpy(&mut h_dot, 1.0, &c);
        dense::axpy(&mut h_dot, 1.0, &c.transpose());
        // d(Λ̂⁻¹)/dt = J̇Ĥ⁻¹Jᵀ + JĤ⁻¹J̇ᵀ − JĤ⁻¹Ĥ̇Ĥ⁻¹Jᵀ; dΛ̂/dt = −Λ̂ d(Λ̂⁻¹)/dt Λ̂.
        let jdot_h = dense::mul(&j_dot, &h_inv);
        let jh_hdot_hinv = dense::mul(&dense::mul(&jh, &h_dot), &h_inv);
        let mut a_dot = dense::mul_tr(&jdot_h, &self.j);
        dense::axpy(&mut a_dot, 1.0, &dense::mul_tr(&jh, &j_dot));
        dense::axpy(&mut a_dot, -1.0, &dense::mul_tr(&jh_hdot_hinv, &self.j));
        let lambda_dot = -dense::mul(&dense::mul(&lambda, &a_dot), &lambda);
        // d(J̄ᵀ)/dt = dΛ̂/dt J Ĥ⁻¹ + Λ̂ J̇ Ĥ⁻¹ − Λ̂ J Ĥ⁻¹ Ĥ̇ Ĥ⁻¹, and ρ = d(J̄ᵀ)/dt e_p1.
        let mut rate = jdot_h;
        dense::axpy(&mut rate, -1.0, &jh_hdot_hinv);
        let mut jbar_t_dot = dense::mul(&lambda_dot, &jh);
        dense::axpy(&mut jbar_t_dot, 1.0, &dense::mul(&lambda, &rate));
        let rho = dense::mul_vec(&jbar_t_dot, &self.e_p1);
        self.rho = Vector3::new(rho[0], rho[1], rho[2]);
        self.lambda = Matrix3::from_column_slice(lambda.as_slice());
        self.uplink.lambda = pack_sym(&self.lambda);
        self.uplink.lambda_dot = pack_sym(&Matrix3::from_column_slice(lambda_dot.as_slice()));
        self.uplink.s = [s[0], s[1], s[2]];
    }

    /// The brake, from this robot's own readings only [not in the paper: what a robot does
    /// without an answer]: ā_i = −k_b ż_i, ż_i = J_i q̇_i its measured tool twist, and μ_i = 0,
    /// through the same computed torque as [`Robot::torque`] ([`BRAKE_RATE`]: k_b). Computed
    /// torque makes the tool's rate J q̈ = ā + Λ̂⁻¹(μ − F), F its wrench on the load, so every
    /// tool decays towards rest while the load, which feels only the wrists, is dragged to rest
    /// with them. μ = 0 lets the squeeze go (the desired internal wrenches balance only with
    /// every arm pushing) and leaves each tool compliant to what the others do, so whatever
    /// internal force is left relaxes (measured: ≈ 0.1 N once at rest); asking μ = F instead
    /// (cancelling the load's push) brakes as fast but holds the arms' disagreement as a squeeze
    /// for good (measured: 23–60 N after a leaf's crash). Zero acceleration is not a brake:
    /// computed torque for ā = 0 keeps the tool's velocity. Nothing pulls a braked tool back:
    /// with no gravity in the plane and no position target it holds where it came to rest.
    #[must_use]
    pub fn brake(&self) -> [f64; MAX_DOF] {
        let v = Vector3::from(self.uplink.twist);
        self.torque(&(-BRAKE_RATE * v), &Vector3::zeros())
    }

    /// Block i of (42)–(47) for the coordinator's (ā_i, μ_i): see the module doc.
    #[must_use]
    pub fn torque(&self, accel: &Vector3<f64>, wrench: &Vector3<f64>) -> [f64; MAX_DOF] {
        let g = &self.cfg.gains;
        let dof = self.dof;
        let task = self.lambda * (accel - self.jdot_qd) + wrench - self.rho / g.lambda_f;
        let mut tau = dense::tr_mul_vec(&self.j, &DVector::from_column_slice(task.as_slice()))
            + &self.n_hat
            + dense::mul_vec(self.filt.y_f(), &self.pi_dot) / g.lambda_f;
        // §9: the arm's self-motion, q̈_N = −k_v q̇ − k_p (θ − θ₀) on the arm joints, through
        // Ĥ − JᵀΛ̂J = Ĥ(I − J̄J).
        let nb = self.cfg.model.n_base();
        let rest = self.q_rest.as_deref().unwrap_or(&self.q);
        let qdd_n = DVector::from_fn(dof, |i, _| {
            let p = if i >= nb {
                g.k_null_p * (self.q[i] - rest[i])
            } else {
                0.0
            };
            -g.k_null_v * self.qd[i] - p
        });
        let lam = DMatrix::from_column_slice(3, 3, self.lambda.as_slice());
        let mut proj = self.h_hat.clone();
        dense::axpy(
            &mut proj,
            -1.0,
            &dense::tr_mul(&self.j, &dense::mul(&lam, &self.j)),
        );
        tau += dense::mul_vec(&proj, &qdd_n);
        let mut out = [0.0; MAX_DOF];
        out[..dof].copy_from_slice(tau.as_slice());
        out
    }
}

/// The regressors of one reading (see [`Robot::regressors`]).
struct Regressors {
    basis: Vec<DMatrix<f64>>,
    coriolis: Vec<DMatrix<f64>>,
    yp: DMatrix<f64>,
    yn: DMatrix<f64>,
    yr: DMatrix<f64>,
}

impl Regressors {
    /// M(q; π) for any π: column k = Y_k π.
    fn mass(&self, pi: &DVector<f64>) -> DMatrix<f64> {
        self.mass_like(&self.basis, pi)
    }

    /// The matrix whose column k is cols[k] π.
    fn mass_like(&self, cols: &[DMatrix<f64>], pi: &DVector<f64>) -> DMatrix<f64> {
        let dof = cols.len();
        let mut out = Vec::with_capacity(dof * dof);
        for b in cols {
            out.extend_from_slice(dense::mul_vec(b, pi).as_slice());
        }
        DMatrix::from_vec(dof, dof, out)
    }
}

/// J̇(q, q̇) of the tool, analytic: the tip's Jacobian is B + Σ_j l_j E_j with E_j = n_j s_j, so
/// J̇ = Σ_j l_j Ė_j with Ė_j = −φ̇_j u_j s_j ([`crate::model::kinematics`]); the angle row is
/// constant.
fn jacobian_dot(model: &ArmModel, q: &[f64], qd: &[f64]) -> DMatrix<f64> {
    let f = model.frames(q);
    let rate = crate::model::kinematics::link_rates(&f, qd);
    let mut jd = DMatrix::zeros(3, model.dof());
    for (j, link) in model.links.iter().enumerate() {
        let w = -link.length_m * rate[j] * f.axis[j];
        for c in f.n_base..=f.n_base + j {
            jd[(0, c)] += w.x;
            jd[(1, c)] += w.y;
        }
    }
    jd
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::arm::tests::{all_arms, axpy, random_vec};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The analytic J̇ against a central difference of J along q̇, and J̇ q̇ against the model's.
    #[test]
    fn jacobian_dot_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(60);
        let h = 1e-6;
        for arm in all_arms(60) {
            let q = random_vec(arm.dof(), 3.0, &mut rng);
            let qd = random_vec(arm.dof(), 2.0, &mut rng);
            let fd =
                (arm.jacobian(&axpy(&q, h, &qd)) - arm.jacobian(&axpy(&q, -h, &qd))) / (2.0 * h);
            let jd = jacobian_dot(&arm, &q, &qd);
            let fd = DMatrix::from_column_slice(3, arm.dof(), fd.as_slice());
            // Central differences: ~1e-9 (as the model's own Jacobian test).
            assert!((&jd - fd).amax() < 1e-7);
            let v = dense::mul_vec(&jd, &DVector::from_column_slice(&qd));
            assert!(
                (v - DVector::from_column_slice(arm.jacobian_dot_qdot(&q, &qd).as_slice())).amax()
                    < 1e-12
            );
        }
    }

    /// The regressor columns give M, C and N_1 for any π, as the model computes them.
    #[test]
    fn regressor_columns_give_the_model_matrices() {
        let mut rng = ChaCha8Rng::seed_from_u64(61);
        for arm in all_arms(61) {
            let dof = arm.dof();
            let cfg = RobotConfig {
                model: arm.clone(),
                gains: PredictiveAdaptiveGains::default(),
                prior: LeastSquaresPrior::default(),
                adapt: true,
            };
            let r = Robot::new(cfg, 1e-3);
            let q = random_vec(dof, 3.0, &mut rng);
            let qd = random_vec(dof, 2.0, &mut rng);
            let pi = DVector::from_vec(random_vec(arm.n_params(), 2.0, &mut rng));
            let reg = r.regressors(&q, &qd);
            let (mut m, mut c) = (DMatrix::zeros(dof, dof), DMatrix::zeros(dof, dof));
            arm.mass_matrix_into(&q, pi.as_slice(), &mut m);
            arm.coriolis_into(&q, &qd, pi.as_slice(), &mut c);
            assert!((reg.mass(&pi) - &m).amax() < 1e-12);
            let fo = arm.n_params() - dof;
            let cf = &c + DMatrix::from_fn(dof, dof, |i, j| if i == j { pi[fo + i] } else { 0.0 });
            assert!((reg.mass_like(&reg.coriolis, &pi) - cf).amax() < 1e-12);
            let qdv = DVector::from_column_slice(&qd);
            assert!((&reg.yp * &pi - &m * &qdv).amax() < 1e-12);
            // Y_r π = −Cᵀ q̇ + F_v q̇ (the page, §4), the difference to ~1e-9.
            let fq = DVector::from_fn(dof, |i, _| pi[fo + i] * qd[i]);
            assert!((&reg.yr * &pi - (-c.transpose() * &qdv + fq)).amax() < 1e-7);
        }
    }
}
