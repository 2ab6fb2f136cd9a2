//! The message layer: what robots may say to each other, and how it travels.
//!
//! Agents read an [`Inbox`] and write an [`Outbox`]; the [`Router`] moves messages along graph
//! edges only, through a [`ChannelModel`] (latency, drops, byte budget, link failures, crashes),
//! and keeps per-robot [`NetCounters`]. Sizes are postcard-encoded wire sizes ([`wire`]).

mod accounting;
mod arena;
mod channel;
mod faults;
mod mailbox;
mod message;
mod router;
mod topology;
pub mod wire;

pub use accounting::NetCounters;
pub use channel::{ChannelModel, Crash, LinkDirection, LinkFailure};
pub use mailbox::{Inbox, InboxIter, Outbox};
pub use message::{Message, encoded_len};
pub use router::{RoundView, Router, UnitPort};
pub use topology::{Layout, Topology, unit_size};
