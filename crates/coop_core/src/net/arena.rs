//! Where one round's messages live: one arena per round, a flat record per sender.
//!
//! The router keeps a ring of `latency + 1` arenas. The arena of round g is written only by
//! its senders, in round g, and read only by their receivers, in the round g + latency (the
//! first one at or after it, if rounds were skipped); it is rewritten `latency + 1` rounds
//! later, after everything in it has been read and retired. So no arena is ever written and
//! read in the same round, and a round needs no lock and no queue.
//!
//! A sender's record holds a **broadcast once**, whatever its degree, with one bit per out-edge
//! saying whether the channel let it through on that edge. Anything else (a send to one
//! neighbour, several messages on one edge, a broadcast mixed with sends, wire round-trip
//! mode) goes to the sender's unit pool as a list of (slot, message) entries, which the router
//! sorts by slot (stably: per-edge FIFO) when it commits them, so a receiver finds its own in
//! O(log entries).

use crate::error::{AllocError, try_vec};

/// How a sender's record of one round is to be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(super) enum Mode {
    /// Nothing sent.
    #[default]
    Empty,
    /// `msg` on every out-edge whose bit is set (`ok`, then the pool's `wide` words).
    Broadcast,
    /// Pool entries `start..start + len`, sorted by slot once committed.
    List,
}

/// One message on one edge (list mode) and what the channel did with it.
#[derive(Debug, Clone)]
pub(super) struct Entry<M> {
    pub(super) slot: u32,
    pub(super) bytes: u32,
    /// Entered the receiver's inbox (not dropped at send).
    pub(super) ok: bool,
    /// Failed its wire round trip: counted sent and dropped, and uses no byte budget.
    pub(super) failed: bool,
    pub(super) msg: M,
}

/// What one sender put on the wire in one round.
#[derive(Debug, Clone)]
pub(super) struct Out<M> {
    /// Broadcast: bit s set ⇔ the message entered slot s's inbox (slots < 64).
    pub(super) ok: u64,
    /// Broadcast: the wire bytes of one copy.
    pub(super) bytes: u32,
    /// List: first entry in the unit's pool. Broadcast with degree > 64: first `wide` word.
    pub(super) start: u32,
    /// List: number of entries.
    pub(super) len: u32,
    pub(super) mode: Mode,
    /// Broadcast: the message. Kept across rounds so that `clone_from` can reuse its buffers.
    pub(super) msg: Option<M>,
}

impl<M> Default for Out<M> {
    fn default() -> Self {
        Self {
            ok: 0,
            bytes: 0,
            start: 0,
            len: 0,
            mode: Mode::Empty,
            msg: None,
        }
    }
}

/// Variable-size storage of the senders of one unit, in one round.
#[derive(Debug, Clone)]
pub(super) struct Pool<M> {
    pub(super) entries: Vec<Entry<M>>,
    /// Delivery bits of broadcast slots ≥ 64 (degree > 64), `ceil(degree / 64) − 1` words per
    /// such sender.
    pub(super) wide: Vec<u64>,
}

impl<M> Default for Pool<M> {
    fn default() -> Self {
        Self {
            entries: Vec::new(),
            wide: Vec::new(),
        }
    }
}

impl<M> Pool<M> {
    pub(super) fn clear(&mut self) {
        self.entries.clear();
        self.wide.clear();
    }

    pub(super) fn heap_bytes(&self) -> usize {
        self.entries.capacity() * std::mem::size_of::<Entry<M>>()
            + self.wide.capacity() * std::mem::size_of::<u64>()
    }
}

/// The messages of one round.
#[derive(Debug, Clone)]
pub(super) struct Arena<M> {
    /// The round its messages were sent in.
    pub(super) round: u64,
    /// By sender position.
    pub(super) out: Vec<Out<M>>,
    /// By unit of senders (`position >> shift`).
    pub(super) pools: Vec<Pool<M>>,
    pub(super) shift: u32,
}

impl<M> Default for Arena<M> {
    fn default() -> Self {
        Self {
            round: 0,
            out: Vec::new(),
            pools: Vec::new(),
            shift: 0,
        }
    }
}

impl<M> Arena<M> {
    /// An empty arena for `n` senders in units of `1 << shift`, its storage reserved fallibly
    /// (one record per robot: the router's largest per-team allocation).
    pub(super) fn new(n: usize, shift: u32) -> Result<Self, AllocError> {
        Ok(Self {
            round: 0,
            out: try_vec("message arenas", n, |_| Out::default())?,
            pools: try_vec("message arenas", n.div_ceil(1 << shift), |_| {
                Pool::default()
            })?,
            shift,
        })
    }

    /// Whether the channel let sender `k`'s broadcast through on its slot `slot`.
    #[inline]
    pub(super) fn broadcast_ok(&self, k: usize, out: &Out<M>, slot: u32) -> bool {
        if slot < 64 {
            out.ok >> slot & 1 == 1
        } else {
            let w = out.start as usize + (slot as usize / 64 - 1);
            self.pools[k >> self.shift].wide[w] >> (slot % 64) & 1 == 1
        }
    }

    /// Sender `k`'s list entries on its slot `slot` (delivered or not), in send order.
    #[inline]
    pub(super) fn entries_on(&self, k: usize, out: &Out<M>, slot: u32) -> &[Entry<M>] {
        let all = &self.pools[k >> self.shift].entries
            [out.start as usize..(out.start + out.len) as usize];
        let lo = all.partition_point(|e| e.slot < slot);
        let hi = lo + all[lo..].partition_point(|e| e.slot == slot);
        &all[lo..hi]
    }

    /// Sender `k`'s list entries, all slots.
    pub(super) fn entries(&self, k: usize, out: &Out<M>) -> &[Entry<M>] {
        &self.pools[k >> self.shift].entries[out.start as usize..(out.start + out.len) as usize]
    }

    /// Messages of sender `k` that entered an inbox (in flight until retired).
    pub(super) fn delivered_count(&self, k: usize, degree: usize) -> usize {
        let out = &self.out[k];
        match out.mode {
            Mode::Empty => 0,
            Mode::Broadcast => {
                let mut c = out.ok.count_ones() as usize;
                for w in 0..degree.div_ceil(64).saturating_sub(1) {
                    c += self.pools[k >> self.shift].wide[out.start as usize + w].count_ones()
                        as usize;
                }
                c
            }
            Mode::List => self.entries(k, out).iter().filter(|e| e.ok).count(),
        }
    }

    pub(super) fn heap_bytes(&self) -> usize {
        self.out.capacity() * std::mem::size_of::<Out<M>>()
            + self
                .pools
                .iter()
                .map(|p| p.heap_bytes() + std::mem::size_of::<Pool<M>>())
                .sum::<usize>()
    }
}
