"""Frames of an :class:`coop.Env` as RGB arrays, drawn with matplotlib's Agg backend: no
display, no Xvfb, no OpenGL (VMAS needs pyglet and a display or Xvfb for its ``render``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..plot import _to_world, outline_in_body


def frame(env: Any, copy: int = 0, size_px: int = 320) -> np.ndarray:
    """(size_px, size_px, 3) uint8: copy ``copy``'s load outline and heading, its robots'
    points and their last forces (arrows), crashed robots grey."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    st = env.state()
    pose = st["pose"][copy]
    pts = st["points"][copy]
    cmd = st["command"][copy]
    alive = env._obs["alive"][copy] if env._obs is not None else np.ones(env.n, dtype=bool)
    body = outline_in_body(env.scenario["payload"]["shape"])
    w = _to_world(body, pose)
    fig = Figure(figsize=(size_px / 100, size_px / 100), dpi=100)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.plot(w[:, 0], w[:, 1], color="0.2", lw=1.2)
    heading = _to_world(np.array([[0.0, 0.0], [body[:, 0].max(), 0.0]]), pose)
    ax.plot(heading[:, 0], heading[:, 1], color="red", lw=1.0)
    ax.scatter(pts[alive, 0], pts[alive, 1], s=14, c="C0", zorder=3)
    ax.scatter(pts[~alive, 0], pts[~alive, 1], s=14, c="0.6", zorder=3)
    if not env.dof:
        scale = 0.25 * np.ptp(w, axis=0).max() / max(float(np.abs(cmd).max()), 1e-12)
        ax.quiver(pts[:, 0], pts[:, 1], cmd[:, 0] * scale, cmd[:, 1] * scale, angles="xy", scale_units="xy",
                  scale=1.0, color="C3", width=0.006)
    span = max(np.ptp(w, axis=0).max(), np.ptp(pts, axis=0).max(), 1e-3) * 0.75
    c = w.mean(axis=0)
    ax.set_xlim(c[0] - span, c[0] + span)
    ax.set_ylim(c[1] - span, c[1] + span)
    ax.set_aspect("equal")
    ax.axis("off")
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()
