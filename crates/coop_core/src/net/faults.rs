//! The channel model of a run resolved against its topology: what the router asks per message
//! (is the link down, is the receiver alive) answered from flat arrays by position, and cheap
//! answers when a fault kind is absent (no crash, no link failure, no budget, no loss).

use super::channel::ChannelModel;
use super::topology::Topology;
use crate::error::RouteError;

#[derive(Debug, Clone)]
pub(super) struct Faults {
    pub(super) latency_rounds: u64,
    pub(super) drop_prob: f64,
    pub(super) byte_budget: Option<u64>,
    /// Crash time by position (∞ for robots that never crash); empty when nobody crashes.
    crash_time_s: Vec<f64>,
    /// Scheduled link failures of each sender's out-edges, (slot, t0_s, t1_s), by position:
    /// `down[down_first[p]..down_first[p + 1]]`; both empty when there are none.
    down: Vec<(u32, f64, f64)>,
    down_first: Vec<u32>,
}

impl Faults {
    /// Refuses a model the router cannot deliver under ([`ChannelModel::validate_delivery`]).
    pub(super) fn new(model: &ChannelModel, topo: &Topology) -> Result<Self, RouteError> {
        model
            .validate_delivery()
            .map_err(|e| RouteError::InvalidChannel(e.to_string()))?;
        let n = topo.n();
        let layout = &topo.layout;
        let crash_time_s = if model.crashes.iter().any(|c| (c.robot as usize) < n) {
            let mut t = vec![f64::INFINITY; n];
            for c in &model.crashes {
                if (c.robot as usize) < n {
                    let p = layout.pos_of(c.robot);
                    t[p] = t[p].min(c.t_s);
                }
            }
            t
        } else {
            Vec::new()
        };
        let (mut down, mut down_first) = (Vec::new(), Vec::new());
        if !model.link_failures.is_empty() {
            let mut per: Vec<Vec<(u32, f64, f64)>> = vec![Vec::new(); n];
            for f in &model.link_failures {
                for (a, b, forward) in [(f.a, f.b, true), (f.b, f.a, false)] {
                    if a as usize >= n || b as usize >= n || !f.direction.silences(forward) {
                        continue;
                    }
                    let p = layout.pos_of(a);
                    if let Ok(slot) = topo.neighbor_ids(p).binary_search(&b) {
                        per[p].push((slot as u32, f.t0_s, f.t1_s));
                    }
                }
            }
            down_first.push(0);
            for v in per {
                down.extend(v);
                down_first.push(down.len() as u32);
            }
        }
        Ok(Self {
            latency_rounds: u64::from(model.latency_rounds),
            drop_prob: model.drop_prob,
            byte_budget: model.byte_budget_per_round,
            crash_time_s,
            down,
            down_first,
        })
    }

    /// Whether any robot ever crashes.
    #[inline]
    pub(super) fn any_crash(&self) -> bool {
        !self.crash_time_s.is_empty()
    }

    /// Whether the robot at position p is running at `t_s`.
    #[inline]
    pub(super) fn alive(&self, p: usize, t_s: f64) -> bool {
        self.crash_time_s.get(p).is_none_or(|&c| t_s < c)
    }

    /// Whether the sender at position p has any scheduled link failure.
    #[inline]
    pub(super) fn has_link_failures(&self, p: usize) -> bool {
        !self.down_first.is_empty() && self.down_first[p] != self.down_first[p + 1]
    }

    /// Whether out-edge `slot` of the sender at position p is down at `t_s`.
    #[inline]
    pub(super) fn link_down(&self, p: usize, slot: u32, t_s: f64) -> bool {
        if !self.has_link_failures(p) {
            return false;
        }
        let r = self.down_first[p] as usize..self.down_first[p + 1] as usize;
        self.down[r]
            .iter()
            .any(|&(s, t0, t1)| s == slot && t0 <= t_s && t_s <= t1)
    }

    /// Whether nothing but constant latency can happen to a message sent at `t_s` by the robot
    /// at position p: no loss, no budget, no link failure, no crash anywhere.
    #[inline]
    pub(super) fn clean(&self, p: usize) -> bool {
        self.drop_prob == 0.0
            && self.byte_budget.is_none()
            && !self.any_crash()
            && !self.has_link_failures(p)
    }

    pub(super) fn heap_bytes(&self) -> usize {
        self.crash_time_s.capacity() * 8
            + self.down.capacity() * std::mem::size_of::<(u32, f64, f64)>()
            + self.down_first.capacity() * 4
    }
}
