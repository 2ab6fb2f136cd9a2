"""Algorithm selectors: each returns the scenario's ``algorithm`` dict."""

from __future__ import annotations

import math
from collections.abc import Sequence


def TransportPI(k: float, v_des_m_s: float | Sequence[float] = 0.1, k_i: float = 0.0, direction_rad: float = 0.0) -> dict:
    """Farivarnejad & Berman, eqs. (3) and (39): u_i = k (v_des − v_i) + k_I ∫ (v_des − v_i) dt.

    ``v_des_m_s`` is the desired speed (along ``direction_rad``) or a velocity vector. Robots
    use only their own measured velocity and this vector; ``k_i = 0`` is P control."""
    if isinstance(v_des_m_s, (int, float)):
        v = [float(v_des_m_s) * math.cos(direction_rad), float(v_des_m_s) * math.sin(direction_rad)]
    else:
        v = [float(x) for x in v_des_m_s]
    return {"kind": "transport_pi", "k": float(k), "k_i": float(k_i), "v_des_m_s": v}


def Consensus(values: Sequence[float] | None = None) -> dict:
    """Metropolis average consensus of one number per robot (no force). Without ``values``
    each robot draws its own initial value uniformly in [0, 1) from the scenario seed."""
    return {"kind": "consensus", "values": None if values is None else [float(v) for v in values]}
