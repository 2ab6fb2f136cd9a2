//! One-hop communication is enforced: an agent cannot address a non-neighbour, and what
//! arrives in an inbox comes from a neighbour.

use coop_core::error::RouteError;
use coop_core::graph::CommGraph;
use coop_core::net::{ChannelModel, Router};

#[test]
fn sending_to_a_non_neighbour_is_an_error_that_stops_the_round() {
    let g = CommGraph::line(4).unwrap();
    let mut router: Router<u32> = Router::new(g, &ChannelModel::default(), 1);
    let mut agents = vec![(); 4];
    let err = router
        .exchange(0, &mut agents, |i, _, _, out| {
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
        "the refused message never entered the network"
    );
}

#[test]
fn inbox_holds_only_neighbours_in_fifo_order_after_the_latency() {
    let g = CommGraph::line(4).unwrap();
    let model = ChannelModel {
        latency_rounds: 2,
        ..Default::default()
    };
    let mut router: Router<u64> = Router::new(g.clone(), &model, 1).wire_roundtrip(true);
    let mut agents = vec![Vec::<(u32, u64)>::new(); 4];
    for round in 0..6u64 {
        router
            .exchange(round, &mut agents, |i, seen, inbox, out| {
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
