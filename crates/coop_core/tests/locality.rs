//! One-hop communication is enforced: an agent cannot address a non-neighbour, and what
//! arrives in an inbox comes from a neighbour.

use coop_core::error::RouteError;
use coop_core::graph::CommGraph;
use coop_core::net::{ChannelModel, Router};

#[test]
fn sending_to_a_non_neighbour_is_an_error_that_stops_the_round() {
    let g = CommGraph::line(4).unwrap();
    let mut router: Router<u32> = Router::new(g, &ChannelModel::default(), 1).unwrap();
    let mut agents = vec![(); 4];
    let err = router
        .exchange(0, 0.0, &mut agents, |i, _, _, out| {
            out.broadcast(&1); // valid sends of a void round must not go out either
            if i == 0 {
                assert_eq!(out.neighbors(), &[1]);
                let r = out.send(3, 7);
                assert_eq!(r, Err(RouteError::NotANeighbour { from: 0, to: 3 }));
            }
        })
        .unwrap_err();
    assert_eq!(err, RouteError::NotANeighbour { from: 0, to: 3 });
    router.deliver_and_send(0, 0.0).unwrap();
    assert_eq!(
        router.in_flight(),
        0,
        "nothing of the void round entered the network"
    );
    // The error is reported once; the next round works again.
    router
        .exchange(1, 0.0, &mut agents, |_, _, _, out| out.broadcast(&1))
        .unwrap();
    router.deliver_and_send(1, 0.0).unwrap();
    assert_eq!(router.in_flight(), 6);
}

#[test]
fn invalid_channel_models_are_refused() {
    let g = CommGraph::ring(3).unwrap();
    for m in [
        ChannelModel {
            drop_prob: 1.5,
            ..Default::default()
        },
        ChannelModel {
            drop_prob: f64::NAN,
            ..Default::default()
        },
        ChannelModel {
            latency_rounds: 0,
            ..Default::default()
        },
    ] {
        assert!(matches!(
            Router::<u8>::new(g.clone(), &m, 0),
            Err(RouteError::InvalidChannel(_))
        ));
    }
}

/// What senders count as delivered is what receivers count as received, crashes included
/// (the fuzzer found a crashed robot counting receptions its senders counted as drops).
#[test]
fn delivered_equals_received_with_crashes_and_drops() {
    use coop_core::net::Crash;
    let g = CommGraph::complete(6).unwrap();
    let model = ChannelModel {
        latency_rounds: 2,
        drop_prob: 0.3,
        crashes: vec![
            Crash {
                robot: 0,
                t_s: 0.25,
            },
            Crash { robot: 3, t_s: 0.6 },
        ],
        ..Default::default()
    };
    let mut router: Router<u32> = Router::new(g, &model, 5).unwrap();
    let mut agents = vec![(); 6];
    for round in 0..20u64 {
        let t_s = round as f64 * 0.1;
        router
            .exchange(round, t_s, &mut agents, |_, _, _, out| out.broadcast(&7))
            .unwrap();
        router.deliver_and_send(round, t_s).unwrap();
        let c: Vec<_> = (0..6).map(|i| router.counters(i)).collect();
        let delivered: u64 = c.iter().map(|c| c.msgs_delivered).sum();
        let received: u64 = c.iter().map(|c| c.msgs_received).sum();
        assert_eq!(delivered, received, "round {round}");
        for (i, c) in c.iter().enumerate() {
            let in_flight = router.in_flight_from(i as u32) as u64;
            assert_eq!(
                c.msgs_sent,
                c.msgs_delivered + c.msgs_dropped + in_flight,
                "robot {i}, round {round}"
            );
        }
    }
}

#[test]
fn inbox_holds_only_neighbours_in_fifo_order_after_the_latency() {
    let g = CommGraph::line(4).unwrap();
    let model = ChannelModel {
        latency_rounds: 2,
        ..Default::default()
    };
    let mut router: Router<u64> = Router::new(g.clone(), &model, 1)
        .unwrap()
        .wire_roundtrip(true);
    let mut agents = vec![Vec::<(u32, u64)>::new(); 4];
    for round in 0..6u64 {
        router
            .exchange(round, 0.0, &mut agents, |i, seen, inbox, out| {
                seen.extend(inbox.iter().map(|(from, m)| (from, *m)));
                out.broadcast(&(round * 100 + u64::from(i)));
            })
            .unwrap();
        router.deliver_and_send(round, 0.0).unwrap();
    }
    for (i, seen) in agents.iter().enumerate() {
        for (from, m) in seen {
            assert!(g.neighbors(i as u32).contains(from));
            assert_eq!(m % 100, u64::from(*from));
        }
        // Sent in rounds 0..6, readable two rounds later: rounds 0..=3 arrive by round 5.
        for &j in g.neighbors(i as u32) {
            let from_j: Vec<u64> = seen
                .iter()
                .filter(|(f, _)| *f == j)
                .map(|(_, m)| m / 100)
                .collect();
            assert_eq!(from_j, vec![0, 1, 2, 3]);
        }
    }
}

/// A message that refuses to serialize, to exercise wire round-trip failures.
#[derive(Debug, Clone, serde::Deserialize)]
struct Unsendable;

impl serde::Serialize for Unsendable {
    fn serialize<S: serde::Serializer>(&self, _: S) -> Result<S::Ok, S::Error> {
        Err(serde::ser::Error::custom("refuses to serialize"))
    }
}

/// Found by the router fuzzer: when several senders fail in one round, every failure is
/// reported with that round and none comes back in a later, clean round; each failed message
/// is counted as sent and dropped.
#[test]
fn wire_failures_are_reported_once_and_accounted() {
    let g = CommGraph::ring(4).unwrap();
    let mut router: Router<Unsendable> = Router::new(g, &ChannelModel::default(), 1)
        .unwrap()
        .wire_roundtrip(true);
    let mut agents = vec![(); 4];
    router
        .exchange(0, 0.0, &mut agents, |i, _, _, out| {
            if i == 0 || i == 2 {
                out.broadcast(&Unsendable);
            }
        })
        .unwrap();
    assert!(router.deliver_and_send(0, 0.0).is_err());
    router
        .exchange(1, 0.0, &mut agents, |_, _, _, _| {})
        .unwrap();
    assert!(
        router.deliver_and_send(1, 0.0).is_ok(),
        "no stale error in a clean round"
    );
    for i in [0, 2] {
        let c = router.counters(i);
        assert_eq!((c.msgs_sent, c.msgs_dropped), (2, 2));
    }
}

/// The byte budget caps what one directed edge carries per round; a scheduled link failure
/// drops everything on that edge, both ways, for exactly its window.
#[test]
fn byte_budget_and_link_failure() {
    use coop_core::net::wire::envelope_len;
    use coop_core::net::{LinkDirection, LinkFailure};
    let per_msg = envelope_len(10) as u64; // u64::MAX is a 10-byte varint
    let model = ChannelModel {
        byte_budget_per_round: Some(2 * per_msg),
        link_failures: vec![LinkFailure {
            a: 0,
            b: 1,
            t0_s: 1.0,
            t1_s: 1.95,
            direction: LinkDirection::Both,
        }],
        ..Default::default()
    };
    let mut router: Router<u64> = Router::new(CommGraph::line(3).unwrap(), &model, 1).unwrap();
    let mut agents = vec![(); 3];
    for round in 0..30u64 {
        let t_s = round as f64 * 0.1;
        router
            .exchange(round, t_s, &mut agents, |i, _, _, out| {
                if i == 1 {
                    for _ in 0..3 {
                        out.send(2, u64::MAX).unwrap(); // three 10-byte payloads: over budget
                    }
                    out.send(0, 1).unwrap();
                }
            })
            .unwrap();
        router.deliver_and_send(round, t_s).unwrap();
    }
    let c = router.counters(1);
    // To robot 2: 3 per round, the third over budget → 30 dropped of 90. To robot 0: rounds
    // with t in [1.0, 1.95] (10 of them) are lost to the failed link.
    assert_eq!(c.msgs_sent, 120);
    assert_eq!(c.msgs_dropped, 30 + 10);
}
