//! The wire format: a versioned envelope encoded with serde + postcard.
//!
//! ```text
//! u8 version | u32 from | u32 to | u64 round | u64 seq | varint len | payload[len]
//! ```
//!
//! Integers of the header are fixed-width little-endian, so a message's wire size depends only
//! on its payload — never on the robots' ids, the team size or the time — and bytes per robot
//! measure the algorithm, not the numbering. The payload is the postcard encoding of the
//! algorithm's message. Decoding untrusted bytes
//! returns a [`WireError`] — never a panic — and never allocates from the length prefix: the
//! payload is borrowed from the input after its length has been checked against both the input
//! and [`MAX_PAYLOAD_BYTES`].

use crate::error::WireError;
use crate::ids::RobotId;
use serde::{Deserialize, Serialize, de::DeserializeOwned};

/// The version this build writes and the only one it reads.
pub const WIRE_VERSION: u8 = 1;
/// Largest payload accepted, far above any message of coop's algorithms.
pub const MAX_PAYLOAD_BYTES: usize = 1 << 20;

/// One message on the wire, with its payload still encoded.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Envelope<'a> {
    pub version: u8,
    #[serde(with = "postcard::fixint::le")]
    pub from: RobotId,
    #[serde(with = "postcard::fixint::le")]
    pub to: RobotId,
    /// Global round index at which it was sent.
    #[serde(with = "postcard::fixint::le")]
    pub round: u64,
    /// Per directed edge sequence number, from 0.
    #[serde(with = "postcard::fixint::le")]
    pub seq: u64,
    #[serde(borrow)]
    pub payload: &'a [u8],
}

/// Encodes a message into a fresh envelope.
pub fn encode<M: Serialize>(
    from: RobotId,
    to: RobotId,
    round: u64,
    seq: u64,
    msg: &M,
) -> Result<Vec<u8>, WireError> {
    let payload = postcard::to_allocvec(msg).map_err(|e| WireError::Payload(e.to_string()))?;
    if payload.len() > MAX_PAYLOAD_BYTES {
        return Err(WireError::PayloadTooLarge {
            len: payload.len(),
            max: MAX_PAYLOAD_BYTES,
        });
    }
    let env = Envelope {
        version: WIRE_VERSION,
        from,
        to,
        round,
        seq,
        payload: &payload,
    };
    postcard::to_allocvec(&env).map_err(|e| WireError::Malformed(e.to_string()))
}

/// Decodes the envelope of untrusted bytes, leaving the payload encoded and borrowed.
pub fn decode_envelope(bytes: &[u8]) -> Result<Envelope<'_>, WireError> {
    let first = *bytes.first().ok_or(WireError::Empty)?;
    // The version is a u8, written raw by postcard; check it before reading anything else.
    if first != WIRE_VERSION {
        return Err(WireError::Version {
            found: first,
            expected: WIRE_VERSION,
        });
    }
    let (env, rest): (Envelope<'_>, &[u8]) =
        postcard::take_from_bytes(bytes).map_err(|e| WireError::Malformed(e.to_string()))?;
    if env.payload.len() > MAX_PAYLOAD_BYTES {
        return Err(WireError::PayloadTooLarge {
            len: env.payload.len(),
            max: MAX_PAYLOAD_BYTES,
        });
    }
    if !rest.is_empty() {
        return Err(WireError::Trailing {
            trailing: rest.len(),
        });
    }
    // The header is fixed-width; only the length prefix could be an overlong varint.
    if bytes.len() != envelope_len(env.payload.len()) {
        return Err(WireError::Malformed("non-canonical length prefix".into()));
    }
    Ok(env)
}

/// Decodes an envelope and its payload as message type `M`. The payload must be exactly the
/// canonical encoding of the message: no trailing bytes, no overlong integers — so one message
/// has one wire form, and its size is what the accounting counts.
pub fn decode<M: Serialize + DeserializeOwned>(
    bytes: &[u8],
) -> Result<(Envelope<'_>, M), WireError> {
    let env = decode_envelope(bytes)?;
    let (msg, rest): (M, &[u8]) =
        postcard::take_from_bytes(env.payload).map_err(|e| WireError::Payload(e.to_string()))?;
    if !rest.is_empty() {
        return Err(WireError::Payload(format!(
            "{} bytes after the message",
            rest.len()
        )));
    }
    let canonical = postcard::to_allocvec(&msg).map_err(|e| WireError::Payload(e.to_string()))?;
    if canonical != env.payload {
        return Err(WireError::Payload(
            "not the canonical encoding of its message".into(),
        ));
    }
    Ok((env, msg))
}

/// Bytes taken by an unsigned LEB128 varint, as postcard writes integers.
#[must_use]
pub const fn varint_len(mut v: u64) -> usize {
    let mut n = 1;
    while v >= 0x80 {
        v >>= 7;
        n += 1;
    }
    n
}

/// Bytes of the fixed part of the header: version, from, to, round, seq.
pub const HEADER_BYTES: usize = 1 + 4 + 4 + 8 + 8;

/// Size of the encoded envelope of a `payload`-byte message, without building it: what the
/// accounting counts per message.
#[must_use]
pub const fn envelope_len(payload: usize) -> usize {
    HEADER_BYTES + varint_len(payload as u64) + payload
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    struct Msg {
        x: f64,
        v: Vec<f64>,
        tag: u32,
    }

    proptest! {
        #[test]
        fn roundtrip(from in any::<u32>(), to in any::<u32>(), round in any::<u64>(), seq in any::<u64>(),
                     x in any::<f64>(), v in proptest::collection::vec(any::<f64>(), 0..20), tag in any::<u32>()) {
            let msg = Msg { x, v, tag };
            let bytes = encode(from, to, round, seq, &msg).unwrap();
            let payload_len = postcard::to_allocvec(&msg).unwrap().len();
            prop_assert_eq!(bytes.len(), envelope_len(payload_len));
            let (env, back): (Envelope<'_>, Msg) = decode(&bytes).unwrap();
            prop_assert_eq!((env.from, env.to, env.round, env.seq), (from, to, round, seq));
            // Compare bit patterns so NaN payloads round-trip too.
            prop_assert_eq!(back.x.to_bits(), msg.x.to_bits());
            prop_assert_eq!(back.v.iter().map(|f| f.to_bits()).collect::<Vec<_>>(),
                            msg.v.iter().map(|f| f.to_bits()).collect::<Vec<_>>());
            prop_assert_eq!(back.tag, msg.tag);
        }

        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..256)) {
            let _ = decode::<Msg>(&bytes);
            let _ = decode::<f64>(&bytes);
            let _ = decode_envelope(&bytes);
        }

        #[test]
        fn versioned_prefix_never_panics(rest in proptest::collection::vec(any::<u8>(), 0..256)) {
            let mut bytes = vec![WIRE_VERSION];
            bytes.extend(rest);
            let _ = decode::<Msg>(&bytes);
        }
    }

    #[test]
    fn huge_length_prefix_is_an_error_not_an_allocation() {
        // version, from, to, round, seq, then a length prefix of u64::MAX-ish.
        let mut bytes = vec![WIRE_VERSION];
        bytes.extend([0u8; HEADER_BYTES - 1]);
        bytes.extend([0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x01]);
        assert!(matches!(
            decode_envelope(&bytes),
            Err(WireError::Malformed(_))
        ));
    }

    #[test]
    fn non_canonical_payloads_are_rejected() {
        // An f64 followed by a junk byte (found by the fuzzer).
        let mut env = vec![WIRE_VERSION];
        env.extend([0u8; HEADER_BYTES - 1]);
        env.push(9);
        env.extend(2.5f64.to_le_bytes());
        env.push(0x45);
        assert!(matches!(decode::<f64>(&env), Err(WireError::Payload(_))));
        // An overlong varint for an empty Vec<f64>: [80 00] instead of [00].
        let mut env = vec![WIRE_VERSION];
        env.extend([0u8; HEADER_BYTES - 1]);
        env.extend([2, 0x80, 0x00]);
        assert!(matches!(
            decode::<Vec<f64>>(&env),
            Err(WireError::Payload(_))
        ));
        // An overlong length prefix: [82 00] for 2.
        let good = encode(1, 2, 3, 4, &7u16).unwrap();
        let mut bad = good[..HEADER_BYTES].to_vec();
        bad.extend([0x80 | good[HEADER_BYTES], 0x00]);
        bad.extend(&good[HEADER_BYTES + 1..]);
        let r = decode_envelope(&bad);
        assert!(matches!(r, Err(WireError::Malformed(_))), "{r:?}");
    }

    #[test]
    fn wrong_version_and_trailing_bytes_are_rejected() {
        let mut bytes = encode(1, 2, 3, 4, &7.5f64).unwrap();
        bytes[0] = 9;
        assert_eq!(
            decode_envelope(&bytes),
            Err(WireError::Version {
                found: 9,
                expected: 1
            })
        );
        let mut bytes = encode(1, 2, 3, 4, &7.5f64).unwrap();
        bytes.push(0);
        assert_eq!(
            decode_envelope(&bytes),
            Err(WireError::Trailing { trailing: 1 })
        );
        assert_eq!(decode_envelope(&[]), Err(WireError::Empty));
    }
}
