"""A run's verdict from the truth: every estimate a robot reported valid against the plant's value
of it, at every recorded sample, and the task against its goals — for the user, never the agents.

The core judges each run as it finishes (``coop_core::verdict``; its ``valid_but_wrong`` and
``goal_missed`` warnings are among ``res.warnings``); :meth:`coop.Result.verdict` returns that, or
judges the result's arrays again with other tolerances by the same code. What each algorithm
judges, and its default tolerances, are on its page (``docs/algorithms/<kind>.md``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from . import _coop
from .errors import ScenarioError


def judge(res: Any, tolerances: Mapping[str, float] | None = None) -> dict:
    """The verdict of ``res`` with ``tolerances`` (by estimate, e.g. ``{"m": 0.02, "z_c":
    0.005}``, or goal, ``"task_velocity"``) in place of the run's. Unknown keys and tolerances that
    are not numbers > 0 are a :class:`coop.ScenarioError` naming ``tolerances.<key>``."""
    tol: dict[str, float] = {}
    for k, x in (tolerances or {}).items():
        if not isinstance(k, str):
            raise ScenarioError("tolerances", f"keys are estimate or goal names, got {k!r}")
        if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)):
            raise ScenarioError(f"tolerances.{k}", f"must be a number, got {type(x).__name__}")
        tol[k] = float(x)
    data = res._data
    alive = np.ascontiguousarray(data["alive"], dtype=np.uint8)
    f64 = lambda a: None if a is None else np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
    est = {k: f64(v) for k, v in res.estimates.items()}
    truth = {k: f64(v) for k, v in res.truth.items()}
    v = _coop.judge(res.scenario, tol, f64(res.t), alive, est, truth, f64(data.get("payload_pose")),
                    f64(data.get("payload_com")), f64(data.get("payload_twist")))
    v.pop("warnings", None)
    return v


def valid_but_wrong(v: Mapping) -> int:
    """Robot-estimates reported valid while wrong (outside the detection windows after faults)."""
    return sum(1 for c in v.get("checks", []) for r in c["robots"] if r["wrong_samples"] > 0)


def flat(v: Mapping | None) -> dict[str, Any]:
    """The verdict as a summary's flat keys (the CLI's JSON, a study's table): ``valid_but_wrong``
    (robot-estimates), ``valid_but_wrong_samples``, ``in_detection_samples`` and the longest such
    stretch (s), ``goals_missed`` and ``goal_reached`` (None when no goal was judged), then per
    estimate its worst error while valid over the robots (``verdict_worst_<name>``, NaN: never
    valid) and per goal its error (``task_err_<name>``)."""
    if not v:
        return {}
    robots = [r for c in v["checks"] for r in c["robots"]]
    judged = [g for g in v["goals"] if g["reached"] is not None]
    out: dict[str, Any] = {
        "valid_but_wrong": valid_but_wrong(v),
        "valid_but_wrong_samples": int(sum(r["wrong_samples"] for r in robots)),
        "in_detection_samples": int(sum(r["in_detection_samples"] for r in robots)),
        "in_detection_longest_s": float(max((r["longest_in_detection_s"] for r in robots), default=0.0)),
        "goals_missed": sum(1 for g in judged if not g["reached"]),
        "goal_reached": all(g["reached"] for g in judged) if judged else None,
    }
    for c in v["checks"]:
        errs = [r["worst_error"] for r in c["robots"] if r["valid_samples"] > 0]
        out[f"verdict_worst_{c['name']}"] = float(max(errs)) if errs else math.nan
    for g in v["goals"]:
        out[f"task_err_{g['name']}"] = float(g["error"])
    return out
