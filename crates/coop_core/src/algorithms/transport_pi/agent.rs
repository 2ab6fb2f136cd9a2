//! The robot controller of eqs. (3) and (39).

use crate::agent::{Agent, AgentContext, Command, Local, ProbeSpec};
use crate::net::{Inbox, Outbox};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// Gains and the one piece of task knowledge each robot has: the desired velocity (speed along
/// the target direction), in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransportPiGains {
    /// Proportional gain k (N·s/m).
    pub k: f64,
    /// Integral gain k_I (N/m); 0 gives the P controller of eq. (3).
    #[serde(default)]
    pub k_i: f64,
    /// v_des times the unit target direction (m/s).
    pub v_des_m_s: [f64; 2],
}

/// One robot of the transport team.
///
/// Eq. (39): u_i = k (v_des − v_i) + k_I ∫₀ᵗ (v_des − v_i) dτ, componentwise along and across
/// the target direction; with k_I = 0 this is eq. (3). The integral is accumulated by the
/// rectangle rule including the current sample: σ_n = σ_{n−1} + e_n dt.
#[derive(Debug, Clone)]
pub struct TransportPiAgent {
    gains: TransportPiGains,
    dt_s: f64,
    v_meas_in_world: Vector2<f64>,
    integral_m: Vector2<f64>,
}

impl TransportPiAgent {
    #[must_use]
    pub fn new(ctx: &AgentContext, gains: TransportPiGains) -> Self {
        Self {
            gains,
            dt_s: ctx.dt_s,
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

    fn exchange(&mut self, _edges: &mut [()], _round: u32, _inbox: &Inbox<'_, ()>, _out: &mut Outbox<'_, ()>) {}

    fn act(&mut self, _edges: &mut [()]) -> Command {
        let e = Vector2::from(self.gains.v_des_m_s) - self.v_meas_in_world;
        self.integral_m += e * self.dt_s;
        Command::Force(Self::control_law(&self.gains, &e, &self.integral_m))
    }

    fn probe(&self, _edges: &[()], out: &mut [f64]) {
        out[0] = self.v_meas_in_world.x;
        out[1] = self.v_meas_in_world.y;
        out[2] = self.integral_m.x;
        out[3] = self.integral_m.y;
    }
}
