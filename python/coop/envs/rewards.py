"""Named reward functions for :class:`coop.Env` and its wrappers, and the hook for your own.

A reward is any callable ``reward(env, state, command) -> (B,) or (B, n)`` where ``state`` is
:meth:`coop.Env.state` after the step (the global view: rewards may use it, observations never
do) and ``command`` the (B, n, C) commands just applied. A (B,) reward is the team's, given to
every robot. Names resolve through :func:`resolve`; parameters through the classes::

    coop.Env(sc, reward="velocity_tracking")          # the default goal, 0.1 m/s along +x
    coop.Env(sc, reward=coop.envs.rewards.VelocityTracking(v_goal_m_s=(0.2, 0.0)))
    coop.Env(sc, reward=lambda env, state, command: -abs(state["pose"][:, 2]))
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np


class Reward:
    """Base of the named rewards: subclasses implement ``__call__``; ``reset(env)`` is called
    at every :meth:`coop.Env.reset` (not when a copy autoresets: a reward that keeps state per
    copy should be stateless)."""

    name = "reward"

    def reset(self, env: Any) -> None:
        pass

    def __call__(self, env: Any, state: dict, command: np.ndarray) -> np.ndarray:
        raise NotImplementedError


class VelocityTracking(Reward):
    """``−‖v_C − v*‖² − w_ω (ω − ω*)²`` per copy (m²/s² and rad²/s²): the load's
    centre-of-mass velocity against a goal. Default goal: 0.1 m/s along +x, no spin."""

    name = "velocity_tracking"

    def __init__(self, v_goal_m_s=(0.1, 0.0), omega_goal_rad_s: float = 0.0, omega_weight: float = 0.0) -> None:
        self.v_goal = np.asarray(v_goal_m_s, dtype=np.float64).reshape(2)
        self.omega_goal = float(omega_goal_rad_s)
        self.omega_weight = float(omega_weight)

    def __call__(self, env, state, command):
        tw = state["twist"]
        e = tw[:, :2] - self.v_goal
        return -(e * e).sum(axis=1) - self.omega_weight * (tw[:, 2] - self.omega_goal) ** 2


class InternalForce(Reward):
    """``−(Σ‖f_i‖² − ‖Σ f_i‖²/n)`` per copy (N²): the part of the team's forces that squeezes or
    stretches the load instead of moving it (zero when every robot pushes the same force). Force
    robots only (manipulators: the same on the last generalized forces' first two entries)."""

    name = "internal_force"

    def __call__(self, env, state, command):
        f = np.asarray(command, dtype=np.float64)[..., :2]
        n = f.shape[1]
        return -((f * f).sum(axis=(1, 2)) - (f.sum(axis=1) ** 2).sum(axis=1) / n)


class Energy(Reward):
    """``−dt ‖u_i‖²`` per robot (N²·s): each robot's control effort this step."""

    name = "energy"

    def __call__(self, env, state, command):
        u = np.asarray(command, dtype=np.float64)
        return -env.dt_s * (u * u).sum(axis=2)


NAMED: dict[str, type[Reward]] = {c.name: c for c in (VelocityTracking, InternalForce, Energy)}


def resolve(reward: Reward | str | Callable | None) -> Callable | None:
    """A reward from a name in :data:`NAMED`, a :class:`Reward`, any callable, or ``None``."""
    if reward is None or callable(reward):
        return reward
    if isinstance(reward, str):
        try:
            return NAMED[reward]()
        except KeyError:
            raise ValueError(f"reward: unknown name {reward!r} (known: {', '.join(sorted(NAMED))}, or a callable)") from None
    raise ValueError(f"reward: must be a name, a coop.envs.rewards.Reward or a callable, got {type(reward).__name__}")
