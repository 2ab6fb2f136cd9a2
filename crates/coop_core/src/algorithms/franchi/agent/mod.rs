//! The fully decentralized `franchi` robot: the slides' estimation pipeline feeding the
//! partially decentralized law. Built from its own config only; it sees its contact velocity,
//! its own force and its neighbours' messages.
//!
//! One control step k, in the runtime's order:
//! - `sense`: store v_Ci(k); set the dynamic-consensus inputs (own velocity, own applied force
//!   of step k − 1, own ‖ẑ_i‖² and ẑ_i^⊥ᵀ f_i).
//! - `exchange` (R rounds): file neighbours' velocity samples; one iteration each of centroid
//!   estimation and of the push-sum averages (which include the count); broadcast.
//! - `act`: process the kinematics of step s = k − D (D = `delay_steps`, so that the
//!   neighbours' samples of step s have arrived): z_ij and ω̂(s); then the dynamic part at s:
//!   the J⁻¹ fit, the z_C observer, the m⁻¹ fit; then predict every estimate to step k and
//!   apply the force of the current phase.
//!
//! Beside this file: `identify.rs` (the kinematics and the dynamic part at step s),
//! `faults.rs` (silent neighbours, adopting a membership change), `geometry.rs` (freezing n̂ and
//! Σ‖ẑ_i‖² only when plausible; the team's averages of J⁻¹ and m⁻¹), `report.rs` (probe rows
//! and warnings), `extend.rs` (phases that last until the team is ready), `amplitude.rs` (the
//! excitation scaled to the load), `vouch.rs` (what a robot vouches for), `spin.rs` (the spin-up's
//! and the spin hold's gains), `estimates.rs` (every estimate predicted to the current step),
//! `force.rs` (what a robot applies in each phase).

use super::control::{
    Knowledge, hold_torque_n_m, references, spin_force_relative, spin_gain_factor, tracking_force,
};
use super::membership::{FaultKey, Schedule};
use super::msg::{DYN, Fixed, FranchiMsg, HISTORY, step_of};
use super::pair::{PairGains, PairTracker};
use super::phase::{Phase, common_force_n, inertia_torque_n_m};
use super::probes::{PROBES, ProbeRow, valid};
use super::spec::{FranchiEstimator, FranchiSpec};
use super::timing::{AlphaBeta, AlphaBetaGains, StepRing, Turner};
use crate::agent::{Agent, AgentContext, Command, Local, ProbeSpec};
use crate::blocks::centroid::CentroidEstimator;
use crate::blocks::consensus::metropolis_weight;
use crate::blocks::filtered_lls::{LlsGains, ScalarLls};
use crate::blocks::noise_level::NoiseLevel;
use crate::blocks::push_sum::{PushSum, PushSumLink, PushSumTotals};
use crate::blocks::zc_observer::ZcObserver;
use crate::geom::perp;
use crate::ids::RobotId;
use crate::net::{Inbox, Outbox};
use crate::warning::Report;
use nalgebra::{Matrix1, Matrix2x1, Rotation2, SVector, Vector1, Vector2};
use std::sync::Arc;

mod amplitude;
mod faults;
mod geometry;
use geometry::GEOMETRY_WINDOW_S;
mod estimates;
mod extend;
mod force;
mod identify;
mod report;
mod spin;
pub use spin::SPIN_RADIUS_GUESS_M;
mod vouch;
use amplitude::{Amplitude, Excited};
use extend::Extension;
use vouch::{Vouching, vouched};

/// Where J⁻¹ and m⁻¹ sit in the team averages (each followed by its robots' count).
const TEAM_J_INV: usize = 10;
const TEAM_M_INV: usize = 12;
/// Steps per window of the reach floods (`FranchiMsg::reach`): long enough for a flood to
/// cross any team the run's latencies allow.
pub const REACH_WINDOW_STEPS: u64 = 200;

/// The low byte of the reach window of step `k`.
fn reach_window_of(k: u64) -> u8 {
    (k / REACH_WINDOW_STEPS) as u8
}

/// The adaptive observer gain's floor (1/s): with no force yet, the observer still damps ω.
pub const MIN_OBSERVER_GAIN: f64 = 0.5;
/// Below this ∫ω²‖f̄‖² dt the z_C observer has not been excited enough to trust (rad²/s³).
pub const MIN_OBSERVABILITY: f64 = 1e-2;

/// What every robot of a team holds identically: its copy of the algorithm's section and the
/// constants derived from it. Kept once per run (an `Arc`), not once per robot, and on cache
/// lines of its own (see [`crate::agent::TeamConstants`]).
#[derive(Debug, Clone)]
#[repr(align(128))]
pub struct FranchiShared {
    spec: FranchiSpec,
    dt_s: f64,
    delay: u64,
    gains: PairGains,
    /// The fits of d_ij (per pair), of J⁻¹ and of m⁻¹.
    pair_lls: LlsGains,
    lls: LlsGains,
    /// The step of the centroid restart (the middle of the spin phase).
    restart_k: u64,
    /// The α-β tracker of ω̂.
    omega_gains: AlphaBetaGains,
    /// Steps without a message after which a neighbour is taken as gone.
    silence: u64,
    /// Steps a membership change leaves the team to re-converge before identification resumes.
    settle_steps: u64,
    /// The per-sample weight of the noise estimate ([`NOISE_TIME_S`]).
    noise_gain: f64,
    /// The per-sample weight of ẑ_i's body-frame average ([`Z_I_SMOOTH_S`]).
    zi_smooth_gain: f64,
}

/// The time constant of ẑ_i's body-frame average between the spin and tracking (s).
pub const Z_I_SMOOTH_S: f64 = 2.0;

/// The time constant over which a robot averages its velocity noise estimate (s).
pub const NOISE_TIME_S: f64 = 5.0;
/// Second differences the noise estimate needs before a gate may rest on it: until then no
/// sample is taken to carry a direction (the estimate of the first few is the noise of a few
/// squares, often far too low, and an axis acquired from noise keeps its wrong sign for good).
pub const NOISE_WARMUP: f64 = 50.0;

impl FranchiShared {
    /// The team's constants for a channel of `latency_rounds`, `rounds_per_step` and
    /// `drop_prob` (from which `delay_steps` and `silence_steps` are derived when not given).
    ///
    /// # Panics
    /// Never for a validated spec (validation checks 0 < k_f dt ≤ 1).
    #[must_use]
    pub fn new(
        spec: &FranchiSpec,
        dt_s: f64,
        latency_rounds: u32,
        rounds_per_step: u32,
        drop_prob: f64,
    ) -> Arc<Self> {
        let e = &spec.estimator;
        let x = &spec.excitation;
        // Every fit burns in its filters first: the measurements are noisy.
        let burned = |k_f: f64| {
            let g = LlsGains::new(k_f, dt_s, 1.0, 0.0).expect("validated k_f dt");
            g.with_burn_in(g.settling_samples())
        };
        let alpha = FranchiEstimator::per_sample_gain(e.axis_time_s, dt_s);
        Arc::new(Self {
            spec: *spec,
            dt_s,
            delay: u64::from(e.delay_for(latency_rounds, rounds_per_step, drop_prob)),
            silence: u64::from(e.silence_for(latency_rounds, rounds_per_step, drop_prob)),
            settle_steps: (e.settle_s / dt_s).round().max(1.0) as u64,
            noise_gain: FranchiEstimator::per_sample_gain(NOISE_TIME_S, dt_s),
            zi_smooth_gain: FranchiEstimator::per_sample_gain(Z_I_SMOOTH_S, dt_s),
            gains: PairGains {
                alpha,
                beta: alpha * alpha / (2.0 - alpha),
                min_rel_speed_m_s: e.min_rel_speed_m_s,
                warmup_steps: (e.warmup_s / dt_s).round() as u32,
                spin_sign: x.spin_sign.signum(),
                dt_s,
            },
            pair_lls: burned(e.pair_k_f),
            lls: burned(e.lls_k_f),
            restart_k: (0.5 * spec.phases.spin_s / dt_s).round() as u64,
            omega_gains: AlphaBetaGains::new(
                FranchiEstimator::per_sample_gain(e.omega_time_s, dt_s),
                dt_s,
            ),
        })
    }
}

/// What a robot keeps about one neighbour: z_ij's tracker and the push-sum totals it last took
/// from that neighbour.
#[derive(Debug, Clone)]
pub struct FranchiEdge {
    pair: PairTracker,
    link: PushSumLink<DYN>,
    /// The step this robot last heard from the neighbour.
    heard_k: u64,
    /// The step at which the neighbour was taken as gone ([`LIVE`]: it is not).
    silent_at: u64,
    /// Its degree, as its last message said (the symmetric weights of the spin-up law).
    nbr_degree: u32,
    /// Whether this robot dropped the link because it stopped hearing the neighbour (it then
    /// tells the neighbour so in its messages), rather than because the neighbour said it no
    /// longer hears this robot.
    active_drop: bool,
}

/// [`FranchiEdge::silent_at`] of a neighbour that is heard from.
const LIVE: u64 = u64::MAX;

fn pairs(edges: &[FranchiEdge]) -> impl Iterator<Item = &PairTracker> {
    edges.iter().map(|e| &e.pair)
}

#[derive(Debug, Clone)]
pub struct FranchiAgent {
    sh: Arc<FranchiShared>,
    id: RobotId,
    /// Neighbours still heard from.
    degree: u32,
    /// The latest membership change adopted (epoch 0: none), the schedule it left, the step
    /// identification resumed at, and the smallest id heard under it (the count's anchor).
    fault: FaultKey,
    schedule: Schedule,
    settled_k: u64,
    min_id: RobotId,
    /// When this robot lost its last neighbour: it then stops.
    isolated_at: Option<u64>,
    /// Why n̂ and Σ‖ẑ_i‖² were not frozen, if they were found implausible.
    geometry_refused: Option<String>,
    /// Whether some robot of the team (this one, or one heard of) could not freeze them under
    /// the current membership: identification is then abandoned by all (see `FranchiMsg`).
    unfit: bool,
    /// When this robot first learnt it (step).
    unfit_at: Option<u64>,
    /// ⟨‖ẑ‖²⟩ and 1/n averaged over the window before last and over the last whole window
    /// ([`GEOMETRY_WINDOW_S`]): (step, ⟨‖ẑ‖²⟩, 1/n), compared at the freeze, the last one
    /// frozen. Averages over a window, not values at one step: under velocity noise the team's ⟨‖ẑ‖²⟩ moves by several percent
    /// from step to step (each ‖ẑ_i‖² by 2‖z_i‖δz, which one round of consensus per step
    /// averages only partly), and the freeze would keep that step's noise for good.
    geometry_snap: Option<(u64, f64, f64)>,
    geometry_last: Option<(u64, f64, f64)>,
    /// Sums of ⟨‖ẑ‖²⟩ and 1/n over the current window, and their count.
    geometry_acc: (f64, f64, u32),
    /// The common step at which the survivors restart the centroid iteration after the last
    /// membership change.
    centroid_restart_k: Option<u64>,
    /// The body's turn since the centroid iteration last restarted (this robot's ω̂, summed),
    /// and the team's mean of x_i turned to now by it (see [`FranchiAgent::z_i`]).
    body_turn: Rotation2<f64>,
    drift_in_world: Vector2<f64>,
    /// Current step and its measurements.
    k: u64,
    v_now: Vector2<f64>,
    /// Of the force commanded last step: its zero-sum part c ẑ_i^⊥ (whose team sums are known:
    /// Σ c ẑ_i^⊥ = 0 and Σ ẑ_i^⊥ᵀ c ẑ_i^⊥ = c Σ‖ẑ_i‖², the torque in `torque_cmd`), and the
    /// ẑ_i it used.
    zero_sum_force: Vector2<f64>,
    /// Its common part (the same vector at every robot under the identification laws; this
    /// robot's m̂/n̂ u_C while tracking): the reference of η's summand.
    common_force: Vector2<f64>,
    z_i_used: Vector2<f64>,
    own_v: StepRing<Vector2<f64>>,
    /// Team averages of step k's inputs, as they stood after each step's rounds.
    force_avg: StepRing<[f64; 3]>,
    centroid: CentroidEstimator,
    /// Whether the pairs without a length were dropped (once, when the spin phase ends).
    pairs_fixed: bool,
    /// Centroid states sent before this step are ignored (see `restart_centroid`).
    centroid_epoch: u64,
    /// Team averages by push-sum with running sums (drop- and latency-proof); the last input
    /// is the anchor's indicator, whose average is 1/n.
    dynamic: Option<PushSum<DYN>>,
    anchor: bool,
    /// ω̂ at step `s_done`, the last step whose kinematics were processed.
    omega: Option<f64>,
    omega_filter: AlphaBeta,
    /// This step's unfiltered least-squares ω: the J⁻¹ and m⁻¹ fits and the z_C observer take
    /// it (its noise is white and averages out there; a filter's lag is a bias: ω changes with
    /// the excitation, so a lagging ω̂ correlates with the very input being fitted).
    omega_raw: Option<f64>,
    /// `omega_raw` of the step before `s_done`.
    omega_raw_prev: Option<f64>,
    s_done: Option<u64>,
    n_hat: Option<f64>,
    s_hat: Option<f64>,
    /// ω̂ when the spin phase ended: the reference of the spin hold.
    omega_ref: Option<f64>,
    /// Torque the team was commanded over each step (known torque + hold), for the J⁻¹ fit.
    torque_cmd: StepRing<f64>,
    j_lls: ScalarLls<1>,
    j_inv: Option<f64>,
    observer: ZcObserver,
    observer_steps: u64,
    /// z_C and z_i frozen in the body frame when tracking starts ([`FranchiAgent::z_i`]).
    zc_frozen_body: Option<Vector2<f64>>,
    zi_frozen_body: Option<Vector2<f64>>,
    /// ẑ_i averaged in the body frame between the spin and tracking ([`FranchiAgent::z_i`]).
    zi_smooth_body: Option<Vector2<f64>>,
    zc_at_s: Option<Vector2<f64>>,
    m_lls: ScalarLls<2>,
    m_inv: Option<f64>,
    idle_track_steps: u64,
    /// The turn of the body from the step just acted to the next, applied to the centroid
    /// estimate when the next step begins (so that the probes of the step see it unturned).
    pending_turn: Option<f64>,
    /// That turn as a rotation, from the step it starts at: the exchange turns the estimates
    /// of that step to now with it.
    last_turn: Option<(u64, Rotation2<f64>)>,
    /// What the robot vouches for, decided as each phase ends (`vouch.rs`).
    vouch: Vouching,
    /// The smallest id reached this window through every live link and through the links with
    /// a known z_ij, and the same at the end of the last window (see `FranchiMsg::reach`).
    reach: [u32; 2],
    reach_last: Option<[u32; 2]>,
    /// The step from which the spin-up gain is held (see `FranchiExcitation::spin_gain_n_s_m`).
    spin_frozen_k: Option<u64>,
    /// sign·ω̂ at the start of the current growth window, if clear of its noise.
    spin_growth_ref: Option<f64>,
    /// The extensions asked and applied of the phase it is in (`extend.rs`).
    ext: Extension,
    /// The excitation's amplitude levels and their proposal round (`amplitude.rs`).
    amplitude: Amplitude,
    /// Its estimate of its own velocity noise, and of its least-squares ω's (variance).
    noise: NoiseLevel,
    omega_var: f64,
}

impl FranchiAgent {
    /// A robot built from its own context and the team's shared section.
    #[must_use]
    pub fn new(ctx: &AgentContext, sh: &Arc<FranchiShared>) -> Self {
        let e = &sh.spec.estimator;
        let degree = ctx.neighbors.len() as u32;
        Self {
            id: ctx.id,
            degree,
            fault: FaultKey::default(),
            schedule: Schedule::new(),
            settled_k: 0,
            min_id: ctx.id,
            isolated_at: None,
            geometry_refused: None,
            unfit: false,
            unfit_at: None,
            geometry_snap: None,
            geometry_last: None,
            geometry_acc: (0.0, 0.0, 0),
            centroid_restart_k: None,
            body_turn: Rotation2::identity(),
            drift_in_world: Vector2::zeros(),
            k: 0,
            v_now: Vector2::zeros(),
            zero_sum_force: Vector2::zeros(),
            common_force: Vector2::zeros(),
            z_i_used: Vector2::zeros(),
            own_v: StepRing::new(Vector2::zeros()),
            force_avg: StepRing::new([0.0; 3]),
            centroid: CentroidEstimator::new(degree),
            centroid_epoch: 0,
            pairs_fixed: false,
            dynamic: None,
            anchor: ctx.id == 0,
            omega: None,
            omega_filter: AlphaBeta::default(),
            omega_raw: None,
            omega_raw_prev: None,
            s_done: None,
            n_hat: None,
            s_hat: None,
            omega_ref: None,
            torque_cmd: StepRing::new(0.0),
            j_lls: ScalarLls::new(),
            j_inv: None,
            observer: ZcObserver::new(e.observer_k_e.unwrap_or(MIN_OBSERVER_GAIN), [0.0, 0.0]),
            observer_steps: 0,
            zc_frozen_body: None,
            zi_frozen_body: None,
            zi_smooth_body: None,
            zc_at_s: None,
            m_lls: ScalarLls::new(),
            m_inv: None,
            idle_track_steps: 0,
            pending_turn: None,
            last_turn: None,
            vouch: Vouching::default(),
            noise: NoiseLevel::default(),
            omega_var: 0.0,
            spin_frozen_k: None,
            spin_growth_ref: None,
            ext: Extension::default(),
            amplitude: Amplitude::default(),
            reach: [ctx.id; 2],
            reach_last: None,
            sh: Arc::clone(sh),
        }
    }

    fn phase(&self, step: u64) -> (Phase, f64) {
        self.schedule.at(&self.sh.spec.phases, self.sh.dt_s, step)
    }

    fn mean(&self) -> SVector<f64, DYN> {
        self.dynamic
            .as_ref()
            .map_or_else(SVector::zeros, PushSum::estimate)
    }

    fn is_anchor(&self) -> bool {
        if self.fault.epoch == 0 {
            self.anchor
        } else {
            self.min_id == self.id
        }
    }

    /// σ̂ for the gates: ∞ until the estimate holds [`NOISE_WARMUP`] samples.
    fn noise_for_gates(&self) -> f64 {
        if self.noise.samples() >= NOISE_WARMUP {
            self.noise.std()
        } else {
            f64::INFINITY
        }
    }
}

impl Agent for FranchiAgent {
    type Msg = FranchiMsg;
    type Edge = FranchiEdge;
    const PROBES: &'static [ProbeSpec] = PROBES;

    fn edge(&self, neighbor: RobotId) -> FranchiEdge {
        FranchiEdge {
            pair: PairTracker::new(neighbor),
            link: PushSumLink::default(),
            heard_k: 0,
            silent_at: LIVE,
            nbr_degree: 0,
            active_drop: false,
        }
    }

    fn sense(&mut self, _edges: &mut [FranchiEdge], local: &Local) {
        // The centroid estimate turns with the body from the last step to this one.
        if let Some(turn) = self.pending_turn.take() {
            let rot = Rotation2::new(turn);
            self.centroid.set(rot * self.centroid.estimate());
            self.last_turn = Some((self.k, rot));
            self.body_turn = rot * self.body_turn;
        }
        if local.step != self.k + 1 {
            self.noise.gap();
        }
        self.k = local.step;
        self.v_now = local.v_contact_in_world;
        self.noise.update(self.v_now, self.sh.noise_gain);
        self.own_v.put(self.k, self.v_now);
        let mean = self.mean();
        let v_rel = self.v_now - Vector2::new(mean[0], mean[1]);
        // The team's mean of x_i, which the iteration should keep at zero (its drift), turned
        // from the body frame of the last restart to now.
        self.drift_in_world = self.body_turn * Vector2::new(mean[8], mean[9]);
        let x_in_body = self.body_turn.inverse() * self.centroid.estimate();
        let z_i = self.z_i();
        // The consensus tracks only what is not known in closed form: the zero-sum part of last
        // step's command adds nothing to f_mean and a known torque to η (added back in use).
        // Under the identification laws every robot's remainder is then the same, so the
        // dynamic consensus has nothing to lag behind.
        let f_rest = local.f_applied_in_world - self.zero_sum_force;
        let r = SVector::from([
            self.v_now.x,
            self.v_now.y,
            if self.dynamic.is_some() {
                v_rel.norm_squared()
            } else {
                0.0
            },
            z_i.norm_squared(),
            f_rest.x,
            f_rest.y,
            // η's summand z_i^⊥ᵀ (f_i − f_mean) of the slides, with the robot's own common part
            // standing in for f_mean: the same team sum (Σ z_i^⊥ = 0), and zero at every robot
            // when the robots apply a common force plus a known zero-sum part, so the dynamic
            // consensus has no disagreement to lag behind even while that force turns.
            perp(&self.z_i_used).dot(&(f_rest - self.common_force)),
            // The anchor is robot 0 by convention: a fact of its own id, not of the team; after
            // a membership change, the smallest id heard since (robot 0 may be gone).
            if self.is_anchor() { 1.0 } else { 0.0 },
            // x_i in the body frame of the last restart: its team mean is the iteration's drift.
            x_in_body.x,
            x_in_body.y,
            // The robot's fits of J⁻¹ and m⁻¹ and whether it has them: averaged over the team
            // (`team_average`).
            self.j_inv.unwrap_or(0.0),
            f64::from(u8::from(self.j_inv.is_some())),
            self.m_inv.unwrap_or(0.0),
            f64::from(u8::from(self.m_inv.is_some())),
        ]);
        match self.dynamic.as_mut() {
            None => self.dynamic = Some(PushSum::new(r)),
            Some(d) => d.input(&r),
        }
    }

    fn exchange(
        &mut self,
        edges: &mut [FranchiEdge],
        _round: u32,
        inbox: &Inbox<'_, FranchiMsg>,
        out: &mut Outbox<'_, FranchiMsg>,
    ) {
        let k = self.k;
        // Membership first: who was heard, the latest change any neighbour knows of, who fell
        // silent, who no longer hears this robot, who is back (`faults.rs`).
        let newest = self.watch_membership(edges, inbox);
        if newest > self.fault {
            self.adopt(edges, newest);
        }
        let turner = self.turner();
        // Every estimate that arrives is turned to now; the steps they refer to are the same
        // for every neighbour (the round's send step, this robot's last processed step), so
        // each rotation is computed once per round, not once per message.
        let mut rotations: [(u64, Rotation2<f64>); 2] = [
            self.last_turn.unwrap_or((u64::MAX, Rotation2::identity())),
            (u64::MAX, Rotation2::identity()),
        ];
        let mut to_now = |from: u64| -> Rotation2<f64> {
            if let Some((_, r)) = rotations.iter().find(|(f, _)| *f == from) {
                return *r;
            }
            let r = Rotation2::new(turner.turn(from, k));
            rotations[usize::from(rotations[0].0 != u64::MAX)] = (from, r);
            r
        };
        // One centroid iteration (Aragüés et al.) from the value before this round, and the
        // push-sum totals taken as they arrive: nothing is buffered.
        let x = self.centroid.estimate();
        let mut next = x;
        let reach_window = reach_window_of(k);
        let dynamic = self.dynamic.as_mut().expect("sensed before exchanging");
        for (slot, _, m) in inbox.iter_indexed() {
            let edge = &mut edges[slot];
            if edge.silent_at != LIVE {
                continue;
            }
            // Velocity samples are facts of a step, whatever the sender's membership; team
            // averages and centroid states only mix within one membership.
            let same_team = m.fault == self.fault;
            if m.reach_window == reach_window && same_team {
                self.reach[0] = self.reach[0].min(m.reach[0].get());
                if edge.pair.z_ij().is_some() {
                    self.reach[1] = self.reach[1].min(m.reach[1].get());
                }
            }
            // The spin-up gain's held step is a fact of the clock: every robot holds the same.
            if m.spin_frozen.get() != u32::MAX {
                let f = u64::from(m.spin_frozen.get());
                self.spin_frozen_k = Some(self.spin_frozen_k.map_or(f, |g| g.min(f)));
            }
            if same_team {
                self.min_id = self.min_id.min(m.min_id);
                extend::hear(&mut self.ext, m.ext);
                self.amplitude.hear(m.amp);
                if m.unfit && !self.unfit {
                    self.unfit = true;
                    self.unfit_at.get_or_insert(k);
                }
                dynamic.receive(
                    &mut edge.link,
                    &PushSumTotals {
                        sigma: SVector::from(m.sigma),
                        tau: m.tau,
                    },
                );
            }
            let pair = &mut edge.pair;
            let Some(sent) = step_of(m.step_lo, k) else {
                continue;
            };
            for (h, v) in m.v_hist.iter().enumerate() {
                if let Some(s) = sent.checked_sub(h as u64) {
                    pair.store(s, *v);
                }
            }
            if sent < self.centroid_epoch || !same_team {
                continue;
            }
            if let (Some(z), Some(_)) = (pair.z_ij(), self.s_done) {
                // ẑ_ij is of step `pair.at`, x_j of step `sent`: turn both to now.
                let x_j = to_now(sent) * Vector2::from(m.centroid);
                let z_ij = to_now(pair.at()) * z;
                next -= metropolis_weight(self.degree, m.degree) * (x - x_j - z_ij);
            }
        }
        self.centroid.set(next);
        let totals = dynamic.share(self.degree as usize);
        let mut v_hist = [[f64::NAN; 2]; HISTORY];
        for (h, slot) in v_hist.iter_mut().enumerate() {
            if let Some(v) = k.checked_sub(h as u64).and_then(|s| self.own_v.get(s)) {
                *slot = v.into();
            }
        }
        out.broadcast(&FranchiMsg {
            step_lo: k as u8,
            v_hist,
            degree: self.degree,
            centroid: next.into(),
            sigma: totals.sigma.into(),
            tau: totals.tau,
            fault: self.fault,
            // Before any change the anchor is robot 0 by convention: nothing to flood (and a
            // message's size does not depend on the sender's id).
            min_id: if self.fault.epoch == 0 {
                0
            } else {
                self.min_id
            },
            unfit: self.unfit,
            dropped: self.dropped_ids(edges),
            reach: self.reach.map(Fixed::of),
            reach_window,
            ext: [self.ext.phase, self.ext.asked],
            amp: self.amplitude.wire(),
            spin_frozen: Fixed::of(
                self.spin_frozen_k
                    .map_or(u32::MAX, |k| u32::try_from(k).unwrap_or(u32::MAX - 1)),
            ),
        });
    }

    fn act(&mut self, edges: &mut [FranchiEdge]) -> Command {
        if self.k >= 1 {
            let m = self.mean();
            self.force_avg.put(self.k - 1, [m[4], m[5], m[6]]);
            let window = (GEOMETRY_WINDOW_S / self.sh.dt_s).round().max(1.0) as u64;
            let acc = &mut self.geometry_acc;
            *acc = (acc.0 + m[3], acc.1 + m[7], acc.2 + 1);
            if self.k % window == 0 {
                let c = f64::from(acc.2);
                self.geometry_snap = self.geometry_last;
                self.geometry_last = Some((self.k, acc.0 / c, acc.1 / c));
                self.geometry_acc = (0.0, 0.0, 0);
            }
        }
        if self.isolated_at.is_some() || self.unfit {
            // Alone, a robot knows nothing of the team; in a team where some robot could not
            // freeze n̂ and Σ‖ẑ_i‖², every fit would miss that robot's forces: it stops.
            return Command::Idle;
        }
        if let Some(s) = self.k.checked_sub(self.sh.delay) {
            self.kinematics(edges, s);
            if self.phase(s).0.after_spin() && s >= self.settled_k {
                self.freeze_geometry(edges);
            }
            self.dynamics(s);
        }
        self.watch_spin();
        self.plan_extension();
        self.smooth_z_i();
        self.pace_excitation();
        if (self.k + 1) % REACH_WINDOW_STEPS == 0 {
            // The last step of a reach window: keep its result, start the next from scratch.
            self.reach_last = Some(self.reach);
            self.reach = [self.id; 2];
        }
        let close = self.k % (GEOMETRY_WINDOW_S / self.sh.dt_s).round().max(1.0) as u64 == 0;
        self.track_estimates(close);
        if self.k == self.sh.restart_k || self.centroid_restart_k == Some(self.k) {
            self.restart_centroid();
        }
        let f = self.force(edges);
        if f.is_none() && self.phase(self.k).0 == Phase::Track {
            self.idle_track_steps += 1;
        }
        // Predict the centroid estimate to the next step, as the body turns (applied when the
        // next step begins).
        self.pending_turn = Some(self.turn(self.k, self.k + 1));
        f.map_or(Command::Idle, Command::Force)
    }

    fn probe(&self, edges: &[FranchiEdge], out: &mut [f64]) {
        self.probe_row(edges).write(out);
    }

    fn report(&self, edges: &[FranchiEdge], out: &mut Vec<Report>) {
        self.report_lines(edges, out);
    }
}
