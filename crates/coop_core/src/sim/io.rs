//! Each robot's private I/O, by position: what it commanded last step, what it measured (kept
//! only for the recorder), its sensor-noise stream — and who is still alive.

use crate::agent::Command;
use crate::ids::{Stream, rng_for};
use crate::model::MAX_DOF;
use crate::net::{ChannelModel, Layout};
use crate::scenario::NoiseSpec;
use nalgebra::Vector2;
use rand_chacha::ChaCha8Rng;

/// Flat per-robot I/O of the loop, indexed by position.
pub(crate) struct Io {
    /// What the world keeps of the command of the step just acted (the plant applies it; the
    /// robot senses it back): a force for force robots (`tau` empty), a generalized force for
    /// manipulators (`force` empty) — 16 or 40 bytes a robot, not a 48-byte `Command`.
    pub(crate) force: Vec<Vector2<f64>>,
    pub(crate) tau: Vec<[f64; MAX_DOF]>,
    /// The velocity each robot measured at a recorded step (force robots; `robot_vel`).
    pub(crate) v_meas: Vec<Vector2<f64>>,
    /// Sensor noise streams, one per robot (empty when the scenario has no sensor noise: the
    /// streams are 300 bytes each and would be swept every step for nothing).
    pub(crate) rng: Vec<ChaCha8Rng>,
}

impl Io {
    pub(crate) fn new(n: usize, seed: u64, noise: &NoiseSpec, layout: &Layout, arms: bool) -> Self {
        Self {
            force: if arms {
                Vec::new()
            } else {
                vec![Vector2::zeros(); n]
            },
            tau: if arms {
                vec![[0.0; MAX_DOF]; n]
            } else {
                Vec::new()
            },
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
        self.force.capacity() * 16
            + self.tau.capacity() * 8 * MAX_DOF
            + self.v_meas.capacity() * 16
            + self.rng.capacity() * std::mem::size_of::<ChaCha8Rng>()
    }
}

/// The force of a command (zero unless it is a force).
#[inline]
pub(crate) fn force_of(cmd: &Command) -> Vector2<f64> {
    match cmd {
        Command::Force(f) => *f,
        Command::Idle | Command::Generalized(_) => Vector2::zeros(),
    }
}

/// The generalized force of a command (zero unless it is one).
#[inline]
pub(crate) fn tau_of(cmd: &Command) -> [f64; MAX_DOF] {
    match cmd {
        Command::Generalized(u) => *u,
        Command::Idle | Command::Force(_) => [0.0; MAX_DOF],
    }
}

/// One robot's I/O during its turn.
pub(crate) struct RobotIo<'a> {
    /// Last step's force (force robots) or generalized force (manipulators).
    pub(crate) force: Option<&'a Vector2<f64>>,
    pub(crate) tau: Option<&'a [f64; MAX_DOF]>,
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
