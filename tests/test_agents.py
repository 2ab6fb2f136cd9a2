"""Python agents (coop.Agent) run by the same loop as the Rust ones: the ports of transport_pi
and consensus reproduce the built-in agents bit for bit — through noise, and through a lossy,
delayed channel with a crash — which is what shows the seam is honest: the runtime hands a
Python agent what it hands a Rust agent (its context, its readings, its inbox, an outbox of its
own), and their messages meet the same channel."""

import numpy as np
import pytest

import coop
from coop.agents.consensus import Consensus
from coop.agents.transport_pi import TransportPI


def transport(seed=3, **kw):
    return coop.Scenario(
        payload=coop.Payload.ring(mass_kg=1.0, inertia_kg_m2=0.33),
        robots=coop.robots.on_circle(n=5, radius_m=0.574, mass_kg=0.05),
        algorithm=coop.algorithms.TransportPI(k=1.5, k_i=0.4, v_des_m_s=0.1),
        noise=coop.Noise(velocity_std_m_s=0.003, force_std_n=0.01),
        duration_s=3.0, dt_s=0.01, seed=seed, rounds_per_step=0, **kw)


def consensus(n=8, **kw):
    return coop.Scenario(
        payload=coop.Payload.disc(radius_m=1.0, mass_kg=1.0),
        robots=coop.robots.on_circle(n=n, radius_m=1.0),
        graph=coop.graph.k_nearest(3),
        algorithm=coop.algorithms.Consensus(values=[float((i * 5) % n) * 0.3 for i in range(n)]),
        channel=coop.Channel(latency_rounds=2, drop_prob=0.2, crashes=[coop.Crash(robot=3, t_s=0.3)]),
        duration_s=1.5, dt_s=0.01, seed=9, **kw)


def same(a, b):
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)


def test_the_transport_pi_port_is_bit_identical_to_the_rust_agent():
    sc = transport()
    rust = coop.run(sc)
    py = coop.run(sc, agents=lambda c: TransportPI(c, k=1.5, k_i=0.4, v_des_m_s=(0.1, 0.0)))
    for a, b in [(rust.payload.pose, py.payload.pose), (rust.payload.twist, py.payload.twist),
                 (rust.robots.force, py.robots.force), (rust.robots.vel, py.robots.vel)]:
        assert same(a, b)
    for name in ("v_meas", "integral"):
        assert same(rust.estimates[name], py.estimates[name])
    assert rust.payload.pose[-1, 0] > 0.1  # it moved
    assert py.scenario["algorithm"]["kind"] == "python"


def test_the_consensus_port_is_bit_identical_through_drops_latency_and_a_crash():
    sc = consensus()
    rust = coop.run(sc)
    values = sc.to_dict()["algorithm"]["values"]
    py = coop.run(sc, agents=lambda c: Consensus(c, value=values[c.id]))
    assert same(rust.estimates["x"], py.estimates["x"])
    for f in ("msgs_sent", "msgs_dropped", "msgs_received"):
        assert np.array_equal(getattr(rust.network, f), getattr(py.network, f)), f
    assert rust.network.msgs_dropped.sum() > 0
    assert not py.robots.alive[-1, 3] and py.robots.alive[-1, 2]
    # Two f64 against an f64 and a varint: 8 more payload bytes per message.
    assert np.all(py.network.bytes_sent >= rust.network.bytes_sent)


def test_a_scenario_names_its_agent_class():
    sc = consensus()
    d = sc.to_dict()
    values = d["algorithm"]["values"]
    d["algorithm"] = coop.algorithms.Python(message_width=2, agent="coop.agents.consensus:Consensus",
                                            params={"per_robot": {"value": values}})
    py = coop.run(d)
    assert same(coop.run(sc).estimates["x"], py.estimates["x"])
    swept = coop.sweep([d, sc])  # a sweep runs Python agents too, in order
    assert same(swept[0].estimates["x"], py.estimates["x"]) and same(swept[1].estimates["x"], py.estimates["x"])
    d["algorithm"] = coop.algorithms.Python(message_width=2)
    with pytest.raises(coop.ScenarioError, match="algorithm.agent"):
        coop.run(d)
    d["algorithm"] = coop.algorithms.Python(message_width=2, agent="no_such_module:X")
    with pytest.raises(coop.ScenarioError, match="cannot import"):
        coop.run(d)


class _Rogue(coop.Agent):
    message_width = 1

    def exchange(self, inbox, outbox):
        outbox.send((self.context.id + 4) % 8, [1.0])

    def act(self):
        return (0.0, 0.0)


class _Wide(_Rogue):
    def exchange(self, inbox, outbox):
        outbox.broadcast([1.0, 2.0])


class _Nan(coop.Agent):
    def act(self):
        return (float("nan"), 0.0)


def test_rules_are_the_rust_agents_rules():
    sc = coop.Scenario(payload=coop.Payload.disc(radius_m=1.0, mass_kg=1.0), robots=coop.robots.on_circle(n=8, radius_m=1.0),
                       graph=coop.graph.ring(), algorithm=coop.algorithms.Python(message_width=1), duration_s=0.05,
                       dt_s=0.01)
    with pytest.raises(coop.RouteError, match="not its neighbour"):
        coop.run(sc, agents=_Rogue)
    with pytest.raises(ValueError, match="message_width = 1 numbers, got 2"):
        coop.run(sc, agents=_Wide)
    with pytest.raises(ValueError, match="actions.command: not finite"):
        coop.run(sc, agents=_Nan)
    with pytest.raises(ValueError, match="one agent per robot"):
        coop.run(sc, agents=[_Nan(coop.Context(0, (), 0.01))])


def test_an_agent_cannot_see_what_other_robots_send():
    class Peek(coop.Agent):
        message_width = 1
        seen = []

        def exchange(self, inbox, outbox):
            outbox.broadcast([float(self.context.id)])
            buf = outbox._values
            Peek.seen.append(buf.base is None or buf.base.size == buf.size)

        def act(self):
            return (0.0, 0.0)

    sc = coop.Scenario(payload=coop.Payload.disc(radius_m=1.0, mass_kg=1.0), robots=coop.robots.on_circle(n=6, radius_m=1.0),
                       graph=coop.graph.ring(), algorithm=coop.algorithms.Python(message_width=1), duration_s=0.03,
                       dt_s=0.01)
    coop.run(sc, agents=Peek)
    assert Peek.seen and all(Peek.seen)  # its outbox is its own buffer, not a view of the team's


def test_an_agent_sees_only_its_own_context():
    seen = []

    class Spy(coop.Agent):
        def __init__(self, context):
            super().__init__(context)
            seen.append(context)

        def act(self):
            return (0.0, 0.0)

    coop.run(consensus(n=6), agents=Spy)
    assert [c.id for c in seen] == list(range(6))
    assert all(isinstance(c.neighbors, tuple) and c.id not in c.neighbors for c in seen)
    assert {f for f in vars(seen[0])} == {"id", "neighbors", "dt_s"}
