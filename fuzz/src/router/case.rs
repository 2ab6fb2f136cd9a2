//! The input of the `router` target, as `arbitrary` derives it, and the team, graph and channel
//! model it maps to (checking `CommGraph::from_edges` on the way).

use arbitrary::Arbitrary;
use coop_core::error::GraphError;
use coop_core::graph::CommGraph;
use coop_core::ids::RobotId;
use coop_core::net::{ChannelModel, Crash, LinkDirection, LinkFailure};
use std::collections::BTreeSet;

/// Robot ids in edge lists and send targets are drawn from `0..ID_SPACE`, so some are unknown.
pub(super) const ID_SPACE: u8 = 40;
pub(super) const MAX_ROUNDS: usize = 40;
pub(super) const MAX_SENDS_PER_ROUND: usize = 64;
/// Seconds per unit of `now`, and per unit of a fault's time fields / 2.
pub(super) const ROUND_S: f64 = 0.5;
const FAULT_TICK_S: f64 = 0.25;

#[derive(Debug, Clone, Arbitrary)]
pub struct Case {
    /// Team size, mapped to 2..=32.
    pub n: u8,
    /// Raw undirected edges; invalid ones are filtered out before building the graph.
    pub edges: Vec<(u8, u8)>,
    /// 255: latency 0 (refused); otherwise mapped to 1..=4.
    pub latency: u8,
    /// See [`map_drop`]: 0, (0, 1), 1, −0.0, and invalid values (NaN, ±out of range).
    pub drop: u8,
    pub byte_budget: Option<u8>,
    /// (a, b, t0, duration) in fault ticks.
    pub link_failures: Vec<(u8, u8, u8, u8)>,
    /// (robot, t) in fault ticks; robot may be unknown.
    pub crashes: Vec<(u8, u8)>,
    pub seed: u64,
    /// Also run with a parallel router and compare traces.
    pub parallel: bool,
    /// Route through real wire bytes (`Router::wire_roundtrip`).
    pub wire_roundtrip: bool,
    pub rounds: Vec<RoundIn>,
}

#[derive(Debug, Clone, Arbitrary)]
pub struct RoundIn {
    /// `now` advances by 1, or by 2..=3 when `gap` ≥ 224.
    pub gap: u8,
    pub sends: Vec<SendIn>,
}

#[derive(Debug, Clone, Arbitrary)]
pub struct SendIn {
    pub from: u8,
    /// < 248: the (to % degree)-th neighbour of `from` (no send if it has none); otherwise
    /// robot `to % ID_SPACE`, which may or may not be a neighbour.
    pub to: u8,
    /// High bits of the payload (they change its varint size, hence its wire bytes).
    pub extra: u64,
    /// 255: the payload fails to serialize (see [`Payload`](super::Payload)).
    pub poison: u8,
}

/// The channel and graph a case describes, after mapping its raw fields.
pub(super) struct Setup {
    pub(super) n: u32,
    pub(super) graph: CommGraph,
    pub(super) model: ChannelModel,
    pub(super) latency: u64,
    pub(super) crash_s: Vec<f64>,
}

/// < 128: no loss; 128..=250: (raw − 128) / 122, so both 0 and 1 are reachable; then −0.0
/// (valid) and four invalid values.
fn map_drop(raw: u8) -> f64 {
    match raw {
        0..=127 => 0.0,
        128..=250 => f64::from(raw - 128) / 122.0,
        251 => -0.0,
        252 => f64::NAN,
        253 => 1.0 + f64::EPSILON,
        254 => -f64::from_bits(1),
        255 => f64::INFINITY,
    }
}

/// Why `Router::new` must refuse `model`, if it must.
pub(super) fn invalid_channel(model: &ChannelModel) -> Option<&'static str> {
    let p = model.drop_prob;
    if model.latency_rounds == 0 {
        Some("latency_rounds = 0")
    } else if p.is_nan() {
        Some("drop_prob is NaN")
    } else if !(0.0..=1.0).contains(&p) {
        Some("drop_prob outside [0, 1]")
    } else {
        None
    }
}

pub(super) fn build_setup(case: &Case) -> Setup {
    let n = 2 + u32::from(case.n) % 31;
    let raw: Vec<(RobotId, RobotId)> = case
        .edges
        .iter()
        .take(256)
        .map(|&(a, b)| (u32::from(a % ID_SPACE), u32::from(b % ID_SPACE)))
        .collect();
    // Predict what from_edges says about the raw list: the first bad edge decides.
    let mut seen = BTreeSet::new();
    let mut valid = Vec::new();
    let mut expected_err = None;
    for &(a, b) in &raw {
        let err = if a >= n || b >= n {
            Some(GraphError::UnknownRobot {
                a,
                b,
                bad: if a >= n { a } else { b },
                n,
            })
        } else if a == b {
            Some(GraphError::SelfLoop { a })
        } else if !seen.insert((a.min(b), a.max(b))) {
            Some(GraphError::DuplicateEdge { a, b })
        } else {
            valid.push((a, b));
            None
        };
        if expected_err.is_none() {
            expected_err = err;
        }
    }
    match (CommGraph::from_edges(n, &raw), expected_err) {
        (Ok(_), None) => {}
        (Err(got), Some(want)) => assert_eq!(got, want, "from_edges rejected {raw:?}"),
        (got, want) => panic!("from_edges({n}, {raw:?}) = {got:?}, expected error {want:?}"),
    }
    let graph = CommGraph::from_edges(n, &valid).expect("filtered edges are valid");
    assert_eq!(graph.n(), n);
    assert_eq!(graph.edge_count(), valid.len());
    let want: Vec<_> = seen.iter().copied().collect();
    assert_eq!(graph.edges(), want);
    for i in 0..n {
        let nb = graph.neighbors(i);
        assert!(nb.windows(2).all(|w| w[0] < w[1]), "unsorted neighbours");
        for (slot, &j) in nb.iter().enumerate() {
            assert_eq!(graph.slot_of(i, j), Some(slot));
            assert!(graph.neighbors(j).contains(&i), "asymmetric adjacency");
        }
    }

    let model = ChannelModel {
        latency_rounds: if case.latency == u8::MAX {
            0
        } else {
            1 + u32::from(case.latency % 4)
        },
        drop_prob: map_drop(case.drop),
        byte_budget_per_round: case.byte_budget.map(u64::from),
        link_failures: case
            .link_failures
            .iter()
            .take(16)
            .map(|&(a, b, t0, d)| {
                let t0_s = f64::from(t0 % 64) * FAULT_TICK_S;
                LinkFailure {
                    a: u32::from(a % ID_SPACE),
                    b: u32::from(b % ID_SPACE),
                    t0_s,
                    t1_s: t0_s + f64::from(d % 16) * FAULT_TICK_S,
                    direction: LinkDirection::Both,
                }
            })
            .collect(),
        crashes: case
            .crashes
            .iter()
            .take(16)
            .map(|&(r, t)| Crash {
                robot: u32::from(r % ID_SPACE),
                t_s: f64::from(t % 64) * FAULT_TICK_S,
            })
            .collect(),
    };
    let crash_s = (0..n)
        .map(|i| model.crash_time(i).unwrap_or(f64::INFINITY))
        .collect();
    Setup {
        n,
        graph,
        latency: u64::from(model.latency_rounds),
        model,
        crash_s,
    }
}
