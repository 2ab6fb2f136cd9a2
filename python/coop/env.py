"""The step API: :class:`Env` steps one scenario, or a batch of copies of it, a control step at
a time, with the robots' decisions taken outside the loop — by a policy, a learning algorithm or
:class:`coop.Agent` objects.

Each robot observes only what its own agent would: its sensors, its inbox (the messages its
neighbours sent, through the scenario's channel: latency, drops, budgets, link failures and
crashes as in :func:`coop.run`) and whether it is alive. Each action is its force (or a
manipulator's generalized force) and, optionally, its messages. :meth:`Env.state` gives the
global view for a centralized critic; it is never part of an observation.

The scenario's ``algorithm`` must be ``{"kind": "python", "message_width": W}``
(:func:`coop.algorithms.Python`): W numbers per message, 0 to 16; ``rounds_per_step`` is 1
(or 0 when nothing is sent).

Arrays always carry the batch first, robots in id order:

============== ======================= ====================================================
observation    shape                   meaning
============== ======================= ====================================================
``sensors``    (B, n, S)               force robots (S = 4): measured contact velocity
                                       (m/s, world frame, with the scenario's noise) and
                                       the force applied last step (N). Manipulators
                                       (S = 3·dof + 3): ``q``, ``qd``, wrist wrench
                                       (f_x, f_y, moment), ``tau_applied``; zero past an
                                       arm's own dof.
``inbox``      (B, n, K, W)            slot j: the message from the j-th neighbour
                                       (:attr:`Env.neighbors`), K the largest degree
``inbox_mask`` (B, n, K)               whether slot j holds a message this step
``alive``      (B, n)                  false once a robot has crashed (its observation is
                                       zero, its action ignored)
============== ======================= ====================================================

An action is an array (B, n, C) of commands — C = 2 (force, N, world frame) for force robots,
dof for manipulators — or a dict ``{"command": (B, n, C), "message": (B, n, W) or (B, n, K, W),
"send": (B, n) or (B, n, K)}``: a message shaped (B, n, W) goes to every neighbour, one shaped
(B, n, K, W) to neighbour slot j; ``send`` masks which are sent (all by default).

Episodes and seeds: an episode ends at the scenario's ``duration_s`` (``truncated``) or when
all its robots have crashed; a robot crash terminates that robot (``terminated``). With ``autoreset`` (the default) a copy whose
episode ended is reset by the next :meth:`step` — Gymnasium's "next-step" mode: that step's
action for the copy is ignored and ``infos["reset"]`` marks it. Copy b's episode e draws its
noise and drops from a seed derived from (base seed, b, e); copy 0's first episode uses the
scenario's own seed, so a policy that computes what a built-in agent computes reproduces
:func:`coop.run` bit for bit. The graph is built once, from the scenario's seed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from . import _coop
from .envs.rewards import Reward, resolve as _resolve_reward
from .result import Result
from .runner import ScenarioLike, _as_dict


class Env:
    """``num_envs`` copies of one scenario stepped together in Rust (rayon over copies, each
    copy serially: results do not depend on the batch or the thread count).

    ``reward``: a name from :mod:`coop.envs.rewards` (``"velocity_tracking"``,
    ``"internal_force"``, ``"energy"``), a :class:`coop.envs.rewards.Reward`, or any callable
    ``reward(env, state, actions) -> (B,) or (B, n)``; ``None`` gives zeros. ``record``: keep
    each copy's recording (``env.result(copy)``); off by default (a batch for learning keeps
    nothing). ``threads``: 0 one per core, 1 serial. ``copy=False``: every call returns the same
    arrays (and dicts), overwritten by the next call — no numpy array or Python object made per
    step, for a policy that reads each observation before stepping again; copy what you keep,
    and do not pass them back as actions (refused before anything steps). It holds the GIL while stepping; ``copy=True`` releases it for steps
    of more than 256 robot-steps. Rewards see ``state()["command"]``, the commands as applied
    (zero for crashed robots)."""

    def __init__(self, scenario: ScenarioLike, num_envs: int = 1, *, reward: Reward | str | Callable | None = None,
                 autoreset: bool = True, record: bool = False, threads: int = 0, copy: bool = True) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs: must be a whole number ≥ 1, got {num_envs!r}")
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or not 0 <= threads < 2**32:
            raise ValueError(f"threads: must be a whole number in [0, 2³²) (0: one per core), got {threads!r}")
        self._core = _coop.EnvCore(_as_dict(scenario), int(num_envs), bool(record), bool(autoreset), int(threads),
                                   bool(copy))
        s = self._core.shape
        self.num_envs: int = s["num_envs"]
        self.n: int = s["n"]
        self.slots: int = s["slots"]
        self.message_width: int = s["message_width"]
        self.sensor_width: int = s["sensor_width"]
        self.command_width: int = s["command_width"]
        self.dof: int = s["dof"]
        self.scenario: dict = self._core.scenario
        self.dt_s: float = float(self.scenario["dt_s"])
        self.neighbors: np.ndarray = self._core.neighbors
        self.reward = _resolve_reward(reward)
        self.record = bool(record)
        #: The index of the last step of an episode (its observation is of t = duration).
        self.last_step: int = s["steps"]
        self._obs: dict[str, np.ndarray] | None = None

    # -- stepping -------------------------------------------------------------------------

    def reset(self, seed: int | None = None) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Starts every copy's next episode (``seed``: a new base seed, which also restarts
        the episode count) and returns ``(observations, infos)``; infos hold ``step``,
        ``t_s`` and ``reset`` per copy."""
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))
                                 or not 0 <= seed < 2**64):
            raise ValueError(f"seed: must be a whole number in [0, 2⁶⁴), got {seed!r}")
        obs, infos = self._core.reset(None if seed is None else int(seed))
        self._obs = obs
        if self.reward is not None and hasattr(self.reward, "reset"):
            self.reward.reset(self)
        return obs, infos

    def step(self, actions: np.ndarray | Mapping[str, Any]):
        """Plays one control step of every copy: returns ``(observations, rewards (B, n),
        terminated (B, n), truncated (B,), infos)``. ``terminated[b, i]``: robot i has crashed
        (at this step or before; a copy whose robots have all crashed has ended, and autoreset
        resets it at the next step); ``truncated[b]``: the observation is of t = duration;
        infos as :meth:`reset`'s, ``reset[b]`` marking a copy this step reset (its action
        unused, its reward 0). Without autoreset, the step after t = duration plays that last
        step once more (recorded, not integrated), then the copy refuses steps until
        :meth:`reset`."""
        if self._obs is None:
            raise RuntimeError("step: call reset() first")
        if type(actions) is np.ndarray:
            command, message, send = actions, None, None
            if actions.dtype != np.float64 or not actions.flags.c_contiguous or actions.ndim != 3:
                command, message, send = self._split(actions)
        else:
            command, message, send = self._split(actions)
        obs, rewards, terminated, truncated, infos = self._core.step(command, message, send)
        self._obs = obs
        if self.reward is not None:
            st = self.state()
            r = np.asarray(self.reward(self, st, st["command"]), dtype=np.float64)
            rewards[:] = r.reshape(self.num_envs, -1)
            rewards[infos["reset"]] = 0.0
        return obs, rewards, terminated, truncated, infos

    def state(self) -> dict[str, np.ndarray]:
        """The global view now (for centralized critics and rewards, never an observation):
        ``pose`` (B, 3) the load frame's x, y, θ; ``twist`` (B, 3) its centre of mass's
        velocity and ω; ``points`` (B, n, 2) each robot's contact point (tool tip for
        manipulators); ``command`` (B, n, C) what each robot applied last step."""
        return self._core.state()

    def running(self, copy: int = 0) -> bool:
        """Whether copy ``copy`` has been reset and has not yet played its last step."""
        return self._core.running(self._copy(copy))

    def result(self, copy: int = 0) -> Result:
        """Copy ``copy``'s run so far as a :class:`coop.Result` (needs ``record=True``); its
        ``scenario["seed"]`` is the seed the copy ran with. The copy keeps its last state and
        must be reset before it steps again. With autoreset, an episode's recording is lost
        when the copy resets: take it before."""
        if not self.record:
            from .errors import NotRecorded

            raise NotRecorded("result: this environment records nothing: make it with coop.Env(..., record=True)")
        return Result(self._core.finish(self._copy(copy)))

    def _copy(self, copy: int) -> int:
        if isinstance(copy, bool) or not isinstance(copy, (int, np.integer)) or not 0 <= copy < self.num_envs:
            raise ValueError(f"copy: must be a whole number in [0, {self.num_envs}), got {copy!r}")
        return int(copy)

    @property
    def warnings(self) -> list[tuple[str, list[int], str]]:
        """(code, robots, text) the scenario and its algorithm warn about."""
        return self._core.warnings()

    def render(self, copy: int = 0) -> np.ndarray:
        """An RGB array (H, W, 3) of copy ``copy`` now: the load's outline, the robots and
        their last forces, drawn with matplotlib's Agg backend (no display needed)."""
        from .envs.render import frame

        return frame(self, self._copy(copy))

    # -- helpers --------------------------------------------------------------------------

    def _split(self, actions):
        if isinstance(actions, Mapping):
            unknown = set(actions) - {"command", "message", "send"}
            if unknown:
                raise ValueError(f"actions: unknown keys {sorted(unknown)} (command, message, send)")
            if "command" not in actions:
                raise ValueError("actions: needs a 'command' array (num_envs, n, command_width)")
            command = actions["command"]
            message = actions.get("message")
            send = actions.get("send")
        else:
            command, message, send = actions, None, None
        command = np.ascontiguousarray(command, dtype=np.float64)
        if self.num_envs == 1 and command.shape == (self.n, self.command_width):
            command = command[None]
        if command.ndim != 3:
            raise ValueError(f"command: expected shape (num_envs, n, command_width) = "
                             f"({self.num_envs}, {self.n}, {self.command_width}), got {command.shape}")
        if message is not None:
            message = np.ascontiguousarray(message, dtype=np.float64)
            if self.num_envs == 1 and message.ndim in (2, 3) and message.shape[0] == self.n:
                message = message[None]
        if send is not None:
            send = np.ascontiguousarray(send, dtype=bool)
            if self.num_envs == 1 and send.ndim in (1, 2) and send.shape[0] == self.n:
                send = send[None]
        return command, message, send

    def __repr__(self) -> str:
        return (f"coop.Env({self.scenario.get('name') or 'scenario'!r}, num_envs={self.num_envs}, n={self.n}, "
                f"message_width={self.message_width})")
