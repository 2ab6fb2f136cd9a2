"""Standard figures. :func:`plot_result` picks the figure for the result's algorithm:

- transport_pi: the payload's path with snapshots of the load and robots (as the paper's
  Figs. 3–5), θ_o, ω_o and drift d over time (Fig. 6), and s_x, s_y (Fig. 7);
- consensus: every robot's value, the spread on a log scale, and the bytes each robot sent.
"""

from __future__ import annotations

import pathlib
from typing import Any

import numpy as np


def _mpl():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        try:
            import matplotlib.pyplot as plt  # noqa: F401
        except Exception:  # no display
            matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def outline_in_body(shape: dict, k: int = 96) -> np.ndarray:
    """Closed outline of the payload in its body frame, (k+1, 2)."""
    kind = shape["kind"]
    if kind in ("disc", "ring"):
        a = np.linspace(0, 2 * np.pi, k + 1)
        r = shape["radius_m"]
        return np.c_[r * np.cos(a), r * np.sin(a)]
    if kind == "box":
        hx, hy = shape["half_extents_m"]
        return np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy], [-hx, -hy]])
    v = np.asarray(shape["vertices_m"], dtype=float)
    return np.vstack([v, v[:1]])


def _to_world(p_body: np.ndarray, pose: np.ndarray) -> np.ndarray:
    c, s = np.cos(pose[2]), np.sin(pose[2])
    return p_body @ np.array([[c, s], [-s, c]]) + pose[:2]


def draw_snapshots(ax, res: Any, count: int = 6) -> None:
    """Load outlines and robots at ``count`` instants; the first and last emphasised."""
    shape = res.scenario["payload"]["shape"]
    body = outline_in_body(shape)
    attach = np.array([r["attach_m"] for r in res.scenario["robots"]])
    T = len(res.t)
    idx = np.unique(np.linspace(0, T - 1, count).astype(int))
    colors = _mpl().cm.tab10(np.arange(min(len(attach), 10)) % 10)
    for j, i in enumerate(idx):
        pose = res.payload.pose[i]
        edge = j in (0, len(idx) - 1)
        w = _to_world(body, pose)
        ax.plot(w[:, 0], w[:, 1], color="0.2" if edge else "0.6", lw=1.2 if edge else 0.6)
        heading = _to_world(np.array([[0.0, 0.0], [body[:, 0].max(), 0.0]]), pose)
        ax.plot(heading[:, 0], heading[:, 1], color="red", lw=1.0)
        if edge and len(attach) <= 60:
            pw = _to_world(attach, pose)
            ax.scatter(pw[:, 0], pw[:, 1], s=18, c=[colors[q % len(colors)] for q in range(len(attach))], zorder=3)
        elif edge:
            pw = _to_world(attach, pose)
            ax.scatter(pw[:, 0], pw[:, 1], s=2, c="C0", zorder=3)


def plot_transport(res: Any, fig=None):
    from .analysis import transport_metrics

    plt = _mpl()
    m = transport_metrics(res)
    fig = fig or plt.figure(figsize=(14, 7), constrained_layout=True)
    gs = fig.add_gridspec(2, 3, height_ratios=[1.1, 1])
    ax = fig.add_subplot(gs[0, :])
    draw_snapshots(ax, res)
    com = res.payload.com
    v = np.asarray(res.scenario["algorithm"]["v_des_m_s"], dtype=float)
    e = v / (np.linalg.norm(v) or 1.0)
    L = float(np.dot(com[-1] - com[0], e)) * 1.05 + 0.5
    ax.plot([com[0, 0], com[0, 0] + L * e[0]], [com[0, 1], com[0, 1] + L * e[1]], "r:", label="desired path")
    ax.plot(com[:, 0], com[:, 1], "b-", lw=1.4, label="centre of mass")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="best")
    ax.set_title(f"{res.scenario.get('name') or 'transport'} (Figs. 3–5): n = {res.n}, k = {res.scenario['algorithm']['k']}, "
                 f"k_I = {res.scenario['algorithm'].get('k_i', 0.0)}")
    t = m.t
    a1 = fig.add_subplot(gs[1, 0])
    a1.plot(t, np.degrees(m.theta), label="θ_o (deg)")
    a1.legend(loc="best", fontsize=8)
    a1.set_title("rotation (Fig. 6)")
    a2 = fig.add_subplot(gs[1, 1], sharex=a1)
    a2.plot(t, m.omega, label="ω_o (rad/s)")
    a2.plot(t, m.drift, label="drift d (m)")
    a2.legend(loc="best", fontsize=8)
    a2.set_title("spin and drift from the path (Fig. 6)")
    a3 = fig.add_subplot(gs[1, 2], sharex=a1)
    a3.plot(t, m.s_x, label="s_x (m/s)")
    a3.plot(t, m.s_y, label="s_y (m/s)")
    a3.legend(loc="best", fontsize=8)
    a3.set_title("velocity errors (Fig. 7)")
    for a in (a1, a2, a3):
        a.set_xlabel("t (s)")
    return fig


def plot_consensus(res: Any, fig=None):
    plt = _mpl()
    fig = fig or plt.figure(figsize=(12, 4), constrained_layout=True)
    x = res.estimates["x"][:, :, 0]
    ax = fig.add_subplot(1, 3, 1)
    ax.plot(res.t, x, lw=0.6)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("x_i")
    ax.set_title(f"Metropolis consensus, n = {res.n}")
    ax = fig.add_subplot(1, 3, 2)
    spread = np.nanmax(x, axis=1) - np.nanmin(x, axis=1)
    ax.semilogy(res.t, np.maximum(spread, 1e-300))
    ax.set_xlabel("t (s)")
    ax.set_ylabel("max x_i − min x_i")
    ax = fig.add_subplot(1, 3, 3)
    ax.bar(np.arange(res.n), res.network.bytes_per_robot_step())
    ax.set_xlabel("robot")
    ax.set_ylabel("wire bytes sent per step")
    return fig


def plot_result(res: Any, path: str | pathlib.Path | None = None, **kw: Any):
    """The standard figure for ``res``; written to ``path`` (PNG, PDF, SVG …) if given."""
    kind = res.algorithm
    if kind == "transport_pi":
        fig = plot_transport(res, **kw)
    elif kind == "consensus":
        fig = plot_consensus(res, **kw)
    else:  # pragma: no cover - every shipped algorithm has a figure
        raise ValueError(f"no standard figure for algorithm {kind!r}")
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig
