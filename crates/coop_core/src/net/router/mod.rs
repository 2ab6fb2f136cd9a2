//! The router: moves messages along graph edges only, through the channel model.
//!
//! A round has three per-robot operations, each touching only that robot's own records:
//!
//! * **stage** (a live robot): count what came due for it, show it its [`Inbox`] (a view of
//!   its neighbours' records in the arenas that came due), and let it write its [`Outbox`]
//!   into its own record of this round's arena;
//! * **commit** (a live robot): decide, from its own random stream and the channel model,
//!   which of its messages enter which inbox, and count them sent or dropped;
//! * **retire** (every robot, crashed or not): count its messages that came due this round as
//!   delivered, or dropped if their receiver crashed in flight.
//!
//! Because no operation writes anything another robot reads in the same round (arenas are read
//! `latency` rounds after they are written, see [`super::arena`]), the three can run robot by
//! robot in one pass — what the simulation loop does ([`Router::round`]), fused with sensing
//! and acting, unit by unit in parallel — or as two phases over all robots
//! ([`Router::exchange`], then [`Router::deliver_and_send`]), which can still void a round in
//! which some robot addressed a non-neighbour. Both orders give the same messages and the same
//! counters; serial and parallel give the same bits.
//!
//! Rounds must be given in increasing order; they may skip numbers (then messages come due in
//! the first round at or after their delivery round).
//!
//! Beside this file: `port.rs` (the three per-robot operations of a unit, [`UnitPort`]) and
//! `peek.rs` (showing a round's inboxes before anything is written in it, for the step API).

use super::accounting::NetCounters;
use super::arena::{Arena, Mode, Out};
use super::channel::ChannelModel;
use super::faults::Faults;
use super::mailbox::{Due, Inbox, Outbox};
use super::message::Message;
use super::topology::{Layout, Topology};
use crate::error::try_vec;
use crate::error::{RouteError, WireError};
use crate::graph::CommGraph;
use crate::ids::{RobotId, Stream, rng_for};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

mod peek;
mod port;

use port::UnitStatus;
pub use port::{RoundView, UnitPort};

/// The round being played.
#[derive(Debug, Clone, Copy)]
struct RoundState {
    now: u64,
    t_s: f64,
    /// Its messages came due in rounds (by call index) `due_first..due_first + due_count`.
    due_first: u64,
    due_count: usize,
    /// Staged by `exchange`, not yet committed.
    staged: bool,
}

/// The message layer of one run.
pub struct Router<M> {
    topo: std::sync::Arc<Topology>,
    faults: Faults,
    /// `latency + 1` arenas; round number c (the c-th round played) writes `ring[c % len]`.
    ring: Vec<Arena<M>>,
    /// Rounds played so far.
    calls: u64,
    /// Rounds below this one have come due and been counted.
    retired: u64,
    last_now: Option<u64>,
    round: Option<RoundState>,
    /// By position.
    counters: Vec<NetCounters>,
    rngs: Vec<ChaCha8Rng>,
    /// By out-edge, in wire round-trip mode only.
    seq: Vec<u64>,
    status: Vec<UnitStatus>,
    parallel: bool,
    wire_roundtrip: bool,
}

impl<M: Message> Router<M> {
    /// A serial router over `graph` with `model`, drawing from `seed`, robots stored at the
    /// positions of their ids. Refuses a model whose drop probability is not in [0, 1] or whose
    /// latency is 0.
    pub fn new(graph: CommGraph, model: &ChannelModel, seed: u64) -> Result<Self, RouteError> {
        Self::with_layout(&graph, Layout::identity(), model, seed)
    }

    /// The same, with robots stored in `layout`'s order (results do not depend on it).
    pub fn with_layout(
        graph: &CommGraph,
        layout: Layout,
        model: &ChannelModel,
        seed: u64,
    ) -> Result<Self, RouteError> {
        let topo = std::sync::Arc::new(Topology::new(graph, layout));
        let faults = Faults::new(model, &topo)?;
        let n = topo.n();
        // The per-team storage is reserved fallibly: a shortfall is an error, not an abort.
        let oom = RouteError::OutOfMemory;
        let ring = (0..=faults.latency_rounds)
            .map(|_| Arena::new(n, topo.unit_shift()))
            .collect::<Result<_, _>>()
            .map_err(oom)?;
        let rngs = if faults.drop_prob > 0.0 {
            try_vec("channel drop streams", n, |p| {
                rng_for(seed, Stream::ChannelDrops, u64::from(topo.layout.id_of(p)))
            })
            .map_err(oom)?
        } else {
            Vec::new()
        };
        let counters = try_vec("network counters", n, |_| NetCounters::default()).map_err(oom)?;
        let status = (0..topo.units()).map(|_| UnitStatus::default()).collect();
        Ok(Self {
            topo,
            faults,
            ring,
            calls: 0,
            retired: 0,
            last_now: None,
            round: None,
            counters,
            rngs,
            seq: Vec::new(),
            status,
            parallel: false,
            wire_roundtrip: false,
        })
    }

    /// Steps robots unit by unit with rayon ([`Router::exchange`], [`Router::deliver_and_send`]).
    /// Results are bit-identical either way.
    #[must_use]
    pub fn parallel(mut self, on: bool) -> Self {
        self.parallel = on;
        self
    }

    /// Encodes every message into its wire envelope and decodes it back before it enters an
    /// inbox, so what arrives is exactly what the bytes carried, and the counted size is the
    /// real one. Slower; for tests and for checking a new message type. Set it before the first
    /// round.
    #[must_use]
    pub fn wire_roundtrip(mut self, on: bool) -> Self {
        debug_assert_eq!(
            self.calls, 0,
            "wire_roundtrip is set before the first round"
        );
        self.wire_roundtrip = on;
        self.seq = if on {
            vec![0; self.topo.directed_edges()]
        } else {
            Vec::new()
        };
        self
    }

    #[must_use]
    pub fn topology(&self) -> &Topology {
        &self.topo
    }

    /// The topology, shared (the loop walks it while the router plays a round).
    #[must_use]
    pub fn topology_shared(&self) -> std::sync::Arc<Topology> {
        std::sync::Arc::clone(&self.topo)
    }

    /// Whether robot `id` is still running at time `t_s`.
    #[must_use]
    pub fn alive(&self, id: RobotId, t_s: f64) -> bool {
        self.faults.alive(self.topo.layout.pos_of(id), t_s)
    }

    /// Whether any robot ever crashes in this run.
    #[must_use]
    pub fn any_crash(&self) -> bool {
        self.faults.any_crash()
    }

    /// Starts round `now`: finds the arenas that come due in it and clears its own.
    fn begin(&mut self, now: u64, t_s: f64, staged: bool) -> Result<(), RouteError> {
        if let Some(last) = self.last_now {
            if now <= last {
                return Err(RouteError::RoundOrder { now, last });
            }
        }
        let latency = self.faults.latency_rounds;
        let len = self.ring.len() as u64;
        let mut due_count = 0;
        while self.retired + (due_count as u64) < self.calls
            && self.ring[((self.retired + due_count as u64) % len) as usize].round + latency <= now
        {
            due_count += 1;
        }
        let idx = (self.calls % len) as usize;
        let a = &mut self.ring[idx];
        a.round = now;
        for p in &mut a.pools {
            p.clear();
        }
        self.round = Some(RoundState {
            now,
            t_s,
            due_first: self.retired,
            due_count,
            staged,
        });
        self.last_now = Some(now);
        Ok(())
    }

    /// Ends the round: what came due is counted, this round's arena is in flight.
    fn end(&mut self) {
        if let Some(r) = self.round.take() {
            self.retired = r.due_first + r.due_count as u64;
            self.calls += 1;
            debug_assert!(self.calls - self.retired <= self.faults.latency_rounds);
        }
    }

    /// Runs `body` on every unit of robots, each with its own `items` element, serially or
    /// with rayon. The round must have begun.
    fn units<U: Send>(
        &mut self,
        parallel: bool,
        items: Vec<U>,
        body: impl Fn(&RoundView<'_, M>, &mut UnitPort<'_, M>, U) + Sync,
    ) {
        assert_eq!(items.len(), self.status.len(), "one item per unit");
        let r = self.round.expect("a round has begun");
        let len = self.ring.len();
        let idx = (self.calls % len as u64) as usize;
        let mut staging = std::mem::take(&mut self.ring[idx]);
        {
            let rv = RoundView {
                topo: &self.topo,
                faults: &self.faults,
                due: Due {
                    ring: &self.ring,
                    first: (r.due_first % len as u64) as usize,
                    count: r.due_count,
                },
                now: r.now,
                t_s: r.t_s,
                roundtrip: self.wire_roundtrip,
            };
            let n = self.topo.n();
            let unit = self.topo.unit();
            let mut rngs = self.rngs.chunks_mut(unit);
            let mut seq_rest: &mut [u64] = &mut self.seq;
            let mut seq_base = 0;
            let mut ports = Vec::with_capacity(self.status.len());
            for (u, ((out, pool), (counters, status))) in staging
                .out
                .chunks_mut(unit)
                .zip(staging.pools.iter_mut())
                .zip(self.counters.chunks_mut(unit).zip(self.status.iter_mut()))
                .enumerate()
            {
                let start = u * unit;
                let seq = if self.wire_roundtrip {
                    let end = self.topo.edges_of((start + unit).min(n) - 1).end;
                    let (mine, rest) = std::mem::take(&mut seq_rest).split_at_mut(end - seq_base);
                    seq_rest = rest;
                    let base = seq_base;
                    seq_base = end;
                    (mine, base)
                } else {
                    (<&mut [u64]>::default(), 0)
                };
                ports.push(UnitPort {
                    start,
                    out,
                    pool,
                    counters,
                    rngs: rngs.next().unwrap_or_default(),
                    seq: seq.0,
                    seq_base: seq.1,
                    status,
                });
            }
            if parallel && ports.len() > 1 {
                ports
                    .into_par_iter()
                    .zip(items)
                    .for_each(|(mut port, item)| body(&rv, &mut port, item));
            } else {
                for (mut port, item) in ports.into_iter().zip(items) {
                    body(&rv, &mut port, item);
                }
            }
        }
        self.ring[idx] = staging;
    }

    /// The lowest robot id's error of this round, taken (reported once).
    fn take_route_error(&mut self) -> Option<RouteError> {
        self.status
            .iter_mut()
            .filter_map(|s| s.route.take())
            .min_by_key(|(id, _)| *id)
            .map(|(_, e)| e)
    }

    fn take_wire_error(&mut self) -> Option<WireError> {
        self.status
            .iter_mut()
            .find_map(|s| s.wire.take())
            .inspect(|_| {
                for s in &mut self.status {
                    s.wire = None;
                }
            })
    }

    /// One whole round at once, robot by robot: the loop's path. `items` has one element per
    /// unit ([`Router::unit_size`] robots by position); `body` gets the unit's port and its item and calls
    /// [`UnitPort::robot`] for each robot of the unit, in position order, doing whatever else
    /// the loop does for that robot (sensing, acting) around it. Fails with the error of the
    /// lowest robot id that addressed a non-neighbour (its messages of this round are not
    /// sent; the caller stops), or with the first message that failed its wire round trip.
    pub fn round<U: Send>(
        &mut self,
        now: u64,
        t_s: f64,
        parallel: bool,
        items: Vec<U>,
        body: impl Fn(&RoundView<'_, M>, &mut UnitPort<'_, M>, U) + Sync,
    ) -> Result<(), crate::error::CoreError> {
        if !self.peeked(now) {
            self.begin(now, t_s, false)?;
        }
        self.units(parallel, items, body);
        self.end();
        if let Some(e) = self.take_route_error() {
            return Err(e.into());
        }
        self.take_wire_error().map_or(Ok(()), |e| Err(e.into()))
    }

    /// Units of this router's team (the length `items` must have in [`Router::round`]).
    #[must_use]
    pub fn unit_count(&self) -> usize {
        self.status.len()
    }

    /// Robots per unit.
    #[must_use]
    pub fn unit_size(&self) -> usize {
        self.topo.unit()
    }

    /// Phase one of round `now` at time `t_s`: calls `f(id, agent, inbox, outbox)` for every
    /// robot still running, each with its own element of `agents` (indexed by position; by id
    /// for a router built with [`Router::new`]). A crashed robot neither reads nor writes (nor
    /// counts anything as received).
    ///
    /// If any agent addressed a non-neighbour, the whole round is void: nothing written in it
    /// is sent, and the error of the lowest such robot is returned (once).
    pub fn exchange<A, F>(
        &mut self,
        now: u64,
        t_s: f64,
        agents: &mut [A],
        f: F,
    ) -> Result<(), RouteError>
    where
        A: Send,
        F: Fn(RobotId, &mut A, &Inbox<'_, M>, &mut Outbox<'_, M>) + Sync,
    {
        assert_eq!(agents.len(), self.topo.n(), "one agent per robot");
        if self.round.is_some_and(|r| r.staged) {
            // Staged twice without delivering: the earlier round is void.
            self.void_staged();
            self.end();
        }
        self.begin(now, t_s, true)?;
        let items: Vec<&mut [A]> = agents.chunks_mut(self.topo.unit()).collect();
        self.units(self.parallel, items, |rv, port, agents| {
            for (local, agent) in agents.iter_mut().enumerate() {
                let p = port.start + local;
                if rv.alive(p) {
                    let id = rv.topo.layout.id_of(p);
                    port.stage(rv, p, |inbox, out| f(id, agent, inbox, out));
                } else {
                    port.skip(p);
                }
            }
        });
        match self.take_route_error() {
            Some(e) => {
                self.void_staged();
                Err(e)
            }
            None => Ok(()),
        }
    }

    /// Forgets everything staged in the current round.
    fn void_staged(&mut self) {
        let idx = (self.calls % self.ring.len() as u64) as usize;
        let a = &mut self.ring[idx];
        for out in &mut a.out {
            out.mode = Mode::Empty;
            out.len = 0;
        }
        for p in &mut a.pools {
            p.clear();
        }
    }

    /// Phase two of round `now` at time `t_s`: what was staged is sent (or dropped), what came
    /// due is counted. Fails only in wire round-trip mode, if a message does not survive its
    /// encoding (that message is counted sent and dropped; the others go).
    pub fn deliver_and_send(&mut self, now: u64, t_s: f64) -> Result<(), WireError> {
        let staged = self.round.is_some_and(|r| r.staged && r.now == now);
        if !staged {
            if self.round.is_some() {
                self.void_staged();
                self.end();
            }
            if self.begin(now, t_s, false).is_err() {
                // A round out of order: nothing to send, nothing comes due.
                return Ok(());
            }
            self.void_staged();
        }
        let items = vec![(); self.status.len()];
        let (n, unit) = (self.topo.n(), self.topo.unit());
        self.units(self.parallel, items, |rv, port, ()| {
            for p in port.start..(port.start + unit).min(n) {
                if port.out[p - port.start].mode != Mode::Empty {
                    port.commit(rv, p);
                }
                port.retire(rv, p);
            }
        });
        self.end();
        self.take_wire_error().map_or(Ok(()), Err)
    }

    /// Counters of robot `id` so far.
    #[must_use]
    pub fn counters(&self, id: RobotId) -> NetCounters {
        self.counters[self.topo.layout.pos_of(id)]
    }

    /// Counters by position.
    #[must_use]
    pub fn counters_by_position(&self) -> &[NetCounters] {
        &self.counters
    }

    /// Messages robot `id` has sent that are still in flight.
    #[must_use]
    pub fn in_flight_from(&self, id: RobotId) -> usize {
        let p = self.topo.layout.pos_of(id);
        let len = self.ring.len() as u64;
        (self.retired..self.calls)
            .map(|c| self.ring[(c % len) as usize].delivered_count(p, self.topo.degree(p)))
            .sum()
    }

    /// Messages currently in flight (sent, not yet come due).
    #[must_use]
    pub fn in_flight(&self) -> usize {
        (0..self.topo.n() as RobotId)
            .map(|id| self.in_flight_from(id))
            .sum()
    }

    /// What a router for `n` robots and `directed_edges` edges will hold, before building it
    /// (the same parts as [`Router::heap_bytes`]; list-mode messages not counted): for the
    /// run's memory estimate.
    #[must_use]
    pub fn bytes_for(
        n: usize,
        directed_edges: usize,
        permuted: bool,
        model: &ChannelModel,
        roundtrip: bool,
    ) -> u64 {
        let (n, e) = (n as u64, directed_edges as u64);
        let topology = 4 * (n + 1) + 8 * e + if permuted { 4 * e + 8 * n } else { 0 };
        let arenas = (u64::from(model.latency_rounds) + 1)
            * (n * std::mem::size_of::<Out<M>>() as u64 + n / 8 * 64);
        let streams = if model.drop_prob > 0.0 {
            n * std::mem::size_of::<ChaCha8Rng>() as u64
        } else {
            0
        };
        let seq = if roundtrip { 8 * e } else { 0 };
        topology
            + arenas
            + n * std::mem::size_of::<NetCounters>() as u64
            + streams
            + seq
            + if model.crashes.is_empty() { 0 } else { 8 * n }
            + 24 * model.link_failures.len() as u64
    }

    /// Bytes the router holds for its whole team: topology, arenas, counters, streams.
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        self.topo.heap_bytes()
            + self.faults.heap_bytes()
            + self.ring.iter().map(Arena::heap_bytes).sum::<usize>()
            + self.counters.capacity() * std::mem::size_of::<NetCounters>()
            + self.rngs.capacity() * std::mem::size_of::<ChaCha8Rng>()
            + self.seq.capacity() * 8
    }
}
