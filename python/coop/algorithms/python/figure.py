"""The figure of a run of Python agents: the load's path, its speed, and the robots' forces."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...plot import _mpl, draw_snapshots


def plot_python(res: Any, fig=None):
    plt = _mpl()
    fig = fig or plt.figure(figsize=(12, 4), constrained_layout=True)
    ax = fig.add_subplot(1, 3, 1)
    draw_snapshots(ax, res)
    ax.set_aspect("equal")
    ax.set_title(f"Python agents, n = {res.n}")
    ax = fig.add_subplot(1, 3, 2)
    ax.plot(res.t, np.linalg.norm(res.payload.twist[:, :2], axis=1))
    ax.set_xlabel("t (s)")
    ax.set_ylabel("‖v_C‖ (m/s)")
    ax = fig.add_subplot(1, 3, 3)
    ax.plot(res.t, np.linalg.norm(res.robots.force, axis=2), lw=0.6)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("‖f_i‖ (N)")
    return fig
