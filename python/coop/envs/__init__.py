"""Environments over :class:`coop.Env` for the learning ecosystems (extra ``coop[rl]``):
:func:`parallel_env` (PettingZoo ``ParallelEnv``: one agent per live robot),
:func:`vector_env` (Gymnasium vector env: one centralized action for the team) and
:func:`single_env` (one copy as a plain ``gymnasium.Env``), with the named rewards of
:mod:`coop.envs.rewards` and headless rendering (:mod:`coop.envs.render`).

PettingZoo and Gymnasium are imported only when one of these functions is called
(``import coop`` needs neither); nothing is registered with ``gymnasium.register``."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from . import rewards

if TYPE_CHECKING:
    from ..runner import ScenarioLike
    from .gymnasium import CoopEnv, CoopVectorEnv
    from .pettingzoo import CoopParallelEnv

__all__ = ["parallel_env", "rewards", "single_env", "vector_env"]

_RL_PACKAGES = ("gymnasium", "pettingzoo")


def _missing(what: str, err: ModuleNotFoundError) -> ImportError:
    return ImportError(f"coop.envs.{what} needs {err.name}, which is not installed: pip install 'coop[rl]'")


def parallel_env(scenario: ScenarioLike, *, reward: Any = "velocity_tracking", message_width: int | None = None,
                 seed: int | None = None, render_mode: str | None = None, **options: Any) -> CoopParallelEnv:
    """A PettingZoo ``ParallelEnv`` over ``coop.Env(scenario, num_envs=1, autoreset=False)``:
    agents ``robot_0 … robot_{n-1}``, a crashed robot terminated and removed, everyone
    truncated at ``duration_s``. ``options``: ``max_command`` (10.0), ``max_message`` (1.0),
    ``per_neighbor_messages`` (False), ``record``, ``threads``. Spaces and their layouts:
    :mod:`coop.envs.pettingzoo`."""
    try:
        from .pettingzoo import CoopParallelEnv
    except ModuleNotFoundError as e:
        if e.name in _RL_PACKAGES:
            raise _missing("parallel_env", e) from e
        raise
    return CoopParallelEnv(scenario, reward=reward, message_width=message_width, seed=seed,
                           render_mode=render_mode, **options)


def vector_env(scenario: ScenarioLike, num_envs: int, *, reward: Any = "velocity_tracking", max_command: float = 10.0,
               **options: Any) -> CoopVectorEnv:
    """A ``gymnasium.vector.VectorEnv`` of ``num_envs`` copies stepped together in Rust, one
    centralized team action per copy, next-step autoreset. ``options``: ``message_width``,
    ``max_message`` (1.0), ``per_neighbor_messages`` (False), ``render_mode``, ``record``,
    ``threads``. Spaces and their layouts: :mod:`coop.envs.gymnasium`."""
    try:
        from .gymnasium import CoopVectorEnv
    except ModuleNotFoundError as e:
        if e.name in _RL_PACKAGES:
            raise _missing("vector_env", e) from e
        raise
    return CoopVectorEnv(scenario, num_envs, reward=reward, max_command=max_command, **options)


def single_env(scenario: ScenarioLike, **options: Any) -> CoopEnv:
    """One copy as a plain ``gymnasium.Env`` (:class:`coop.envs.gymnasium.CoopEnv`): the
    vector env's single spaces, ``terminated`` when every robot has crashed, ``truncated`` at
    ``duration_s``. ``options``: those of :func:`vector_env` and ``reward``."""
    try:
        from .gymnasium import CoopEnv
    except ModuleNotFoundError as e:
        if e.name in _RL_PACKAGES:
            raise _missing("single_env", e) from e
        raise
    return CoopEnv(scenario, **options)
