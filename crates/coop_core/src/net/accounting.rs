//! Per-robot traffic counters, the measurement behind every "decentralized" claim.

use serde::{Deserialize, Serialize};

/// What one robot sent and what became of it, plus what it received. Bytes are wire bytes: the
/// postcard size of the whole envelope (header and payload).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct NetCounters {
    pub msgs_sent: u64,
    pub bytes_sent: u64,
    /// Sent messages that reached their receiver's inbox.
    pub msgs_delivered: u64,
    pub bytes_delivered: u64,
    /// Sent messages lost to a drop, a failed link, a crashed receiver or the byte budget.
    pub msgs_dropped: u64,
    pub bytes_dropped: u64,
    /// Messages that arrived in this robot's own inbox.
    pub msgs_received: u64,
    pub bytes_received: u64,
}

impl NetCounters {
    /// Field names in the order of [`NetCounters::to_array`].
    pub const FIELDS: [&'static str; 8] = [
        "msgs_sent",
        "bytes_sent",
        "msgs_delivered",
        "bytes_delivered",
        "msgs_dropped",
        "bytes_dropped",
        "msgs_received",
        "bytes_received",
    ];

    #[must_use]
    pub fn to_array(&self) -> [u64; 8] {
        [
            self.msgs_sent,
            self.bytes_sent,
            self.msgs_delivered,
            self.bytes_delivered,
            self.msgs_dropped,
            self.bytes_dropped,
            self.msgs_received,
            self.bytes_received,
        ]
    }
}
