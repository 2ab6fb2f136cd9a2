"""Environments over :class:`coop.Env` for the learning ecosystems (extra ``coop[rl]``):
:func:`parallel_env` (PettingZoo ``ParallelEnv``: one agent per live robot) and
:func:`vector_env` (Gymnasium vector env: one centralized action for the team), with the
named rewards of :mod:`coop.envs.rewards` and headless rendering (:mod:`coop.envs.render`)."""

from . import rewards

__all__ = ["rewards"]
