"""Gymnasium environments over :class:`coop.Env` (extra ``coop[rl]``): a centralized team.

:class:`CoopVectorEnv` (:func:`coop.envs.vector_env`) is a ``gymnasium.vector.VectorEnv`` of
``num_envs`` copies of one scenario stepped together in Rust; :class:`CoopEnv`
(:func:`coop.envs.single_env`) is one copy as a plain ``gymnasium.Env``. In both, one action
moves the whole team and one observation shows every robot's own view, side by side. For one
agent per robot (decentralized), see :mod:`coop.envs.pettingzoo`.

Layouts (n robots, S sensor numbers, K inbox slots, W message numbers; all float64)
----------------------------------------------------------------------------------

Observation, shape ``(n·(S + K·W + K + 1),)``: robot-major, robot i's row
``[sensors (S) | inbox (K·W, slot-major) | inbox mask (K, 0/1) | alive (1, 0/1)]``, i.e.
``obs.reshape(n, S + K*W + K + 1)[i]``:

* ``sensors``: force robots (S = 4): the measured velocity of the robot's contact point
  (v_x, v_y; m/s, world frame, with the scenario's noise) and the force it applied last step
  (f_x, f_y; N, world frame). Manipulators (S = 3·dof + 3): ``q`` (rad), ``qd`` (rad/s), the
  wrist wrench (f_x, f_y in N, moment in N·m) and the generalized forces applied last step.
  Unbounded (±inf) in the space.
* ``inbox``: slot j holds the W numbers the robot's j-th neighbour (``neighbors[i, j]``,
  :attr:`coop.Env.neighbors`; −1 pads a robot with fewer than K neighbours) sent it, after
  the scenario's channel (latency, drops, budgets, link failures, crashes); within
  ±``max_message``.
* ``inbox mask``: 1 where slot j holds a message this step. With ``message_width`` 0 nothing
  is sent: the K·W inbox numbers are absent and the mask stays 0.
* ``alive``: 0 once the robot has crashed (its other numbers are then 0, its action ignored).

Action, shape ``(n·(C + M),)``: robot-major, robot i's row ``[command (C) | message (M)]``, i.e.
``action.reshape(n, C + M)[i]`` — the same per-robot action as the PettingZoo environment's:

* ``command``: force robots (C = 2): the force on the load (f_x, f_y; N, world frame);
  manipulators (C = dof): generalized forces (joint torques, N·m). Clipped to ±``max_command``.
* ``message``: M = W numbers sent to every neighbour, or with ``per_neighbor_messages=True``
  M = K·W numbers, slot j's W going to neighbour ``neighbors[i, j]`` (slot-major). Clipped to
  ±``max_message``. Absent (M = 0) when the scenario's ``message_width`` is 0.

Reward: the mean over robots of :class:`coop.Env`'s per-robot rewards (the default
``"velocity_tracking"`` is the team's, the same for every robot). ``terminated``: every robot
has crashed. ``truncated``: the observation is of t = ``duration_s``. Infos: ``step`` (control
steps since the episode began), ``t_s`` (s) and, for the vector env, ``reset`` (this step
started a new episode: its action was unused, its reward is 0).

Autoreset (vector env): next-step (``AutoresetMode.NEXT_STEP``, as :class:`coop.Env`): the step
after one that returned ``truncated`` — or ``terminated``, every robot of the copy crashed —
returns the copy's new episode's first observation (its action unused, its reward 0,
``infos["reset"]`` true).

Seeds: ``reset(seed=s)`` is ``coop.Env.reset(seed=s)``: copy b's episode e draws its noise and
drops from (s, b, e); ``reset()`` without a seed goes on to each copy's next episode; the very
first ``reset()`` uses the scenario's own seed (copy 0 then reproduces :func:`coop.run`).
Nothing is registered with ``gymnasium.register``.
"""

from __future__ import annotations

import math
from typing import Any, SupportsFloat

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import VectorEnv
from gymnasium.vector.utils import batch_space

try:
    from gymnasium.vector import AutoresetMode
except ImportError as e:  # gymnasium < 1.1
    raise ImportError(f"coop.envs needs gymnasium >= 1.1 (found {gymnasium.__version__}): "
                      "pip install -U 'coop[rl]'") from e

from .. import algorithms as _algorithms
from ..env import Env
from ..runner import ScenarioLike, _as_dict

__all__ = ["CoopEnv", "CoopVectorEnv"]

RENDER_MODES = ["rgb_array"]


# -- shared with coop.envs.pettingzoo ---------------------------------------------------------


def _scenario(scenario: ScenarioLike, message_width: int | None) -> ScenarioLike:
    """The scenario, or with ``message_width`` given a copy of it whose algorithm is
    ``coop.algorithms.Python(message_width)`` (and ``rounds_per_step`` 1, or 0 when W = 0): any
    scenario's robots, load and channel under a learned policy. The caller's is never changed."""
    if message_width is None:
        return scenario
    if isinstance(message_width, bool) or not isinstance(message_width, (int, np.integer)) or message_width < 0:
        raise ValueError(f"message_width: must be a whole number ≥ 0, got {message_width!r}")
    d = dict(_as_dict(scenario))
    d["algorithm"] = _algorithms.Python(message_width=int(message_width))
    d["rounds_per_step"] = 1 if message_width else 0
    return d


def _bound(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value) or value <= 0:
        raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")
    return float(value)


class _Layout:
    """Per-robot observation and action layouts of one :class:`coop.Env` (see the module's
    docstring), and the conversions between them and the Env's arrays."""

    def __init__(self, env: Env, max_command: float, max_message: float, per_neighbor_messages: bool) -> None:
        self.n, self.S, self.K, self.W, self.C = env.n, env.sensor_width, env.slots, env.message_width, env.command_width
        self.max_command = _bound("max_command", max_command)
        self.max_message = _bound("max_message", max_message)
        self.per_neighbor = bool(per_neighbor_messages)
        self.M = self.K * self.W if self.per_neighbor else self.W
        self.obs_width = self.S + self.K * self.W + self.K
        self.act_width = self.C + self.M
        inf = np.full(self.S, np.inf)
        self.obs_low = np.concatenate([-inf, np.full(self.K * self.W, -self.max_message), np.zeros(self.K)])
        self.obs_high = np.concatenate([inf, np.full(self.K * self.W, self.max_message), np.ones(self.K)])
        self.act_high = np.concatenate([np.full(self.C, self.max_command), np.full(self.M, self.max_message)])
        self.act_low = -self.act_high

    def robot_obs(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        """(B, n, S + K·W + K) float64: each robot's sensors, inbox, mask."""
        s = obs["sensors"]
        b = s.shape[0]
        return np.concatenate([s, obs["inbox"].reshape(b, self.n, self.K * self.W),
                               obs["inbox_mask"].astype(np.float64)], axis=2)

    def robot_box(self, alive: bool = False) -> spaces.Box:
        low, high = self.obs_low, self.obs_high
        if alive:
            low, high = np.append(low, 0.0), np.append(high, 1.0)
        return spaces.Box(low=low, high=high, dtype=np.float64)

    def action_box(self) -> spaces.Box:
        return spaces.Box(low=self.act_low, high=self.act_high, dtype=np.float64)

    def team_boxes(self) -> tuple[spaces.Box, spaces.Box]:
        """The team's observation (every robot's row and alive flag) and action (every robot's
        command and message numbers) of one copy, robot-major: :func:`_team_obs`'s and
        :func:`_team_actions`'s layouts."""
        row = self.robot_box(alive=True)
        obs = spaces.Box(low=np.tile(row.low, self.n), high=np.tile(row.high, self.n), dtype=np.float64)
        act = spaces.Box(low=np.tile(self.act_low, self.n), high=np.tile(self.act_high, self.n), dtype=np.float64)
        return obs, act

    def env_actions(self, a: np.ndarray, send: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """A (B, n, C + M) array of per-robot actions, clipped to the action space, as
        :meth:`coop.Env.step`'s dict; ``send`` (B, n): which robots send (all by default)."""
        a = np.clip(a, self.act_low, self.act_high)
        out = {"command": np.ascontiguousarray(a[..., :self.C])}
        if self.W:
            b = a.shape[0]
            if self.per_neighbor:
                out["message"] = np.ascontiguousarray(a[..., self.C:].reshape(b, self.n, self.K, self.W))
                if send is not None:
                    out["send"] = np.repeat(send[:, :, None], self.K, axis=2)
            else:
                out["message"] = np.ascontiguousarray(a[..., self.C:])
                if send is not None:
                    out["send"] = send
        return out

    def flat_state(self, state: dict[str, np.ndarray], copy: int = 0) -> np.ndarray:
        return np.concatenate([state["pose"][copy], state["twist"][copy], state["points"][copy].reshape(-1)]).astype(np.float64)

    def state_box(self) -> spaces.Box:
        return spaces.Box(low=-np.inf, high=np.inf, shape=(6 + 2 * self.n,), dtype=np.float64)


class _Wrapper:
    """What every wrapper holds and sets up first (:meth:`_open`): ``render_mode``, its
    :class:`coop.Env` (``coop_env``, ``copy=False``: what the wrappers return is built anew), the
    ``_layout``, ``n``, ``neighbors`` and ``metadata`` with the scenario's ``render_fps``."""

    metadata: dict[str, Any]
    render_mode: str | None
    coop_env: Env
    _layout: _Layout
    n: int
    neighbors: np.ndarray

    def _open(self, scenario: ScenarioLike, num_envs: int, autoreset: bool, *, reward: Any,
              message_width: int | None, max_command: float, max_message: float, per_neighbor_messages: bool,
              render_mode: str | None, record: bool, threads: int) -> None:
        self.render_mode = _render_mode(render_mode)
        self.coop_env = Env(_scenario(scenario, message_width), num_envs, reward=reward, autoreset=autoreset,
                            record=record, threads=threads, copy=False)
        self._layout = _Layout(self.coop_env, max_command, max_message, per_neighbor_messages)
        self.n = self.coop_env.n
        self.neighbors = self.coop_env.neighbors
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / self.coop_env.dt_s}


def _can_render(render_mode: str | None) -> bool:
    """Whether frames were asked for; warns (as Gymnasium's envs do) when they were not."""
    if render_mode is None:
        gymnasium.logger.warn("render: no render_mode was given (render_mode='rgb_array' gives frames)")
        return False
    return True


def _render_mode(render_mode: str | None) -> str | None:
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode: must be None or one of {RENDER_MODES}, got {render_mode!r}")
    return render_mode


def _team_obs(layout: _Layout, obs: dict[str, np.ndarray]) -> np.ndarray:
    """(B, n·(S + K·W + K + 1)): every robot's row and its alive flag, robot-major."""
    rows = layout.robot_obs(obs)
    alive = obs["alive"].astype(np.float64)[..., None]
    return np.concatenate([rows, alive], axis=2).reshape(rows.shape[0], -1)


def _team_actions(layout: _Layout, actions: Any, num_envs: int) -> dict[str, np.ndarray]:
    a = np.asarray(actions, dtype=np.float64)
    want = (num_envs, layout.n * layout.act_width)
    if a.shape == want[1:] and num_envs == 1:
        a = a[None]
    if a.shape != want:
        raise ValueError(f"actions: expected shape {want} (num_envs, n·(command_width + message numbers)), got {a.shape}")
    return layout.env_actions(a.reshape(num_envs, layout.n, layout.act_width))


# -- the environments -------------------------------------------------------------------------


class CoopVectorEnv(_Wrapper, VectorEnv):
    """``num_envs`` copies of one scenario as a Gymnasium vector environment: one centralized
    action per copy for the whole team (layouts, units, autoreset and seeds: see
    :mod:`coop.envs.gymnasium`).

    ``scenario``: a :class:`coop.Scenario`, dict or file whose algorithm is
    :func:`coop.algorithms.Python`; or any scenario with ``message_width`` given (its algorithm
    is then replaced by ``Python(message_width)``). ``reward``: as :class:`coop.Env`'s (a name
    of :mod:`coop.envs.rewards`, a Reward or a callable). ``max_command``: the bound of each
    command number (N, or N·m for manipulators); ``max_message``: of each message number.
    ``render_mode``: None or ``"rgb_array"`` (:meth:`render` gives every copy's frame).
    ``record``/``threads``: passed to :class:`coop.Env`.

    Attributes: ``single_observation_space``, ``single_action_space`` (Boxes, float64), their
    batched ``observation_space``, ``action_space``; ``coop_env`` (the :class:`coop.Env`),
    ``n``, ``neighbors`` ((n, K), −1 padding)."""

    metadata: dict[str, Any] = {"render_modes": RENDER_MODES, "autoreset_mode": AutoresetMode.NEXT_STEP, "name": "coop_v0"}

    def __init__(self, scenario: ScenarioLike, num_envs: int = 1, *, reward: Any = "velocity_tracking",
                 message_width: int | None = None, max_command: float = 10.0, max_message: float = 1.0,
                 per_neighbor_messages: bool = False, render_mode: str | None = None, record: bool = False,
                 threads: int = 0) -> None:
        self._open(scenario, num_envs, True, reward=reward, message_width=message_width, max_command=max_command,
              max_message=max_message, per_neighbor_messages=per_neighbor_messages, render_mode=render_mode,
              record=record, threads=threads)
        self.num_envs = self.coop_env.num_envs
        self.single_observation_space, self.single_action_space = self._layout.team_boxes()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts every copy's next episode; ``seed``: one whole number for the batch (copy b
        draws from (seed, b, episode)). ``options`` is accepted and unused."""
        if seed is not None and not isinstance(seed, (int, np.integer)):
            raise ValueError(f"seed: one whole number for the whole batch (copy b draws from (seed, b, episode)), got {seed!r}")
        super().reset(seed=seed)
        obs, infos = self.coop_env.reset(seed=seed)
        return _team_obs(self._layout, obs), self._infos(infos)

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """``actions`` (num_envs, n·(C + M)), clipped to the action space: returns
        ``(observations, rewards, terminated, truncated, infos)``, each batched first."""
        obs, rewards, terminated, truncated, infos = self.coop_env.step(_team_actions(self._layout, actions, self.num_envs))
        # coop.Env ends a copy whose robots have all crashed, and resets it at the next step.
        reset = np.asarray(infos["reset"], dtype=bool)
        team_rewards = rewards.mean(axis=1)
        done = terminated.all(axis=1) & ~reset
        return (_team_obs(self._layout, obs), team_rewards, done, np.array(truncated, dtype=bool),
                self._infos(infos))

    def render(self) -> tuple[np.ndarray, ...] | None:
        """Every copy's frame, (H, W, 3) uint8 each (``render_mode="rgb_array"``); None without
        a render mode."""
        if not _can_render(self.render_mode):
            return None
        return tuple(self.coop_env.render(b) for b in range(self.num_envs))

    def state(self) -> np.ndarray:
        """(num_envs, 6 + 2n): each copy's load pose (x, y in m, θ in rad; world frame), its
        centre of mass's twist (v_x, v_y in m/s, ω in rad/s) and the robots' contact points
        (x, y in m, robot-major) — the global view, never part of an observation."""
        st = self.coop_env.state()
        return np.stack([self._layout.flat_state(st, b) for b in range(self.num_envs)])

    def _infos(self, infos: dict[str, Any]) -> dict[str, Any]:
        return {"step": np.array(infos["step"], dtype=np.int64), "t_s": np.array(infos["t_s"], dtype=np.float64),
                "reset": np.array(infos["reset"], dtype=bool)}

    def __repr__(self) -> str:
        return f"CoopVectorEnv(num_envs={self.num_envs}, n={self.n})"


class CoopEnv(_Wrapper, gymnasium.Env[np.ndarray, np.ndarray]):
    """One copy of a scenario as a plain ``gymnasium.Env``: the team under one centralized
    action, with :class:`CoopVectorEnv`'s single observation and action spaces, rewards and
    infos (``step``, ``t_s``; see :mod:`coop.envs.gymnasium`). The episode ends with
    ``terminated`` (every robot crashed) or ``truncated`` (t = ``duration_s``); stepping past
    its end raises until :meth:`reset`. Options as :class:`CoopVectorEnv`'s."""

    metadata: dict[str, Any] = {"render_modes": RENDER_MODES, "name": "coop_v0"}

    def __init__(self, scenario: ScenarioLike, *, reward: Any = "velocity_tracking", message_width: int | None = None,
                 max_command: float = 10.0, max_message: float = 1.0, per_neighbor_messages: bool = False,
                 render_mode: str | None = None, record: bool = False, threads: int = 1) -> None:
        self._open(scenario, 1, False, reward=reward, message_width=message_width, max_command=max_command,
              max_message=max_message, per_neighbor_messages=per_neighbor_messages, render_mode=render_mode,
              record=record, threads=threads)
        self.observation_space, self.action_space = self._layout.team_boxes()
        self._running = False

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts the next episode (``seed``: :meth:`coop.Env.reset`'s). ``options`` is
        accepted and unused."""
        super().reset(seed=seed)
        obs, infos = self.coop_env.reset(seed=seed)
        self._running = True
        return _team_obs(self._layout, obs)[0], self._info(infos)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """``action`` (n·(C + M),), clipped to the action space."""
        if not self._running:
            raise RuntimeError("step: the episode is over (or never began): call reset()")
        obs, rewards, terminated, truncated, infos = self.coop_env.step(_team_actions(self._layout, action, 1))
        term, trunc = bool(terminated[0].all()), bool(truncated[0])
        self._running = not (term or trunc)
        return _team_obs(self._layout, obs)[0], float(rewards[0].mean()), term, trunc, self._info(infos)

    def render(self) -> np.ndarray | None:
        """The frame (H, W, 3) uint8 (``render_mode="rgb_array"``); None without a render mode."""
        if not _can_render(self.render_mode):
            return None
        return self.coop_env.render()

    def state(self) -> np.ndarray:
        """(6 + 2n,): the global view, as :meth:`CoopVectorEnv.state`'s row."""
        return self._layout.flat_state(self.coop_env.state())

    @staticmethod
    def _info(infos: dict[str, Any]) -> dict[str, Any]:
        return {"step": int(infos["step"][0]), "t_s": float(infos["t_s"][0])}
