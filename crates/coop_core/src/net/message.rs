//! What an agent may put on the wire.

use serde::{Serialize, de::DeserializeOwned};

/// A message type of an algorithm. It must serialize (its postcard size is what the accounting
/// counts, and what the wire format carries) and move between threads.
pub trait Message: Clone + Serialize + DeserializeOwned + Send + Sync + 'static {}

impl<T: Clone + Serialize + DeserializeOwned + Send + Sync + 'static> Message for T {}

/// The postcard-encoded size of `msg` in bytes, computed without allocating.
#[must_use]
pub fn encoded_len<M: Serialize>(msg: &M) -> usize {
    // The Size flavor only counts; serialization into it cannot fail for serde-derived types.
    postcard::serialize_with_flavor(msg, postcard::ser_flavors::Size::default()).unwrap_or(0)
}
