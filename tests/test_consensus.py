"""The consensus block from Python, across graph builders (incl. networkx)."""

import numpy as np
import pytest

import coop


def consensus(n, graph, steps=2000, **kw):
    return coop.Scenario(
        payload=coop.Payload.disc(radius_m=1.0, mass_kg=1.0),
        robots=coop.robots.on_circle(n=n, radius_m=1.0),
        graph=graph,
        algorithm=coop.algorithms.Consensus(values=list(np.linspace(0.0, 1.0, n))),
        duration_s=steps * 0.01, dt_s=0.01, record=coop.Record(every=steps, channels=["estimates", "network"]), **kw)


@pytest.mark.parametrize("graph", [coop.graph.complete(), coop.graph.k_nearest(4), coop.graph.disk(0.9),
                                   coop.graph.star(3), coop.graph.line()])
def test_agrees_on_the_average(graph):
    r = coop.run(consensus(12, graph, steps=3000))
    x = r.estimates["x"][-1, :, 0]
    assert np.allclose(x, 0.5, atol=1e-9)


def test_networkx_graph():
    nx = pytest.importorskip("networkx")
    g = nx.cycle_graph(10)
    g.add_edge(0, 5)
    sc = consensus(10, coop.graph.from_networkx(g))
    n, edges, connected = sc.graph_edges()
    assert n == 10 and (0, 5) in edges and connected and len(edges) == 11
    x = coop.run(sc).estimates["x"][-1, :, 0]
    assert np.allclose(x, 0.5, atol=1e-9)


def test_bytes_and_state_per_robot_do_not_grow_with_n_on_a_ring():
    """Decentralization, measured: same degree ⇒ the same wire bytes per robot per step and the
    same agent state, whatever n. The envelope header is fixed-width (25 bytes), the payload is
    one f64 and one varint degree (9 bytes), plus a 1-byte length: 35 bytes to each of 2
    neighbours."""
    for n in (10, 100, 1000, 10000):
        r = coop.run(consensus(n, coop.graph.ring(), steps=20))
        per = r.network.bytes_per_robot_step()
        assert np.all(per == 70.0), (n, np.unique(per))
        assert np.all(r.state_bytes == r.state_bytes[0])
