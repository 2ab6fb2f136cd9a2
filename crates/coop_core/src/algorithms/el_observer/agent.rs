//! One robot of the distributed-observer paper, planar (`docs/reproductions/el-observer-equations.md`
//! gives every equation in the plane; the numbers below are the paper's).
//!
//! Each step: the finite-time estimate of the reference (14)–(15), the global state observer
//! (17)–(18), then the adaptive law (24)–(26) with the null-space term (50) and, in the
//! interaction case, the momentum-observer estimate of the internal wrench (36)–(40) and the
//! interaction control (41)–(45). The robot knows its own arm (kinematics exactly, dynamics
//! with an error), the load's geometry and mass (Assumption 3.4), the team size N and, if it is
//! a leader, the reference; it hears only its neighbours.

use super::msg::ElObserverMsg;
use super::spec::{ElObserverGains, ElObserverMode, KinematicDtau, MoveSpec};
use super::task;
use crate::agent::{Agent, AgentContext, ArmSense, Command, Local, ProbeSpec};
use crate::blocks::finite_time::FiniteTimeEstimate;
use crate::ids::RobotId;
use crate::model::{ArmModel, MAX_DOF, MAX_PARAMS};
use crate::net::{Inbox, Outbox};
use crate::warning::Report;
use nalgebra::{DMatrix, DVector, Vector2, Vector3};

/// What one robot is built from besides its context: the scenario's `el_observer` section
/// resolved for this robot.
#[derive(Debug, Clone, PartialEq)]
pub struct ElObserverConfig {
    pub mode: ElObserverMode,
    pub gains: ElObserverGains,
    pub kinematic_dtau: KinematicDtau,
    /// Team size N: every robot estimates every robot's pose.
    pub n: usize,
    /// The reference, for a leader (b_i = 1) only.
    pub reference: Option<MoveSpec>,
    /// The robot's own model: exact kinematics, dynamic parameters with an error.
    pub model: ArmModel,
    /// Offset from the tool frame to the load point p_o, in the tool frame (as the robot
    /// believes it), and the angle of the load frame relative to the tool.
    pub rho_in_tool_m: Vector2<f64>,
    pub load_angle_in_tool_rad: f64,
    /// Desired internal wrench (world frame, at p_o).
    pub internal_wrench_desired: [f64; 3],
    /// The load's mass and inertia about p_o as the robot knows them.
    pub object_mass_kg: f64,
    pub object_inertia_kg_m2: f64,
    /// Steps without a message after which a neighbour is taken to have crashed (derived from
    /// the channel like franchi's `silence_for`: a live neighbour is that silent with
    /// probability ≤ 10⁻¹²).
    pub silence_steps: u64,
}

/// The robot's kinematics at one reading, at the load point (option V of the equations page).
struct Kin {
    /// x_i: pose of p_o from this robot's joints.
    x: Vector3<f64>,
    /// J_i (3 × dof) of x_i, and J̇_i.
    j: DMatrix<f64>,
    j_dot: DMatrix<f64>,
    /// ρ = R(φ_tool) ρ_e: tool point to p_o, world frame.
    rho: Vector2<f64>,
}

pub struct ElObserverAgent {
    id: usize,
    neighbors: Vec<RobotId>,
    dt_s: f64,
    cfg: ElObserverConfig,
    /// π̂_i of (25).
    pi_hat: DVector<f64>,
    /// (14)–(15): the estimate ⁱζ, ⁱζ̇ of ζ_d = σ̇_d + k_c σ_d.
    reference: FiniteTimeEstimate,
    /// (17): ⁱx̂ ∈ ℝ^{3N}.
    x_hat: Vec<f64>,
    /// The latest message of each neighbour (a dropped message leaves the previous one).
    heard: Vec<Option<ElObserverMsg>>,
    /// Block i of J_σ† ⁱγ and of J_σ† ⁱγ̇: the velocity this robot is asked to give p_o.
    w: [f64; 3],
    w_dot: [f64; 3],
    /// Interaction: the force integral u_f (41), the momentum observer's state (36).
    u_f: [f64; 3],
    momentum0: Option<Vector3<f64>>,
    momentum_integral: Vector3<f64>,
    theta: Vector3<f64>,
    /// The arm joints' configuration the null-space term keeps (the first reading).
    q_rest: Option<[f64; MAX_DOF]>,
    sense: Option<ArmSense>,
    t_s: f64,
    /// The load angle of the last reading, to unwrap the next one.
    phi_last: Option<f64>,
    /// This step's kinematics, from `sense`.
    kin: Option<Kin>,
    /// Steps at which J_i Jᵢᵀ could not be inverted: the robot applied nothing (reported).
    singular_steps: u64,
    // Probes.
    x_meas: Vector3<f64>,
    h_int_hat: Vector3<f64>,
    kappa: f64,
    q_err_norm: f64,
    /// Scratch for the consensus sums.
    s: Vec<f64>,
    s_dot: Vec<f64>,
    x_hat_dot: Vec<f64>,
    /// The step of the current reading, and the step each neighbour was last heard at.
    step: u64,
    last_heard: Vec<u64>,
    /// The team has stopped (a neighbour fell silent here, or a neighbour said so): the robot
    /// holds the load where it is.
    stopped: bool,
    /// Whether this robot saw the silence itself (else it heard of it), and whether its
    /// reference is frozen where the team stopped.
    saw_silence: bool,
    frozen: bool,
}

/// A planar arm's joint-limit criterion (50) has no limits to keep away from: the planar
/// arms have none. It keeps the redundant joints near their first configuration instead,
/// with this half-range (rad).
const REST_HALF_RANGE_RAD: f64 = std::f64::consts::PI;

/// The rate k_b (s⁻¹) of a stopped robot's brake. Stopped, a robot's law (24)–(26) is given
/// ẋ_r = ẋ_i and ẍ_r = −k_b ẋ_i, ẋ_i = J_i q̇_i its own measured load-point velocity, and
/// Δτ_i = 0: then q̃_σ has no task part, and τ = Y π̂ is computed torque for the load point's
/// velocity to decay at k_b — a damping through the arm's model M̂ (≈ 400 N·s/m on a 20 kg
/// base at 20 s⁻¹) where the velocity feedback k_q alone is 8 N·s/m (a 2.5 s time constant, and
/// the swing and creep the first stop showed). Stable for k_b·dt < 2 whatever the arm (an
/// acceleration, like predictive_adaptive's K_v, whose 20 s⁻¹ it takes); far below the
/// wrists' contact modes (≈ 80–260 rad/s). From 0.45 m/s (the fastest move the studies draw)
/// the load point goes on ≈ |ẋ_i|/k_b = 2.2 cm and falls under 1 cm/s after
/// ln(0.45/0.01)/k_b = 0.19 s, each robot from when it learns of the stop; nothing pulls it
/// back, so it holds where it came to rest.
pub const BRAKE_RATE: f64 = 20.0;

/// The fraction of the explicit-feedback stability limit (k·dt/m < 2) that k_q + κ may use.
pub const KAPPA_STABILITY: f64 = 1.5;

impl ElObserverAgent {
    #[must_use]
    pub fn new(ctx: &AgentContext, cfg: ElObserverConfig) -> Self {
        let m = task::task_dim(cfg.mode, cfg.n);
        let g = cfg.gains;
        Self {
            id: ctx.id as usize,
            neighbors: ctx.neighbors.clone(),
            dt_s: ctx.dt_s,
            pi_hat: cfg.model.params(),
            reference: FiniteTimeEstimate::new(vec![0.0; m], g.k_1, g.k_2, g.boundary_layer),
            x_hat: vec![0.0; 3 * cfg.n],
            heard: vec![None; ctx.neighbors.len()],
            w: [0.0; 3],
            w_dot: [0.0; 3],
            u_f: [0.0; 3],
            momentum0: None,
            momentum_integral: Vector3::zeros(),
            theta: Vector3::zeros(),
            q_rest: None,
            sense: None,
            t_s: 0.0,
            phi_last: None,
            kin: None,
            singular_steps: 0,
            x_meas: Vector3::zeros(),
            h_int_hat: Vector3::zeros(),
            kappa: 0.0,
            q_err_norm: 0.0,
            s: vec![0.0; m],
            s_dot: vec![0.0; m],
            x_hat_dot: vec![0.0; 3 * cfg.n],
            step: 0,
            last_heard: vec![0; ctx.neighbors.len()],
            stopped: false,
            saw_silence: false,
            frozen: false,
            cfg,
        }
    }

    /// A neighbour silent for more than `silence_steps` has crashed: what it last said no longer
    /// counts (its ζ and x̂ would pull the survivors' estimates to a dead robot's values for
    /// good), and the team stops. Why stop rather than go on: the reference is known to the
    /// leaders only, and the survivors' laws are written for N arms carrying the load (the
    /// internal-force share (38) divides by N, the task (46)–(49) names every arm); a crashed
    /// arm stays on the load, limp. Holding the load where it is, is what every survivor can do
    /// from what it knows, and it says so.
    fn watch_neighbours(&mut self) {
        for k in 0..self.neighbors.len() {
            let silent = self.step.saturating_sub(self.last_heard[k]);
            if silent > self.cfg.silence_steps && self.heard[k].is_some() {
                self.heard[k] = None;
                self.stopped = true;
                self.saw_silence = true;
            }
        }
    }

    fn m(&self) -> usize {
        self.reference.zeta.len()
    }

    /// x_i, J_i and J̇_i at the load point from the measured joints: x_i = (p_tool + ρ,
    /// φ_tool + φ_off), J_i = [[I₂, ρ^⊥], [0, 1]] J_tool. J̇ by a central difference of J along
    /// q̇ (exact to O(h²) ≈ 1e-12 relative: J is smooth and cheap).
    fn kinematics(&self, q: &[f64], qd: &[f64]) -> Kin {
        let a = &self.cfg.model;
        let pose = a.tool_pose(q);
        let (s, c) = pose[2].sin_cos();
        let re = self.cfg.rho_in_tool_m;
        let rho = Vector2::new(c * re.x - s * re.y, s * re.x + c * re.y);
        let at = |q: &[f64]| -> DMatrix<f64> {
            let jt = a.jacobian(q);
            let (s, c) = a.tool_pose(q)[2].sin_cos();
            let rho = Vector2::new(c * re.x - s * re.y, s * re.x + c * re.y);
            let mut j = DMatrix::from_iterator(3, q.len(), jt.iter().copied());
            for k in 0..q.len() {
                let jphi = j[(2, k)];
                j[(0, k)] += -rho.y * jphi;
                j[(1, k)] += rho.x * jphi;
            }
            j
        };
        let h = 1e-6;
        let qp: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + h * b).collect();
        let qm: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a - h * b).collect();
        let j_dot = (at(&qp) - at(&qm)) / (2.0 * h);
        // Every robot must report the same angle for the same load: the raw φ_tool + φ_off
        // differs between robots by multiples of 2π. Unwrap it continuously against the last
        // reading, the first one taken in (−π, π].
        let raw = pose[2] + self.cfg.load_angle_in_tool_rad;
        let near = self.phi_last.unwrap_or(0.0);
        let d = raw - near;
        let phi = near + d.sin().atan2(d.cos());
        Kin {
            x: Vector3::new(pose[0] + rho.x, pose[1] + rho.y, phi),
            j: at(q),
            j_dot,
            rho,
        }
    }

    /// ζ_d and ζ̇_d of a leader at t (σ_d = [σ₁,d; 0] in the kinematic case).
    fn zeta_d(&self, r: &MoveSpec, t_s: f64, out: &mut [f64], out_dot: &mut [f64]) {
        let k_c = self.cfg.gains.k_c;
        out.fill(0.0);
        out_dot.fill(0.0);
        let s = r.at(t_s);
        for c in 0..3 {
            out[c] = s.vel[c] + k_c * s.pos[c];
            out_dot[c] = s.acc[c] + k_c * s.vel[c];
        }
    }

    /// The first reading: ⁱx̂(0) puts every robot where this one measures the load point
    /// (option V: they coincide up to geometry errors; the robot knows nothing better), and
    /// ⁱζ(0) = k_c J_σ ⁱx̂(0), so ⁱγ(0) = 0: no motion before information arrives.
    fn initialise(&mut self, x: &Vector3<f64>) {
        for j in 0..self.cfg.n {
            for c in 0..3 {
                self.x_hat[3 * j + c] = x[c];
            }
        }
        let mut s = vec![0.0; self.m()];
        task::apply(self.cfg.mode, &self.x_hat, &mut s);
        for (z, s) in self.reference.zeta.iter_mut().zip(&s) {
            *z = self.cfg.gains.k_c * s;
        }
    }

    /// The wrench on the load at p_o from the wrist reading (moment about the tool point):
    /// h_i = (f, τ − ρ × f).
    fn wrench_at_load_point(h_tip: &[f64; 3], rho: &Vector2<f64>) -> Vector3<f64> {
        Vector3::new(
            h_tip[0],
            h_tip[1],
            h_tip[2] - (rho.x * h_tip[1] - rho.y * h_tip[0]),
        )
    }
}

impl Agent for ElObserverAgent {
    type Msg = ElObserverMsg;
    type Edge = ();

    fn edge(&self, _neighbor: crate::ids::RobotId) {}
    const PROBES: &'static [ProbeSpec] = &[];

    fn probe_specs(n: usize) -> Vec<ProbeSpec> {
        super::probes::specs(n)
    }

    /// Reads the sensors and computes this step's kinematics once, for the exchange and the
    /// law alike.
    fn sense(&mut self, _edges: &mut [()], local: &Local) {
        self.t_s = local.t_s;
        self.step = local.step;
        self.sense = local.arm;
        self.kin = local
            .arm
            .map(|a| self.kinematics(&a.q[..a.dof], &a.qd[..a.dof]));
        if let Some(k) = &self.kin {
            self.phi_last = Some(k.x[2]);
        }
    }

    /// (15), (17)–(18): one consensus round on the reference estimate and the global state.
    fn exchange(
        &mut self,
        _edges: &mut [()],
        round: u32,
        inbox: &Inbox<'_, ElObserverMsg>,
        out: &mut Outbox<'_, ElObserverMsg>,
    ) {
        for (from, msg) in inbox.iter() {
            if let Ok(k) = self.neighbors.binary_search(&from) {
                if msg.x_hat.len() == self.x_hat.len() && msg.zeta.len() == self.m() {
                    self.last_heard[k] = self.step;
                    self.stopped |= msg.stop;
                    // Reuse the neighbour's buffers: no allocation once every one was heard.
                    match &mut self.heard[k] {
                        Some(h) => h.clone_from(msg),
                        slot => *slot = Some(msg.clone()),
                    }
                }
            }
        }
        if round > 0 {
            return;
        }
        self.watch_neighbours();
        let (Some(sense), Some(x)) = (self.sense, self.kin.as_ref().map(|k| k.x)) else {
            return;
        };
        if self.q_rest.is_none() {
            self.q_rest = Some(sense.q);
            self.initialise(&x);
        }
        self.x_meas = x;
        let (n, m, i) = (self.cfg.n, self.m(), self.id);
        let g = self.cfg.gains;
        // (15): position- and velocity-level consensus errors, plus the reference for a leader.
        self.s.fill(0.0);
        self.s_dot.fill(0.0);
        for msg in self.heard.iter().flatten() {
            for c in 0..m {
                self.s[c] += msg.zeta[c] - self.reference.zeta[c];
                self.s_dot[c] += msg.zeta_dot[c] - self.reference.zeta_dot[c];
            }
        }
        if let Some(r) = self.cfg.reference {
            let mut zd = vec![0.0; m];
            let mut zd_dot = vec![0.0; m];
            self.zeta_d(&r, self.t_s, &mut zd, &mut zd_dot);
            for c in 0..m {
                self.s[c] += zd[c] - self.reference.zeta[c];
                self.s_dot[c] += zd_dot[c] - self.reference.zeta_dot[c];
            }
        }
        // (18): ⁱγ = ⁱζ − k_c J_σ ⁱx̂ and ⁱv = J_σ† ⁱγ; (17): ⁱx̂̇.
        let mut sigma = vec![0.0; m];
        task::apply(self.cfg.mode, &self.x_hat, &mut sigma);
        if self.stopped && !self.frozen {
            // Stopped: the reference is where the team is when it learns of the stop, at rest
            // (ⁱζ = k_c σ(ⁱx̂) held, ⁱζ̇ = 0): ⁱγ = k_c (σ_stop − σ(ⁱx̂)) then servoes the load
            // back to that point, as a reference that ended there would.
            for (z, s) in self.reference.zeta.iter_mut().zip(&sigma) {
                *z = g.k_c * s;
            }
            self.reference.zeta_dot.fill(0.0);
            self.frozen = true;
        }
        if self.frozen {
            self.s.fill(0.0);
            self.s_dot.fill(0.0);
        }
        let gamma: Vec<f64> = (0..m)
            .map(|c| self.reference.zeta[c] - g.k_c * sigma[c])
            .collect();
        for j in 0..n {
            let mut v = [0.0; 3];
            task::inverse_block(self.cfg.mode, n, &gamma, j, &mut v);
            for (c, v_c) in v.iter().enumerate() {
                let k = 3 * j + c;
                let mut cons = 0.0;
                for msg in self.heard.iter().flatten() {
                    cons += msg.x_hat[k] - self.x_hat[k];
                }
                if j == i {
                    cons += x[c] - self.x_hat[k];
                }
                self.x_hat_dot[k] = g.k_o * cons + v_c;
            }
            if j == i {
                self.w = v;
            }
        }
        // ⁱγ̇ = ⁱζ̇ − k_c J_σ ⁱx̂̇ (J_σ constant), and its block i.
        let mut sigma_dot = vec![0.0; m];
        task::apply(self.cfg.mode, &self.x_hat_dot, &mut sigma_dot);
        let gamma_dot: Vec<f64> = (0..m)
            .map(|c| self.reference.zeta_dot[c] - g.k_c * sigma_dot[c])
            .collect();
        task::inverse_block(self.cfg.mode, n, &gamma_dot, i, &mut self.w_dot);
        // Integrate and tell the neighbours.
        let dt = self.dt_s;
        if !self.frozen {
            self.reference.step(&self.s, &self.s_dot, dt);
        }
        for (x, xd) in self.x_hat.iter_mut().zip(&self.x_hat_dot) {
            *x += dt * xd;
        }
        out.broadcast(&ElObserverMsg {
            x_hat: self.x_hat.clone(),
            zeta: self.reference.zeta.clone(),
            zeta_dot: self.reference.zeta_dot.clone(),
            stop: self.stopped,
        });
    }

    /// (24)–(26) with (50), and (36)–(45) in the interaction case.
    fn act(&mut self, _edges: &mut [()]) -> Command {
        let Some(sense) = self.sense else {
            return Command::Idle;
        };
        let Some(kin) = self.kin.take() else {
            return Command::Idle;
        };
        let dof = sense.dof;
        let (q, qd) = (&sense.q[..dof], &sense.qd[..dof]);
        let g = self.cfg.gains;
        let dt = self.dt_s;
        let n = self.cfg.n as f64;
        let qd_v = DVector::from_column_slice(qd);
        let x_dot = &kin.j * &qd_v;
        let h_i = Self::wrench_at_load_point(&sense.wrench_on_load, &kin.rho);
        let x_dot3 = Vector3::new(x_dot[0], x_dot[1], x_dot[2]);
        // Stopped: the brake (see [`BRAKE_RATE`]) from the robot's own joints, not the team's
        // estimates — so there is no point the survivors can disagree about.
        let (mut x_r_dot, mut x_r_ddot) = if self.stopped {
            (x_dot3, -BRAKE_RATE * x_dot3)
        } else {
            (Vector3::from(self.w), Vector3::from(self.w_dot))
        };
        let mut dtau_wrench = Vector3::zeros();
        let mut h_err_plus = Vector3::zeros();
        match self.cfg.mode {
            ElObserverMode::Kinematic => {
                if self.cfg.kinematic_dtau == KinematicDtau::Wrench && !self.stopped {
                    dtau_wrench = h_i;
                }
            }
            ElObserverMode::Interaction => {
                // (36): θ_i = K (m − m₀ − ∫(θ_i + h_i)), m = M_o ẋ_o with ẋ_o = J_i q̇_i.
                let mo = Vector3::new(
                    self.cfg.object_mass_kg,
                    self.cfg.object_mass_kg,
                    self.cfg.object_inertia_kg_m2,
                );
                let momentum = mo.component_mul(&x_dot);
                let m0 = *self.momentum0.get_or_insert(momentum);
                self.theta = g.k_momentum * (momentum - m0 - self.momentum_integral);
                self.momentum_integral += dt * (self.theta + h_i);
                // (38): ĥ_int,i = h_i − (h_i + θ_i)/N; (41): u_f = k_f ∫ h̃_int.
                let share = (h_i + self.theta) / n;
                self.h_int_hat = h_i - share;
                if self.stopped {
                    // Stopped: Δτ_i = 0. The squeeze is let go (with an arm limp on the load the
                    // survivors' desired wrenches no longer sum to zero, and the force integral
                    // (41) would drive the load to wherever it stops balancing), and so is the
                    // motion share, which (36) computes for a load without the limp arm: each arm
                    // brakes itself, the wrists drag the load, and whatever internal force is left
                    // relaxes against the brake's damping instead of being held (as cancelling the
                    // wrench, Δτ = J_iᵀ h_i, would hold it).
                } else {
                    let h_d = Vector3::from(self.cfg.internal_wrench_desired);
                    let h_err = h_d - self.h_int_hat;
                    let u_f = Vector3::from(self.u_f);
                    x_r_dot += u_f;
                    x_r_ddot += g.k_f * h_err;
                    // (43): the motion share, the desired internal wrench and k_f u_f.
                    dtau_wrench = share + h_d + g.k_f * u_f;
                    h_err_plus = h_err + g.k_f * u_f;
                    for c in 0..3 {
                        self.u_f[c] += dt * g.k_f * h_err[c];
                    }
                }
            }
        }
        // (26): q̇_r = J†(ẋ_r) + q̇_n, q̈_r = J† ẍ_r + J̇† ẋ_r + q̈_n.
        let j = &kin.j;
        let Some(jjt_inv) = (j * j.transpose()).try_inverse() else {
            self.singular_steps += 1;
            return Command::Idle;
        };
        let j_pinv = j.transpose() * &jjt_inv;
        let id = DMatrix::<f64>::identity(dof, dof);
        let null = &id - &j_pinv * j;
        let j_pinv_dot = -&j_pinv * &kin.j_dot * &j_pinv + &null * kin.j_dot.transpose() * &jjt_inv;
        // (50): descend w = (1/2n_a) Σ ((q_l − q̄_l)/Δ)² over the arm joints.
        let n_base = self.cfg.model.n_base();
        let n_a = (dof - n_base) as f64;
        let rest = self.q_rest.unwrap_or(sense.q);
        let kn = g.k_n / (n_a * REST_HALF_RANGE_RAD * REST_HALF_RANGE_RAD);
        let mut q0_dot = DVector::zeros(dof);
        let mut dq0_dq_qd = DVector::zeros(dof);
        for l in n_base..dof {
            q0_dot[l] = -kn * (q[l] - rest[l]);
            dq0_dq_qd[l] = -kn * qd[l];
        }
        let qn_dot = &null * &q0_dot;
        let qn_ddot = -(&j_pinv_dot * j + &j_pinv * &kin.j_dot) * &q0_dot + &null * dq0_dq_qd;
        let xr = DVector::from_column_slice(x_r_dot.as_slice());
        let xrr = DVector::from_column_slice(x_r_ddot.as_slice());
        let qr_dot = &j_pinv * &xr + qn_dot;
        let qr_ddot = &j_pinv * xrr + &j_pinv_dot * &xr + qn_ddot;
        let q_err = &qr_dot - &qd_v;
        self.q_err_norm = q_err.norm();
        // (24): τ = Y π̂ + k_q q̃_σ + Δτ.
        let y = self
            .cfg
            .model
            .regressor(q, qd, qr_dot.as_slice(), qr_ddot.as_slice());
        let mut tau = &y * &self.pi_hat
            + g.k_q * &q_err
            + j.transpose() * DVector::from_column_slice(dtau_wrench.as_slice());
        if self.cfg.mode == ElObserverMode::Interaction && !self.stopped {
            // (44)–(45): κ_i = ‖Γ_i J_σ† γ − ẋ_i‖ ‖h̃_int + k_f u_f‖ / max(‖q̃_σ‖², ε).
            let w = Vector3::from(self.w);
            self.kappa =
                (w - x_dot3).norm() * h_err_plus.norm() / q_err.norm_squared().max(g.epsilon);
            // In discrete time the robust term is a velocity feedback like k_q: explicit
            // feedback of gain k on an inertia m is stable only for k·dt/m < 2, so k_q + κ is
            // kept below 1.5 m_min/dt (m_min the smallest eigenvalue of the model's M). (45)
            // bounds κ through ε only; this bound is what the step size needs.
            let m_min = self.cfg.model.mass_matrix(q).symmetric_eigenvalues().min();
            let kappa_max = (KAPPA_STABILITY * m_min / dt - g.k_q).max(0.0);
            self.kappa = self.kappa.min(kappa_max);
            tau += self.kappa * &q_err;
        } else if self.stopped {
            self.kappa = 0.0;
        }
        // (25): π̂̇ = K_π Yᵀ q̃_σ — not while stopped: the brake's ẍ_r is not the derivative of
        // its ẋ_r, which the update's convergence argument needs, so it would only drift π̂.
        if !self.stopped {
            self.pi_hat += dt * g.k_pi * y.transpose() * &q_err;
        }
        let mut u = [0.0; MAX_DOF];
        u[..dof].copy_from_slice(tau.as_slice());
        Command::Generalized(u)
    }

    fn probe(&self, _edges: &[()], out: &mut [f64]) {
        let n = self.cfg.n;
        let mut row = super::probes::ProbeRow::new(out, n);
        row.x(&self.x_meas);
        row.x_hat(&self.x_hat);
        row.zeta(&self.reference.zeta);
        row.pi_hat(self.pi_hat.as_slice(), MAX_PARAMS);
        row.h_int_hat(&self.h_int_hat);
        row.u_f(&self.u_f);
        row.kappa(self.kappa);
        row.q_err(self.q_err_norm);
    }

    fn report(&self, _edges: &[()], out: &mut Vec<Report>) {
        if self.stopped {
            out.push(Report::new(
                "team_stopped",
                format!(
                    "a robot of the team fell silent for more than {} steps (a crash) and the team \
                     stopped: this robot braked its arm to rest from its own joint velocities \
                     and holds it there, and the move was not finished",
                    self.cfg.silence_steps
                ),
            ));
        }
        if self.singular_steps > 0 {
            out.push(Report::new(
"jacobian_singular", format!(
                "at {} step(s) the arm's Jacobian was singular (J Jᵀ not invertible): the robot applied no torque there",
                self.singular_steps
            )));
        }
    }

    fn state_bytes(&self, _edges: &[()]) -> usize {
        std::mem::size_of_val(self)
            + 8 * (self.x_hat.capacity()
                + self.x_hat_dot.capacity()
                + self.reference.zeta.capacity() * 2
                + self.s.capacity() * 2
                + self.pi_hat.len())
            + self
                .heard
                .iter()
                .flatten()
                .map(|m| 8 * (m.x_hat.capacity() + m.zeta.capacity() + m.zeta_dot.capacity()))
                .sum::<usize>()
            + std::mem::size_of_val(self.heard.as_slice())
            + 4 * self.neighbors.capacity()
    }
}
