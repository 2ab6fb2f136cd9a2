//! What travels on the star (variant B of the equations page, §10): robot-level work stays on
//! each robot, only object-space vectors travel, so a message's size depends neither on the
//! team size nor on the robot's number of joints.
//!
//! - [`Uplink`], robot → coordinator, 24 f64 + a 1-byte step tag: postcard payload
//!   1 (variant) + 1 + 192 = 194 B, on the wire 25 (header) + 2 (length) + 194 = 221 B.
//! - [`Downlink`], coordinator → robot, 6 f64 + the tag: 1 + 1 + 48 = 50 B, on the wire
//!   25 + 1 + 50 = 76 B.
//!
//! - [`PredictiveAdaptiveMsg::Hold`] and [`PredictiveAdaptiveMsg::Stop`], coordinator → robot,
//!   no payload: 1 B, on the wire 25 + 1 + 1 = 27 B. Sent only when the coordinator cannot
//!   answer (an uplink more than [`super::agent::STALE_STEPS`] steps old) or has stopped the
//!   team (a robot fell silent), in place of the downlink: a fault-free run never sends one.
//!
//! A leaf sends and receives one of each per step, whatever N; the coordinator receives N − 1
//! uplinks and sends N − 1 downlinks: (221 + 76)(N − 1) = 297 (N − 1) B per step — centralized,
//! so linear in N, and measured by the router like any other traffic.
//!
//! **The step tags are one byte** (the step mod 256), so that a message's size never depends on
//! the time. A tag is decoded once, when its message arrives, into the full step (the latest
//! step up to now with that tag), and only full steps are compared after that. The decoding is
//! exact while a message's data are less than 256 steps old when it arrives, and the agents
//! make sure they are: an uplink arrives within ⌈L/R⌉ + 1 steps of its reading, the coordinator
//! never sends an answer from data more than `STALE_STEPS` old (it sends `Hold` instead), and
//! the run is refused when the answers could not arrive within `STALE_STEPS` (`build::check`),
//! so a downlink's data are at most 2·`STALE_STEPS` + 1 < 256 steps old on arrival.

use serde::{Deserialize, Serialize};

/// One message type for both directions (the runtime routes one type per algorithm).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum PredictiveAdaptiveMsg {
    Up(Uplink),
    Down(Downlink),
    /// The coordinator has no answer from data at most `STALE_STEPS` old this step (a robot's
    /// uplinks were lost, or it has fallen silent and the bound has not yet passed): brake.
    Hold,
    /// The coordinator has stopped the team (a robot fell silent for longer than the channel
    /// explains: a crash): brake to rest and hold, for good.
    Stop,
}

/// Robot i's reading and local results of one step, in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Uplink {
    /// The sender's step index mod 256: the coordinator knows which uplinks are of this step.
    pub step: u8,
    /// Tool pose z_i = K_i(q_i) (9): x, y (m), φ (rad, unwrapped).
    pub pose: [f64; 3],
    /// Tool twist ż_i = J_i q̇_i (10).
    pub twist: [f64; 3],
    /// The measured wrist wrench F_i on the load (N, N·m about the grasp point).
    pub wrench: [f64; 3],
    /// Λ̂_i = (J_i Ĥ_i⁻¹ J_iᵀ)⁻¹, the tool's operational-space inertia, upper triangle
    /// (00, 01, 02, 11, 12, 22): the robot's block of Â (47).
    pub lambda: [f64; 6],
    /// dΛ̂_i/dt, same layout: its block of dÂ/dt in τ_3 (45).
    pub lambda_dot: [f64; 6],
    /// s_i = J̄_iᵀ e_p1,i: the robot's prediction error mapped to its tool, its block of
    /// G J⁻ᵀ e_p1 in (45) and (62).
    pub s: [f64; 3],
}

/// What the coordinator asks of robot i for this step, world frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Downlink {
    /// The step (mod 256) of the data this was computed from.
    pub step: u8,
    /// ā_i = T_iᵀ z̈* + Ṫ_iᵀ ż: the acceleration the tool must have (grasp-point twist rate).
    pub accel: [f64; 3],
    /// μ_i = F_I,d,i − k_I (∫e_f)_i + T_iᵀ β: the wrench the tool must apply on the load
    /// (N, N·m about the grasp point): internal part (43) plus its share of the motion (44)–(45).
    pub wrench: [f64; 3],
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::net::encoded_len;
    use crate::net::wire::envelope_len;

    /// The sizes the module doc (and the traffic test) rely on.
    #[test]
    fn wire_sizes_are_fixed() {
        let up = PredictiveAdaptiveMsg::Up(Uplink {
            step: 255,
            pose: [1e300; 3],
            twist: [0.0; 3],
            wrench: [-1.0; 3],
            lambda: [2.0; 6],
            lambda_dot: [0.0; 6],
            s: [f64::NAN; 3],
        });
        let down = PredictiveAdaptiveMsg::Down(Downlink {
            step: 0,
            accel: [0.5; 3],
            wrench: [1.0; 3],
        });
        assert_eq!(encoded_len(&up), 194);
        assert_eq!(envelope_len(encoded_len(&up)), 221);
        assert_eq!(encoded_len(&down), 50);
        assert_eq!(envelope_len(encoded_len(&down)), 76);
        for m in [PredictiveAdaptiveMsg::Hold, PredictiveAdaptiveMsg::Stop] {
            assert_eq!(envelope_len(encoded_len(&m)), 27);
        }
    }
}
