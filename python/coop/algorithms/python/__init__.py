"""``python``: robots whose agents are written in Python (:class:`coop.Agent`) or driven step by
step (:class:`coop.Env`) — the builder, its metrics and its registry entry (figure in
:mod:`.figure`)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ...errors import ScenarioError, _whole
from .._registry import Entry, register


def Python(message_width: int = 0, agent: str | type | None = None, params: Mapping[str, Any] | None = None) -> dict:
    """Agents from outside the Rust core. ``message_width``: numbers per message (0 to 16; 0
    sends nothing, and then ``rounds_per_step`` may be 0). ``agent``: the :class:`coop.Agent`
    subclass :func:`coop.run` builds for every robot, as a class or ``"module:Class"``;
    ``params``: its keyword arguments (JSON-like values)."""
    d: dict[str, Any] = {"kind": "python", "message_width": _whole("algorithm.message_width", message_width)}
    if agent is not None:
        if isinstance(agent, type):
            agent = f"{agent.__module__}:{agent.__qualname__}"
        if not isinstance(agent, str):
            raise ScenarioError("algorithm.agent", f"must be a class or \"module:Class\", got {type(agent).__name__}")
        d["agent"] = agent
    if params:
        d["params"] = dict(params)
    return d


def summary(res: Any) -> dict:
    """The load's mean speed over the run and its final heading; empty without the payload
    channel."""
    try:
        twist, pose = res.payload.twist, res.payload.pose
    except AttributeError:
        return {}
    return {"mean_speed_m_s": float(np.linalg.norm(twist[:, :2], axis=1).mean()),
            "final_heading_rad": float(pose[-1, 2])}


register(Entry(kind="python", metrics=f"{__name__}:summary", figure=f"{__name__}.figure:plot_python"))
