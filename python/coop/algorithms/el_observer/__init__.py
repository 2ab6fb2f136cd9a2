"""``el_observer``: the distributed-observer paper (planar) — the builder and the registry entry
(metrics in :mod:`.metrics`, figure in :mod:`.figure`, the reproduction in :mod:`.paper`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ...errors import ScenarioError, _number, _rows, _whole
from .._common import _given, _section, _text
from .._registry import Entry, Paper, register


def ElObserver(reference: dict, mode: str | None = None, leaders: Sequence[int] | None = None,
               internal_wrench_desired: Sequence[Sequence[float]] | None = None, gains: dict | None = None,
               model_error: float | None = None, grasp_offset_error_m: Sequence[Sequence[float]] | None = None,
               kinematic_dtau: str | None = None) -> dict:
    """The distributed-observer paper (planar; ``docs/reproductions/el-observer.md``): every robot
    runs a finite-time estimate of the reference (known to ``leaders`` only), an observer of the
    whole team's state, and adaptive control of its own arm (model off by ``model_error``).
    ``mode="kinematic"`` controls the absolute and relative tasks (case 1); ``"interaction"``
    controls the absolute task and the internal wrenches ``internal_wrench_desired`` (one
    (f_x, f_y, τ) per robot, summing to zero; case 2). ``gains`` overrides the defaults key by key.
    ``grasp_offset_error_m`` gives robots a wrong idea of their grasp geometry (tool frame, m).
    ``kinematic_dtau``: the kinematic case's Δτ_i — ``"wrench"`` (Theorem 5.1: J_iᵀ h_i) or
    ``"zero"`` (the Section VII text). Only the keys given are written: the core holds the
    defaults (interaction mode, leader 0, 15 % model error, ``"wrench"``)."""
    if not isinstance(reference, Mapping):
        raise ScenarioError("algorithm.reference", f"must be a dict (coop.algorithms.Move), got {type(reference).__name__}")
    out: dict = {"kind": "el_observer", "reference": dict(reference)}
    _given(out, "algorithm.mode", mode, _text)
    if leaders is not None:
        if np.ndim(leaders) == 0:
            raise ScenarioError("algorithm.leaders", f"must be a list of robot ids, got {leaders!r}")
        out["leaders"] = [_whole(f"algorithm.leaders[{k}]", i) for k, i in enumerate(leaders)]
    _given(out, "algorithm.model_error", model_error, _number)
    _given(out, "algorithm.kinematic_dtau", kinematic_dtau, _text)
    _given(out, "algorithm.internal_wrench_desired", internal_wrench_desired, _rows, 3)
    _given(out, "algorithm.grasp_offset_error_m", grasp_offset_error_m, _rows, 2)
    if gains:
        out["gains"] = _section("algorithm.gains", gains)
    return out


register(Entry(
    kind="el_observer",
    metrics=f"{__name__}.metrics:summary",
    figure=f"{__name__}.figure:plot_el_observer",
    points=f"{__name__}.metrics:load_point_readings",
    points_label="readings of C",
    papers=(Paper(
        name="el-observer",
        title="The distributed-observer paper: networked mobile manipulators",
        reproduce=f"{__name__}.paper:reproduce",
        columns=("case", "observer_err_final", "observer_err_peak", "task_err_final_m", "centroid_err_final_m",
                 "task_vel_err_final", "internal_force_rel_err_final", "param_rel_err_final", "bytes_per_step"),
    ),),
))
