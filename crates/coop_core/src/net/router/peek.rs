//! Reading a round's inboxes before anything is written in it: what a step API needs, where
//! the decision (what to send, what force to apply) is taken outside the loop after the robot
//! has seen its inbox.
//!
//! [`Router::peek`] opens round `now` (the arenas that come due in it are found, its own is
//! cleared) and shows every live robot its inbox; [`Router::round`] then plays the same round
//! without opening it again. Nothing is counted by the peek: the round counts what each robot
//! received when it stages, as always, so a peeked round and a fused one give the same
//! messages and the same counters. This holds because a round's inboxes are arenas written
//! `latency ≥ 1` rounds earlier: nothing the round writes can change what it shows.

use super::Router;
use crate::error::RouteError;
use crate::net::mailbox::{Due, Inbox};
use crate::net::message::Message;

impl<M: Message> Router<M> {
    /// Opens round `now` at time `t_s` and calls `f(position, inbox)` for every robot running
    /// in it, in position order. The next call must be [`Router::round`] for the same `now`.
    pub fn peek(
        &mut self,
        now: u64,
        t_s: f64,
        mut f: impl FnMut(usize, &Inbox<'_, M>),
    ) -> Result<(), RouteError> {
        self.begin(now, t_s, false)?;
        let r = self.round.expect("begun");
        let len = self.ring.len();
        let due = Due {
            ring: &self.ring,
            first: (r.due_first % len as u64) as usize,
            count: r.due_count,
        };
        for p in 0..self.topo.n() {
            if self.faults.alive(p, t_s) {
                let inbox = Inbox {
                    nb_id: self.topo.neighbor_ids(p),
                    nb_pos: self.topo.neighbor_positions(p),
                    rev: self.topo.reverse_slots(p),
                    due,
                };
                f(p, &inbox);
            }
        }
        Ok(())
    }

    /// Whether round `now` was opened by [`Router::peek`] and not played yet.
    pub(super) fn peeked(&self, now: u64) -> bool {
        self.round.is_some_and(|r| r.now == now && !r.staged)
    }
}

#[cfg(test)]
mod tests {
    use crate::graph::CommGraph;
    use crate::net::{ChannelModel, Router};

    /// A peeked round shows what the fused round shows, and counts the same.
    #[test]
    fn peek_then_round_is_the_fused_round() {
        let model = ChannelModel {
            drop_prob: 0.3,
            latency_rounds: 2,
            ..ChannelModel::default()
        };
        let g = CommGraph::ring(6).unwrap();
        let mut fused: Router<u32> = Router::new(g.clone(), &model, 7).unwrap();
        let mut peeked: Router<u32> = Router::new(g, &model, 7).unwrap();
        let units = fused.unit_count();
        for now in 0..20u64 {
            let t = now as f64 * 0.1;
            let seen_fused = std::sync::Mutex::new(Vec::new());
            fused
                .round(now, t, false, vec![(); units], |rv, port, ()| {
                    for p in 0..6 {
                        port.robot(rv, p, |inbox, out| {
                            let got: Vec<_> = inbox.iter().map(|(j, m)| (j, *m)).collect();
                            seen_fused.lock().unwrap().push((p, got));
                            out.broadcast(&(now as u32 * 10 + p as u32));
                        });
                    }
                })
                .unwrap();
            let mut seen_peek = Vec::new();
            peeked
                .peek(now, t, |p, inbox| {
                    seen_peek.push((p, inbox.iter().map(|(j, m)| (j, *m)).collect::<Vec<_>>()));
                })
                .unwrap();
            peeked
                .round(now, t, false, vec![(); units], |rv, port, ()| {
                    for p in 0..6 {
                        port.robot(rv, p, |_, out| out.broadcast(&(now as u32 * 10 + p as u32)));
                    }
                })
                .unwrap();
            assert_eq!(seen_fused.into_inner().unwrap(), seen_peek, "round {now}");
        }
        for id in 0..6 {
            assert_eq!(fused.counters(id), peeked.counters(id));
        }
        assert!(fused.counters(0).msgs_received > 0);
    }
}
