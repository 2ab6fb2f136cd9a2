//! One copy of a batch: a run of [`Puppet`]s over either world, observed and acted on in turn.

use super::puppet::{Floats, Puppet};
use super::{EnvShape, Messages};
use crate::agent::Command;
use crate::error::CoreError;
use crate::model::MAX_DOF;
use crate::plant::BodySnapshot;
use crate::scenario::Plan;
use crate::sim::arm_world::ArmWorld;
use crate::sim::engine::Engine;
use crate::sim::payload_world::PayloadWorld;
use crate::sim::{Notes, RunOutput, World};
use nalgebra::Vector2;
use std::sync::Arc;

/// One copy's part of the observation arrays (robots in id order).
pub(super) struct ObsRows<'a> {
    pub(super) sensors: &'a mut [f64],
    pub(super) inbox: &'a mut [f64],
    pub(super) inbox_mask: &'a mut [bool],
    pub(super) alive: &'a mut [bool],
}

/// One copy's part of the actions.
pub(super) struct ActRows<'a> {
    pub(super) command: &'a [f64],
    pub(super) messages: Messages<'a>,
}

/// A copy's run, whatever its world.
pub(super) trait Driven: Send {
    /// Opens the current step and writes what each robot observes; returns whether any robot
    /// is alive.
    fn observe(&mut self, shape: &EnvShape, obs: &mut ObsRows<'_>) -> Result<bool, CoreError>;
    /// Applies the actions and plays the rest of the step (record, integrate).
    fn act(&mut self, shape: &EnvShape, act: &ActRows<'_>) -> Result<(), CoreError>;
    /// The load and each robot's point and last command (id order).
    fn state(
        &self,
        shape: &EnvShape,
        points: &mut [Vector2<f64>],
        command: &mut [f64],
    ) -> BodySnapshot;
    /// The step about to be played (observed, not yet acted on).
    fn k(&self) -> u64;
    /// The last step of the run (the one at t = duration).
    fn last(&self) -> u64;
    fn finish(self: Box<Self>) -> RunOutput;
}

/// Builds copy `plan` (its `spec.seed` is the copy's) with recording on or off.
pub(super) fn build(
    plan: &Plan,
    record: bool,
    notes: &Notes,
) -> Result<Box<dyn Driven>, CoreError> {
    let n = plan.n();
    let agents = crate::error::try_vec("agents", n, |_| Puppet::new())?;
    let physics = plan.spec.execution.physics;
    Ok(match &plan.arms {
        Some(arms) => {
            let mut e = Engine::new(
                plan,
                ArmWorld::new(arms, physics, &plan.layout),
                agents,
                false,
            )?;
            e.set_recording(record);
            Box::new(e)
        }
        None => {
            let world = PayloadWorld::new(&plan.plant, &plan.layout, Arc::clone(notes));
            let mut e = Engine::new(plan, world, agents, false)?;
            e.set_recording(record);
            Box::new(e)
        }
    })
}

/// What stays of a copy whose run was taken ([`super::EnvBatch::finish`]): its last state,
/// until the copy is reset. It cannot be stepped.
pub(super) struct Finished {
    pub(super) k: u64,
    pub(super) last: u64,
    pub(super) load: BodySnapshot,
    pub(super) points: Vec<Vector2<f64>>,
    pub(super) command: Vec<f64>,
}

impl Finished {
    pub(super) fn of(run: &dyn Driven, shape: &EnvShape) -> Self {
        let mut points = vec![Vector2::zeros(); shape.n];
        let mut command = vec![0.0; shape.n * shape.command_width];
        let load = run.state(shape, &mut points, &mut command);
        Self {
            k: run.k(),
            last: run.last(),
            load,
            points,
            command,
        }
    }

    fn taken() -> CoreError {
        CoreError::Env {
            field: "step".into(),
            reason: "this copy's run was taken (result()): reset() first".into(),
        }
    }
}

impl Driven for Finished {
    fn observe(&mut self, _: &EnvShape, _: &mut ObsRows<'_>) -> Result<bool, CoreError> {
        Err(Self::taken())
    }
    fn act(&mut self, _: &EnvShape, _: &ActRows<'_>) -> Result<(), CoreError> {
        Err(Self::taken())
    }
    fn state(
        &self,
        _: &EnvShape,
        points: &mut [Vector2<f64>],
        command: &mut [f64],
    ) -> BodySnapshot {
        points.copy_from_slice(&self.points);
        command.copy_from_slice(&self.command);
        self.load
    }
    fn k(&self) -> u64 {
        self.k
    }
    fn last(&self) -> u64 {
        self.last
    }
    fn finish(self: Box<Self>) -> RunOutput {
        unreachable!("a finished copy is never finished again (EnvBatch::finish checks `taken`)")
    }
}

impl<W: World + Send> Driven for Engine<Puppet, W> {
    fn observe(&mut self, shape: &EnvShape, obs: &mut ObsRows<'_>) -> Result<bool, CoreError> {
        self.begin_step();
        self.sense_all();
        for e in &mut self.edges {
            e.inbox = None;
        }
        if self.rounds > 0 {
            let (g, t_s) = (self.k * u64::from(self.rounds), self.t_s());
            let (edges, topo) = (&mut self.edges, &self.topo);
            self.router.peek(g, t_s, |p, inbox| {
                let base = topo.edges_of(p).start;
                // With consecutive rounds at most one arena comes due: one message per edge
                // (a later one from the same neighbour would replace it).
                for (slot, _, m) in inbox.iter_indexed() {
                    edges[base + slot].inbox = Some(*m);
                }
            })?;
        }
        let (s_w, k_n, m_w) = (shape.sensor_width, shape.slots, shape.message_width);
        obs.sensors.fill(0.0);
        obs.inbox.fill(0.0);
        obs.inbox_mask.fill(false);
        let mut any_alive = false;
        for id in 0..shape.n {
            let p = self.layout.pos_of(id as u32);
            let alive = self.live.alive[p];
            obs.alive[id] = alive;
            if !alive {
                continue;
            }
            any_alive = true;
            let row = &mut obs.sensors[id * s_w..(id + 1) * s_w];
            if let Some(local) = &self.agents[p].local {
                match &local.arm {
                    None => {
                        row[0] = local.v_contact_in_world.x;
                        row[1] = local.v_contact_in_world.y;
                        row[2] = local.f_applied_in_world.x;
                        row[3] = local.f_applied_in_world.y;
                    }
                    Some(a) => {
                        let d = shape.dof;
                        let own = a.dof.min(d);
                        row[..own].copy_from_slice(&a.q[..own]);
                        row[d..d + own].copy_from_slice(&a.qd[..own]);
                        row[2 * d..2 * d + 3].copy_from_slice(&a.wrench_on_load);
                        row[2 * d + 3..2 * d + 3 + own].copy_from_slice(&a.tau_applied[..own]);
                    }
                }
            }
            if m_w > 0 {
                let r = self.topo.edges_of(p);
                for (slot, e) in self.edges[r].iter().enumerate() {
                    if let Some(m) = &e.inbox {
                        let at = (id * k_n + slot) * m_w;
                        obs.inbox[at..at + m_w].copy_from_slice(m.as_slice());
                        obs.inbox_mask[id * k_n + slot] = true;
                    }
                }
            }
        }
        Ok(any_alive)
    }

    fn act(&mut self, shape: &EnvShape, act: &ActRows<'_>) -> Result<(), CoreError> {
        let (c_w, k_n, m_w) = (shape.command_width, shape.slots, shape.message_width);
        for id in 0..shape.n {
            let p = self.layout.pos_of(id as u32);
            let c = &act.command[id * c_w..(id + 1) * c_w];
            let agent = &mut self.agents[p];
            agent.command = if shape.arms() {
                let mut u = [0.0; MAX_DOF];
                u[..c_w].copy_from_slice(c);
                Command::Generalized(u)
            } else {
                Command::Force(Vector2::new(c[0], c[1]))
            };
            agent.broadcast = None;
            let r = self.topo.edges_of(p);
            let edges = &mut self.edges[r];
            for e in edges.iter_mut() {
                e.outgoing = None;
            }
            match act.messages {
                Messages::None => {}
                Messages::Broadcast { values, send } => {
                    if send.is_none_or(|s| s[id]) {
                        agent.broadcast = Some(Floats::new(&values[id * m_w..(id + 1) * m_w]));
                    }
                }
                Messages::PerNeighbor { values, send } => {
                    for (slot, e) in edges.iter_mut().enumerate() {
                        if send.is_none_or(|s| s[id * k_n + slot]) {
                            let at = (id * k_n + slot) * m_w;
                            e.outgoing = Some(Floats::new(&values[at..at + m_w]));
                        }
                    }
                }
            }
        }
        self.play(false)?;
        self.end_step();
        Ok(())
    }

    fn state(
        &self,
        shape: &EnvShape,
        points: &mut [Vector2<f64>],
        command: &mut [f64],
    ) -> BodySnapshot {
        let c_w = shape.command_width;
        for id in 0..shape.n {
            let p = self.layout.pos_of(id as u32);
            let row = &mut command[id * c_w..(id + 1) * c_w];
            if shape.arms() {
                row.copy_from_slice(&self.io.tau[p][..c_w]);
            } else {
                row[0] = self.io.force[p].x;
                row[1] = self.io.force[p].y;
            }
        }
        self.world.state_now(points)
    }

    fn k(&self) -> u64 {
        self.k
    }

    fn last(&self) -> u64 {
        self.steps
    }

    fn finish(self: Box<Self>) -> RunOutput {
        Engine::finish(*self)
    }
}
