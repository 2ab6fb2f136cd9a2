"""Manipulator results: the truths the analysis compares estimates with (the load point, the
internal wrenches, each arm's dynamic parameters and the reference move, the last two as the
core recorded them in ``res.truth``).

Conventions (``docs/scenario.md``): the load point p_o is the load's centre of mass; a robot's
internal wrench is its wrench on the load, moved to p_o, minus the team's mean (what squeezes
the load without moving it); π follows ``coop_core::model::ArmModel::params``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .errors import NotRecorded


def _truth(res: Any, name: str) -> np.ndarray:
    tr = getattr(res, "truth", {})
    if name not in tr:
        raise NotRecorded(f"the truth '{name}' was not recorded: add 'truth' to the scenario's record.channels")
    return tr[name]


def true_params(res: Any, robot: int) -> np.ndarray:
    """π of robot ``robot``'s arm, as the core lays it out (``ArmModel::params``: per link m,
    m c, I + m c²; the base mass and friction if the base is free; one viscous friction per
    coordinate), from the run's truth."""
    pi = _truth(res, "pi")[robot]
    return pi[~np.isnan(pi)]


def reference(res: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """σ_d, σ̇_d, σ̈_d of the run's reference move at every sample, each (T, 3), as the core
    gave them to the robots (the septic rest-to-rest law, ``MoveSpec::at``)."""
    return _truth(res, "ref_pos"), _truth(res, "ref_vel"), _truth(res, "ref_acc")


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
    for i in range(res.n):
        pi = true_params(res, i)
        out.append(float(np.linalg.norm(est[i, : len(pi)] - pi) / np.linalg.norm(pi)))
    return out
