//! `wire_decode`: untrusted bytes into the wire decoder.
//!
//! Decoding must never panic, and every form it accepts must be canonical:
//!
//! * `decode_envelope` succeeds ⇒ the version is ours, the payload is within
//!   `MAX_PAYLOAD_BYTES` and the input is exactly `envelope_len(payload)` bytes long (the header
//!   is fixed-width, so this means the length prefix is the shortest varint);
//! * `decode::<M>` succeeds ⇒ `decode_envelope` succeeds with the same header and payload, and
//!   re-encoding the message with [`wire::encode`] gives back the input byte for byte; decoding
//!   that again gives a bit-identical message, and `envelope_len` agrees with `encode`.
//!
//! Each input is also wrapped, as a payload, in a canonical envelope built here: that envelope
//! must be accepted by `decode_envelope` as is, so the payload decoders see the raw bytes.

use coop_core::blocks::consensus::ConsensusMsg;
use coop_core::net::wire::{self, Envelope, HEADER_BYTES, WIRE_VERSION};
use coop_core::net::{Message, encoded_len};
use std::fmt::Debug;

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

/// Runs every check on `data`, then on `data` as the payload of a canonical envelope.
pub fn run(data: &[u8]) {
    check_all(data);
    if data.len() <= wire::MAX_PAYLOAD_BYTES {
        let wrapped = wrap(data);
        let env = wire::decode_envelope(&wrapped)
            .unwrap_or_else(|e| panic!("rejected a canonical envelope of {data:02x?}: {e}"));
        assert_eq!(header(&env), (WIRE_VERSION, 7, 9, 300, 5));
        assert_eq!(env.payload, data);
        check_all(&wrapped);
    }
}

/// A canonical envelope around raw `payload` bytes, built by hand: fixed-width little-endian
/// header, shortest LEB128 length prefix.
fn wrap(payload: &[u8]) -> Vec<u8> {
    let mut out = vec![WIRE_VERSION];
    out.extend(7u32.to_le_bytes());
    out.extend(9u32.to_le_bytes());
    out.extend(300u64.to_le_bytes());
    out.extend(5u64.to_le_bytes());
    assert_eq!(out.len(), HEADER_BYTES);
    let mut len = payload.len() as u64;
    while len >= 0x80 {
        out.push((len as u8) | 0x80);
        len >>= 7;
    }
    out.push(len as u8);
    out.extend(payload);
    assert_eq!(out.len(), wire::envelope_len(payload.len()));
    out
}

fn check_all(data: &[u8]) {
    let env = wire::decode_envelope(data);
    if let Ok(env) = &env {
        assert_eq!(env.version, WIRE_VERSION, "accepted a foreign version");
        assert!(env.payload.len() <= wire::MAX_PAYLOAD_BYTES);
        assert_eq!(
            data.len(),
            wire::envelope_len(env.payload.len()),
            "accepted a non-canonical envelope (overlong length prefix): {data:02x?}"
        );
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
    assert_eq!(
        bytes2,
        data,
        "accepted a non-canonical {} envelope: payload {:02x?} decodes as {:?}, whose encoding \
         is {:02x?}",
        std::any::type_name::<M>(),
        env1.payload,
        msg,
        bytes2
    );
    let (env2, msg2) = wire::decode::<M>(&bytes2)
        .unwrap_or_else(|e| panic!("cannot decode the re-encoding of {msg:?}: {e}"));
    assert_eq!(header(&env2), header(&env1), "envelope fields changed");
    assert_eq!(
        msg2.bits(),
        msg.bits(),
        "message changed across re-encoding"
    );
}
