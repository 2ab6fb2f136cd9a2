//! One robot of the predictive-adaptive paper on a star graph: every robot runs this type; the
//! one whose config carries a [`CoordinatorConfig`] is the star's centre.
//!
//! Per step: `sense` runs the robot's own part ([`Robot::sense`]: filters, least squares,
//! Λ̂_i, s_i). A leaf sends its [`Uplink`] to the coordinator in round 0 and acts on the
//! latest [`Downlink`] it has. The coordinator stores every uplink; in the first round in which
//! it holds this step's uplink of every robot — or in the last round, with whatever it has — it
//! runs [`Coordinator::compute`] once and sends each leaf its answer. With latency L rounds,
//! uplinks arrive in round L and answers in round 2L, so leaves act on same-step data iff
//! `rounds_per_step` ≥ 2L + 1; otherwise on data ⌈(2L + 1)/R⌉ − 1 steps old (the run warns).
//!
//! **Faults** [not in the paper, which is centralized and assumes every robot always there]:
//! - A robot applies an answer only while the data behind it are at most [`STALE_STEPS`] old;
//!   otherwise it brakes ([`Robot::brake`]: its tool driven to rest from its own joint
//!   velocities). Ages are full step counts: the one-byte tags are decoded once, on arrival,
//!   where they are exact (see [`super::msg`]), so an old answer can never read as fresh.
//! - The coordinator answers only from uplinks at most [`STALE_STEPS`] old, and tells the
//!   leaves to brake ([`PredictiveAdaptiveMsg::Hold`]) when it cannot.
//! - A robot silent for longer than the channel explains (`silence_steps`, franchi's rule:
//!   [`crate::algorithms::manipulation::silence_steps`]) has crashed. A crashed leaf's last
//!   uplink is dropped and the coordinator **stops the team** ([`PredictiveAdaptiveMsg::Stop`],
//!   every step from then on): every survivor brakes to rest and holds, for good, and says so
//!   (`team_stopped`). Why stop rather than carry on with N − 1 arms: the crashed arm stays on
//!   the load, limp — a passive arm of unknown configuration (nobody reads its joints any more)
//!   whose inertia the load model P̂_2 and the split of the wrenches (49) do not contain, and
//!   the paper's law has no case for it. A leaf that hears nothing from the coordinator for as
//!   long takes it to have crashed, and stops in the same way (nobody is left who knows the
//!   reference).

use super::coordinator::{Command as Answer, Coordinator, CoordinatorConfig};
use super::msg::{Downlink, PredictiveAdaptiveMsg, Uplink};
use super::robot::{Robot, RobotConfig};
use crate::agent::{Agent, AgentContext, Command, Local, ProbeSpec};
use crate::ids::RobotId;
use crate::model::MAX_PARAMS;
use crate::net::{Inbox, Outbox};
use crate::warning::Report;
use nalgebra::Vector3;

/// Robot i's configuration: its own robot part, and the coordinator's part iff it is the
/// coordinator.
#[derive(Debug, Clone, PartialEq)]
pub struct PredictiveAdaptiveConfig {
    pub robot: RobotConfig,
    /// The star's centre (a leaf's only neighbour).
    pub coordinator_id: RobotId,
    pub coordinator: Option<CoordinatorConfig>,
    /// Steps without a message after which the other end of a link is taken to have crashed
    /// ([`crate::algorithms::manipulation::silence_steps`] of the channel: a live robot is that
    /// silent with probability ≤ 10⁻¹²).
    pub silence_steps: u64,
}

/// The coordinator's mailbox: the latest uplink of every robot, the step it was read at and
/// the step it arrived.
struct Hub {
    core: Coordinator,
    ups: Vec<Option<Uplink>>,
    /// The step of each stored uplink's reading, decoded from its tag on arrival (exact: it
    /// arrives within ⌈L/R⌉ + 1 steps), and the step it arrived (0 before the first).
    up_step: Vec<u64>,
    heard_at: Vec<u64>,
    answered: bool,
    /// Steps answered with at least one uplink from an earlier step.
    stale_answers: u64,
    /// Steps with no answer at all (some robot had never reported).
    unanswered: u64,
    /// Steps at which the leaves were told to brake ([`PredictiveAdaptiveMsg::Hold`]): an
    /// uplink was more than [`STALE_STEPS`] old.
    held: u64,
    /// The robots taken to have crashed, in the order they were found silent.
    silent: Vec<RobotId>,
}

impl Hub {
    /// Whether it holds this step's uplink of every robot.
    fn all_fresh(&self, now: u64) -> bool {
        self.ups
            .iter()
            .zip(&self.up_step)
            .all(|(u, &s)| u.is_some() && s == now)
    }
}

/// Why a robot stopped for good.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stop {
    /// The coordinator found a robot silent (its own finding).
    SilentRobot,
    /// A leaf was told by the coordinator.
    Told,
    /// A leaf heard nothing from the coordinator for longer than `silence_steps`.
    CoordinatorSilent,
}

/// What the robot did this step (the `braking` probe).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// It applied an answer (or has had none yet: at rest, the brake holds it there).
    Applied = 0,
    /// It braked: no answer from data at most [`STALE_STEPS`] old.
    Braked = 1,
    /// It has stopped for good and brakes.
    Stopped = 2,
}

pub struct PredictiveAdaptiveAgent {
    id: RobotId,
    coordinator_id: RobotId,
    robot: Robot,
    hub: Option<Box<Hub>>,
    silence_steps: u64,
    /// The command in force and the step of the data behind it (the full step, decoded from
    /// the wire's one-byte tag when it arrived).
    command: Option<(Answer, u64)>,
    /// Whether an answer ever arrived (before the first, the robot brakes at rest unreported).
    started: bool,
    /// This step's index k (the runtime's): the same on every robot, so tags agree.
    step: u64,
    t_s: f64,
    sensed: bool,
    /// How many steps old the data behind the last applied command were, and the most seen.
    delay: u64,
    max_delay: u64,
    /// A leaf: the step the coordinator was last heard.
    heard_coordinator: u64,
    stop: Option<Stop>,
    /// When it stopped (s).
    stopped_at_s: f64,
    mode: Mode,
    /// Steps braked without having stopped: no answer at most [`STALE_STEPS`] old (lost
    /// messages, or a silent robot not yet taken to have crashed).
    braked_steps: u64,
}

/// A command from data older than this many steps is not applied: the robot brakes instead
/// of repeating an old acceleration for ever.
pub const STALE_STEPS: u64 = 10;

impl PredictiveAdaptiveAgent {
    #[must_use]
    pub fn new(ctx: &AgentContext, cfg: PredictiveAdaptiveConfig) -> Self {
        let hub = cfg.coordinator.map(|c| {
            let n = c.grasps.len();
            Box::new(Hub {
                core: Coordinator::new(c, ctx.dt_s),
                ups: vec![None; n],
                up_step: vec![0; n],
                heard_at: vec![0; n],
                answered: false,
                stale_answers: 0,
                unanswered: 0,
                held: 0,
                silent: Vec::new(),
            })
        });
        Self {
            id: ctx.id,
            coordinator_id: cfg.coordinator_id,
            robot: Robot::new(cfg.robot, ctx.dt_s),
            hub,
            silence_steps: cfg.silence_steps,
            command: None,
            started: false,
            step: 0,
            t_s: 0.0,
            sensed: false,
            delay: 0,
            max_delay: 0,
            heard_coordinator: 0,
            stop: None,
            stopped_at_s: 0.0,
            mode: Mode::Applied,
            braked_steps: 0,
        }
    }

    fn tag(&self) -> u8 {
        (self.step % 256) as u8
    }

    /// The step a one-byte tag names: the latest step ≤ now with that tag. Exact for data less
    /// than 256 steps old, which is all a robot is ever sent (see [`super::msg`]).
    fn step_of(&self, tag: u8) -> u64 {
        self.step
            .saturating_sub(u64::from(self.tag().wrapping_sub(tag)))
    }

    fn stop_now(&mut self, why: Stop) {
        if self.stop.is_none() {
            self.stop = Some(why);
            self.stopped_at_s = self.t_s;
            self.command = None;
        }
    }

    /// The coordinator's turn, once per step: first the silence check (a robot silent for
    /// more than `silence_steps` has crashed: its uplink is dropped and the team stops); then,
    /// if every robot has reported within [`STALE_STEPS`], [`Coordinator::compute`] and each
    /// leaf's answer, else a [`PredictiveAdaptiveMsg::Hold`].
    fn answer(&mut self, out: &mut Outbox<'_, PredictiveAdaptiveMsg>) {
        let me = self.id as usize;
        let now = self.step;
        let t_s = self.t_s;
        let silence = self.silence_steps;
        let Some(hub) = self.hub.as_mut() else { return };
        hub.answered = true;
        for j in 0..hub.ups.len() {
            let id = j as RobotId;
            if j != me && !hub.silent.contains(&id) && now - hub.heard_at[j] > silence {
                hub.ups[j] = None;
                hub.silent.push(id);
            }
        }
        let leaves = |hub: &Hub| {
            (0..hub.ups.len() as RobotId)
                .filter(|&j| j as usize != me && !hub.silent.contains(&j))
                .collect::<Vec<_>>()
        };
        if !hub.silent.is_empty() {
            for j in leaves(hub) {
                // Every robot is a neighbour of the centre (checked when the run is built).
                let _ = out.send(j, PredictiveAdaptiveMsg::Stop);
            }
            if self.stop.is_none() {
                self.stop = Some(Stop::SilentRobot);
                self.stopped_at_s = t_s;
                self.command = None;
            }
            return;
        }
        if hub.ups.iter().any(Option::is_none) {
            hub.unanswered += 1;
            return;
        }
        // Full steps: the age cannot wrap.
        let data_step = hub.up_step.iter().copied().min().unwrap_or(now);
        if now - data_step > STALE_STEPS {
            hub.held += 1;
            for j in leaves(hub) {
                let _ = out.send(j, PredictiveAdaptiveMsg::Hold);
            }
            self.command = None;
            return;
        }
        if !hub.all_fresh(now) {
            hub.stale_answers += 1;
        }
        let ups: Vec<Uplink> = hub.ups.iter().flatten().copied().collect();
        let answers = hub.core.compute(t_s, &ups);
        self.started = true;
        let data_tag = (data_step % 256) as u8;
        for (j, a) in answers.iter().enumerate() {
            if j == me {
                self.command = Some((*a, data_step));
            } else {
                let _ = out.send(
                    j as RobotId,
                    PredictiveAdaptiveMsg::Down(Downlink {
                        step: data_tag,
                        accel: a.accel.into(),
                        wrench: a.wrench.into(),
                    }),
                );
            }
        }
    }
}

impl Agent for PredictiveAdaptiveAgent {
    type Msg = PredictiveAdaptiveMsg;
    type Edge = ();

    fn edge(&self, _neighbor: crate::ids::RobotId) {}
    const PROBES: &'static [ProbeSpec] = &[];

    fn probe_specs(n: usize) -> Vec<ProbeSpec> {
        super::probes::specs(n)
    }

    fn sense(&mut self, _edges: &mut [()], local: &Local) {
        self.t_s = local.t_s;
        self.step = local.step;
        self.sensed = false;
        let Some(arm) = local.arm else { return };
        let tag = self.tag();
        self.robot.sense(&arm, tag);
        self.sensed = true;
        let now = self.step;
        if let Some(hub) = self.hub.as_mut() {
            let me = self.id as usize;
            hub.ups[me] = Some(self.robot.uplink);
            hub.up_step[me] = now;
            hub.heard_at[me] = now;
            hub.answered = false;
        }
    }

    fn exchange(
        &mut self,
        _edges: &mut [()],
        round: u32,
        inbox: &Inbox<'_, PredictiveAdaptiveMsg>,
        out: &mut Outbox<'_, PredictiveAdaptiveMsg>,
    ) {
        let now = self.step;
        for (from, msg) in inbox.iter() {
            match (msg, self.hub.is_some()) {
                (PredictiveAdaptiveMsg::Up(u), true) => {
                    let step = self.step_of(u.step);
                    let hub = self.hub.as_mut().expect("matched");
                    let j = from as usize;
                    // A robot taken to have crashed stays out (a crash-stop is for good).
                    if j < hub.ups.len() && !hub.silent.contains(&from) {
                        hub.ups[j] = Some(*u);
                        hub.up_step[j] = step;
                        hub.heard_at[j] = now;
                    }
                }
                (m, false) if from == self.coordinator_id => {
                    self.heard_coordinator = now;
                    match m {
                        PredictiveAdaptiveMsg::Down(d) if self.stop.is_none() => {
                            let step = self.step_of(d.step);
                            self.started = true;
                            self.command = Some((
                                Answer {
                                    accel: Vector3::from(d.accel),
                                    wrench: Vector3::from(d.wrench),
                                },
                                step,
                            ));
                        }
                        PredictiveAdaptiveMsg::Hold => self.command = None,
                        PredictiveAdaptiveMsg::Stop => self.stop_now(Stop::Told),
                        _ => {}
                    }
                }
                _ => {}
            }
        }
        if !self.sensed {
            return;
        }
        let Some(hub) = self.hub.as_ref() else {
            if round == 0 {
                let _ = out.send(
                    self.coordinator_id,
                    PredictiveAdaptiveMsg::Up(self.robot.uplink),
                );
            }
            return;
        };
        let last = round + 1 >= hub.core.cfg.rounds_per_step;
        if !hub.answered && (hub.all_fresh(now) || last) {
            self.answer(out);
        }
    }

    /// An answer from data at most [`STALE_STEPS`] old is applied; otherwise, and for good once
    /// the team has stopped, the robot brakes ([`Robot::brake`]).
    fn act(&mut self, _edges: &mut [()]) -> Command {
        if !self.sensed {
            return Command::Idle;
        }
        if self.hub.is_none() && self.step - self.heard_coordinator > self.silence_steps {
            self.stop_now(Stop::CoordinatorSilent);
        }
        let fresh = self
            .command
            .filter(|(_, data_step)| self.step - (*data_step).min(self.step) <= STALE_STEPS);
        self.mode = if self.stop.is_some() {
            Mode::Stopped
        } else if fresh.is_some() {
            Mode::Applied
        } else {
            if self.started {
                self.braked_steps += 1;
            }
            Mode::Braked
        };
        match fresh {
            Some((a, data_step)) if self.mode == Mode::Applied => {
                self.delay = self.step - data_step.min(self.step);
                self.max_delay = self.max_delay.max(self.delay);
                Command::Generalized(self.robot.torque(&a.accel, &a.wrench))
            }
            _ => Command::Generalized(self.robot.brake()),
        }
    }

    fn probe(&self, _edges: &[()], out: &mut [f64]) {
        let n = super::probes::team_size(out.len());
        let mut row = super::probes::ProbeRow::new(out, n);
        let pi = self.robot.pi_hat();
        row.pi_hat(&pi.as_slice()[..pi.len().min(MAX_PARAMS)]);
        row.gamma_trace(self.robot.gamma_trace());
        row.e_p1(self.robot.e_p1.norm());
        if self.mode == Mode::Applied {
            if let Some((a, _)) = &self.command {
                row.mu(&a.wrench);
                row.delay(self.delay as f64);
            }
        } else {
            row.mu(&Vector3::zeros());
        }
        row.braking(self.mode as u8 as f64);
        row.rejected(self.robot.rejected as f64);
        if let Some(hub) = &self.hub {
            let c = &hub.core;
            row.z(&c.z);
            row.e(&c.e);
            row.e_dot(&c.e_dot);
            row.p2_hat(c.p2_hat().as_slice());
            row.e_p2(c.e_p2.norm());
            row.gamma2_trace(c.gamma_trace());
            row.f_int(&c.f_int_at_o);
        }
    }

    fn report(&self, _edges: &[()], out: &mut Vec<Report>) {
        if self.robot.rejected > 0 {
            out.push(Report::new(
"arm_update_refused", format!(
                "{} least-squares updates of the arm parameters were refused: they would have left \
                 the region C_r (Ĥ ⪰ 0.1 M(π̂(0)) here), which the paper assumes but does not enforce",
                self.robot.rejected
            )));
        }
        if self.robot.fallbacks > 0 {
            out.push(Report::new(
"arm_estimate_outside", format!(
                "at {} step(s) the arm estimate π̂ was outside C_r at the current configuration: the \
                 control law used the initial model there",
                self.robot.fallbacks
            )));
        }
        if let Some(why) = self.stop {
            let why = match why {
                Stop::SilentRobot => {
                    let ids: Vec<String> = self
                        .hub
                        .as_ref()
                        .map(|h| h.silent.iter().map(ToString::to_string).collect())
                        .unwrap_or_default();
                    format!(
                        "robot {} fell silent for more than {} steps (a crash): the coordinator \
                         dropped its last reading and stopped the team",
                        ids.join(", "),
                        self.silence_steps
                    )
                }
                Stop::Told => "the coordinator stopped the team (a robot fell silent)".to_owned(),
                Stop::CoordinatorSilent => format!(
                    "the coordinator fell silent for more than {} steps (a crash): nobody is left \
                     who knows the reference",
                    self.silence_steps
                ),
            };
            out.push(Report::new(
                "team_stopped",
                format!(
                    "{why}; this robot braked its tool to rest from its own joint velocities and \
                     holds it there, and the move was not finished"
                ),
            ));
        }
        if self.braked_steps > 0 {
            out.push(Report::new(
                "coordinator_stale",
                format!(
                    "braked (drove its tool towards rest from its own joint velocities) for {} \
                     step(s) without stopping: the coordinator had no answer from data at most \
                     {STALE_STEPS} steps old (lost messages, or a robot silent but not yet taken \
                     to have crashed)",
                    self.braked_steps
                ),
            ));
        }
        if self.max_delay > 0 {
            out.push(Report::new(
                "acted_on_old_data",
                format!(
                    "acted on coordinator data up to {} step(s) old (the paper's law assumes none)",
                    self.max_delay
                ),
            ));
        }
        if let Some(hub) = &self.hub {
            if hub.core.rejected > 0 {
                out.push(Report::new(
"load_update_refused", format!(
                    "the coordinator refused {} load least-squares updates that would have left C_r \
                     (Ŝ ⪰ 0.1 Ŝ(P̂_2(0)) here; without the margin m̂ > 0 and m̂ Î_O > |ĥ|²)",
                    hub.core.rejected
                )));
            }
            if hub.stale_answers > 0 {
                out.push(Report::new(
                    "answered_with_old_uplink",
                    format!(
                        "the coordinator answered {} step(s) with an uplink from an earlier step \
                     (latency, drops or too few rounds_per_step)",
                        hub.stale_answers
                    ),
                ));
            }
            if hub.held > 0 {
                out.push(Report::new(
                    "coordinator_held",
                    format!(
                        "the coordinator told the robots to brake at {} step(s): a robot's latest \
                         reading was more than {STALE_STEPS} steps old",
                        hub.held
                    ),
                ));
            }
            if hub.unanswered > 1 {
                out.push(Report::new(
"coordinator_unanswered", format!(
                    "the coordinator could not answer {} step(s): some robot had not reported yet",
                    hub.unanswered
                )));
            }
        }
    }

    fn state_bytes(&self, _edges: &[()]) -> usize {
        let robot = {
            let dof = self.robot.q.len();
            let np = self.robot.pi_hat().len();
            // Filters (ℱY_p, ℱY_r, Y_f and the last Y_p, Y_r), Γ, and the per-step matrices.
            8 * (5 * dof * np + np * np + 4 * np + dof * dof + 12 * dof)
        };
        let hub = self.hub.as_ref().map_or(0, |h| {
            let n = h.ups.len();
            std::mem::size_of::<Hub>()
                + n * (std::mem::size_of::<Option<Uplink>>() + 2 * 8)
                + h.silent.capacity() * std::mem::size_of::<RobotId>()
                + n * 8 * (3 * 3 + 3)
                + 8 * (5 * 12 + 16)
        });
        std::mem::size_of_val(self) + robot + hub
    }
}
