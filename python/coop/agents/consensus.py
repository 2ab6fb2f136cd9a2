"""``consensus`` in Python: Metropolis average consensus (Xiao, Boyd & Lall 2005),
x_i ← x_i + Σ_j w_ij (x_j − x_i), w_ij = 1 / (1 + max(d_i, d_j)), with each robot's degree
travelling beside its value — the operations of ``crates/coop_core/src/blocks/consensus.rs`` in
the same order, so the values are bit-identical to the built-in agent's (tests/test_agents.py).
The bytes are not: a message here is two f64 (17 wire bytes), the Rust one an f64 and a varint
(9)."""

from __future__ import annotations

from . import Agent, Context, Inbox, Outbox


class Consensus(Agent):
    message_width = 2
    probes = {"x": 1}

    def __init__(self, context: Context, value: float | None = None, values=None) -> None:
        super().__init__(context)
        if value is None:
            if values is None:
                raise ValueError("Consensus: give value= (this robot's) or values= (one per robot)")
            value = values[context.id]
        self.value = float(value)
        self.degree = len(context.neighbors)

    def exchange(self, inbox: Inbox, outbox: Outbox) -> None:
        x = self.value
        # Rust's f64 sum starts from −0.0 (the additive identity); so does this one.
        delta = -0.0
        for _, m in inbox:
            delta += 1.0 / (1.0 + float(max(self.degree, int(m[1])))) * (float(m[0]) - x)
        self.value = x + delta
        outbox.broadcast((self.value, float(self.degree)))

    def act(self):
        return (0.0, 0.0)

    def probe(self):
        return (self.value,)
