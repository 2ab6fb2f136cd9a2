//! One Force-ANTS robot: the leader, which knows the goal, or a follower, which knows only its
//! own velocity readings and the law's constants. No robot sends or reads a message. Under the
//! consensus law the leader runs the followers' law too, and steers; every consensus robot
//! counts the team from its own readings ([`law::total_drop`]), the leader reports a speed
//! that stays short of its goal (a crash nobody could count), and every robot stops pushing
//! when the velocity at its point has turned a full revolution ([`law::turn`]: the load spins,
//! which this law can only feed).

use super::law;
use super::spec::ForceAntsLaw;
use crate::agent::{Agent, AgentContext, Command, Local, ProbeSpec, TeamConstants};
use crate::net::{Inbox, Outbox};
use crate::warning::Report;
use nalgebra::Vector2;
use std::sync::Arc;

/// What every robot of the team is configured with (held once for the team).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceAntsConfig {
    pub law: ForceAntsLaw,
    pub dt_s: f64,
    /// Consensus: the team size N, the mass M and the viscous friction c the followers assume,
    /// and γ.
    pub n: usize,
    pub model_mass_kg: f64,
    pub model_viscous_n_s_per_m: f64,
    pub sync_gain_per_s: f64,
    /// Kinematic: F̄, τ and v₀.
    pub follower_force_n: f64,
    pub follower_time_s: f64,
    pub min_speed_m_s: f64,
    /// The leader's goal, its steering (consensus) and its feedback (kinematic), read by the
    /// leader only.
    pub v_des_m_s: Vector2<f64>,
    pub steer_gain_n_per_m: f64,
    pub leader_gain_n_s_m: f64,
    pub leader_max_force_n: Option<f64>,
}

/// Who a robot is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Leader,
    Follower,
}

/// One robot.
#[derive(Debug, Clone)]
pub struct ForceAntsAgent {
    sh: Arc<TeamConstants<ForceAntsConfig>>,
    role: Role,
    /// This step's and the last step's velocity readings (the last is valid after one step).
    v_m_s: Vector2<f64>,
    v_prev_m_s: Option<Vector2<f64>>,
    /// The force it applies this step.
    f_n: Vector2<f64>,
    /// Consensus: the team's total force the last step, as this robot's readings show it.
    total_seen_n: Vector2<f64>,
    /// Consensus: the team size this robot counts (N at the start, less every crash it saw).
    count: usize,
    /// The previous reading of the total and its previous change, for [`law::total_drop`].
    total_prev_n: Option<Vector2<f64>>,
    change_prev_n: Option<Vector2<f64>>,
    /// The running mean square of [`law::total_drop`] (N²: what it reads without a crash, the
    /// steering's smooth change, rotation, noise), and how many samples it has averaged.
    jitter: f64,
    jitter_samples: u64,
    /// The sample after a counted crash rebounds by as much: it is left out of `jitter`.
    skip_jitter: bool,
    /// The leader: since when its speed has been short of its goal by more than [`SHORT_REL`].
    short_since_s: Option<f64>,
    /// The net angle its point velocity has turned (rad), and when it stopped pushing (s).
    turned_rad: f64,
    stopped_at_s: Option<f64>,
    t_s: f64,
}

/// A crash is counted when more than half a robot's share vanished in one step…
const RECOUNT_MIN_SHARES: f64 = 0.5;
/// …within this of a whole number of shares…
const RECOUNT_WHOLE: f64 = 0.25;
/// …and that is this many times the root mean square of what the robot reads without one (6:
/// a Gaussian reading exceeds it once in 10⁹ samples).
const RECOUNT_SIGMAS: f64 = 6.0;
/// A robot stops pushing once the velocity at its point has turned, net, more than half a
/// turn while the load moved (readings slower than `min_speed_m_s` add nothing): a load the law
/// translates turns it by the load's own small rotation only — a reversal passes through rest,
/// and is not counted —, a load that spins up turns it round and round.
pub const MAX_TURN_RAD: f64 = std::f64::consts::PI;
/// The leader reports a speed that stays short of its goal by more than this fraction…
const SHORT_REL: f64 = 0.02;
/// …for this long (s), in a run this long at least (s): the steering's loop settles in a few
/// seconds on the pages' loads (4.6 s on the plank, 6.1 s under the piano).
const SHORT_FOR_S: f64 = 5.0;
const SHORT_FROM_S: f64 = 10.0;
/// The running mean square averages over this long (s); nothing is counted before a robot has
/// averaged this long.
const JITTER_TIME_S: f64 = 1.0;

impl ForceAntsAgent {
    /// The team's constants, shared by every robot.
    #[must_use]
    pub fn shared(cfg: ForceAntsConfig) -> Arc<TeamConstants<ForceAntsConfig>> {
        Arc::new(TeamConstants(cfg))
    }

    /// A robot from its own context, its role, the team's constants and the force it starts
    /// with.
    #[must_use]
    pub fn new(
        ctx: &AgentContext,
        role: Role,
        sh: &Arc<TeamConstants<ForceAntsConfig>>,
        f0_n: Vector2<f64>,
    ) -> Self {
        debug_assert_eq!(ctx.dt_s, sh.dt_s, "the team's dt is the robot's");
        Self {
            sh: Arc::clone(sh),
            role,
            v_m_s: Vector2::zeros(),
            v_prev_m_s: None,
            f_n: f0_n,
            total_seen_n: Vector2::from_element(f64::NAN),
            count: sh.n,
            total_prev_n: None,
            change_prev_n: None,
            jitter: 0.0,
            jitter_samples: 0,
            skip_jitter: false,
            short_since_s: None,
            turned_rad: 0.0,
            stopped_at_s: None,
            t_s: 0.0,
        }
    }

    /// The team size this robot counts now.
    #[must_use]
    pub fn count(&self) -> usize {
        self.count
    }

    /// Counts the robots whose force vanished from this reading of the total (see
    /// [`law::total_drop`]): a drop of more than half a share that stands out of the readings'
    /// own jitter by [`RECOUNT_SIGMAS`]. Under velocity noise the jitter is tens of shares and
    /// nothing is counted, and the leader reports the speed the leak leaves (`speed_short`).
    fn recount(&mut self, seen: &Vector2<f64>) {
        if let Some(prev) = self.total_prev_n {
            let change = seen - prev;
            if let Some(change_prev) = self.change_prev_n {
                let drop_n = law::total_drop(seen, &prev, &change_prev);
                let share_n = prev.norm() / self.count as f64;
                let d = if share_n > 0.0 { drop_n / share_n } else { 0.0 };
                let warm = self.jitter_samples as f64 * self.sh.dt_s >= JITTER_TIME_S;
                // A drop of whole shares: what a synchronised team shows. A drop between two whole
                // numbers comes from robots that did not share equally (an unsynchronised team):
                // it cannot be counted (the leader reports the leak it leaves).
                let whole = (d - d.round()).abs() <= RECOUNT_WHOLE;
                let crash = warm
                    && whole
                    && d > RECOUNT_MIN_SHARES
                    && drop_n * drop_n > RECOUNT_SIGMAS.powi(2) * self.jitter;
                if crash {
                    let k = d.round() as usize;
                    self.count = self.count.saturating_sub(k).max(1);
                    self.skip_jitter = true;
                } else if self.skip_jitter {
                    self.skip_jitter = false;
                } else {
                    let w = (self.sh.dt_s / JITTER_TIME_S).min(1.0);
                    self.jitter += w * (drop_n * drop_n - self.jitter);
                    self.jitter_samples += 1;
                }
            }
            self.change_prev_n = Some(change);
        }
        self.total_prev_n = Some(*seen);
    }

    /// The leader's watch on its goal: with every robot counted, the steering integrates the
    /// velocity error into the team's force and the speed reaches v_des; a crash nobody could
    /// count (velocity noise hides it, or the team had not synchronised) leaves the survivors
    /// dividing by a stale N̂, a leak of γ (N̂ − n) S that holds the speed at
    /// k_s v_des / (k_s + γ (N̂ − n) c) for good (see [`law::total_drop`]). The leader sees that
    /// steady shortfall at its own point, and reports it.
    fn watch_speed(&mut self, c: &ForceAntsConfig) {
        let goal = c.v_des_m_s.norm();
        if c.steer_gain_n_per_m <= 0.0 || goal <= 0.0 {
            return;
        }
        let short = (c.v_des_m_s - self.v_m_s).norm() > SHORT_REL * goal;
        self.short_since_s = match (short, self.short_since_s) {
            (false, _) => None,
            (true, None) => Some(self.t_s),
            (true, since) => since,
        };
    }

    /// The consensus law for this step (followers and leader) and its guard.
    fn consensus(&mut self) -> Vector2<f64> {
        let c = self.sh.0;
        if let Some(v_prev) = self.v_prev_m_s {
            self.turned_rad += law::turn(&v_prev, &self.v_m_s, c.min_speed_m_s);
            if self.stopped_at_s.is_none() && self.turned_rad.abs() > MAX_TURN_RAD {
                self.stopped_at_s = Some(self.t_s);
            }
        }
        if self.stopped_at_s.is_some() {
            return Vector2::zeros();
        }
        // The first step has no acceleration to read: the force is held.
        let seen = self.v_prev_m_s.map(|v_prev| {
            law::total_force_seen(
                c.model_mass_kg,
                c.model_viscous_n_s_per_m,
                &self.v_m_s,
                &v_prev,
                c.dt_s,
            )
        });
        let mut f = match seen {
            None => self.f_n,
            Some(seen) => {
                self.recount(&seen);
                self.total_seen_n = seen;
                law::consensus_step(&self.f_n, &seen, self.count, c.sync_gain_per_s, c.dt_s)
            }
        };
        if self.role == Role::Leader {
            let u = law::steer(&c.v_des_m_s, &self.v_m_s, c.steer_gain_n_per_m);
            self.watch_speed(&c);
            f += u * c.dt_s;
        }
        f
    }
}

impl Agent for ForceAntsAgent {
    /// No communication at all: the papers' point.
    type Msg = ();
    type Edge = ();

    fn edge(&self, _neighbor: crate::ids::RobotId) {}

    const PROBES: &'static [ProbeSpec] = &[
        ProbeSpec {
            name: "force",
            width: 2,
        },
        ProbeSpec {
            name: "total_seen",
            width: 2,
        },
        ProbeSpec {
            name: "leader",
            width: 1,
        },
        ProbeSpec {
            name: "count",
            width: 1,
        },
        ProbeSpec {
            name: "stopped",
            width: 1,
        },
    ];

    fn sense(&mut self, _edges: &mut [()], local: &Local) {
        self.t_s = local.t_s;
        self.v_prev_m_s = if local.step == 0 {
            None
        } else {
            Some(self.v_m_s)
        };
        self.v_m_s = local.v_contact_in_world;
    }

    fn exchange(
        &mut self,
        _edges: &mut [()],
        _round: u32,
        _inbox: &Inbox<'_, ()>,
        _out: &mut Outbox<'_, ()>,
    ) {
    }

    fn act(&mut self, _edges: &mut [()]) -> Command {
        let c = &self.sh.0;
        self.f_n = match (c.law, self.role) {
            (ForceAntsLaw::Consensus, _) => self.consensus(),
            (ForceAntsLaw::Kinematic, Role::Leader) => law::leader_force(
                &c.v_des_m_s,
                &self.v_m_s,
                c.leader_gain_n_s_m,
                c.leader_max_force_n,
            ),
            (ForceAntsLaw::Kinematic, Role::Follower) => {
                let u = law::kinematic_target(&self.v_m_s, c.follower_force_n, c.min_speed_m_s);
                law::kinematic_step(&self.f_n, &u, c.follower_time_s, c.dt_s)
            }
        };
        Command::Force(self.f_n)
    }

    fn probe(&self, _edges: &[()], out: &mut [f64]) {
        out[0] = self.f_n.x;
        out[1] = self.f_n.y;
        out[2] = self.total_seen_n.x;
        out[3] = self.total_seen_n.y;
        out[4] = f64::from(u8::from(self.role == Role::Leader));
        out[5] = self.count as f64;
        out[6] = f64::from(u8::from(self.stopped_at_s.is_some()));
    }

    fn report(&self, _edges: &[()], out: &mut Vec<Report>) {
        if let Some(since) = self.short_since_s {
            if self.stopped_at_s.is_none()
                && self.t_s >= SHORT_FROM_S
                && self.t_s - since >= SHORT_FOR_S
            {
                out.push(Report::new(
                    "speed_short",
                    format!(
                        "the leader's velocity stayed more than {:.0} % off its goal over the last {:.0} s: \
                         either the team's force leaks (a robot that stopped pushing was not counted: \
                         velocity noise hides a crash from the robots, and so does a team not yet \
                         synchronised, so the survivors still divide by the old team size), or the load \
                         turns (the survivors of a crash no longer stand balanced about its centre of \
                         mass, and robots that apply no torque cannot hold its heading), or the goal \
                         needs more force than the team has",
                        100.0 * SHORT_REL,
                        self.t_s - since
                    ),
                ));
            }
        }
        if self.stopped_at_s.is_some() {
            out.push(Report::new(
                "spin_runaway",
                format!(
                    "the velocity at its attachment point turned more than {:.0}° (the load spins, \
                     which the consensus law feeds when the robots stand outside the load's radius of \
                     gyration): it stopped pushing",
                    MAX_TURN_RAD.to_degrees()
                ),
            ));
        }
    }
}
