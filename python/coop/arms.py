"""Manipulator results: the truths the analysis compares estimates with (the load point, the
internal wrenches, each arm's dynamic parameters) and the reference time law.

Conventions (``docs/scenario.md``): the load point p_o is the load's centre of mass; a robot's
internal wrench is its wrench on the load, moved to p_o, minus the team's mean (what squeezes
the load without moving it); π follows ``coop_core::model::ArmModel::params``.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def true_params(arm: dict) -> np.ndarray:
    """π of an arm as the scenario describes it: per link (m, m c, I + m c²), the base mass if
    the base is free, then one viscous friction per coordinate (base x, y, then joints)."""
    pi: list[float] = []
    for l in arm["links"]:
        m, c, i = l["mass_kg"], l["com_m"], l["inertia_kg_m2"]
        pi += [m, m * c, i + m * c * c]
    if arm["base"] == "free":
        b = arm.get("base_friction_n_s_m", 0.0)
        pi += [arm.get("base_mass_kg", 0.0), b, b]
    pi += [l.get("friction_n_m_s", 0.0) for l in arm["links"]]
    return np.asarray(pi)


def move_at(ref: dict, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """σ₁,d, σ̇₁,d, σ̈₁,d of a ``Move`` at times t, each (T, 3): the septic rest-to-rest law."""
    t = np.asarray(t, dtype=float)
    T = float(ref["duration_s"])
    tau = np.clip((t - float(ref["t0_s"])) / T, 0.0, 1.0)
    inside = (t > ref["t0_s"]) & (t < ref["t0_s"] + T)
    s = tau ** 4 * (35 - 84 * tau + 70 * tau ** 2 - 20 * tau ** 3)
    ds = np.where(inside, (140 * tau ** 3 - 420 * tau ** 4 + 420 * tau ** 5 - 140 * tau ** 6) / T, 0.0)
    dds = np.where(inside, (420 * tau ** 2 - 1680 * tau ** 3 + 2100 * tau ** 4 - 840 * tau ** 5) / T ** 2, 0.0)
    a, b = np.asarray(ref["from"], float), np.asarray(ref["to"], float)
    d = b - a
    return a + s[:, None] * d, ds[:, None] * d, dds[:, None] * d


def load_point(res: Any) -> np.ndarray:
    """(T, 3): the load's centre of mass and angle."""
    return np.concatenate([res.payload.com, res.payload.pose[:, 2:3]], axis=1)


def internal_wrench(res: Any, about: str = "com") -> np.ndarray:
    """(T, n, 3): each robot's true internal wrench, world frame, moments about the load's
    centre of mass (``about="com"``, el_observer's load point) or its body-frame origin
    (``"origin"``, predictive_adaptive's reference point O). Forces do not depend on the point;
    the team-mean split is the same about either point only when the mean force is zero."""
    w = res.arms.wrench
    point = res.payload.com if about == "com" else res.payload.pose[:, :2]
    r = res.robots.pos - point[:, None, :]
    h = w.copy()
    h[..., 2] = w[..., 2] + r[..., 0] * w[..., 1] - r[..., 1] * w[..., 0]
    return h - h.mean(axis=1, keepdims=True)


def last_second(res: Any) -> np.ndarray:
    """Indices of the samples in the run's last second."""
    return np.nonzero(res.t >= res.t[-1] - 1.0)[0]


def bytes_per_step(res: Any) -> list[float]:
    """Wire bytes each robot sent per control step."""
    return [float(b) for b in res.network.bytes_per_robot_step()]


def param_rel_err(res: Any, probe: str = "pi_hat") -> list[float]:
    """‖π̂_i − π_i‖ / ‖π_i‖ at the end, per robot (π̂ as the agent reports it)."""
    est = res.estimates[probe][-1]
    out = []
    for i, r in enumerate(res.scenario["robots"]):
        pi = true_params(r["arm"])
        out.append(float(np.linalg.norm(est[i, : len(pi)] - pi) / np.linalg.norm(pi)))
    return out
