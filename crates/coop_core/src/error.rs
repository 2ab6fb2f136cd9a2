//! One error tree for the core: one `thiserror` enum per concern, gathered in [`CoreError`].
//!
//! The Python binding maps [`CoreError`] onto its exception tree in one place, so every error
//! that can reach a user is listed here.

use thiserror::Error;

/// A scenario that cannot be run: names the field (a dotted path such as `payload.mass_kg`) and
/// the reason. Raised before anything is built.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{field}: {reason}")]
pub struct ScenarioError {
    pub field: String,
    pub reason: String,
}

impl ScenarioError {
    #[must_use]
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// Problems with a communication graph.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum GraphError {
    #[error("a graph needs at least one robot")]
    Empty,
    #[error("edge ({a}, {b}) names robot {bad}, but robots are 0..{n}")]
    UnknownRobot { a: u32, b: u32, bad: u32, n: u32 },
    #[error("edge ({a}, {a}) is a self-loop")]
    SelfLoop { a: u32 },
    #[error("edge ({a}, {b}) is listed twice")]
    DuplicateEdge { a: u32, b: u32 },
    #[error("{reason}")]
    Invalid { reason: String },
}

/// A message that the router refused to carry.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum RouteError {
    #[error("robot {from} tried to send to robot {to}, which is not one of its neighbours")]
    NotANeighbour { from: u32, to: u32 },
    #[error("invalid channel model: {0}")]
    InvalidChannel(String),
    #[error("round {now} played after round {last}: rounds must increase")]
    RoundOrder { now: u64, last: u64 },
    /// The router's per-team storage could not be allocated (see [`AllocError`]).
    #[error(transparent)]
    OutOfMemory(AllocError),
}

/// Bytes that are not a valid wire envelope. Decoding never panics and never allocates from an
/// unchecked length: every failure is one of these.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum WireError {
    #[error("empty input")]
    Empty,
    #[error("unsupported wire version {found} (this build speaks {expected})")]
    Version { found: u8, expected: u8 },
    #[error("payload of {len} bytes exceeds the limit of {max} bytes")]
    PayloadTooLarge { len: usize, max: usize },
    #[error("{trailing} trailing bytes after the envelope")]
    Trailing { trailing: usize },
    #[error("malformed envelope: {0}")]
    Malformed(String),
    #[error("malformed payload: {0}")]
    Payload(String),
}

/// A per-team allocation made while a run is set up that the allocator refused.
///
/// Validation estimates a run's memory and refuses one that will not fit (naming `robots`), but
/// the estimate is an estimate: the few big allocations of a session (agents, message arenas,
/// counters) are reserved fallibly, so a shortfall becomes this error — a Python
/// `MemoryError` — instead of an abort that takes the interpreter with it.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("out of memory: cannot allocate {bytes} bytes for {what} (run fewer robots)")]
pub struct AllocError {
    pub what: &'static str,
    pub bytes: u64,
}

/// A vector of `len` items made by `item`, its storage reserved fallibly (one exact
/// reservation: no doubling, no second copy).
pub(crate) fn try_vec<T>(
    what: &'static str,
    len: usize,
    item: impl FnMut(usize) -> T,
) -> Result<Vec<T>, AllocError> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| AllocError {
        what,
        bytes: (len as u64).saturating_mul(std::mem::size_of::<T>() as u64),
    })?;
    v.extend((0..len).map(item));
    Ok(v)
}

/// Everything the core can fail with.
#[derive(Debug, Error)]
pub enum CoreError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Graph(#[from] GraphError),
    #[error(transparent)]
    Route(RouteError),
    #[error(transparent)]
    Wire(#[from] WireError),
    #[error("{0}")]
    Io(String),
    /// A step API was asked for something it cannot do (Python: `ValueError`), e.g. an action
    /// that is not finite; `field` names the argument.
    #[error("{field}: {reason}")]
    Env { field: String, reason: String },
    /// An allocation of the run's set-up failed (Python: `MemoryError`).
    #[error(transparent)]
    OutOfMemory(#[from] AllocError),
}

impl From<RouteError> for CoreError {
    /// A router that could not allocate is out of memory, not a routing fault.
    fn from(e: RouteError) -> Self {
        match e {
            RouteError::OutOfMemory(a) => CoreError::OutOfMemory(a),
            other => CoreError::Route(other),
        }
    }
}

impl From<std::io::Error> for CoreError {
    fn from(e: std::io::Error) -> Self {
        CoreError::Io(e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_impossible_reservation_is_an_error_not_an_abort() {
        let e = try_vec::<u64>("agents", usize::MAX / 4, |_| 0).expect_err("cannot fit");
        assert_eq!(e.what, "agents");
        assert!(e.bytes > 1 << 60, "{e}");
        assert_eq!(try_vec("agents", 3, |i| i * 2), Ok(vec![0, 2, 4]));
    }

    #[test]
    fn a_router_out_of_memory_is_the_core_out_of_memory() {
        let a = AllocError {
            what: "message arenas",
            bytes: 1,
        };
        let e: CoreError = RouteError::OutOfMemory(a.clone()).into();
        assert!(matches!(e, CoreError::OutOfMemory(b) if b == a));
        let e: CoreError = RouteError::RoundOrder { now: 1, last: 2 }.into();
        assert!(matches!(e, CoreError::Route(_)));
    }
}
