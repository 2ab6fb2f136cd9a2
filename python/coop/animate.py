"""Animations of a run: :func:`animate` writes a GIF (Pillow, which ships with matplotlib) or an
MP4 (ffmpeg, when it is on the PATH), drawn headless with matplotlib's Agg canvas (no pyplot, no
display). :func:`frame` draws one sample as an RGB array, the same picture.

What a frame shows, and from which arrays (T samples, n robots; ``i`` the frame's sample):

- the load's outline and heading (body-frame +x, red), from ``scenario["payload"]["shape"]``
  placed at ``payload.pose[i]``; the path of the centre of mass so far, ``payload.com[:i+1]``;
- the robots' points ``robots.pos[i]`` (manipulators: the tool tips), blue, grey once
  ``robots.alive[i]`` says a robot crashed;
- ``forces``: each live robot's force ``robots.force[i]`` as an arrow from its point (for
  manipulators that column is the wrist wrench's force), one scale for the whole run (the
  largest live force drawn as long as the load's circumradius, as in :mod:`coop.viewer`);
- ``arms``: every arm's base, joints and tip, ``arms.points[i]`` (manipulator runs);
- ``estimates``: each live robot's estimate of the centre of mass C, from the algorithm's
  registry entry (``Entry.points``; e.g. ``franchi``: p_Ci − ẑ_i − ẑ_C from the probes,
  ``el_observer``: each robot's reading of the load point) — purple crosses, beside the true
  C, ``payload.com[i]`` (black +). NaN estimates (not yet formed; crashed robots) are not
  drawn. Algorithms whose entry has no ``points`` get no such layer;
- the communication graph, ``meta["graph_edges"]``, between the robots' points: a grey line per
  link; red dashed while a scheduled ``channel.link_failures`` entry holds it down at ``t[i]``;
  grey dotted once one of its robots crashed;
- ``network`` (channel ``network``): the counters are per robot, not per link, so what is drawn
  is per robot: over the frame's interval (since the previous frame's sample; the first frame:
  since the start), a link is drawn green when one of its two robots sent messages
  (``msgs_sent`` rose), and a robot whose sent messages were dropped (``msgs_dropped`` rose,
  counted by the sender: loss, a link down, a byte budget, a crashed receiver) gets a red ring;
- the time ``t[i]`` and the number of crashed robots.

The axis limits are fixed for the whole run (every frame's load, robots, arms and arrows fit),
so the load visibly moves. The layers ``forces``, ``estimates``, ``network`` and ``arms`` are
drawn when recorded (``None``, the default), required (``True``: an error naming the record
channel when it is not) or left out (``False``). ``payload`` and ``robots`` are always needed.
"""

from __future__ import annotations

import math
import os
import pathlib
import uuid
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.artist import Artist

from .errors import NotRecorded, ScenarioError, _number, _whole
from .plot import _to_world, outline_in_body

if TYPE_CHECKING:
    from .result import Result

#: The default frame rate never leaves this range: real time when it falls inside.
FPS_MIN, FPS_MAX = 1.0, 30.0
#: A GIF holds every frame in memory until it is written (~0.2 MB each at 480 px, 256 colours): above this
#: many, :func:`animate` asks for a larger ``every`` (or ``max_frames=None``).
MAX_GIF_FRAMES = 1000
#: The channels every animation needs (``payload.pose``, ``payload.com``, ``robots.pos``).
REQUIRED_CHANNELS = ("payload", "robots")
WRITERS = {".gif": "pillow", ".mp4": "ffmpeg"}

# Colours (matplotlib's tab10 cycle, as the standard figures use).
_ROBOT, _CRASHED, _FORCE, _ESTIMATE = "C0", "0.6", "C1", "C4"
_LINK, _LINK_USED, _DROP = "0.75", "C2", "red"


# ---- arguments ------------------------------------------------------------------------------

# The builders' readers (coop.errors): a ScenarioError, a ValueError, naming the argument.

def _check_every(every: Any) -> int:
    return _whole("every", every, low=1)


def _check_fps(fps: Any) -> float | None:
    if fps is None:
        return None
    v = _number("fps", fps)
    if not (math.isfinite(v) and v > 0):
        raise ScenarioError("fps", f"must be finite and > 0 (frames per second) or None, got {fps!r}")
    return v


def _check_size(size_px: Any) -> int:
    v = _whole("size_px", size_px, low=None)
    if not 160 <= v <= 4096:
        raise ScenarioError("size_px", f"must be in [160, 4096] (the frame's width in pixels), got {v}")
    return v


def writer_name(path: str | pathlib.Path) -> str:
    """The matplotlib writer for ``path``, chosen by its suffix: ``"pillow"`` for ``.gif``,
    ``"ffmpeg"`` for ``.mp4``. Raises before anything is drawn: ValueError for another suffix,
    RuntimeError for an ``.mp4`` when ffmpeg is not on the PATH (the CLI checks this before
    the run)."""
    from matplotlib import animation

    p = pathlib.Path(path)
    suffix = p.suffix.lower()
    if suffix not in WRITERS:
        got = f"a {p.suffix!r} suffix" if p.suffix else "no suffix"
        raise ValueError(f"{p}: cannot write an animation with {got}; use .gif (Pillow) or .mp4 (ffmpeg)")
    name = WRITERS[suffix]
    if name == "ffmpeg" and not animation.writers.is_available("ffmpeg"):
        raise RuntimeError(f"{p}: ffmpeg not found; use .gif or install ffmpeg")
    return name


def frame_samples(samples: int, every: int) -> np.ndarray:
    """The recorded samples drawn, one every ``every`` from the first: ceil(samples / every)
    frames (the last sample is drawn when ``every`` divides samples − 1)."""
    return np.arange(0, samples, _check_every(every))


def _sample_dt(t: np.ndarray) -> float | None:
    """The recording's interval (s): the median, since the last instant is kept off the grid."""
    if len(t) < 2:
        return None
    dt = float(np.median(np.diff(t)))
    return dt if dt > 0 else None


def default_fps(t: np.ndarray, every: int) -> float:
    """Real time — one frame per ``every`` recorded intervals, 1 / (every · Δt) frames per
    second — clipped to [FPS_MIN, FPS_MAX]: a finely sampled run plays slowed down to 30 fps
    (GIF viewers do not show faster frames faithfully), a coarse one sped up to 1 fps.

    A GIF holds each frame's delay in whole centiseconds (:func:`_gif_delay_ms`): it plays in
    exact real time when every · Δt is a multiple of 0.01 s, else at the nearest delay (the
    30 fps cap: 30 ms, 33⅓ fps). An MP4 takes the rate as it is."""
    dt = _sample_dt(np.asarray(t))
    if dt is None:
        return FPS_MIN
    return float(np.clip(1.0 / (_check_every(every) * dt), FPS_MIN, FPS_MAX))


def suggest_every(sample_dt: float | None, samples: int, frame_s: float = 0.1,
                  max_frames: int = MAX_GIF_FRAMES) -> int:
    """A frame per ``frame_s`` of simulated time (at least every sample: ``sample_dt`` is the
    recording's interval), and no more than ``max_frames`` frames over ``samples`` samples: the
    CLI's default for ``--every`` (which knows both from the scenario before it runs)."""
    every = 1 if not sample_dt or sample_dt <= 0 else max(1, round(frame_s / sample_dt))
    return max(every, math.ceil(samples / max_frames))


# ---- what is drawn ---------------------------------------------------------------------------

def _column(res: Result, group: str, field: str, channel: str) -> np.ndarray:
    try:
        return np.asarray(getattr(getattr(res, group), field))
    except NotRecorded:
        raise NotRecorded(f"the animation needs {group}.{field}, which was not recorded: add '{channel}' to the "
                          "scenario's record.channels") from None


def _optional(res: Result, want: bool | None, group: str, field: str, channel: str) -> np.ndarray | None:
    """A layer's array: None when not wanted, or not recorded and not asked for explicitly."""
    if want is False:
        return None
    try:
        return np.asarray(getattr(getattr(res, group), field))
    except NotRecorded:
        if want:
            raise NotRecorded(f"{channel}=True needs {group}.{field}, which was not recorded: add '{channel}' to "
                              "the scenario's record.channels") from None
        return None


def _estimates(res: Result, want: bool | None) -> tuple[np.ndarray, str] | None:
    """The algorithm's estimates of C (its registry entry's ``points``) and their label."""
    if want is False:
        return None
    from .algorithms import entries, entry

    e = entry(res.algorithm)
    if e.points is None:
        if want:
            with_points = [x.kind for x in entries() if x.points]
            raise ValueError(f"estimates=True: a {res.algorithm!r} run records no position estimate to draw "
                             f"(drawn for {', '.join(with_points)})")
        return None
    points = e.estimated_points(res)
    if points is None:
        if want:
            raise NotRecorded("estimates=True needs the algorithm's estimates, which were not recorded: add "
                              "'estimates' to the scenario's record.channels")
        return None
    return np.asarray(points), e.points_label


def frame_traffic(res: Result, samples: np.ndarray) -> dict[str, np.ndarray] | None:
    """Messages each robot sent and had dropped over each frame's interval, (frames, n) each
    (``msgs_sent``, ``msgs_dropped``): the cumulative ``network.series`` at the frame's sample
    minus that at the previous frame's (the first frame: since the start), so that nothing
    between two frames is missed. None when the network channel was not recorded."""
    try:
        series = res.network.series
    except NotRecorded:
        return None
    fields = res.network.fields
    s = np.asarray(series)[samples].astype(np.int64)
    d = np.diff(s, axis=0, prepend=np.zeros_like(s[:1]))
    return {k: d[:, :, fields.index(k)] for k in ("msgs_sent", "msgs_dropped")}


@dataclass
class _Run:
    """The arrays a frame is drawn from, read (and checked) once."""

    t: np.ndarray
    pose: np.ndarray
    com: np.ndarray
    pos: np.ndarray
    alive: np.ndarray
    body: np.ndarray
    edges: np.ndarray
    failures: list[tuple[int, int, float, float]]
    force: np.ndarray | None
    arms: np.ndarray | None
    estimates: tuple[np.ndarray, str] | None
    traffic: dict[str, np.ndarray] | None


def _read(res: Result, samples: np.ndarray, forces: bool | None, estimates: bool | None, network: bool | None,
          arms: bool | None) -> _Run:
    pose = _column(res, "payload", "pose", "payload")
    com = _column(res, "payload", "com", "payload")
    pos = _column(res, "robots", "pos", "robots")
    traffic = frame_traffic(res, samples) if network is not False else None
    if network and traffic is None:
        raise NotRecorded("network=True needs network.series, which was not recorded: add 'network' to the "
                          "scenario's record.channels")
    edges = np.asarray(res.meta.get("graph_edges") or np.zeros((0, 2)), dtype=np.int64).reshape(-1, 2)
    failures = [(int(f["a"]), int(f["b"]), float(f["t0_s"]), float(f["t1_s"]))
                for f in (res.scenario.get("channel") or {}).get("link_failures", [])]
    return _Run(t=np.asarray(res.t), pose=pose, com=com, pos=pos, alive=np.asarray(res.robots.alive, dtype=bool),
                body=outline_in_body(res.scenario["payload"]["shape"]), edges=edges, failures=failures,
                force=_optional(res, forces, "robots", "force", "forces"),
                arms=_optional(res, arms, "arms", "points", "arms"), estimates=_estimates(res, estimates),
                traffic=traffic)


def _size(run: _Run) -> float:
    """The load's size (m): the longest side of its outline's bounding box."""
    return float(np.ptp(run.body, axis=0).max()) or 1.0


def _force_scale(body: np.ndarray, force: np.ndarray, alive: np.ndarray) -> float:
    """Metres of arrow per newton, one for the whole run: its largest finite force of a live
    robot (``force`` (…, 2) where ``alive`` (…)) is drawn as long as the load's circumradius,
    the farthest point of its outline ``body`` from the body-frame origin; 0 when every such
    force is zero. The one rule of the animation and of the rerun recording (:mod:`coop.viewer`),
    so that the two draw a run's arrows alike."""
    norms = np.hypot(force[..., 0], force[..., 1])
    top = float(np.max(norms[alive & np.isfinite(norms)], initial=0.0))
    radius = float(np.max(np.hypot(body[:, 0], body[:, 1])))
    return radius / top if top > 0 else 0.0


def _bounds(run: _Run, samples: np.ndarray, scale: float) -> tuple[float, float, float, float]:
    """x0, x1, y0, y1 covering every frame's load, robots, arms and force arrows, padded."""
    pts = [_to_world(run.body, run.pose[i]) for i in samples]
    pts += [run.pos[samples].reshape(-1, 2), run.com[: samples[-1] + 1]]  # the path of C: every sample
    if run.arms is not None:
        pts.append(run.arms[samples].reshape(-1, 2))
    if scale > 0 and run.force is not None:
        pts.append((run.pos[samples] + scale * run.force[samples]).reshape(-1, 2))
    p = np.concatenate(pts)
    p = p[np.isfinite(p).all(axis=1)]
    if not len(p):
        raise ValueError("nothing to draw: every recorded load pose and robot position is NaN")
    lo, hi = p.min(axis=0), p.max(axis=0)
    pad = 0.06 * float(max(hi - lo)) + 0.05 * _size(run)
    return float(lo[0] - pad), float(hi[0] + pad), float(lo[1] - pad), float(hi[1] + pad)


def _decimals(t: np.ndarray) -> int:
    """Enough decimals that no two frames' time labels are the same."""
    if len(t) < 2:
        return 2
    step = float(np.min(np.diff(t)))
    return int(np.clip(math.ceil(-math.log10(step) - 1e-9), 0, 6)) if step > 0 else 6


def _fit(x0: float, x1: float, y0: float, y1: float, ratio: float) -> tuple[float, float, float, float]:
    """The limits widened about their centre so that height / width = ``ratio`` (the axes box's):
    equal scales on both axes, without matplotlib re-fitting them at draw time."""
    dx, dy = x1 - x0, y1 - y0
    if dy < dx * ratio:
        c, dy = (y0 + y1) / 2, dx * ratio
        y0, y1 = c - dy / 2, c + dy / 2
    else:
        c, dx = (x0 + x1) / 2, dy / ratio
        x0, x1 = c - dx / 2, c + dx / 2
    return x0, x1, y0, y1


def _handles(run: _Run, samples: np.ndarray, forces: bool) -> list[Any]:
    """The legend: one entry per layer that this animation draws."""
    from matplotlib.lines import Line2D

    def line(label: str, color: str, **kw: Any) -> Line2D:
        return Line2D([], [], color=color, label=label, **kw)

    def mark(label: str, color: str, marker: str, **kw: Any) -> Line2D:
        return Line2D([], [], ls="", marker=marker, color=color, label=label, **kw)

    h = [line("load", "0.2", lw=1.2), line("path of C", "0.5", lw=0.8), mark("robot", _ROBOT, "o", ms=5)]
    if not run.alive[samples].all():
        h.append(mark("crashed", _CRASHED, "o", ms=5))
    if forces:
        h.append(line("force", _FORCE, lw=1.5))
    if run.arms is not None:
        h.append(line("arm", "0.35", lw=1.2, marker="s", ms=4))
    if run.estimates is not None:
        h += [mark(run.estimates[1], _ESTIMATE, "x", ms=5), mark("true C", "k", "+", ms=8)]
    if len(run.edges):
        h.append(line("link", _LINK, lw=0.8))
        if run.traffic is not None:
            h.append(line("link, robot sent", _LINK_USED, lw=1.0))
        if run.failures:
            h.append(line("link down", _DROP, lw=1.0, ls="--"))
    if run.traffic is not None and bool((run.traffic["msgs_dropped"] > 0).any()):
        h.append(mark("msgs dropped", _DROP, "o", ms=8, mfc="none"))
    return h


class _Backdrop(Artist):
    """Pixels saved from an earlier draw of the same canvas, put back first on every draw."""

    def __init__(self, region: Any) -> None:
        super().__init__()
        self._region = region
        self.set_zorder(-1)

    def draw(self, renderer: Any) -> None:
        renderer.restore_region(self._region)


class _Scene:
    """The figure and its artists, built once; :meth:`show` moves them to a frame.

    The static part (axes, ticks, labels, title, legend) is drawn once into an image that every
    frame shows behind the data: text is most of the cost of drawing a frame (~8× the rest), and
    the writers redraw the whole figure for each frame."""

    def __init__(self, res: Result, run: _Run, samples: np.ndarray, size_px: int) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.collections import LineCollection
        from matplotlib.figure import Figure

        self.run, self.samples = run, samples
        self.scale = 0.0 if run.force is None else _force_scale(run.body, run.force[samples], run.alive[samples])
        self.label_fmt = f"t = {{:.{_decimals(run.t[samples])}f}} s"
        n = run.pos.shape[1]
        dot = 16.0 if n <= 60 else max(2.0, 16.0 * math.sqrt(60.0 / n))
        handles = _handles(run, samples, self.scale > 0)

        # The layout is designed at 480 px wide (margins in those pixels, fonts in points) and
        # scaled to size_px by the dpi. The axes box has the data's aspect, clipped to 1:2 … 1:1.
        x0, x1, y0, y1 = _bounds(run, samples, self.scale)
        ncol = 3
        width, left, right, top, bottom = 480, 56, 12, 26, 52 + 14 * math.ceil(len(handles) / ncol)
        ax_w = width - left - right
        ax_h = round(ax_w * float(np.clip((y1 - y0) / (x1 - x0), 0.5, 1.0)))
        height = ax_h + top + bottom
        dpi = 100.0 * size_px / width
        # Even pixel sizes, as video codecs (h264's 4:2:0) need: a writer would otherwise resize
        # the figure. + 1e-3: the canvas truncates inches × dpi to whole pixels.
        w_px, h_px = size_px // 2 * 2, round(height * size_px / width / 2) * 2
        fig = Figure(figsize=((w_px + 1e-3) / dpi, (h_px + 1e-3) / dpi), dpi=dpi)
        FigureCanvasAgg(fig)
        ax = fig.add_axes((left / width, bottom / height, ax_w / width, ax_h / height))
        x0, x1, y0, y1 = _fit(x0, x1, y0, y1, ax_h / ax_w)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal", adjustable="box")  # the limits already fit the box: nothing moves
        ax.set_xlabel("x (m)", fontsize=8)
        ax.set_ylabel("y (m)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_title(f"{res.scenario.get('name') or res.algorithm} ({res.algorithm}, n = {n})", fontsize=9)
        legend = fig.legend(handles=handles, loc="lower center", ncol=ncol, fontsize=7, frameon=False)
        self.fig, self.ax = fig, ax

        self.links = {k: LineCollection([], colors=c, linewidths=w, linestyles=s, zorder=1)
                      for k, c, w, s in (("up", _LINK, 0.8, "solid"), ("used", _LINK_USED, 1.0, "solid"),
                                         ("down", _DROP, 1.0, "dashed"), ("dead", _LINK, 0.8, "dotted"))}
        for lc in self.links.values():
            ax.add_collection(lc)
        (self.outline,) = ax.plot([], [], color="0.2", lw=1.2, zorder=2)
        (self.trail,) = ax.plot([], [], color="0.5", lw=0.8, zorder=2)
        (self.heading,) = ax.plot([], [], color="red", lw=1.0, zorder=3)
        empty = np.zeros((0, 2))
        self.arm_lines = self.arm_bases = None
        if run.arms is not None:
            (self.arm_lines,) = ax.plot([], [], color="0.35", lw=1.2, marker="o", ms=2.5, zorder=3)
            self.arm_bases = ax.scatter(empty[:, 0], empty[:, 1], s=30, marker="s", c="0.35", zorder=3)
        # zorder 4.5: over the tails of the arrows (4).
        self.robots = ax.scatter(run.pos[0, :, 0], run.pos[0, :, 1], s=dot, zorder=4.5, linewidths=0)
        self.rings = ax.scatter(empty[:, 0], empty[:, 1], s=dot * 4, facecolors="none", edgecolors=_DROP,
                                linewidths=1.0, zorder=5)
        self.arrows = None
        if self.scale > 0:
            zero = np.ma.masked_all(n)
            self.arrows = ax.quiver(run.pos[0, :, 0], run.pos[0, :, 1], zero, zero, angles="xy", scale_units="xy",
                                    scale=1.0, color=_FORCE, width=0.004, zorder=4)
        self.est = self.true_c = None
        if run.estimates is not None:
            self.est = ax.scatter(empty[:, 0], empty[:, 1], s=dot * 1.5, marker="x", c=_ESTIMATE, linewidths=1.0,
                                  zorder=6)
            (self.true_c,) = ax.plot([], [], ls="", marker="+", color="k", ms=10, mew=1.5, zorder=7)
        self.clock = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=8, zorder=10,
                             bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none", "pad": 1.5})
        dynamic = [*self.links.values(), self.outline, self.trail, self.heading, self.arm_lines, self.arm_bases,
                   self.robots, self.rings, self.arrows, self.est, self.true_c, self.clock]
        self._dynamic: list[Artist] = [a for a in dynamic if a is not None]
        self._static: list[Artist] = [legend]
        self._frozen = False

    def freeze(self) -> None:
        """Draws the static part once and keeps its pixels as a backdrop that every later draw
        starts from (one copy, no resampling); from then on a draw renders the data only. Called
        once the figure has its final size (a writer may round it to even pixels)."""
        if self._frozen:
            return
        self._frozen = True
        dynamic, static = self._dynamic, self._static
        for a in dynamic:
            a.set_visible(False)
        canvas = self.fig.canvas
        canvas.draw()
        region = canvas.copy_from_bbox(self.fig.bbox)  # type: ignore[attr-defined]
        for a in dynamic:
            a.set_visible(True)
        for a in static:
            a.set_visible(False)
        self.ax.set_axis_off()  # ticks, labels, spines and the axes' patch: in the backdrop now
        self.ax.set_title("")  # else every draw lays the ticks out again to place the (hidden) title
        self.fig.patch.set_visible(False)
        self.fig.add_artist(_Backdrop(region))

    def show(self, j: int) -> None:
        """Frame ``j``: sample ``samples[j]``."""
        run, i = self.run, int(self.samples[j])
        pose, pos, alive = run.pose[i], run.pos[i], run.alive[i]
        w = _to_world(run.body, pose)
        self.outline.set_data(w[:, 0], w[:, 1])
        h = _to_world(np.array([[0.0, 0.0], [run.body[:, 0].max(), 0.0]]), pose)
        self.heading.set_data(h[:, 0], h[:, 1])
        self.trail.set_data(run.com[: i + 1, 0], run.com[: i + 1, 1])
        self._links(j, i)
        self.robots.set_offsets(pos)
        self.robots.set_facecolor([_ROBOT if a else _CRASHED for a in alive])
        dropped = run.traffic["msgs_dropped"][j] > 0 if run.traffic is not None else np.zeros(len(pos), bool)
        self.rings.set_offsets(pos[dropped].reshape(-1, 2))
        if self.arrows is not None and run.force is not None:
            f = run.force[i] * self.scale
            hide = ~alive | ~np.isfinite(f).all(axis=1)
            self.arrows.set_offsets(pos)
            self.arrows.set_UVC(np.ma.array(f[:, 0], mask=hide), np.ma.array(f[:, 1], mask=hide))
        if self.arm_lines is not None and self.arm_bases is not None and run.arms is not None:
            a = run.arms[i]
            gaps = np.full((a.shape[0], 1, 2), np.nan)
            line = np.concatenate([a, gaps], axis=1).reshape(-1, 2)
            self.arm_lines.set_data(line[:, 0], line[:, 1])
            self.arm_bases.set_offsets(a[:, 0])
        if self.est is not None and self.true_c is not None and run.estimates is not None:
            e = run.estimates[0][i]
            self.est.set_offsets(e[alive & np.isfinite(e).all(axis=1)].reshape(-1, 2))
            self.true_c.set_data([run.com[i, 0]], [run.com[i, 1]])
        crashed = int((~alive).sum())
        self.clock.set_text(self.label_fmt.format(run.t[i]) + (f"   {crashed} crashed" if crashed else ""))

    def _links(self, j: int, i: int) -> None:
        """Sorts the graph's links into up, used (a robot sent), down (scheduled) and dead."""
        run = self.run
        if not len(run.edges):
            return
        a, b = run.edges[:, 0], run.edges[:, 1]
        seg = np.stack([run.pos[i][a], run.pos[i][b]], axis=1)
        dead = ~(run.alive[i][a] & run.alive[i][b])
        t = run.t[i]
        held = {(min(p, q), max(p, q)) for p, q, t0, t1 in run.failures if t0 <= t <= t1}
        down = np.zeros(len(a), bool)
        if held:
            down = ~dead & np.array([(min(p, q), max(p, q)) in held for p, q in run.edges.tolist()], dtype=bool)
        used = np.zeros(len(a), bool)
        if run.traffic is not None:
            sent = run.traffic["msgs_sent"][j] > 0
            used = ~dead & ~down & (sent[a] | sent[b])
        up = ~dead & ~down & ~used
        for key, mask in (("up", up), ("used", used), ("down", down), ("dead", dead)):
            self.links[key].set_segments(list(seg[mask]))

    def rgb(self) -> np.ndarray:
        """The current frame as (height, width, 3) uint8."""
        canvas = self.fig.canvas
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()  # type: ignore[attr-defined]


def _scene(res: Result, samples: np.ndarray, size_px: int, forces: bool | None, estimates: bool | None,
           network: bool | None, arms: bool | None) -> _Scene:
    return _Scene(res, _read(res, samples, forces, estimates, network, arms), samples, _check_size(size_px))


# ---- output ----------------------------------------------------------------------------------

def frame(result: Result, sample: int = -1, every: int = 1, size_px: int = 480, forces: bool | None = None,
          estimates: bool | None = None, network: bool | None = None, arms: bool | None = None) -> np.ndarray:
    """Recorded sample ``sample`` drawn as in :func:`animate` with ``every`` (the axis limits and
    the network interval are those of that animation; ``sample`` should be one of its frames),
    as (height, width, 3) uint8."""
    samples = frame_samples(len(result.t), every)
    s = range(len(result.t))[sample]  # IndexError for a sample out of range
    j = int(np.searchsorted(samples, s))
    if j >= len(samples) or samples[j] != s:
        raise ValueError(f"sample {sample} is not a frame of every={every} (frames: samples 0, {every}, …)")
    scene = _scene(result, samples, size_px, forces, estimates, network, arms)
    scene.freeze()
    scene.show(j)
    return scene.rgb()


def _gif_delay_ms(fps: float) -> int:
    """A GIF frame's delay (ms) at ``fps``: the nearest that a GIF holds, a whole number of
    centiseconds (16 bits: 10 ms … 655.35 s); a half rounds up, to the slower. Pillow takes
    milliseconds and truncates them to centiseconds (``int(duration / 10)``): given 1000 / fps,
    10.0000000002 fps (99.99… ms) would be written as 90 ms, 11 % fast."""
    return 10 * min(max(math.floor(100.0 / fps + 0.5), 1), 0xFFFF)


def _gif_writer(fps: float) -> Any:
    """matplotlib's PillowWriter, each frame reduced to 256 colours (fast octree) as it is
    grabbed rather than all at the end with Pillow's adaptive palette: ~8× less time per frame
    for that step (the writer's largest cost after drawing) and a third of the memory held."""
    from io import BytesIO

    from matplotlib.animation import PillowWriter
    from PIL import Image

    class GifWriter(PillowWriter):
        def setup(self, fig: Any, outfile: Any, dpi: float | None = None) -> None:
            super().setup(fig, outfile, dpi=dpi)
            self.images: list[Image.Image] = []

        def grab_frame(self, **savefig_kwargs: Any) -> None:
            buf = BytesIO()
            self.fig.savefig(buf, **{**savefig_kwargs, "format": "rgba", "dpi": self.dpi})
            im = Image.frombuffer("RGBA", self.frame_size, buf.getvalue(), "raw", "RGBA", 0, 1)
            self.images.append(im.convert("RGB").quantize(256, method=Image.Quantize.FASTOCTREE))

        def finish(self) -> None:
            self.images[0].save(self.outfile, save_all=True, append_images=self.images[1:],
                                duration=_gif_delay_ms(self.fps), loop=0)

    return GifWriter(fps=fps)  # type: ignore[arg-type]  # the stubs say int; a float works


def _writer(name: str, fps: float) -> Any:
    from matplotlib import animation

    if name == "pillow":
        return _gif_writer(fps)
    return animation.FFMpegWriter(fps=fps)  # type: ignore[arg-type]  # the stubs say int; ffmpeg takes a float


def animate(result: Result, path: str | pathlib.Path, every: int = 1, fps: float | None = None, size_px: int = 480,
            forces: bool | None = None, estimates: bool | None = None, network: bool | None = None,
            arms: bool | None = None, max_frames: int | None = MAX_GIF_FRAMES) -> pathlib.Path:
    """Writes ``result`` as an animation to ``path`` and returns it: one frame every ``every``
    recorded samples (ceil(samples / every) frames, from t = 0), ``size_px`` wide (rounded down to
    an even number, as video codecs need).

    ``path`` ends in ``.gif`` (Pillow) or ``.mp4`` (ffmpeg, which must be on the PATH: otherwise
    a RuntimeError); any other suffix is a ValueError. ``fps`` defaults to real time,
    1 / (every · recording interval), clipped to [1, 30] (:func:`default_fps`); a GIF plays it
    at the nearest frame delay it holds, a multiple of 10 ms. A GIF of more
    than ``max_frames`` frames is refused (Pillow holds every frame until it writes the file):
    raise ``every`` or pass ``max_frames=None``. Every argument and the path are checked before
    anything is drawn; the file appears only once complete (written beside it, then renamed).
    What is drawn, and from which arrays: see :mod:`coop.animate`; a channel it needs and the
    run did not record raises :class:`coop.NotRecorded` naming it."""
    p = pathlib.Path(path)
    every = _check_every(every)
    fps = _check_fps(fps)
    size_px = _check_size(size_px)
    if max_frames is not None:
        max_frames = _whole("max_frames", max_frames, low=1)
    name = writer_name(p)
    parent = p.parent if str(p.parent) else pathlib.Path(".")
    if not parent.is_dir():
        raise FileNotFoundError(f"{p}: directory {parent} does not exist")
    if p.is_dir():
        raise IsADirectoryError(f"{p}: is a directory, give a file name")
    samples = frame_samples(len(result.t), every)
    if name == "pillow" and max_frames is not None and len(samples) > max_frames:
        least = math.ceil(len(result.t) / max_frames)
        raise ValueError(f"every={every} makes {len(samples)} GIF frames, more than max_frames={max_frames}: pass "
                         f"every ≥ {least} (or max_frames=None, or an .mp4)")
    rate = default_fps(result.t, every) if fps is None else fps
    scene = _scene(result, samples, size_px, forces, estimates, network, arms)
    _write(scene, _writer(name, rate), p)
    return p


def _write(scene: _Scene, writer: Any, p: pathlib.Path) -> None:
    """Every frame into a temporary file beside ``p`` (same suffix: Pillow and ffmpeg choose the
    format by it), renamed to ``p`` once complete; removed if drawing fails."""
    tmp = p.with_name(f".{p.stem}.{os.getpid()}-{uuid.uuid4().hex[:8]}{p.suffix}")
    try:
        with writer.saving(scene.fig, tmp, dpi=scene.fig.dpi):  # the backdrop's pixels
            scene.freeze()
            for j in range(len(scene.samples)):
                scene.show(j)
                writer.grab_frame()
        os.replace(tmp, p)
    finally:
        tmp.unlink(missing_ok=True)


__all__ = ["FPS_MAX", "FPS_MIN", "MAX_GIF_FRAMES", "REQUIRED_CHANNELS", "animate",
           "default_fps", "frame", "frame_samples", "frame_traffic", "suggest_every", "writer_name"]
