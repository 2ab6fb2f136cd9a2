//! The graph as the runtime walks it: robots at memory *positions*, which may differ from their
//! ids (the runtime renumbers big teams for locality, see [`crate::graph::ordering`]).
//!
//! Everything a robot sees is in ids: its own id, its neighbours' ids (sorted), who a message
//! came from. Everything the runtime stores is by position: agent state, mailboxes, counters.
//! Each robot's neighbour list is kept in id order, so the order in which an agent meets its
//! neighbours — and with it every sum it takes — does not depend on the numbering.

use crate::graph::CommGraph;
use crate::ids::RobotId;

/// Robots per unit of work for a team of `n`: the runtime's parallel sections hand out whole
/// units, and each unit of senders owns its own message pool. A power of two (so that finding
/// a robot's unit is a shift), at most 1024 (a unit's state stays within L2), and small enough
/// that even a small team has several units (so that the parallel path is the one tested).
#[must_use]
pub fn unit_size(n: usize) -> usize {
    (n / 32).next_power_of_two().clamp(8, 1024)
}

/// Where each robot sits in memory: a permutation of `0..n`, or the identity.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Layout {
    /// `id_of[position]`, `None` for the identity.
    id_of: Option<Vec<RobotId>>,
    pos_of: Option<Vec<u32>>,
}

impl Layout {
    /// Every robot at the position of its id.
    #[must_use]
    pub fn identity() -> Self {
        Self::default()
    }

    /// Robots stored in the order `order` (a permutation of `0..n`: `order[p]` is the id at
    /// position p). Returns `None` if `order` is not a permutation.
    #[must_use]
    pub fn from_order(order: Vec<RobotId>) -> Option<Self> {
        let n = order.len();
        let mut pos_of = vec![u32::MAX; n];
        for (p, &id) in order.iter().enumerate() {
            let slot = pos_of.get_mut(id as usize)?;
            if *slot != u32::MAX {
                return None;
            }
            *slot = p as u32;
        }
        if order.iter().enumerate().all(|(p, &id)| p as u32 == id) {
            return Some(Self::identity());
        }
        Some(Self {
            id_of: Some(order),
            pos_of: Some(pos_of),
        })
    }

    #[must_use]
    pub fn is_identity(&self) -> bool {
        self.id_of.is_none()
    }

    #[inline]
    #[must_use]
    pub fn id_of(&self, position: usize) -> RobotId {
        self.id_of
            .as_ref()
            .map_or(position as RobotId, |v| v[position])
    }

    #[inline]
    #[must_use]
    pub fn pos_of(&self, id: RobotId) -> usize {
        self.pos_of
            .as_ref()
            .map_or(id as usize, |v| v[id as usize] as usize)
    }

    /// Bytes held (two u32 per robot unless the identity).
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        self.id_of.as_ref().map_or(0, |v| v.capacity() * 4)
            + self.pos_of.as_ref().map_or(0, |v| v.capacity() * 4)
    }
}

/// CSR adjacency by position, neighbour lists in id order.
#[derive(Debug, Clone)]
pub struct Topology {
    pub(crate) layout: Layout,
    /// Edge range of position p: `offsets[p]..offsets[p + 1]`.
    offsets: Vec<u32>,
    /// Neighbours' positions.
    nb_pos: Vec<u32>,
    /// Neighbours' ids (`None` for the identity layout: the positions are the ids).
    nb_id: Option<Vec<RobotId>>,
    /// For the in-edge at edge index e of robot p (neighbour k = nb_pos[e]): p's slot in k's list.
    rev_slot: Vec<u32>,
    /// log2 of [`unit_size`].
    unit_shift: u32,
}

impl Topology {
    /// `graph` in ids, stored in `layout`'s order.
    #[must_use]
    pub fn new(graph: &CommGraph, layout: Layout) -> Self {
        let n = graph.n() as usize;
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0u32);
        let mut nb_pos = Vec::with_capacity(graph.edge_count() * 2);
        let mut nb_id = (!layout.is_identity()).then(|| Vec::with_capacity(nb_pos.capacity()));
        let mut rev_slot = Vec::with_capacity(nb_pos.capacity());
        for p in 0..n {
            let id = layout.id_of(p);
            for &j in graph.neighbors(id) {
                nb_pos.push(layout.pos_of(j) as u32);
                if let Some(v) = nb_id.as_mut() {
                    v.push(j);
                }
                rev_slot.push(graph.slot_of(j, id).expect("graph adjacency is symmetric") as u32);
            }
            offsets.push(nb_pos.len() as u32);
        }
        Self {
            layout,
            offsets,
            nb_pos,
            nb_id,
            rev_slot,
            unit_shift: unit_size(n).trailing_zeros(),
        }
    }

    /// Robots per unit (see [`unit_size`]).
    #[inline]
    #[must_use]
    pub fn unit(&self) -> usize {
        1 << self.unit_shift
    }

    #[inline]
    #[must_use]
    pub fn unit_shift(&self) -> u32 {
        self.unit_shift
    }

    /// Number of units.
    #[must_use]
    pub fn units(&self) -> usize {
        self.n().div_ceil(self.unit())
    }

    #[must_use]
    pub fn n(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Directed edges (twice the undirected ones).
    #[must_use]
    pub fn directed_edges(&self) -> usize {
        self.nb_pos.len()
    }

    #[inline]
    #[must_use]
    pub fn edges_of(&self, p: usize) -> std::ops::Range<usize> {
        self.offsets[p] as usize..self.offsets[p + 1] as usize
    }

    #[inline]
    #[must_use]
    pub fn degree(&self, p: usize) -> usize {
        (self.offsets[p + 1] - self.offsets[p]) as usize
    }

    /// Neighbours of position p as positions, in id order.
    #[inline]
    #[must_use]
    pub fn neighbor_positions(&self, p: usize) -> &[u32] {
        &self.nb_pos[self.edges_of(p)]
    }

    /// Neighbours of position p as ids, sorted.
    #[inline]
    #[must_use]
    pub fn neighbor_ids(&self, p: usize) -> &[RobotId] {
        let r = self.edges_of(p);
        match &self.nb_id {
            Some(v) => &v[r],
            None => &self.nb_pos[r],
        }
    }

    /// For each neighbour of position p (in the order above), p's slot in that neighbour's list.
    #[inline]
    #[must_use]
    pub fn reverse_slots(&self, p: usize) -> &[u32] {
        &self.rev_slot[self.edges_of(p)]
    }

    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        self.offsets.capacity() * 4
            + self.nb_pos.capacity() * 4
            + self.nb_id.as_ref().map_or(0, |v| v.capacity() * 4)
            + self.rev_slot.capacity() * 4
            + self.layout.heap_bytes()
    }
}
