//! The step API: a run whose robots are driven from outside the loop, one control step at a
//! time, in batches of independent copies.
//!
//! A step of a copy is the loop's step cut in two at the decision. [`EnvBatch::reset`] and the
//! end of every [`EnvBatch::step`] *observe*: who is alive, each live robot's own sensor reading
//! (the same [`crate::agent::Local`] a built-in agent gets, noise from its own stream) and its
//! inbox, read before anything is sent in the round ([`crate::net::Router::peek`]). The caller
//! decides; `step` then *acts*: each robot's command and its messages (one for every neighbour,
//! or one per neighbour) go through the same router — latency, drops, byte budgets, link
//! failures, crashes and counters unchanged — and the world integrates one control step.
//!
//! So a robot that decides on its observation at step k does what a built-in agent does in a
//! step with one communication round: it reads what its neighbours sent `latency` rounds ago,
//! sends, and acts. `rounds_per_step` is therefore 0 (no messages) or 1.
//!
//! Arrays are flat, row-major, robots in id order: observations `(copies, n, …)`, actions the
//! same. Copies are stepped in parallel (rayon), each serially, so a copy's results do not
//! depend on the batch, the thread count or the other copies.
//!
//! **Seeds.** The graph and everything else the plan builds come from the scenario's seed, once
//! for the batch (every copy has the same team and shapes). Episode e of copy b draws its sensor
//! noise and message drops from [`copy_seed`]`(base, b, e)`: the scenario's own seed for copy 0's
//! first episode (so `reset()` then stepping the policy of a built-in algorithm reproduces
//! `run`), a mix of (base, b, e) otherwise. `reset(Some(s))` makes `s` the base and restarts
//! every copy's episode count.

mod batch;
mod copy;
mod puppet;

pub use batch::{Actions, Buffers, EnvBatch, Messages, Observations, StepInfo};
pub use puppet::{Floats, MAX_MESSAGE_WIDTH, Puppet, PuppetEdge};

use crate::ids::mix64;

/// The seed of episode `episode` of copy `copy` under base seed `base`: `base` itself for the
/// first episode of copy 0, SplitMix64 of (base, copy, episode) otherwise.
#[must_use]
pub fn copy_seed(base: u64, copy: u64, episode: u64) -> u64 {
    if copy == 0 && episode == 0 {
        base
    } else {
        mix64(mix64(mix64(base) ^ copy.wrapping_add(1)) ^ episode)
    }
}

/// The shapes of one copy's arrays, per robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EnvShape {
    pub n: usize,
    /// Inbox slots: the team's largest degree. Slot j of robot i is its j-th neighbour in id
    /// order ([`EnvBatch::neighbors`]).
    pub slots: usize,
    /// Numbers per message (0: no messages).
    pub message_width: usize,
    /// Sensor values: 4 for force robots (`v_contact_x, v_contact_y, f_applied_x,
    /// f_applied_y`), 3·dof + 3 for manipulators (`q[dof], qd[dof], wrench_on_load[3],
    /// tau_applied[dof]`, zero past an arm's own dof).
    pub sensor_width: usize,
    /// Command values: 2 for a force robot (the force, N, world frame), `dof` for manipulators
    /// (the generalized force in q order).
    pub command_width: usize,
    /// The team's largest number of generalized coordinates (0 for force robots).
    pub dof: usize,
}

impl EnvShape {
    #[must_use]
    pub fn arms(&self) -> bool {
        self.dof > 0
    }
}
