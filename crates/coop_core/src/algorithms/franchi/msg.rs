//! What a `franchi` robot tells its neighbours each round. Fixed size: it depends on nothing
//! but the constants below, so a robot's bandwidth is (its degree) × (this) × R.

use super::membership::FaultKey;
use serde::{Deserialize, Serialize};

/// Velocity samples each message repeats, newest first: up to HISTORY − 1 consecutive lost
/// messages cost no sample.
pub const HISTORY: usize = 4;

/// Inputs of the team averages, in order: contact velocity (2), ‖v_Ci − v̄‖² (1), ‖ẑ_i‖² (1),
/// applied force less its known zero-sum part (2), η's summand (1), the anchor's indicator (1),
/// the centroid iteration's x_i in the body frame (2: its mean is the iteration's drift), the
/// robot's fit of J⁻¹ and whether it has one (2), the same for m⁻¹ (2).
pub const DYN: usize = 14;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FranchiMsg {
    /// Low byte of the sender's step of `v_hist[0]` (the receiver knows the step to within 255).
    pub step_lo: u8,
    /// The sender's measured contact velocity at steps step, step − 1, …
    pub v_hist: [[f64; 2]; HISTORY],
    pub degree: u32,
    /// Centroid estimation state x_j (≈ z_j).
    pub centroid: [f64; 2],
    /// Push-sum running totals of the team averages (σ, and τ for the weights).
    pub sigma: [f64; DYN],
    pub tau: f64,
    /// The latest change of the team's membership the sender knows of (zero: none), and the
    /// smallest robot id it has heard of since: the count's anchor (see `membership`).
    pub fault: FaultKey,
    pub min_id: u32,
    /// Some robot of the team could not freeze n̂ and Σ‖ẑ_i‖² under this membership (it
    /// excites nothing), so what the others fit would miss its forces: flooded, and every
    /// robot then stops identifying.
    pub unfit: bool,
    /// The step from which the spin-up gain is held (the smallest heard; `u32::MAX`: not yet).
    /// Fixed width ([`Fixed`]), as the ids below: a message's size must not depend on the time,
    /// the ids or n.
    pub spin_frozen: Fixed,
    /// Up to [`DROPPED`] neighbours the sender no longer hears (`u32::MAX`: none): a neighbour
    /// that still hears the sender drops the link too, so that no link is one-sided.
    pub dropped: [Fixed; DROPPED],
    /// The smallest robot id the sender reaches in the current window (its low byte:
    /// `reach_window`) through every live link, and through the links whose z_ij is known: if
    /// the two differ anywhere, the links with a direction do not connect the team.
    pub reach: [Fixed; 2],
    pub reach_window: u8,
    /// The phase the sender is in and how many extensions of it it knows are asked for
    /// (`FranchiPhases::max_extensions`).
    pub ext: [u8; 2],
    /// The sender's excitation-amplitude proposal round (its tag) and the smallest proposals
    /// it heard in it, torque and force, as levels (`agent/amplitude.rs`).
    pub amp: [u8; 3],
}

/// A u32 sent as its four little-endian bytes (postcard writes a u32 as a varint, whose length
/// depends on the value).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fixed(pub [u8; 4]);

impl Fixed {
    #[must_use]
    pub fn of(v: u32) -> Self {
        Self(v.to_le_bytes())
    }

    #[must_use]
    pub fn get(self) -> u32 {
        u32::from_le_bytes(self.0)
    }
}

/// Neighbours a message can name as no longer heard.
pub const DROPPED: usize = 2;

/// The full step a low byte refers to, for a receiver at step `now` (messages are never more
/// than 255 steps old: the router's latency is bounded far below that).
#[must_use]
pub fn step_of(step_lo: u8, now: u64) -> Option<u64> {
    let back = (now as u8).wrapping_sub(step_lo);
    now.checked_sub(u64::from(back))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn size_is_fixed_and_steps_round_trip() {
        let m = FranchiMsg {
            step_lo: 200,
            v_hist: [[1.0, -2.0]; HISTORY],
            degree: 2,
            centroid: [0.1, 0.2],
            sigma: [f64::MAX; DYN],
            tau: 0.5,
            fault: FaultKey::default(),
            min_id: 3,
            unfit: false,
            spin_frozen: Fixed::of(u32::MAX),
            dropped: [Fixed::of(u32::MAX); DROPPED],
            reach: [Fixed::of(3); 2],
            reach_window: 0,
            ext: [1, 0],
            amp: [0; 3],
        };
        // Varints: degree, the key's three fields and min_id take one byte each here; a bool one;
        // the fixed-width fields four bytes each, whatever their value.
        assert_eq!(
            crate::net::encoded_len(&m),
            1 + 8 * 8 + 1 + 16 + 8 * DYN + 8 + 3 + 1 + 1 + 4 + 4 * DROPPED + 4 * 2 + 1 + 2 + 3
        );
        for now in [0u64, 5, 255, 256, 1000, 70_000] {
            for back in 0..5u64.min(now + 1) {
                assert_eq!(step_of((now - back) as u8, now), Some(now - back));
            }
        }
    }
}
