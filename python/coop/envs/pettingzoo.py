"""A PettingZoo ``ParallelEnv`` over :class:`coop.Env` (extra ``coop[rl]``): one agent per live
robot, each seeing only what its own controller would (decentralized execution), with the
global state for a centralized critic.

Agents are ``robot_0 … robot_{n-1}`` (robot ids, in order). ``agents`` holds the robots still
in the episode: a robot that crashes (the scenario's ``channel.crashes``) is reported
``terminations[a] = True`` in the step where it crashes and leaves ``agents``; at
t = ``duration_s`` every remaining agent gets ``truncations[a] = True`` and ``agents`` becomes
empty. Stepping with no agents left raises until :meth:`CoopParallelEnv.reset`.

Observation of robot i, a ``Box`` (float64) of shape ``(S + K·W + K,)``:
``[sensors (S) | inbox (K·W, slot-major) | inbox mask (K, 0/1)]``, i.e.
``sensors = o[:S]``, ``inbox = o[S:S + K*W].reshape(K, W)``, ``mask = o[S + K*W:]``:

* ``sensors``: force robots (S = 4): the measured velocity of the robot's contact point
  (v_x, v_y; m/s, world frame, with the scenario's noise) and the force it applied last step
  (f_x, f_y; N, world frame). Manipulators (S = 3·dof + 3): ``q`` (rad), ``qd`` (rad/s), the
  wrist wrench (f_x, f_y in N, moment in N·m) and the generalized forces applied last step.
  Unbounded (±inf) in the space.
* ``inbox``: slot j holds the W numbers that robot ``neighbors[i, j]`` (the env's
  ``neighbors`` array, (n, K), −1 padding a robot with fewer than K neighbours) sent it this
  round, through the scenario's channel (latency, drops, budgets, link failures, crashes);
  within ±``max_message``.
* ``inbox mask``: 1 where slot j holds a message this step. With ``message_width`` 0 nothing is
  sent: the inbox is empty (K·W = 0) and the mask stays 0.

Action of robot i, a ``Box`` (float64) of shape ``(C + M,)``: ``[command (C) | message (M)]``:

* ``command``: force robots (C = 2): the force it applies to the load (f_x, f_y; N, world
  frame); manipulators (C = dof): generalized forces (joint torques, N·m). Clipped to
  ±``max_command``.
* ``message``: M = W numbers broadcast to every neighbour; with ``per_neighbor_messages=True``
  M = K·W, slot j's W numbers going to neighbour ``neighbors[i, j]``. Clipped to
  ±``max_message``. Absent (M = 0) when ``message_width`` is 0.

A live agent left out of the actions dict (or given ``None``) applies no force and sends nothing;
actions of agents no longer in ``agents`` are ignored.

Rewards: each agent gets its robot's entry of :class:`coop.Env`'s rewards row (for the default
``"velocity_tracking"``, the team's reward, the same for all). Infos per agent: ``step``
(control steps since the episode began) and ``t_s`` (s).

State (:meth:`CoopParallelEnv.state`, ``state_space``), shape ``(6 + 2n,)``: the load's pose
(x, y in m, θ in rad; world frame), its centre of mass's twist (v_x, v_y in m/s, ω in rad/s)
and each robot's contact point (x, y in m, robot-major) — never part of an observation.

Seeds: ``reset(seed=s)`` is ``coop.Env.reset(seed=s)`` (the episode's noise and drops come from
s); ``reset()`` goes on to the next episode of the current seed; the first ``reset()`` without
a seed uses the constructor's ``seed``, or the scenario's own (then the run is
:func:`coop.run`'s).
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from pettingzoo import ParallelEnv

from ..runner import ScenarioLike
from .gymnasium import _can_render, _Wrapper

__all__ = ["CoopParallelEnv"]


class CoopParallelEnv(_Wrapper, ParallelEnv):
    """One copy of a scenario as a PettingZoo ``ParallelEnv`` (layouts, units, seeds: see
    :mod:`coop.envs.pettingzoo`).

    ``scenario``: a :class:`coop.Scenario`, dict or file whose algorithm is
    :func:`coop.algorithms.Python`; or any scenario with ``message_width`` given (its algorithm
    is then replaced by ``Python(message_width)``, ``rounds_per_step`` set to match).
    ``reward``: as :class:`coop.Env`'s. ``seed``: the base seed of the first :meth:`reset`
    called without one. ``max_command``: the bound of each command number (N, or N·m for
    manipulators); ``max_message``: of each message number. ``render_mode``: None or
    ``"rgb_array"``. ``record``/``threads``: passed to :class:`coop.Env`.

    Attributes besides PettingZoo's: ``coop_env`` (the :class:`coop.Env`, one copy, no
    autoreset), ``n``, ``neighbors`` ((n, K) robot ids, −1 padding), ``state_space``."""

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "name": "coop_v0", "is_parallelizable": True}

    def __init__(self, scenario: ScenarioLike, *, reward: Any = "velocity_tracking", message_width: int | None = None,
                 seed: int | None = None, render_mode: str | None = None, max_command: float = 10.0,
                 max_message: float = 1.0, per_neighbor_messages: bool = False, record: bool = False,
                 threads: int = 1) -> None:
        self._open(scenario, 1, False, reward=reward, message_width=message_width, max_command=max_command,
              max_message=max_message, per_neighbor_messages=per_neighbor_messages, render_mode=render_mode,
              record=record, threads=threads)
        self.possible_agents: list[str] = [f"robot_{i}" for i in range(self.n)]
        self.agents: list[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self.observation_spaces = {a: self._layout.robot_box() for a in self.possible_agents}
        self.action_spaces = {a: self._layout.action_box() for a in self.possible_agents}
        self.state_space = self._layout.state_box()
        self._first_seed = seed
        self._started = False

    def observation_space(self, agent: str) -> gymnasium.spaces.Box:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> gymnasium.spaces.Box:
        return self.action_spaces[agent]

    def reset(self, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """Starts the next episode; returns ``(observations, infos)`` of the live robots.
        ``options`` is accepted and unused."""
        if seed is None and not self._started:
            seed = self._first_seed
        obs, infos = self.coop_env.reset(seed=seed)
        self._started = True
        rows = self._layout.robot_obs(obs)[0]
        alive = obs["alive"][0]
        self.agents = [a for i, a in enumerate(self.possible_agents) if alive[i]]
        info = self._info(infos)
        return ({a: rows[self._index[a]] for a in self.agents},
                {a: dict(info) for a in self.agents})

    def step(self, actions: dict[str, Any]) -> tuple[dict[str, np.ndarray], dict[str, float], dict[str, bool],
                                                     dict[str, bool], dict[str, dict[str, Any]]]:
        """Plays one control step with every live agent's action (clipped to its space)."""
        if not self._started:
            raise RuntimeError("step: call reset() first")
        if not self.agents:
            raise RuntimeError("step: the episode is over (no agents left): call reset()")
        unknown = set(actions) - set(self._index)
        if unknown:
            raise ValueError(f"actions: unknown agents {sorted(unknown)} (agents are robot_0 … robot_{self.n - 1})")
        lay = self._layout
        a = np.zeros((1, self.n, lay.act_width))
        send = np.zeros((1, self.n), dtype=bool)
        for agent in self.agents:
            act = actions.get(agent)
            if act is not None:
                if np.shape(act) != (lay.act_width,):
                    raise ValueError(f"actions[{agent!r}]: expected shape ({lay.act_width},) (command_width {lay.C} "
                                     f"+ message numbers {lay.M}), got {np.shape(act)}")
                i = self._index[agent]
                a[0, i] = act
                send[0, i] = True
        obs, rewards, terminated, truncated, infos = self.coop_env.step(lay.env_actions(a, send))
        rows = lay.robot_obs(obs)[0]  # a new array each step: its rows are the agents' observations
        trunc = bool(truncated[0])
        info = self._info(infos)
        stepping = self.agents
        ix = [self._index[a] for a in stepping]
        r, t = rewards[0].tolist(), terminated[0].tolist()
        observations = {a: rows[i] for a, i in zip(stepping, ix)}
        rew = {a: r[i] for a, i in zip(stepping, ix)}
        terminations = {a: t[i] for a, i in zip(stepping, ix)}
        truncations = {a: trunc for a in stepping}
        self.agents = [a for a in stepping if not (terminations[a] or trunc)]
        return observations, rew, terminations, truncations, {a: dict(info) for a in stepping}

    def render(self) -> np.ndarray | None:
        """The frame, (H, W, 3) uint8 (``render_mode="rgb_array"``): the load's outline, the
        robots and their last forces; None without a render mode."""
        if not _can_render(self.render_mode):
            return None
        return self.coop_env.render()

    def state(self) -> np.ndarray:
        """(6 + 2n,): the global view (see :mod:`coop.envs.pettingzoo`)."""
        return self._layout.flat_state(self.coop_env.state())

    def close(self) -> None:
        pass

    @staticmethod
    def _info(infos: dict[str, Any]) -> dict[str, Any]:
        return {"step": int(infos["step"][0]), "t_s": float(infos["t_s"][0])}

    def __repr__(self) -> str:
        return f"CoopParallelEnv(n={self.n}, message_width={self._layout.W})"
