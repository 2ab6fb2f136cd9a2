//! The harness's message type, and its model of every message: who sent it to whom, in which
//! round, with which per-edge sequence number, and what the channel must or may do with it.
//! The model is updated phase by phase as the driver runs a round, asserting what it can as it
//! goes (encoding, messages that must have arrived).

use super::case::{SendIn, Setup};
use coop_core::error::WireError;
use coop_core::ids::RobotId;
use coop_core::net::{ChannelModel, encoded_len, wire};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::HashMap;

/// The payload carries (from, to, seq) so the harness can identify every message it sees.
const SEQ_BITS: u32 = 20;
const ID_BITS: u32 = 5;
const LOW_BITS: u32 = SEQ_BITS + 2 * ID_BITS;
/// The bit above (from, to, seq): a payload with it set refuses to serialize.
const POISON: u64 = 1 << LOW_BITS;

/// The message type of the harness: a `u64` on the wire, except that one with the [`POISON`]
/// bit fails to serialize, so wire round-trip mode sees encode failures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Payload(pub u64);

impl Serialize for Payload {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.0 & POISON != 0 {
            Err(serde::ser::Error::custom("poisoned payload"))
        } else {
            s.serialize_u64(self.0)
        }
    }
}

impl<'de> Deserialize<'de> for Payload {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        u64::deserialize(d).map(Payload)
    }
}

fn payload(from: RobotId, to: RobotId, seq: u64, extra: u64, poisoned: bool) -> Payload {
    Payload(
        (extra & !((POISON << 1) - 1))
            | if poisoned { POISON } else { 0 }
            | (u64::from(to) << (SEQ_BITS + ID_BITS))
            | (u64::from(from) << SEQ_BITS)
            | seq,
    )
}

pub(super) fn unpack(p: u64) -> (RobotId, RobotId, u64) {
    let mask = (1u64 << ID_BITS) - 1;
    (
        ((p >> SEQ_BITS) & mask) as RobotId,
        ((p >> (SEQ_BITS + ID_BITS)) & mask) as RobotId,
        p & ((1u64 << SEQ_BITS) - 1),
    )
}

/// What the channel must do with a message, decided when it is sent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Fate {
    MustDrop(&'static str),
    /// Unless its receiver crashes before it is due.
    MustArrive,
    Either,
}

/// What became of a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum End {
    /// Written in a void round: never sent, never counted.
    Voided,
    /// Dropped by the channel when sent.
    DroppedAtSend,
    /// Seen by its receiver, and retired as delivered, in this round index.
    Delivered(usize),
    /// Came due in this round index with its receiver crashed: retired as dropped then if it
    /// was in flight. With fate `Either` it may instead have been dropped at send.
    DeadReceiver(usize),
}

#[derive(Debug, Clone)]
pub(super) struct MsgModel {
    pub(super) from: RobotId,
    pub(super) to: RobotId,
    pub(super) seq: u64,
    pub(super) payload: Payload,
    pub(super) poisoned: bool,
    /// Round index in which it was written.
    pub(super) written: usize,
    /// Round index (not `now`) and `now` of the `deliver_and_send` that committed it.
    pub(super) commit: Option<(usize, u64)>,
    pub(super) bytes: u64,
    pub(super) fate: Fate,
    /// Round index in which its receiver saw it.
    pub(super) seen: Option<usize>,
    pub(super) end: Option<End>,
}

/// The harness's bookkeeping of messages, shared by the phases of a round.
pub(super) struct Book {
    pub(super) msgs: Vec<MsgModel>,
    pub(super) index: HashMap<(RobotId, RobotId, u64), usize>,
    /// Last sequence number seen per directed edge, for FIFO.
    pub(super) last_seen: HashMap<(RobotId, RobotId), u64>,
    /// Next sequence number per directed edge.
    next_seq: HashMap<(RobotId, RobotId), u64>,
    /// Per robot: messages written to its outbox this round, in order.
    pending: Vec<Vec<usize>>,
}

impl Book {
    pub(super) fn new(n: usize) -> Self {
        Book {
            msgs: Vec::new(),
            index: HashMap::new(),
            last_seen: HashMap::new(),
            next_seq: HashMap::new(),
            pending: vec![Vec::new(); n],
        }
    }

    /// Records a message `from` writes to its neighbour `to` in round index `k`, with the next
    /// sequence number of that edge; returns its payload.
    pub(super) fn write(&mut self, from: RobotId, to: RobotId, snd: &SendIn, k: usize) -> Payload {
        let seq = self.next_seq.entry((from, to)).or_insert(0);
        let poisoned = snd.poison == u8::MAX;
        let p = payload(from, to, *seq, snd.extra, poisoned);
        self.index.insert((from, to, *seq), self.msgs.len());
        self.msgs.push(MsgModel {
            from,
            to,
            seq: *seq,
            payload: p,
            poisoned,
            written: k,
            commit: None,
            bytes: 0,
            fate: Fate::Either,
            seen: None,
            end: None,
        });
        self.pending[from as usize].push(self.msgs.len() - 1);
        *seq += 1;
        p
    }

    /// Commits what was written in round index `k` (at `now`, `t_s`), unless the round is void,
    /// and decides each message's fate. Returns whether `deliver_and_send` must report a
    /// payload that failed to encode.
    pub(super) fn commit(
        &mut self,
        void: bool,
        k: usize,
        now: u64,
        t_s: f64,
        s: &Setup,
        wire_roundtrip: bool,
    ) -> bool {
        let mut expect_wire_error = false;
        for (i, list) in self.pending.iter_mut().enumerate() {
            let from = i as RobotId;
            let mut used: HashMap<RobotId, u64> = HashMap::new();
            for idx in list.drain(..) {
                let msg = &mut self.msgs[idx];
                if void {
                    msg.end = Some(End::Voided);
                    continue;
                }
                let bytes = wire::envelope_len(encoded_len(&msg.payload)) as u64;
                match wire::encode(from, msg.to, now, msg.seq, &msg.payload) {
                    Ok(enc) => {
                        assert!(!msg.poisoned, "a poisoned payload encoded");
                        assert_eq!(
                            enc.len() as u64,
                            bytes,
                            "envelope_len disagrees with encode"
                        );
                    }
                    Err(e) => {
                        assert!(msg.poisoned, "{:?} failed to encode: {e}", msg.payload);
                        assert!(matches!(e, WireError::Payload(_)), "{e:?}");
                    }
                }
                msg.commit = Some((k, now));
                msg.bytes = bytes;
                if wire_roundtrip && msg.poisoned {
                    // Never on the wire: uses no budget.
                    expect_wire_error = true;
                    msg.fate = Fate::MustDrop("it failed to encode");
                    msg.end = Some(End::DroppedAtSend);
                    continue;
                }
                let u = used.entry(msg.to).or_insert(0);
                *u += bytes;
                let over_budget = s.model.byte_budget_per_round.is_some_and(|b| *u > b);
                msg.fate = if link_down(&s.model, from, msg.to, t_s) {
                    Fate::MustDrop("the link was down")
                } else if t_s >= s.crash_s[msg.to as usize] {
                    Fate::MustDrop("the receiver had crashed")
                } else if over_budget {
                    Fate::MustDrop("it was over the byte budget")
                } else if s.model.drop_prob >= 1.0 {
                    Fate::MustDrop("drop_prob = 1")
                } else if s.model.drop_prob <= 0.0 {
                    Fate::MustArrive
                } else {
                    Fate::Either
                };
                if matches!(msg.fate, Fate::MustDrop(_)) {
                    msg.end = Some(End::DroppedAtSend);
                }
            }
        }
        expect_wire_error
    }

    /// Messages due in round index `k` (at `now`, `t_s`): seen (delivered), receiver crashed
    /// (dropped), or lost at send.
    pub(super) fn retire_due(&mut self, k: usize, now: u64, t_s: f64, s: &Setup) {
        for msg in &mut self.msgs {
            let Some((_, sent_now)) = msg.commit else {
                continue;
            };
            if msg.end.is_some() || sent_now + s.latency > now {
                continue;
            }
            msg.end = Some(if msg.seen == Some(k) {
                End::Delivered(k)
            } else if t_s >= s.crash_s[msg.to as usize] {
                End::DeadReceiver(k)
            } else {
                assert!(
                    msg.fate != Fate::MustArrive,
                    "{} -> {} seq {}: sent in round {sent_now} with drop_prob = 0 and no fault, \
                     not delivered in round {now}",
                    msg.from,
                    msg.to,
                    msg.seq
                );
                End::DroppedAtSend
            });
        }
    }

    /// After draining: every message not yet retired was lost at send (it must not have been
    /// bound to arrive).
    pub(super) fn finish(&mut self) {
        for msg in &mut self.msgs {
            if msg.end.is_none() {
                assert!(
                    msg.commit.is_some(),
                    "a message written in round index {} was neither committed nor voided",
                    msg.written
                );
                assert!(
                    msg.fate != Fate::MustArrive,
                    "{} -> {} seq {}: sent with drop_prob = 0 and no fault, but the router has \
                 nothing in flight before it is due",
                    msg.from,
                    msg.to,
                    msg.seq
                );
                msg.end = Some(End::DroppedAtSend);
            }
        }
    }
}

fn link_down(model: &ChannelModel, a: RobotId, b: RobotId, t_s: f64) -> bool {
    model.link_failures.iter().any(|f| {
        ((f.a == a && f.b == b) || (f.a == b && f.b == a)) && f.t0_s <= t_s && t_s <= f.t1_s
    })
}
