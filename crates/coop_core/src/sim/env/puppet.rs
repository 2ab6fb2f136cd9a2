//! The agent a step API drives: it keeps what its robot sensed and received, and sends and
//! commands what it is told. Everything else about the step — who is alive, what the channel
//! drops, what is counted — is the loop's, as for any agent.

use crate::agent::{Agent, Command, Local, ProbeSpec};
use crate::ids::RobotId;
use crate::net::{Inbox, Outbox};
use serde::de::{SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The most numbers one message of an outside agent carries: 128 bytes inline, kept twice per
/// edge (what came in, what goes out) and once per message in flight — enough for a state
/// estimate and its covariance terms in the plane, small enough that a 1 000-robot team's
/// edges stay in a few MB.
pub const MAX_MESSAGE_WIDTH: usize = 16;

/// A message of an outside agent: up to [`MAX_MESSAGE_WIDTH`] numbers, stored inline (no
/// allocation per message). On the wire it is a postcard sequence — a length byte and 8 bytes a
/// number — so the bytes counted are those of its width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Floats {
    len: u8,
    data: [f64; MAX_MESSAGE_WIDTH],
}

impl Floats {
    /// The first `MAX_MESSAGE_WIDTH` of `values` (callers check the width beforehand).
    #[must_use]
    pub fn new(values: &[f64]) -> Self {
        let len = values.len().min(MAX_MESSAGE_WIDTH);
        let mut data = [0.0; MAX_MESSAGE_WIDTH];
        data[..len].copy_from_slice(&values[..len]);
        Self {
            len: len as u8,
            data,
        }
    }

    #[must_use]
    pub fn as_slice(&self) -> &[f64] {
        &self.data[..self.len as usize]
    }
}

impl Serialize for Floats {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.as_slice())
    }
}

impl<'de> Deserialize<'de> for Floats {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Floats;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "at most {MAX_MESSAGE_WIDTH} numbers")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Floats, A::Error> {
                let mut out = Floats::new(&[]);
                while let Some(x) = seq.next_element::<f64>()? {
                    if out.len as usize == MAX_MESSAGE_WIDTH {
                        return Err(serde::de::Error::invalid_length(
                            MAX_MESSAGE_WIDTH + 1,
                            &self,
                        ));
                    }
                    out.data[out.len as usize] = x;
                    out.len += 1;
                }
                Ok(out)
            }
        }
        d.deserialize_seq(V)
    }
}

/// What a driven robot keeps about one neighbour: the message that came from it this step, and
/// the one it is told to send it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PuppetEdge {
    pub(super) inbox: Option<Floats>,
    pub(super) outgoing: Option<Floats>,
}

/// A robot driven from outside the loop (see [`super`]).
#[derive(Debug, Clone)]
pub struct Puppet {
    /// What it sensed at the step being played (`None` before its first sensing).
    pub(super) local: Option<Local>,
    /// What it applies this step.
    pub(super) command: Command,
    /// A message for every neighbour; when `None`, `outgoing` per edge.
    pub(super) broadcast: Option<Floats>,
}

impl Puppet {
    pub(super) fn new() -> Self {
        Self {
            local: None,
            command: Command::Idle,
            broadcast: None,
        }
    }
}

impl Agent for Puppet {
    type Msg = Floats;
    type Edge = PuppetEdge;

    fn edge(&self, _neighbor: RobotId) -> PuppetEdge {
        PuppetEdge::default()
    }

    const PROBES: &'static [ProbeSpec] = &[];

    fn sense(&mut self, _edges: &mut [PuppetEdge], local: &Local) {
        self.local = Some(*local);
    }

    /// Sends what it was told; its inbox was read before the decision ([`crate::net::Router::peek`]).
    fn exchange(
        &mut self,
        edges: &mut [PuppetEdge],
        _round: u32,
        _inbox: &Inbox<'_, Floats>,
        out: &mut Outbox<'_, Floats>,
    ) {
        if let Some(m) = &self.broadcast {
            out.broadcast(m);
            return;
        }
        for (slot, e) in edges.iter().enumerate() {
            if let Some(m) = e.outgoing {
                let to = out.neighbors()[slot];
                // `to` is a neighbour by construction: the send cannot be refused.
                let _ = out.send(to, m);
            }
        }
    }

    fn act(&mut self, _edges: &mut [PuppetEdge]) -> Command {
        self.command
    }

    fn probe(&self, _edges: &[PuppetEdge], _out: &mut [f64]) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The wire carries exactly the numbers given, and counts 1 + 8·width bytes.
    #[test]
    fn floats_round_trip_and_size() {
        for w in [0, 1, 3, MAX_MESSAGE_WIDTH] {
            let v: Vec<f64> = (0..w).map(|i| i as f64 * 0.25 - 1.0).collect();
            let m = Floats::new(&v);
            let bytes = postcard::to_allocvec(&m).unwrap();
            assert_eq!(bytes.len(), 1 + 8 * w);
            assert_eq!(crate::net::encoded_len(&m), bytes.len());
            let back: Floats = postcard::from_bytes(&bytes).unwrap();
            assert_eq!(back.as_slice(), &v[..]);
        }
        let too_long = postcard::to_allocvec(&vec![0.0f64; MAX_MESSAGE_WIDTH + 1]).unwrap();
        assert!(postcard::from_bytes::<Floats>(&too_long).is_err());
    }
}
