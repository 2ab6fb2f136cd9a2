//! `wire_decode`: untrusted bytes into the wire decoder.
//!
//! Decoding must never panic. When it succeeds, re-encoding the decoded message with
//! [`wire::encode`] and decoding that must give back the same envelope fields, the same payload
//! bytes and a bit-identical message.

use crate::flag;
use coop_core::blocks::consensus::ConsensusMsg;
use coop_core::net::{Message, encoded_len};
use coop_core::net::wire::{self, Envelope, WIRE_VERSION};
use std::fmt::Debug;
use std::sync::OnceLock;

static ALLOW_NONCANONICAL: OnceLock<bool> = OnceLock::new();

/// Bit-level identity of a decoded message, so NaN payloads compare equal to themselves.
trait Bits {
    fn bits(&self) -> Vec<u64>;
}

impl Bits for f64 {
    fn bits(&self) -> Vec<u64> {
        vec![self.to_bits()]
    }
}

impl Bits for Vec<f64> {
    fn bits(&self) -> Vec<u64> {
        std::iter::once(self.len() as u64)
            .chain(self.iter().map(|x| x.to_bits()))
            .collect()
    }
}

impl Bits for ConsensusMsg {
    fn bits(&self) -> Vec<u64> {
        vec![self.value.to_bits(), u64::from(self.degree)]
    }
}

fn header(e: &Envelope<'_>) -> (u8, u32, u32, u64, u64) {
    (e.version, e.from, e.to, e.round, e.seq)
}

/// Runs every check on `data`.
pub fn run(data: &[u8]) {
    let env = wire::decode_envelope(data);
    if let Ok(env) = &env {
        assert_eq!(env.version, WIRE_VERSION, "accepted a foreign version");
        assert!(env.payload.len() <= wire::MAX_PAYLOAD_BYTES);
    }
    check::<f64>(data, env.as_ref().ok());
    check::<ConsensusMsg>(data, env.as_ref().ok());
    check::<Vec<f64>>(data, env.as_ref().ok());
}

fn check<M>(data: &[u8], env: Option<&Envelope<'_>>)
where
    M: Message + Bits + Debug,
{
    let Ok((env1, msg)) = wire::decode::<M>(data) else {
        return;
    };
    let env = env.expect("decode succeeded where decode_envelope failed");
    assert_eq!(header(&env1), header(env));
    assert_eq!(env1.payload, env.payload);

    let bytes2 = wire::encode(env1.from, env1.to, env1.round, env1.seq, &msg)
        .unwrap_or_else(|e| panic!("cannot re-encode a decoded {msg:?}: {e}"));
    assert_eq!(
        bytes2.len(),
        wire::envelope_len(encoded_len(&msg)),
        "envelope_len disagrees with encode"
    );
    let (env2, msg2) = wire::decode::<M>(&bytes2)
        .unwrap_or_else(|e| panic!("cannot decode the re-encoding of {msg:?}: {e}"));
    assert_eq!(header(&env2), header(&env1), "envelope fields changed");
    assert_eq!(msg2.bits(), msg.bits(), "message changed across re-encoding");
    if !flag("COOP_FUZZ_ALLOW_NONCANONICAL", &ALLOW_NONCANONICAL) {
        assert_eq!(
            env2.payload,
            env1.payload,
            "payload bytes changed across decode/encode: accepted {} payload bytes {:02x?} as {:?}, \
             whose encoding is {:02x?}",
            std::any::type_name::<M>(),
            env1.payload,
            msg,
            env2.payload
        );
    }
    // The canonical form is a fixed point.
    let bytes3 = wire::encode(env2.from, env2.to, env2.round, env2.seq, &msg2).unwrap();
    assert_eq!(bytes3, bytes2, "encode is not a fixed point");
}
