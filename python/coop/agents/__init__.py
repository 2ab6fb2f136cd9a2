"""Agents written in Python, run by the same loop as the Rust ones.

A :class:`Agent` is built from its robot's own :class:`Context` (id, neighbour ids, dt) and
its parameters, never from n, the graph or the load. Each control step the runtime calls, for
every live robot, ``sense(local)`` with its own sensors, ``exchange(inbox, outbox)`` (when the
scenario has a communication round) with the messages its neighbours sent through the channel
— latency, drops, budgets, crashes and byte counts as for a Rust agent — and ``act()``, which
returns its force (N, world frame) or a manipulator's generalized force. ``Outbox.send`` to a
robot that is not a neighbour raises :class:`coop.RouteError`, as the Rust router refuses it.

Run them with ``coop.run(scenario, agents=...)``: a list of n agents, a class (built once per
robot from its context and the scenario's ``algorithm.params``) or a callable ``context ->
agent``; or name the class in the scenario (``algorithm = {kind = "python", agent =
"module:Class"}``). :mod:`coop.agents.transport_pi` and :mod:`coop.agents.consensus` are
ports of two Rust agents that reproduce them bit for bit (tests/test_agents.py).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import RouteError, ScenarioError


@dataclass(frozen=True)
class Context:
    """What an agent is built from: its id, its neighbours' ids (sorted) and the control period."""

    id: int
    neighbors: tuple[int, ...]
    dt_s: float


@dataclass(frozen=True)
class ArmSense:
    """A manipulator's own joint and wrist sensors (``dof`` values each; the wrench on the
    load as f_x, f_y in N and the moment about the grasp point in N·m)."""

    dof: int
    q: np.ndarray
    qd: np.ndarray
    wrench_on_load: np.ndarray
    tau_applied: np.ndarray


@dataclass(frozen=True)
class Local:
    """One robot's own sensor readings at the start of step ``step`` (t_s = step·dt): the
    measured velocity of its contact point and the force it applied last step (force robots;
    zero for manipulators), or its arm's sensors."""

    step: int
    t_s: float
    v_contact_in_world: np.ndarray
    f_applied_in_world: np.ndarray
    arm: ArmSense | None = None


class Inbox:
    """The messages that arrived for a robot this round, as (sender id, message) pairs in
    neighbour id order."""

    __slots__ = ("_items",)

    def __init__(self, items: list[tuple[int, np.ndarray]]) -> None:
        self._items = items

    def __iter__(self) -> Iterator[tuple[int, np.ndarray]]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __repr__(self) -> str:
        return f"Inbox({len(self._items)} messages)"


class Outbox:
    """Where a robot writes its messages this round: to one neighbour (:meth:`send`) or to
    every neighbour (:meth:`broadcast`); each message is ``message_width`` numbers."""

    __slots__ = ("me", "neighbors", "_slots", "_values", "_send", "_width", "broadcasted", "sent")

    def __init__(self, me: int, neighbors: tuple[int, ...], values: np.ndarray, send: np.ndarray, width: int) -> None:
        self.me = me
        self.neighbors = neighbors
        self._slots = {j: s for s, j in enumerate(neighbors)}
        self._values = values
        self._send = send
        self._width = width
        self.broadcasted = False
        self.sent = False

    def _message(self, msg) -> np.ndarray:
        m = np.asarray(msg, dtype=np.float64).reshape(-1)
        if m.shape[0] != self._width:
            raise ValueError(f"robot {self.me}: a message has algorithm.message_width = {self._width} numbers, got {m.shape[0]}")
        if not np.isfinite(m).all():
            raise ValueError(f"robot {self.me}: a message must be finite, got {m}")
        return m

    def send(self, to: int, msg) -> None:
        """Sends ``msg`` to neighbour ``to`` (one message per neighbour per round: a second
        replaces the first)."""
        slot = self._slots.get(int(to))
        if slot is None:
            raise RouteError(f"robot {self.me} addressed robot {to}, which is not its neighbour")
        self._values[slot] = self._message(msg)
        self._send[slot] = True
        self.sent = True

    def broadcast(self, msg) -> None:
        """Sends a copy of ``msg`` to every neighbour."""
        m = self._message(msg)
        k = len(self.neighbors)
        self._values[:k] = m
        self._send[:k] = True
        self.broadcasted = True


class Agent:
    """Base of Python agents (see the module). Subclasses set ``message_width`` (numbers per
    message, 0 to 16), may declare ``probes = {"name": width}`` with a ``probe()`` returning
    that many numbers (recorded as ``res.estimates[name]``), and implement ``act``."""

    message_width: int = 0
    probes: dict[str, int] = {}

    def __init__(self, context: Context, **params: Any) -> None:
        self.context = context

    def sense(self, local: Local) -> None:
        """Reads this step's own sensors."""

    def exchange(self, inbox: Inbox, outbox: Outbox) -> None:
        """Reads what arrived and writes what to send (once per step, in its one round)."""

    def act(self):
        """The command for this step: a force (2,) in N, or a generalized force (dof,)."""
        raise NotImplementedError

    def probe(self) -> Sequence[float] | np.ndarray:
        """The values of ``probes``, concatenated in their order."""
        return ()


def _import(ref: str) -> Any:
    module, _, name = ref.partition(":")
    try:
        obj: Any = importlib.import_module(module)
        for part in name.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as e:
        raise ScenarioError("algorithm.agent", f"cannot import {ref!r}: {e}") from None
    return obj


def build_team(spec: Any, contexts: list[Context], params: dict) -> list[Agent]:
    """n agents from a list, a class or a factory (see the module). A class gets ``params`` as
    keyword arguments, except ``per_robot``: a table of lists, one entry per robot, of which
    each robot gets its own (so that no agent is handed the team's data)."""
    n = len(contexts)
    if isinstance(spec, str):
        spec = _import(spec)
    if isinstance(spec, type):
        shared = {k: v for k, v in params.items() if k != "per_robot"}
        per = params.get("per_robot") or {}
        if not isinstance(per, dict):
            raise ScenarioError("algorithm.params.per_robot", "must be a table of lists, one entry per robot")
        for k, v in per.items():
            if not isinstance(v, (list, tuple)) or len(v) != n:
                raise ScenarioError(f"algorithm.params.per_robot.{k}", f"needs one entry per robot ({n})")
        return [spec(c, **shared, **{k: v[c.id] for k, v in per.items()}) for c in contexts]
    if callable(spec) and not isinstance(spec, Agent):
        return [spec(c) for c in contexts]
    team = list(spec)
    if len(team) != n:
        raise ValueError(f"agents: needs one agent per robot ({n}), got {len(team)}")
    return team


def is_outside(scenario: dict) -> bool:
    """Whether the scenario's agents come from Python."""
    alg = scenario.get("algorithm")
    return isinstance(alg, dict) and alg.get("kind") == "python"


from .runner import run_agents  # noqa: E402

__all__ = ["Agent", "ArmSense", "Context", "Inbox", "Local", "Outbox", "build_team", "is_outside", "run_agents"]
