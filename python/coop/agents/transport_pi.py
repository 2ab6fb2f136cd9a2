"""``transport_pi`` in Python: Farivarnejad & Berman's eq. (39), u_i = k (v_des − v_i) +
k_I ∫ (v_des − v_i) dt, the integral by the rectangle rule including the current sample — the
same operations in the same order as ``crates/coop_core/src/algorithms/transport_pi/agent.rs``,
so a run with these agents is bit-identical to the built-in one (tests/test_agents.py)."""

from __future__ import annotations

import numpy as np

from . import Agent, Context, Local


class TransportPI(Agent):
    """No messages: each robot uses only its own measured contact velocity."""

    message_width = 0
    probes = {"v_meas": 2, "integral": 2}

    def __init__(self, context: Context, k: float, k_i: float = 0.0, v_des_m_s=(0.1, 0.0)) -> None:
        super().__init__(context)
        self.k, self.k_i = float(k), float(k_i)
        self.v_des = np.asarray(v_des_m_s, dtype=np.float64).reshape(2)
        self.dt_s = context.dt_s
        self.v_meas = np.zeros(2)
        self.integral = np.zeros(2)

    def sense(self, local: Local) -> None:
        self.v_meas = local.v_contact_in_world

    def act(self) -> np.ndarray:
        e = self.v_des - self.v_meas
        self.integral = self.integral + e * self.dt_s
        return self.k * e + self.k_i * self.integral

    def probe(self) -> np.ndarray:
        return np.concatenate([self.v_meas, self.integral])
