//! What an agent holds during a round: an [`Inbox`] (a read-only view of the messages that came
//! due for it) and an [`Outbox`] (which can address its neighbours only).

use super::arena::{Arena, Entry, Mode, Out, Pool};
use crate::error::RouteError;
use crate::ids::RobotId;

/// The arenas whose messages come due in a round, oldest first: one, unless the caller skipped
/// rounds (then every arena whose latency ran out in the gap).
pub(super) struct Due<'a, M> {
    pub(super) ring: &'a [Arena<M>],
    pub(super) first: usize,
    pub(super) count: usize,
}

impl<M> Clone for Due<'_, M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M> Copy for Due<'_, M> {}

impl<'a, M> Due<'a, M> {
    #[inline]
    pub(super) fn get(&self, j: usize) -> &'a Arena<M> {
        // j < count ≤ latency < ring length: one wrap at most (no division).
        let i = self.first + j;
        &self.ring[if i >= self.ring.len() {
            i - self.ring.len()
        } else {
            i
        }]
    }
}

/// Messages that have arrived for one robot this round, in neighbour id order and FIFO per
/// edge. A zero-copy view of its neighbours' records.
pub struct Inbox<'a, M> {
    pub(super) nb_id: &'a [RobotId],
    pub(super) nb_pos: &'a [u32],
    pub(super) rev: &'a [u32],
    pub(super) due: Due<'a, M>,
}

impl<'a, M> Inbox<'a, M> {
    /// (sender, message) pairs, grouped by neighbour in id order, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = (RobotId, &'a M)> + use<'a, M> {
        self.iter_indexed().map(|(_, from, m)| (from, m))
    }

    /// (slot, sender, message): the same, with the sender's index in this robot's neighbour
    /// list (the index of its edge state), so that nothing has to be looked up.
    #[must_use]
    pub fn iter_indexed(&self) -> InboxIter<'a, M> {
        InboxIter {
            nb_id: self.nb_id,
            nb_pos: self.nb_pos,
            rev: self.rev,
            due: self.due,
            s: 0,
            j: 0,
            list: [].iter(),
            list_from: (0, 0),
        }
    }

    #[must_use]
    pub fn len(&self) -> usize {
        self.iter().count()
    }

    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.iter().next().is_none()
    }

    /// (messages, wire bytes) visible: what the receiver counts as received.
    #[inline]
    pub(super) fn wire_totals(&self) -> (u64, u64) {
        let (mut msgs, mut bytes) = (0u64, 0u64);
        for j in 0..self.due.count {
            let a = self.due.get(j);
            for (&k, &slot) in self.nb_pos.iter().zip(self.rev) {
                let k = k as usize;
                let out = &a.out[k];
                match out.mode {
                    Mode::Empty => {}
                    Mode::Broadcast => {
                        if a.broadcast_ok(k, out, slot) {
                            msgs += 1;
                            bytes += u64::from(out.bytes);
                        }
                    }
                    Mode::List => {
                        for e in a.entries_on(k, out, slot).iter().filter(|e| e.ok) {
                            msgs += 1;
                            bytes += u64::from(e.bytes);
                        }
                    }
                }
            }
        }
        (msgs, bytes)
    }
}

/// Iterator of [`Inbox::iter`].
pub struct InboxIter<'a, M> {
    nb_id: &'a [RobotId],
    nb_pos: &'a [u32],
    rev: &'a [u32],
    due: Due<'a, M>,
    /// Next (neighbour slot, due arena) to look at.
    s: usize,
    j: usize,
    /// Entries of a list-mode sender still to yield, and its slot and id.
    list: std::slice::Iter<'a, Entry<M>>,
    list_from: (usize, RobotId),
}

impl<'a, M> Iterator for InboxIter<'a, M> {
    type Item = (usize, RobotId, &'a M);

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        loop {
            for e in self.list.by_ref() {
                if e.ok {
                    return Some((self.list_from.0, self.list_from.1, &e.msg));
                }
            }
            if self.s >= self.nb_pos.len() || self.due.count == 0 {
                return None;
            }
            let s = self.s;
            let a = self.due.get(self.j);
            self.j += 1;
            if self.j == self.due.count {
                self.j = 0;
                self.s += 1;
            }
            let k = self.nb_pos[s] as usize;
            let out = &a.out[k];
            match out.mode {
                Mode::Empty => {}
                Mode::Broadcast => {
                    if a.broadcast_ok(k, out, self.rev[s]) {
                        let msg = out
                            .msg
                            .as_ref()
                            .expect("a broadcast record holds its message");
                        return Some((s, self.nb_id[s], msg));
                    }
                }
                Mode::List => {
                    self.list = a.entries_on(k, out, self.rev[s]).iter();
                    self.list_from = (s, self.nb_id[s]);
                }
            }
        }
    }
}

/// Where an agent writes. It can only address its own neighbours: [`Outbox::send`] to anyone
/// else is refused with [`RouteError::NotANeighbour`], and the run stops with that error.
pub struct Outbox<'a, M> {
    pub(super) me: RobotId,
    pub(super) neighbors: &'a [RobotId],
    pub(super) out: &'a mut Out<M>,
    pub(super) pool: &'a mut Pool<M>,
    /// Wire round-trip mode: every copy of a broadcast is its own entry (its own envelope).
    pub(super) expand: bool,
    pub(super) error: &'a mut Option<RouteError>,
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
                self.switch_to_list();
                self.push(slot as u32, msg);
                Ok(())
            }
            Err(_) => {
                let err = RouteError::NotANeighbour { from: self.me, to };
                self.error.get_or_insert(err.clone());
                Err(err)
            }
        }
    }

    /// Sends a copy of `msg` to every neighbour. Stored once, whatever the degree.
    pub fn broadcast(&mut self, msg: &M) {
        if self.out.mode == Mode::Empty && !self.expand {
            match &mut self.out.msg {
                Some(m) => m.clone_from(msg),
                None => self.out.msg = Some(msg.clone()),
            }
            self.out.mode = Mode::Broadcast;
            return;
        }
        self.switch_to_list();
        for slot in 0..self.neighbors.len() {
            self.push(slot as u32, msg.clone());
        }
    }

    /// Switches this round's record to list mode (a broadcast already written becomes one
    /// entry per edge, in slot order, as if it had been sent edge by edge).
    fn switch_to_list(&mut self) {
        match self.out.mode {
            Mode::List => {}
            Mode::Empty => {
                self.out.mode = Mode::List;
                self.out.start = self.pool.entries.len() as u32;
                self.out.len = 0;
            }
            Mode::Broadcast => {
                self.out.mode = Mode::List;
                self.out.start = self.pool.entries.len() as u32;
                self.out.len = 0;
                let m = self
                    .out
                    .msg
                    .clone()
                    .expect("a broadcast record holds its message");
                for slot in 0..self.neighbors.len() {
                    self.push(slot as u32, m.clone());
                }
            }
        }
    }

    fn push(&mut self, slot: u32, msg: M) {
        self.pool.entries.push(Entry {
            slot,
            bytes: 0,
            ok: false,
            failed: false,
            msg,
        });
        self.out.len += 1;
    }
}
