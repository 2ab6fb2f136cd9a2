//! The robot controller of eqs. (3) and (39).

use crate::agent::{Agent, AgentContext, Command, Local, ProbeSpec, TeamConstants};
use crate::net::{Inbox, Outbox};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Gains and the one piece of task knowledge each robot has: the desired velocity (speed along
/// the target direction), in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TransportPiGains {
    /// Proportional gain k (N·s/m).
    pub k: f64,
    /// Integral gain k_I (N/m); 0 gives the P controller of eq. (3).
    #[serde(default)]
    pub k_i: f64,
    /// v_des times the unit target direction (m/s); default the paper's v_des = 0.1 m/s, along
    /// +x.
    #[serde(default = "paper_v_des")]
    pub v_des_m_s: [f64; 2],
}

fn paper_v_des() -> [f64; 2] {
    [0.1, 0.0]
}

/// One robot of the transport team.
///
/// Eq. (39): u_i = k (v_des − v_i) + k_I ∫₀ᵗ (v_des − v_i) dτ, componentwise along and across
/// the target direction; with k_I = 0 this is eq. (3). The integral is accumulated by the
/// rectangle rule including the current sample: σ_n = σ_{n−1} + e_n dt.
#[derive(Debug, Clone)]
pub struct TransportPiAgent {
    /// The gains and dt, identical at every robot: kept once for the team.
    sh: Arc<TeamConstants<(TransportPiGains, f64)>>,
    v_meas_in_world: Vector2<f64>,
    integral_m: Vector2<f64>,
}

impl TransportPiAgent {
    /// The team's shared constants: the gains and the control period.
    #[must_use]
    pub fn shared(
        gains: TransportPiGains,
        dt_s: f64,
    ) -> Arc<TeamConstants<(TransportPiGains, f64)>> {
        Arc::new(TeamConstants((gains, dt_s)))
    }

    /// A robot from its own context and the team's gains ([`TransportPiAgent::shared`]).
    #[must_use]
    pub fn new(ctx: &AgentContext, sh: &Arc<TeamConstants<(TransportPiGains, f64)>>) -> Self {
        debug_assert_eq!(ctx.dt_s, sh.1, "the team's dt is the robot's");
        Self {
            sh: Arc::clone(sh),
            v_meas_in_world: Vector2::zeros(),
            integral_m: Vector2::zeros(),
        }
    }

    /// The force of eq. (39) for velocity error `e` and accumulated error `sigma`.
    #[must_use]
    pub fn control_law(
        gains: &TransportPiGains,
        e: &Vector2<f64>,
        sigma: &Vector2<f64>,
    ) -> Vector2<f64> {
        gains.k * e + gains.k_i * sigma
    }
}

impl Agent for TransportPiAgent {
    /// No communication at all: the paper's point.
    type Msg = ();
    type Edge = ();

    fn edge(&self, _neighbor: crate::ids::RobotId) {}
    const PROBES: &'static [ProbeSpec] = &[
        ProbeSpec {
            name: "v_meas",
            width: 2,
        },
        ProbeSpec {
            name: "integral",
            width: 2,
        },
    ];

    fn sense(&mut self, _edges: &mut [()], local: &Local) {
        self.v_meas_in_world = local.v_contact_in_world;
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
        let (gains, dt_s) = &self.sh.0;
        let e = Vector2::from(gains.v_des_m_s) - self.v_meas_in_world;
        self.integral_m += e * *dt_s;
        Command::Force(Self::control_law(gains, &e, &self.integral_m))
    }

    fn probe(&self, _edges: &[()], out: &mut [f64]) {
        out[0] = self.v_meas_in_world.x;
        out[1] = self.v_meas_in_world.y;
        out[2] = self.integral_m.x;
        out[3] = self.integral_m.y;
    }
}
