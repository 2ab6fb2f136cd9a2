//! Each robot's private I/O, by position: what it commanded last step, what it measured (kept
//! only for the recorder), its sensor-noise stream — and who is still alive.

use crate::agent::Command;
use crate::ids::{Stream, rng_for};
use crate::net::{ChannelModel, Layout};
use crate::scenario::NoiseSpec;
use nalgebra::Vector2;
use rand_chacha::ChaCha8Rng;

/// Flat per-robot I/O of the loop, indexed by position.
pub(crate) struct Io {
    /// The command of the step just acted (the plant applies it; the robot senses it back).
    pub(crate) cmd: Vec<Command>,
    /// The velocity each robot measured at a recorded step (force robots; `robot_vel`).
    pub(crate) v_meas: Vec<Vector2<f64>>,
    /// Sensor noise streams, one per robot (empty when the scenario has no sensor noise: the
    /// streams are 300 bytes each and would be swept every step for nothing).
    pub(crate) rng: Vec<ChaCha8Rng>,
}

impl Io {
    pub(crate) fn new(n: usize, seed: u64, noise: &NoiseSpec, layout: &Layout) -> Self {
        Self {
            cmd: vec![Command::Idle; n],
            v_meas: vec![Vector2::zeros(); n],
            rng: if noise.is_zero() {
                Vec::new()
            } else {
                (0..n)
                    .map(|p| rng_for(seed, Stream::SensorNoise, u64::from(layout.id_of(p))))
                    .collect()
            },
        }
    }

    pub(crate) fn heap_bytes(&self) -> usize {
        self.cmd.capacity() * std::mem::size_of::<Command>()
            + self.v_meas.capacity() * 16
            + self.rng.capacity() * std::mem::size_of::<ChaCha8Rng>()
    }
}

/// One robot's I/O during its turn.
pub(crate) struct RobotIo<'a> {
    pub(crate) cmd: &'a mut Command,
    /// `Some` on recorded steps only.
    pub(crate) v_meas: Option<&'a mut Vector2<f64>>,
    /// `Some` when the scenario has sensor noise.
    pub(crate) rng: Option<&'a mut ChaCha8Rng>,
}

/// Who is alive, by position, kept up to date from the crash schedule in O(crashes) per step.
pub(crate) struct Liveness {
    pub(crate) alive: Vec<bool>,
    /// (t_s, position), latest first (popped from the back as time passes).
    pending: Vec<(f64, usize)>,
}

impl Liveness {
    pub(crate) fn new(n: usize, channel: &ChannelModel, layout: &Layout) -> Self {
        let mut pending: Vec<(f64, usize)> = channel
            .crashes
            .iter()
            .filter(|c| (c.robot as usize) < n)
            .map(|c| (c.t_s, layout.pos_of(c.robot)))
            .collect();
        pending.sort_by(|a, b| b.0.total_cmp(&a.0));
        Self {
            alive: vec![true; n],
            pending,
        }
    }

    /// Marks the robots whose crash time has come by `t_s` (a robot runs while t < t_crash).
    pub(crate) fn advance(&mut self, t_s: f64) {
        while self.pending.last().is_some_and(|&(t, _)| t_s >= t) {
            let (_, p) = self.pending.pop().expect("checked");
            self.alive[p] = false;
        }
    }
}
