//! The loop of one run, for any agent type and world: per control step, **one pass per
//! communication round** over the robots, unit by unit (in parallel when asked), in which each
//! robot does everything it does that round — sense (first round), read its inbox and write
//! its outbox, have its messages committed and its due ones retired, act and write its probes
//! (last round) — touching its own state once. Only what sums over robots (physics, the
//! recorder) runs serially, in id order, between passes.
//!
//! A step with R ≥ 1 rounds is R passes (a round's messages must be complete before the next
//! round reads them when the latency is one round); with R = 0, sensing and acting are one pass.

use super::World;
use super::io::{Io, Liveness, RobotIo, force_of, tau_of};
use super::reports::collect_reports;
use super::{Progress, RunOutput};
use crate::agent::{Agent, Command, probe_width};
use crate::error::CoreError;
use crate::net::{Layout, NetCounters, Router, Topology};
use crate::record::{Recording, TruthColumn, TruthSource, WorldTruth};
use crate::scenario::{NoiseSpec, Plan};
use nalgebra::Vector2;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::Arc;

/// What every robot's turn reads in one step.
struct Step<'a, W> {
    world: &'a W,
    topo: &'a Topology,
    k: u64,
    t_s: f64,
    noise: &'a NoiseSpec,
    /// Whether this step is recorded (then probes and measured velocities are kept).
    recorded: bool,
    width: usize,
}

/// The mutable per-robot state of one unit of robots (positions `start..start + len`).
struct UnitItem<'a, A: Agent> {
    start: usize,
    agents: &'a mut [A],
    /// The unit's robots' edge states, in position-CSR order from edge index `edge_base`.
    edges: &'a mut [A::Edge],
    edge_base: usize,
    force: &'a mut [Vector2<f64>],
    tau: &'a mut [[f64; crate::model::MAX_DOF]],
    v_meas: &'a mut [Vector2<f64>],
    /// Empty without sensor noise.
    rng: &'a mut [ChaCha8Rng],
    /// (len, width) probe rows, by position.
    probes: &'a mut [f64],
}

fn split_units<'a, A: Agent>(
    topo: &Topology,
    width: usize,
    agents: &'a mut [A],
    edges: &'a mut [A::Edge],
    io: &'a mut Io,
    probes: &'a mut [f64],
) -> Vec<UnitItem<'a, A>> {
    let unit = topo.unit();
    let n = agents.len();
    let mut rng = io.rng.chunks_mut(unit);
    let mut force = io.force.chunks_mut(unit);
    let mut tau = io.tau.chunks_mut(unit);
    let mut probe_rows = probes.chunks_mut((unit * width).max(1));
    let mut edges_rest = edges;
    agents
        .chunks_mut(unit)
        .zip(io.v_meas.chunks_mut(unit))
        .enumerate()
        .map(|(u, (agents, v_meas))| {
            let start = u * unit;
            let edge_base = topo.edges_of(start).start;
            let edge_end = topo.edges_of((start + unit).min(n) - 1).end;
            let (edges, rest) = std::mem::take(&mut edges_rest).split_at_mut(edge_end - edge_base);
            edges_rest = rest;
            (start, edge_base, edges, agents, v_meas)
        })
        .map(|(start, edge_base, edges, agents, v_meas)| UnitItem {
            start,
            agents,
            edges,
            edge_base,
            force: force.next().unwrap_or_default(),
            tau: tau.next().unwrap_or_default(),
            v_meas,
            rng: rng.next().unwrap_or_default(),
            probes: if width > 0 {
                probe_rows.next().unwrap_or_default()
            } else {
                Default::default()
            },
        })
        .collect()
}

/// Runs `body` on every unit, in parallel when asked and there is more than one.
fn each_unit<'a, A: Agent>(
    parallel: bool,
    items: Vec<UnitItem<'a, A>>,
    body: impl Fn(UnitItem<'a, A>) + Sync + Send,
) {
    if parallel && items.len() > 1 {
        items.into_par_iter().for_each(body);
    } else {
        items.into_iter().for_each(body);
    }
}

impl<A: Agent> UnitItem<'_, A> {
    /// Robot `local`'s agent and its edge states.
    #[inline]
    fn robot(&mut self, topo: &Topology, local: usize) -> (&mut A, &mut [A::Edge]) {
        let r = topo.edges_of(self.start + local);
        (
            &mut self.agents[local],
            &mut self.edges[r.start - self.edge_base..r.end - self.edge_base],
        )
    }

    /// Robot `local` of the unit senses (alive) or is marked dead for the recorder.
    #[inline]
    fn sense<W: World>(&mut self, s: &Step<'_, W>, local: usize, alive: bool) {
        if !alive {
            if s.recorded {
                self.v_meas[local] = Vector2::repeat(f64::NAN);
            }
            return;
        }
        let io = RobotIo {
            force: self.force.get(local),
            tau: self.tau.get(local),
            v_meas: if s.recorded {
                Some(&mut self.v_meas[local])
            } else {
                None
            },
            rng: self.rng.get_mut(local),
        };
        let reading = s.world.sense(self.start + local, s.k, s.t_s, io, s.noise);
        let (agent, edges) = self.robot(s.topo, local);
        agent.sense(edges, &reading);
    }

    /// Robot `local` acts (zero force once crashed) and, on recorded steps, writes its probes.
    #[inline]
    fn act<W>(&mut self, s: &Step<'_, W>, local: usize, alive: bool) {
        let r = s.topo.edges_of(self.start + local);
        let agent = &mut self.agents[local];
        let edges = &mut self.edges[r.start - self.edge_base..r.end - self.edge_base];
        let cmd = if alive {
            agent.act(edges)
        } else {
            Command::Idle
        };
        if let Some(f) = self.force.get_mut(local) {
            *f = force_of(&cmd);
        } else if let Some(t) = self.tau.get_mut(local) {
            *t = tau_of(&cmd);
        }
        if s.recorded && s.width > 0 {
            let row = &mut self.probes[local * s.width..(local + 1) * s.width];
            if alive {
                agent.probe(edges, row);
            } else {
                row.fill(f64::NAN);
            }
        }
    }
}

/// Per-robot arrays in id order for the recorder, gathered from position order (or borrowed
/// as they are when robots sit at the positions of their ids).
struct Gather {
    alive: Vec<bool>,
    probes: Vec<f64>,
    counters: Vec<NetCounters>,
}

impl Gather {
    fn new() -> Self {
        Self {
            alive: Vec::new(),
            probes: Vec::new(),
            counters: Vec::new(),
        }
    }

    fn by_id<'a, T: Copy>(
        layout: &Layout,
        scratch: &'a mut Vec<T>,
        by_pos: &'a [T],
        per: usize,
    ) -> &'a [T] {
        if layout.is_identity() {
            return by_pos;
        }
        scratch.clear();
        let n = by_pos.len() / per.max(1);
        for id in 0..n {
            let p = layout.pos_of(id as u32);
            scratch.extend_from_slice(&by_pos[p * per..(p + 1) * per]);
        }
        scratch
    }
}

/// A run in progress, for one agent type and world: everything the loop keeps between steps.
pub(crate) struct Engine<A: Agent, W> {
    pub(super) world: W,
    /// By position.
    pub(super) agents: Vec<A>,
    /// Every robot's edge states, in position-CSR order.
    pub(super) edges: Vec<A::Edge>,
    pub(super) topo: Arc<Topology>,
    pub(super) router: Router<A::Msg>,
    pub(super) io: Io,
    pub(super) live: Liveness,
    rec: Recording,
    /// The algorithm's truth columns, when recorded.
    truth: Option<Box<dyn TruthSource>>,
    /// (n, width) by position.
    probes: Vec<f64>,
    gather: Gather,
    pub(super) layout: Layout,
    width: usize,
    parallel: bool,
    dt_s: f64,
    pub(super) rounds: u32,
    noise: NoiseSpec,
    every: u64,
    /// The next step to play, and the last one (recorded, not integrated past).
    pub(super) k: u64,
    pub(super) steps: u64,
    tick_every: u64,
    cancelled: bool,
    /// False: nothing is recorded (a step API that does not keep the run).
    record: bool,
}

impl<A: Agent, W: World> Engine<A, W> {
    /// Builds the router, the I/O and the recorder around `agents` (by position) and `world`.
    pub(crate) fn new(
        plan: &Plan,
        world: W,
        agents: Vec<A>,
        parallel: bool,
    ) -> Result<Self, CoreError> {
        let spec = &plan.spec;
        let n = plan.n();
        let layout = plan.layout.clone();
        let router: Router<A::Msg> =
            Router::with_layout(&plan.graph, layout.clone(), &spec.channel, spec.seed)?
                .wire_roundtrip(spec.execution.wire_roundtrip);
        let width = probe_width::<A>(n);
        let topo = router.topology_shared();
        let edges = (0..n)
            .flat_map(|p| topo.neighbor_ids(p).iter().map(move |&j| (p, j)))
            .map(|(p, j)| agents[p].edge(j))
            .collect();
        Ok(Self {
            edges,
            topo,
            io: Io::new(n, spec.seed, &spec.noise, &layout, plan.arms.is_some()),
            live: Liveness::new(n, &spec.channel, &layout),
            rec: Recording::new(n, &spec.record, plan.arms.is_some(), &A::probe_specs(n)),
            truth: None,
            probes: vec![0.0; n * width],
            gather: Gather::new(),
            layout,
            width,
            parallel,
            dt_s: spec.dt_s,
            rounds: spec.rounds_per_step,
            noise: spec.noise,
            every: u64::from(spec.record.every),
            k: 0,
            steps: plan.steps,
            tick_every: (plan.steps / 200).max(1),
            cancelled: false,
            record: true,
            world,
            agents,
            router,
        })
    }

    /// Whether every step has been played (or the run was cancelled).
    pub(crate) fn done(&self) -> bool {
        self.k > self.steps || self.cancelled
    }

    /// Plays up to `max_steps` steps (fewer at the end of the run). Returns how many.
    pub(crate) fn advance(
        &mut self,
        max_steps: u64,
        progress: &mut dyn Progress,
    ) -> Result<u64, CoreError> {
        let mut played = 0;
        while played < max_steps && !self.done() {
            self.step()?;
            played += 1;
            let k = self.k - 1;
            if k < self.steps && k % self.tick_every == 0 && !progress.tick(k, self.steps) {
                self.cancelled = true;
            }
        }
        if self.k > self.steps && played > 0 && !self.cancelled {
            progress.tick(self.steps, self.steps);
        }
        Ok(played)
    }

    /// Step k: sense, the rounds, act, record, then integrate (except after the last step).
    fn step(&mut self) -> Result<(), CoreError> {
        self.begin_step();
        self.play(true)?;
        self.end_step();
        Ok(())
    }

    /// The time of step k.
    pub(super) fn t_s(&self) -> f64 {
        self.k as f64 * self.dt_s
    }

    /// Whether step k is recorded (then probes and measured velocities are kept).
    fn recorded(&self) -> bool {
        self.record && (self.k % self.every == 0 || self.k == self.steps)
    }

    /// Stops (or resumes) recording from the next step on.
    pub(super) fn set_recording(&mut self, on: bool) {
        self.record = on;
    }

    /// Opens step k: who is alive, and the world's state read once.
    pub(super) fn begin_step(&mut self) {
        self.live.advance(self.t_s());
        self.world.begin_step(&self.live.alive, A::ORACLE);
    }

    /// Every live robot senses (without its rounds): for a step whose rounds are played later
    /// by [`Engine::play`] with `sense = false`.
    pub(super) fn sense_all(&mut self) {
        let step = Step {
            world: &self.world,
            topo: &self.topo,
            k: self.k,
            t_s: self.t_s(),
            noise: &self.noise,
            recorded: self.recorded(),
            width: self.width,
        };
        let alive = &self.live.alive;
        let items = split_units(
            step.topo,
            self.width,
            &mut self.agents,
            &mut self.edges,
            &mut self.io,
            &mut self.probes,
        );
        each_unit(self.parallel, items, |mut u| {
            for local in 0..u.agents.len() {
                u.sense(&step, local, alive[u.start + local]);
            }
        });
    }

    /// The rounds of step k and the act (sensing in the first pass when `sense`).
    pub(super) fn play(&mut self, sense: bool) -> Result<(), CoreError> {
        let (k, t_s) = (self.k, self.t_s());
        let (width, parallel, rounds) = (self.width, self.parallel, self.rounds);
        let step = Step {
            world: &self.world,
            topo: &self.topo,
            k,
            t_s,
            noise: &self.noise,
            recorded: self.recorded(),
            width,
        };
        let alive = &self.live.alive;
        if rounds == 0 {
            let items = split_units(
                step.topo,
                width,
                &mut self.agents,
                &mut self.edges,
                &mut self.io,
                &mut self.probes,
            );
            each_unit(parallel, items, |mut u| {
                for local in 0..u.agents.len() {
                    let a = alive[u.start + local];
                    if sense {
                        u.sense(&step, local, a);
                    }
                    u.act(&step, local, a);
                }
            });
        }
        for r in 0..rounds {
            let g = k * u64::from(rounds) + u64::from(r);
            let (first, last) = (r == 0 && sense, r + 1 == rounds);
            let items = split_units(
                &self.topo,
                width,
                &mut self.agents,
                &mut self.edges,
                &mut self.io,
                &mut self.probes,
            );
            self.router
                .round(g, t_s, parallel, items, |rv, port, mut u| {
                    for local in 0..u.agents.len() {
                        let p = u.start + local;
                        let a = alive[p];
                        if first {
                            u.sense(&step, local, a);
                        }
                        let (agent, edges) = u.robot(step.topo, local);
                        port.robot(rv, p, |inbox, out| agent.exchange(edges, r, inbox, out));
                        if last {
                            u.act(&step, local, a);
                        }
                    }
                })?;
        }
        Ok(())
    }

    /// Closes step k: records it if it is a recorded step, integrates (except after the last
    /// step) and moves to step k + 1.
    pub(super) fn end_step(&mut self) {
        let (k, t_s, width) = (self.k, self.t_s(), self.width);
        if self.recorded() {
            let layout = &self.layout;
            let g = &mut self.gather;
            let alive_id = Gather::by_id(layout, &mut g.alive, &self.live.alive, 1);
            let probes_id = Gather::by_id(layout, &mut g.probes, &self.probes, width);
            let counters_id = Gather::by_id(
                layout,
                &mut g.counters,
                self.router.counters_by_position(),
                1,
            );
            self.rec.push(t_s, alive_id, probes_id, |i| counters_id[i]);
            self.world.record(&mut self.rec, &self.io);
            if let Some(source) = self.truth.as_deref_mut() {
                let (load, points_in_world) = self.world.recorded_state();
                let (mass_kg, inertia_kg_m2) = self.world.mass_properties();
                let world = WorldTruth {
                    t_s,
                    mass_kg,
                    inertia_kg_m2,
                    load,
                    points_in_world,
                    alive: alive_id,
                };
                self.rec.push_truth(source, &world);
            }
        }
        if k < self.steps {
            self.world.step(&self.io);
        }
        self.k += 1;
    }

    /// Agents with their edge states, in id order.
    fn agents_by_id(&self) -> Vec<(&A, &[A::Edge])> {
        (0..self.agents.len() as u32)
            .map(|id| {
                let p = self.layout.pos_of(id);
                (&self.agents[p], &self.edges[self.topo.edges_of(p)])
            })
            .collect()
    }

    /// Every robot's probes now, (n, width) in id order (NaN for crashed robots), and their
    /// names and widths.
    pub(crate) fn probes_now(&self) -> (Vec<crate::agent::ProbeSpec>, Vec<f64>) {
        let n = self.agents.len();
        let mut out = vec![f64::NAN; n * self.width];
        for id in 0..n {
            let p = self.layout.pos_of(id as u32);
            if self.live.alive[p] && self.width > 0 {
                let edges = &self.edges[self.topo.edges_of(p)];
                self.agents[p].probe(edges, &mut out[id * self.width..(id + 1) * self.width]);
            }
        }
        (A::probe_specs(n), out)
    }

    /// The next step to play.
    pub(crate) fn step_index(&self) -> u64 {
        self.k
    }

    /// Switches between serial and parallel execution (results do not change).
    pub(crate) fn set_parallel(&mut self, on: bool) {
        self.parallel = on;
    }

    /// Bytes the runtime holds for the team besides the agents.
    pub(crate) fn runtime_bytes(&self) -> usize {
        self.router.heap_bytes() + self.io.heap_bytes() + self.probes.capacity() * 8
    }

    /// Records the algorithm's truth columns from the next sample on (set before the first).
    pub(crate) fn set_truth(
        &mut self,
        columns: &'static [TruthColumn],
        source: Box<dyn TruthSource>,
    ) {
        self.rec.with_truth(columns);
        self.truth = Some(source);
    }

    /// The run's output so far (the whole run once `done`).
    pub(crate) fn finish(self) -> RunOutput {
        let by_id = self.agents_by_id();
        let mut warnings = collect_reports(&by_id);
        if self.cancelled {
            warnings.push(crate::warning::Warning::new(
                "cancelled",
                "the run was cancelled before its end: the recording stops early",
            ));
        }
        let n = self.agents.len() as u32;
        let (total_mass_kg, total_inertia_kg_m2) = self.world.mass_properties();
        let state_bytes = by_id.iter().map(|(a, e)| a.state_bytes(e)).collect();
        let runtime_bytes = self.runtime_bytes();
        RunOutput {
            net_totals: (0..n).map(|id| self.router.counters(id)).collect(),
            state_bytes,
            runtime_bytes,
            warnings,
            steps: self.steps,
            total_mass_kg,
            total_inertia_kg_m2,
            cancelled: self.cancelled,
            recording: self.rec,
            verdict: None,
        }
    }
}
