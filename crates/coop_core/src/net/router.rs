//! The router: moves messages along graph edges only, through the channel model.
//!
//! One control step has R synchronous rounds. Each round has two phases over double buffers:
//!
//! * **read/write** (parallel over receivers): every live agent reads its [`Inbox`] — a view of
//!   the messages on its incoming edges whose delivery round has come — and writes its
//!   [`Outbox`], a buffer of its own. Nothing shared is mutated.
//! * **move** (parallel over senders): each sender retires the messages its receivers just saw
//!   and enqueues what it wrote, deciding drops from its own random stream. Every sender owns
//!   its outgoing queues, so no two threads touch the same queue.
//!
//! Per-edge order is FIFO and latency is constant, so each queue is sorted by delivery round.

use super::accounting::NetCounters;
use super::channel::ChannelModel;
use super::message::{Message, encoded_len};
use super::wire::{self, envelope_len};
use crate::error::{RouteError, WireError};
use crate::graph::CommGraph;
use crate::ids::{RobotId, Stream, rng_for};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::collections::VecDeque;

#[derive(Debug, Clone)]
struct InFlight<M> {
    deliver_round: u64,
    bytes: u32,
    msg: M,
}

/// Everything a sender owns: its outgoing queues (one per neighbour slot), its sequence
/// numbers, its channel stream and its counters.
#[derive(Debug)]
struct Sender<M> {
    queues: Vec<VecDeque<InFlight<M>>>,
    seq: Vec<u64>,
    rng: ChaCha8Rng,
    counters: NetCounters,
    /// Scheduled link failures on this sender's edges: (slot, t0_s, t1_s).
    down: Vec<(usize, f64, f64)>,
    /// First wire failure in round-trip mode.
    wire_error: Option<WireError>,
    /// Bytes put on each edge this round (kept only with a byte budget).
    budget_used: Vec<u64>,
}

/// The write buffer of one robot for the current round.
#[derive(Debug)]
pub struct Mailbox<M> {
    pending: Vec<(u32, M)>,
    error: Option<RouteError>,
    msgs_received: u64,
    bytes_received: u64,
}

/// Messages that have arrived for one robot this round, in neighbour order and FIFO per edge.
pub struct Inbox<'a, M> {
    me: RobotId,
    graph: &'a CommGraph,
    senders: &'a [Sender<M>],
    rev_slot: &'a [u32],
    first_edge: usize,
    now: u64,
}

impl<'a, M> Inbox<'a, M> {
    /// (sender, message) pairs, grouped by neighbour in id order, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = (RobotId, &'a M)> + '_ {
        let now = self.now;
        self.graph
            .neighbors(self.me)
            .iter()
            .enumerate()
            .flat_map(move |(s, &k)| {
                let q =
                    &self.senders[k as usize].queues[self.rev_slot[self.first_edge + s] as usize];
                q.iter()
                    .take_while(move |m| m.deliver_round <= now)
                    .map(move |m| (k, &m.msg))
            })
    }

    #[must_use]
    pub fn len(&self) -> usize {
        self.iter().count()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.iter().next().is_none()
    }

    fn wire_totals(&self) -> (u64, u64) {
        let now = self.now;
        let mut msgs = 0;
        let mut bytes = 0;
        for (s, &k) in self.graph.neighbors(self.me).iter().enumerate() {
            let q = &self.senders[k as usize].queues[self.rev_slot[self.first_edge + s] as usize];
            for m in q.iter().take_while(|m| m.deliver_round <= now) {
                msgs += 1;
                bytes += u64::from(m.bytes);
            }
        }
        (msgs, bytes)
    }
}

/// Where an agent writes. It can only address its own neighbours: [`Outbox::send`] to anyone
/// else is refused with [`RouteError::NotANeighbour`], and the run stops with that error.
pub struct Outbox<'a, M> {
    me: RobotId,
    neighbors: &'a [RobotId],
    mailbox: &'a mut Mailbox<M>,
}

impl<M: Clone> Outbox<'_, M> {
    #[must_use]
    pub fn me(&self) -> RobotId {
        self.me
    }

    /// This robot's neighbour ids, sorted.
    #[must_use]
    pub fn neighbors(&self) -> &[RobotId] {
        self.neighbors
    }

    /// Sends `msg` to neighbour `to`.
    pub fn send(&mut self, to: RobotId, msg: M) -> Result<(), RouteError> {
        match self.neighbors.binary_search(&to) {
            Ok(slot) => {
                self.mailbox.pending.push((slot as u32, msg));
                Ok(())
            }
            Err(_) => {
                let err = RouteError::NotANeighbour { from: self.me, to };
                self.mailbox.error.get_or_insert(err.clone());
                Err(err)
            }
        }
    }

    /// Sends a copy of `msg` to every neighbour.
    pub fn broadcast(&mut self, msg: &M) {
        for slot in 0..self.neighbors.len() {
            self.mailbox.pending.push((slot as u32, msg.clone()));
        }
    }
}

/// The message layer of one run.
pub struct Router<M> {
    graph: CommGraph,
    /// For CSR edge index e = (i → j), the slot of i in j's neighbour list.
    rev_slot: Vec<u32>,
    senders: Vec<Sender<M>>,
    mailboxes: Vec<Mailbox<M>>,
    crash_time_s: Vec<f64>,
    latency_rounds: u64,
    drop_prob: f64,
    byte_budget: Option<u64>,
    parallel: bool,
    wire_roundtrip: bool,
}

impl<M: Message> Router<M> {
    /// A serial router over `graph` with `model`, drawing from `seed`. Refuses a model whose
    /// drop probability is not in [0, 1] or whose latency is 0.
    pub fn new(graph: CommGraph, model: &ChannelModel, seed: u64) -> Result<Self, RouteError> {
        if !(0.0..=1.0).contains(&model.drop_prob) {
            return Err(RouteError::InvalidChannel(format!(
                "drop_prob = {} is not in [0, 1]",
                model.drop_prob
            )));
        }
        if model.latency_rounds == 0 {
            return Err(RouteError::InvalidChannel(
                "latency_rounds must be ≥ 1".into(),
            ));
        }
        let n = graph.n();
        let mut rev_slot = Vec::with_capacity(graph.edge_count() * 2);
        for i in 0..n {
            for &j in graph.neighbors(i) {
                rev_slot.push(graph.slot_of(j, i).expect("graph adjacency is symmetric") as u32);
            }
        }
        let senders = (0..n)
            .map(|i| {
                let deg = graph.degree(i);
                let mut down = Vec::new();
                for f in &model.link_failures {
                    let other = if f.a == i {
                        Some(f.b)
                    } else if f.b == i {
                        Some(f.a)
                    } else {
                        None
                    };
                    if let Some(slot) = other.and_then(|o| graph.slot_of(i, o)) {
                        down.push((slot, f.t0_s, f.t1_s));
                    }
                }
                Sender {
                    queues: (0..deg).map(|_| VecDeque::new()).collect(),
                    seq: vec![0; deg],
                    rng: rng_for(seed, Stream::ChannelDrops, u64::from(i)),
                    counters: NetCounters::default(),
                    down,
                    wire_error: None,
                    budget_used: if model.byte_budget_per_round.is_some() {
                        vec![0; deg]
                    } else {
                        Vec::new()
                    },
                }
            })
            .collect();
        let mailboxes = (0..n)
            .map(|_| Mailbox {
                pending: Vec::new(),
                error: None,
                msgs_received: 0,
                bytes_received: 0,
            })
            .collect();
        let crash_time_s = (0..n)
            .map(|i| model.crash_time(i).unwrap_or(f64::INFINITY))
            .collect();
        Ok(Self {
            graph,
            rev_slot,
            senders,
            mailboxes,
            crash_time_s,
            latency_rounds: u64::from(model.latency_rounds),
            drop_prob: model.drop_prob,
            byte_budget: model.byte_budget_per_round,
            parallel: false,
            wire_roundtrip: false,
        })
    }

    /// Steps both phases with rayon. Results are bit-identical either way.
    #[must_use]
    pub fn parallel(mut self, on: bool) -> Self {
        self.parallel = on;
        self
    }

    /// Encodes every message into its wire envelope and decodes it back before queueing it, so
    /// what arrives is exactly what the bytes carried, and the counted size is the real one.
    /// Slower; for tests and for checking a new message type.
    #[must_use]
    pub fn wire_roundtrip(mut self, on: bool) -> Self {
        self.wire_roundtrip = on;
        self
    }

    #[must_use]
    pub fn graph(&self) -> &CommGraph {
        &self.graph
    }

    /// Whether robot `i` is still running at time `t_s`.
    #[must_use]
    pub fn alive(&self, i: RobotId, t_s: f64) -> bool {
        t_s < self.crash_time_s[i as usize]
    }

    /// Phase one of round `now` at time `t_s`: calls `f(i, inbox, outbox)` for every robot
    /// still running, each with its own element of `agents`. A crashed robot neither reads nor
    /// writes (nor counts anything as received).
    ///
    /// If any agent addressed a non-neighbour, the whole round is void: nothing written in it
    /// is sent, and the error is returned (once).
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
        let graph = &self.graph;
        let senders = &self.senders[..];
        let rev_slot = &self.rev_slot[..];
        let crash = &self.crash_time_s[..];
        let body = |(i, (agent, mailbox)): (usize, (&mut A, &mut Mailbox<M>))| {
            if t_s >= crash[i] {
                return;
            }
            let me = i as RobotId;
            let inbox = Inbox {
                me,
                graph,
                senders,
                rev_slot,
                first_edge: graph.edge_base(me),
                now,
            };
            let (msgs, bytes) = inbox.wire_totals();
            mailbox.msgs_received += msgs;
            mailbox.bytes_received += bytes;
            let mut out = Outbox {
                me,
                neighbors: graph.neighbors(me),
                mailbox,
            };
            f(me, agent, &inbox, &mut out);
        };
        if self.parallel {
            agents
                .par_iter_mut()
                .zip(self.mailboxes.par_iter_mut())
                .enumerate()
                .for_each(body);
        } else {
            agents
                .iter_mut()
                .zip(self.mailboxes.iter_mut())
                .enumerate()
                .for_each(body);
        }
        match self.mailboxes.iter_mut().find_map(|m| m.error.take()) {
            Some(e) => {
                for m in &mut self.mailboxes {
                    m.pending.clear();
                    m.error = None;
                }
                Err(e)
            }
            None => Ok(()),
        }
    }

    /// Phase two of round `now` at time `t_s`: retire what was delivered, enqueue what was sent.
    /// Fails only in wire round-trip mode, if a message does not survive its encoding.
    pub fn deliver_and_send(&mut self, now: u64, t_s: f64) -> Result<(), WireError> {
        let roundtrip = self.wire_roundtrip;
        let latency = self.latency_rounds;
        let drop_prob = self.drop_prob;
        let budget = self.byte_budget;
        let graph = &self.graph;
        let crash = &self.crash_time_s[..];
        let body = |(i, (sender, mailbox)): (usize, (&mut Sender<M>, &mut Mailbox<M>))| {
            let neighbors = graph.neighbors(i as RobotId);
            for (slot, q) in sender.queues.iter_mut().enumerate() {
                let receiver_alive = t_s < crash[neighbors[slot] as usize];
                while q.front().is_some_and(|m| m.deliver_round <= now) {
                    let m = q.pop_front().expect("front exists");
                    if receiver_alive {
                        sender.counters.msgs_delivered += 1;
                        sender.counters.bytes_delivered += u64::from(m.bytes);
                    } else {
                        sender.counters.msgs_dropped += 1;
                        sender.counters.bytes_dropped += u64::from(m.bytes);
                    }
                }
            }
            sender.budget_used.fill(0);
            for (slot, mut msg) in mailbox.pending.drain(..) {
                let slot = slot as usize;
                let to = neighbors[slot];
                let seq = sender.seq[slot];
                sender.seq[slot] += 1;
                let mut bytes = envelope_len(encoded_len(&msg)) as u64;
                if roundtrip {
                    match wire::encode(i as RobotId, to, now, seq, &msg)
                        .and_then(|b| wire::decode::<M>(&b).map(|(_, m)| (b.len(), m)))
                    {
                        Ok((len, back)) => {
                            debug_assert_eq!(len as u64, bytes, "computed and encoded sizes agree");
                            bytes = len as u64;
                            msg = back;
                        }
                        Err(e) => {
                            sender.counters.msgs_sent += 1;
                            sender.counters.bytes_sent += bytes;
                            sender.counters.msgs_dropped += 1;
                            sender.counters.bytes_dropped += bytes;
                            sender.wire_error.get_or_insert(e);
                            continue;
                        }
                    }
                }
                sender.counters.msgs_sent += 1;
                sender.counters.bytes_sent += bytes;
                // Draw for every message, so the stream does not depend on other faults.
                let lost = sender.rng.random_bool(drop_prob);
                let link_down = sender
                    .down
                    .iter()
                    .any(|&(s, t0, t1)| s == slot && t0 <= t_s && t_s <= t1);
                let over_budget = budget.is_some_and(|b| {
                    sender.budget_used[slot] += bytes;
                    sender.budget_used[slot] > b
                });
                if lost || link_down || over_budget || t_s >= crash[to as usize] {
                    sender.counters.msgs_dropped += 1;
                    sender.counters.bytes_dropped += bytes;
                } else {
                    sender.queues[slot].push_back(InFlight {
                        deliver_round: now + latency,
                        bytes: bytes as u32,
                        msg,
                    });
                }
            }
        };
        if self.parallel {
            self.senders
                .par_iter_mut()
                .zip(self.mailboxes.par_iter_mut())
                .enumerate()
                .for_each(body);
        } else {
            self.senders
                .iter_mut()
                .zip(self.mailboxes.iter_mut())
                .enumerate()
                .for_each(body);
        }
        // Take every sender's error, so none is reported again in a later round.
        let mut first = None;
        for s in &mut self.senders {
            if let Some(e) = s.wire_error.take() {
                first.get_or_insert(e);
            }
        }
        first.map_or(Ok(()), Err)
    }

    /// Counters of robot `i` so far.
    #[must_use]
    pub fn counters(&self, i: RobotId) -> NetCounters {
        let mut c = self.senders[i as usize].counters;
        let mb = &self.mailboxes[i as usize];
        c.msgs_received = mb.msgs_received;
        c.bytes_received = mb.bytes_received;
        c
    }

    /// Messages robot `i` has sent that are still in flight.
    #[must_use]
    pub fn in_flight_from(&self, i: RobotId) -> usize {
        self.senders[i as usize]
            .queues
            .iter()
            .map(VecDeque::len)
            .sum()
    }

    /// Messages currently in flight (sent, not yet delivered or retired).
    #[must_use]
    pub fn in_flight(&self) -> usize {
        self.senders
            .iter()
            .map(|s| s.queues.iter().map(VecDeque::len).sum::<usize>())
            .sum()
    }
}
