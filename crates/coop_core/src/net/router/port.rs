//! One unit's part of a round: the three per-robot operations ([`UnitPort::robot`]: stage,
//! commit, retire) over what every unit reads ([`RoundView`]), each touching only the records
//! of its own robots — the hot path of the message layer, run unit by unit in parallel by
//! [`super::Router::round`] and [`super::Router::exchange`].

use crate::error::{RouteError, WireError};
use crate::ids::RobotId;
use crate::net::accounting::NetCounters;
use crate::net::arena::{Mode, Out, Pool};
use crate::net::faults::Faults;
use crate::net::mailbox::{Due, Inbox, Outbox};
use crate::net::message::{Message, encoded_len};
use crate::net::topology::Topology;
use crate::net::wire::{self, envelope_len};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Errors seen in one unit during a round.
#[derive(Debug, Default)]
pub(super) struct UnitStatus {
    /// The lowest robot id that addressed a non-neighbour, with its first such error.
    pub(super) route: Option<(RobotId, RouteError)>,
    /// The first payload that failed its wire round trip (lowest position).
    pub(super) wire: Option<WireError>,
}

/// What every unit reads during a round: the topology, the channel, the arenas that came due.
pub struct RoundView<'r, M> {
    pub(super) topo: &'r Topology,
    pub(super) faults: &'r Faults,
    pub(super) due: Due<'r, M>,
    pub(super) now: u64,
    pub(super) t_s: f64,
    pub(super) roundtrip: bool,
}

impl<M> RoundView<'_, M> {
    /// Whether the robot at `position` is running this round.
    #[inline]
    #[must_use]
    pub fn alive(&self, position: usize) -> bool {
        self.faults.alive(position, self.t_s)
    }
}

/// What one unit of robots (positions `start..start + unit`) owns during a round.
pub struct UnitPort<'r, M> {
    pub(super) start: usize,
    pub(super) out: &'r mut [Out<M>],
    pub(super) pool: &'r mut Pool<M>,
    pub(super) counters: &'r mut [NetCounters],
    /// Empty when the channel loses nothing.
    pub(super) rngs: &'r mut [ChaCha8Rng],
    /// Per out-edge sequence numbers of the unit's senders (wire round-trip mode only).
    pub(super) seq: &'r mut [u64],
    pub(super) seq_base: usize,
    pub(super) status: &'r mut UnitStatus,
}

impl<M: Message> UnitPort<'_, M> {
    /// The fused round of the robot at `position`: stage and commit if it is alive, retire in
    /// any case. `f` is called (for a live robot) with its inbox and outbox.
    #[inline]
    pub fn robot(
        &mut self,
        rv: &RoundView<'_, M>,
        position: usize,
        f: impl FnOnce(&Inbox<'_, M>, &mut Outbox<'_, M>),
    ) {
        if rv.alive(position) {
            if self.stage(rv, position, f) {
                self.commit(rv, position);
            } else {
                self.skip(position);
            }
        } else {
            self.skip(position);
        }
        self.retire(rv, position);
    }

    /// Resets the record of a robot that sends nothing this round.
    #[inline]
    pub(super) fn skip(&mut self, p: usize) {
        let out = &mut self.out[p - self.start];
        out.mode = Mode::Empty;
        out.len = 0;
    }

    /// Counts what came due for the live robot at `p`, then lets `f` read and write. Returns
    /// false (and records the error) if it addressed a non-neighbour.
    #[inline]
    pub(super) fn stage(
        &mut self,
        rv: &RoundView<'_, M>,
        p: usize,
        f: impl FnOnce(&Inbox<'_, M>, &mut Outbox<'_, M>),
    ) -> bool {
        let local = p - self.start;
        let inbox = Inbox {
            nb_id: rv.topo.neighbor_ids(p),
            nb_pos: rv.topo.neighbor_positions(p),
            rev: rv.topo.reverse_slots(p),
            due: rv.due,
        };
        let (msgs, bytes) = inbox.wire_totals();
        let c = &mut self.counters[local];
        c.msgs_received += msgs;
        c.bytes_received += bytes;
        let out = &mut self.out[local];
        out.mode = Mode::Empty;
        out.len = 0;
        let me = rv.topo.layout.id_of(p);
        let mut error = None;
        let mut outbox = Outbox {
            me,
            neighbors: rv.topo.neighbor_ids(p),
            out,
            pool: self.pool,
            expand: rv.roundtrip,
            error: &mut error,
        };
        f(&inbox, &mut outbox);
        match error {
            None => true,
            Some(e) => {
                if self.status.route.as_ref().is_none_or(|(id, _)| me < *id) {
                    self.status.route = Some((me, e));
                }
                false
            }
        }
    }

    /// Decides the fate of every message the robot at `p` staged this round.
    pub(super) fn commit(&mut self, rv: &RoundView<'_, M>, p: usize) {
        let local = p - self.start;
        let f = rv.faults;
        let topo = rv.topo;
        let out = &mut self.out[local];
        let c = &mut self.counters[local];
        match out.mode {
            Mode::Empty => {}
            Mode::Broadcast => {
                let d = topo.degree(p);
                let msg = out
                    .msg
                    .as_ref()
                    .expect("a broadcast record holds its message");
                let bytes = envelope_len(encoded_len(msg)) as u64;
                out.bytes = bytes as u32;
                c.msgs_sent += d as u64;
                c.bytes_sent += d as u64 * bytes;
                let words = d.div_ceil(64).saturating_sub(1);
                if words > 0 {
                    out.start = self.pool.wide.len() as u32;
                    self.pool.wide.resize(self.pool.wide.len() + words, 0);
                }
                if f.clean(p) {
                    out.ok = low_bits(d.min(64));
                    for w in 0..words {
                        self.pool.wide[out.start as usize + w] =
                            low_bits((d - 64 * (w + 1)).min(64));
                    }
                    return;
                }
                out.ok = 0;
                let nb = topo.neighbor_positions(p);
                let mut dropped = 0u64;
                for (s, &to) in nb.iter().enumerate() {
                    // Draw for every message, so the stream does not depend on other faults.
                    let lost = f.drop_prob > 0.0 && self.rngs[local].random_bool(f.drop_prob);
                    let down = f.link_down(p, s as u32, rv.t_s);
                    let over = f.byte_budget.is_some_and(|b| bytes > b);
                    if lost || down || over || !f.alive(to as usize, rv.t_s) {
                        dropped += 1;
                    } else if s < 64 {
                        out.ok |= 1 << s;
                    } else {
                        self.pool.wide[out.start as usize + s / 64 - 1] |= 1 << (s % 64);
                    }
                }
                c.msgs_dropped += dropped;
                c.bytes_dropped += dropped * bytes;
            }
            Mode::List => {
                let range = out.start as usize..(out.start + out.len) as usize;
                let entries = &mut self.pool.entries[range];
                let me = topo.layout.id_of(p);
                let nb_id = topo.neighbor_ids(p);
                // In send order: size, round trip, the loss draw.
                for e in entries.iter_mut() {
                    let mut bytes = envelope_len(encoded_len(&e.msg)) as u64;
                    if rv.roundtrip {
                        let k = topo.edges_of(p).start - self.seq_base + e.slot as usize;
                        let seq = self.seq[k];
                        self.seq[k] += 1;
                        match wire::encode(me, nb_id[e.slot as usize], rv.now, seq, &e.msg)
                            .and_then(|b| wire::decode::<M>(&b).map(|(_, m)| (b.len(), m)))
                        {
                            Ok((len, back)) => {
                                debug_assert_eq!(
                                    len as u64, bytes,
                                    "computed and encoded sizes agree"
                                );
                                bytes = len as u64;
                                e.msg = back;
                            }
                            Err(err) => {
                                c.msgs_sent += 1;
                                c.bytes_sent += bytes;
                                c.msgs_dropped += 1;
                                c.bytes_dropped += bytes;
                                e.bytes = bytes as u32;
                                e.ok = false;
                                e.failed = true;
                                self.status.wire.get_or_insert(err);
                                continue;
                            }
                        }
                    }
                    c.msgs_sent += 1;
                    c.bytes_sent += bytes;
                    e.bytes = bytes as u32;
                    e.failed = false;
                    e.ok = !(f.drop_prob > 0.0 && self.rngs[local].random_bool(f.drop_prob));
                }
                // By slot, FIFO within a slot (stable), so a receiver finds its own.
                if !entries.is_sorted_by_key(|e| e.slot) {
                    entries.sort_by_key(|e| e.slot);
                }
                let nb = topo.neighbor_positions(p);
                let (mut slot, mut used) = (u32::MAX, 0u64);
                for e in entries.iter_mut().filter(|e| !e.failed) {
                    if e.slot != slot {
                        slot = e.slot;
                        used = 0;
                    }
                    used += u64::from(e.bytes);
                    let over = f.byte_budget.is_some_and(|b| used > b);
                    let down = f.link_down(p, e.slot, rv.t_s);
                    let dead = !f.alive(nb[e.slot as usize] as usize, rv.t_s);
                    if !e.ok || over || down || dead {
                        e.ok = false;
                        c.msgs_dropped += 1;
                        c.bytes_dropped += u64::from(e.bytes);
                    }
                }
            }
        }
    }

    /// Counts the messages of the robot at `p` that came due this round: delivered, or dropped
    /// if the receiver crashed while they were in flight.
    #[inline]
    pub(super) fn retire(&mut self, rv: &RoundView<'_, M>, p: usize) {
        let c = &mut self.counters[p - self.start];
        let f = rv.faults;
        for j in 0..rv.due.count {
            let a = rv.due.get(j);
            let out = &a.out[p];
            match out.mode {
                Mode::Empty => {}
                Mode::Broadcast if !f.any_crash() => {
                    let k = a.delivered_count(p, rv.topo.degree(p)) as u64;
                    c.msgs_delivered += k;
                    c.bytes_delivered += k * u64::from(out.bytes);
                }
                Mode::Broadcast => {
                    for (s, &to) in rv.topo.neighbor_positions(p).iter().enumerate() {
                        if a.broadcast_ok(p, out, s as u32) {
                            count_due(c, f.alive(to as usize, rv.t_s), out.bytes);
                        }
                    }
                }
                Mode::List => {
                    let nb = rv.topo.neighbor_positions(p);
                    for e in a.entries(p, out).iter().filter(|e| e.ok) {
                        let alive = f.alive(nb[e.slot as usize] as usize, rv.t_s);
                        count_due(c, alive, e.bytes);
                    }
                }
            }
        }
    }
}

fn count_due(c: &mut NetCounters, receiver_alive: bool, bytes: u32) {
    if receiver_alive {
        c.msgs_delivered += 1;
        c.bytes_delivered += u64::from(bytes);
    } else {
        c.msgs_dropped += 1;
        c.bytes_dropped += u64::from(bytes);
    }
}

/// The lowest `k` bits set.
fn low_bits(k: usize) -> u64 {
    if k >= 64 { u64::MAX } else { (1u64 << k) - 1 }
}
