"""A run as a rerun recording (``.rrd``): :meth:`coop.Result.to_rerun`.

A figure shows a few instants and an animation one view at a time; a long run (10⁴ samples, a
team of many robots, estimates that converge at different times) is easier to read in the
rerun viewer, where the scene and every time series share one time cursor. Everything is sent
column-wise (one ``send_columns`` per entity, not one call per sample; only the payload's
outline is placed pose by pose), so 10⁴ samples take under a second. The file is written
headless: no viewer is spawned, nothing goes over a network. Open it with ``rerun run.rrd``;
entity paths are in :func:`to_rerun` and docs/viewer.md. Needs the ``viewer`` extra
(``pip install 'coop[viewer]'``): rerun-sdk ≥ 0.23, the first with ``TimeColumn``, ``Scalars``
and ``SeriesLines``.
"""

from __future__ import annotations

import math
import os
import pathlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import NotRecorded, ScenarioError, _number, _whole
from .plot import _to_world, outline_in_body

if TYPE_CHECKING:
    import rerun as rr
    import rerun.blueprint as rrb

#: matplotlib's tab10 as rerun's 0xRRGGBBAA: robot i is drawn, and its series coloured, with
#: entry i mod 10, as in coop's figures.
PALETTE = (0x1F77B4FF, 0xFF7F0EFF, 0x2CA02CFF, 0xD62728FF, 0x9467BDFF,
           0x8C564BFF, 0xE377C2FF, 0x7F7F7FFF, 0xBCBD22FF, 0x17BECFFF)
#: A crashed robot (``robots.alive`` false): its point, force arrow and arm.
CRASHED = 0x50505080
#: The truth series, drawn beside the robots' coloured estimates.
TRUTH = 0xF0F0F0FF
PAYLOAD = 0xC8C8C8FF
HEADING = 0xE03030FF
COM = 0xFFD700FF

_NEEDS = "Result.to_rerun needs the rerun SDK: pip install 'coop[viewer]'"


def to_rerun(result: Any, path: str | pathlib.Path, *, application_id: str = "coop",
             recording_id: str | None = None, every: int = 1, robots: Sequence[int] | None = None,
             force_scale_m_per_n: float | None = None) -> pathlib.Path:
    """Writes ``result`` to ``path`` (an ``.rrd`` file in an existing, writable directory; an
    existing file is replaced) and returns it as a Path. Only what the run recorded is written:
    a channel not recorded leaves its entities out (``info`` lists what is there).

    Timelines, on every row: ``t_s`` (simulation time: ``result.t``, to the nanosecond) and
    ``sample`` (the index into ``result.t``). Instance ``i`` of a multi-robot entity is robot ``i``. Scene
    coordinates are rerun's float32 (7 significant digits: 0.1 mm at 1 km from the origin);
    the time series keep float64.

    Scene (2-D, world frame, m):

    - ``world/payload/outline`` LineStrips2D: the payload's closed outline
      (:func:`coop.plot.outline_in_body` placed at ``payload.pose``);
    - ``world/payload/origin`` Points2D: the body-frame origin, ``payload.pose[:, :2]``;
    - ``world/payload/heading`` Arrows2D: from that origin along the body's x axis;
    - ``world/payload/com`` Points2D: ``payload.com`` (load plus robots);
    - ``world/robots`` Points2D: ``robots.pos``, robot i in palette colour i, grey once crashed
      (``robots.alive`` false);
    - ``world/robots/force`` Arrows2D at ``robots.pos``: ``robots.force`` ×
      ``force_scale_m_per_n`` (default: the largest force of a live robot drawn as long as the
      payload's circumradius, as in :mod:`coop.animate`; ``info`` says the scale);
    - ``world/arms/robot_<i>`` LineStrips2D: manipulator i from base to tip (``arms.points``).

    Time series (Scalars, one series per component, named and coloured by a static
    SeriesLines):

    - ``payload/pose`` (x, y m; θ rad) and ``payload/twist`` (v_x, v_y m/s; ω rad/s);
    - ``robots/alive``: how many robots are alive;
    - ``estimates/<name>/robot_<i>``: ``result.estimates[name][:, i, :]``, every component
      (series ``robot_<i>``, or ``robot_<i>[k]`` for a vector), in robot i's colour;
    - ``truth/<name>``: ``result.truth[name]`` of the team, (T, w), or constant, (w,) drawn
      over the whole run; ``truth/<name>/robot_<i>`` per robot, (T, n, w) or constant (n, w).
      (A 2-D truth is read as (T, w) when its first axis has len(result.t) entries, else as
      (n, w).) The blueprint plots each beside the estimate of the same name;
    - ``network/<field>/robot_<i>``: ``result.network.series[:, i, k]``, the cumulative
      counter ``field = result.network.fields[k]`` (msgs_sent, bytes_sent, …), when the
      ``network`` channel was recorded;
    - ``info``: a static TextDocument (algorithm, team, samples, force scale, warnings).

    ``every`` writes one recorded sample in ``every`` (and always the last); ``robots`` limits
    the per-robot series (estimates, per-robot truth, network) to those ids, for large teams
    (the scene shows every robot). The default blueprint puts the scene beside one plot per
    estimate (with its truth), the payload's, the team's and one per network counter.

    Raises ImportError without the SDK, ValueError/FileNotFoundError/PermissionError (naming
    ``path``) for a path it cannot write, and RuntimeError when rerun is disabled (``RERUN=off``),
    which would otherwise write nothing."""
    rerun = _import_rerun()
    out = _checked_path(path)
    rows = _rows(len(result.t), every)
    ids = _robot_ids(result.n, robots)
    scale = _checked_scale(force_scale_m_per_n)
    rec = rerun.RecordingStream(application_id, recording_id=recording_id)
    if not rerun.is_enabled(recording=rec):
        raise RuntimeError(f"{str(out)!r} not written: rerun logging is disabled (is RERUN=off set?)")
    rerun.save(out, default_blueprint=_blueprint(result), recording=rec)
    try:
        w = _Writer(rec, rows, _indexes(result.t, rows))
        _payload(w, result)
        _robots(w, result, scale)
        _arms(w, result)
        _payload_series(w, result)
        _estimates(w, result, ids)
        _truth(w, result, ids)
        _network(w, result, ids)
        _info(w, result)
    except BaseException:
        rerun.disconnect(recording=rec)
        out.unlink(missing_ok=True)  # half a recording would open as if it were the run
        raise
    rerun.disconnect(recording=rec)  # flushes and closes the file
    return out


def _import_rerun() -> Any:
    try:
        import rerun
    except ImportError as e:
        raise ImportError(_NEEDS) from e
    return rerun


def _checked_path(path: str | pathlib.Path) -> pathlib.Path:
    """``path`` as a Path, refused before anything is sent: rerun's file sink reports a path it
    cannot open on its own thread, after the data has been handed over."""
    p = pathlib.Path(path)
    if p.suffix.lower() != ".rrd":
        raise ValueError(f"{str(p)!r}: a rerun recording is an '.rrd' file, got suffix {p.suffix!r}")
    if p.is_dir():
        raise IsADirectoryError(f"{str(p)!r} is a directory, not an '.rrd' file")
    if not p.parent.is_dir():
        raise FileNotFoundError(f"{str(p)!r}: its directory {str(p.parent)!r} does not exist")
    if not os.access(p.parent, os.W_OK | os.X_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise PermissionError(f"{str(p)!r}: not writable")
    return p


# The arguments are read by the builders' readers (coop.errors): a ScenarioError, a ValueError,
# naming the argument.

def _rows(samples: int, every: int) -> np.ndarray:
    """Indices into ``result.t`` to write: every ``every``-th, and the last."""
    every = _whole("every", every, low=1)
    if samples == 0:
        return np.zeros(0, dtype=np.int64)
    return np.unique(np.r_[np.arange(0, samples, every), samples - 1]).astype(np.int64)


def _robot_ids(n: int, robots: Sequence[int] | None) -> list[int]:
    if robots is None:
        return list(range(n))
    ids = [_whole(f"robots[{k}]", r, low=None) for k, r in enumerate(robots)]
    bad = [r for r in ids if not 0 <= r < n]
    if bad:
        raise ScenarioError("robots", f"{bad} are not ids of this team's robots (0 … {n - 1})")
    return sorted(set(ids))


def _checked_scale(scale: float | None) -> float | None:
    """The arrows' m per N, or None to derive it from the run."""
    if scale is None:
        return None
    v = _number("force_scale_m_per_n", scale)
    if not (math.isfinite(v) and v > 0):
        raise ScenarioError("force_scale_m_per_n", f"must be a positive number (m per N), got {scale!r}")
    return v


def _indexes(t: np.ndarray, rows: np.ndarray) -> list[rr.TimeColumn]:
    """The two timelines. rerun keeps durations in integer nanoseconds: they are rounded here
    (rerun 0.23 truncated seconds × 1e9, putting 2.05 s at 2.049999999 s)."""
    import rerun as rr

    ns = np.round(np.asarray(t, dtype=np.float64)[rows] * 1e9).astype(np.int64)
    return [rr.TimeColumn("t_s", duration=ns.astype("timedelta64[ns]")), rr.TimeColumn("sample", sequence=rows)]


def _recorded(channel: Any, name: str) -> np.ndarray | None:
    """``channel.<name>``, or None when its channel was not recorded."""
    try:
        return getattr(channel, name)
    except NotRecorded:
        return None


def _part(name: str) -> str:
    """A name as one entity-path part (a '/' or a space in it would split or break the path)."""
    import rerun as rr

    return rr.escape_entity_path_part(str(name))


def _robot_colors(alive: np.ndarray) -> np.ndarray:
    """(rows, n) 0xRRGGBBAA: the robot's palette colour while alive, grey once crashed."""
    own = np.array(PALETTE, dtype=np.uint32)[np.arange(alive.shape[1]) % len(PALETTE)]
    return np.where(alive, own[None, :], np.uint32(CRASHED)).astype(np.uint32)


def _component_names(prefix: str, width: int) -> list[str]:
    return [prefix] if width == 1 else [f"{prefix}[{k}]" for k in range(width)]


@dataclass
class _Writer:
    """The stream and the rows being written, and what has been: every entity goes through
    :meth:`columns`, on the same two time columns."""

    rec: rr.RecordingStream
    rows: np.ndarray
    idx: list[rr.TimeColumn]
    entities: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def columns(self, entity: str, columns: Any) -> None:
        import rerun as rr

        rr.send_columns(entity, indexes=self.idx, columns=columns, recording=self.rec)
        self.entities.append(entity)

    def fill(self, color: int) -> np.ndarray:
        """One colour per row: a colour column as long as the others of a ``columns`` call."""
        return np.full(len(self.rows), color, dtype=np.uint32)

    def series(self, entity: str, values: np.ndarray, names: Sequence[str], color: int,
               width: float | None = None) -> None:
        """A Scalars entity, values (rows, k), its k series named and coloured (static)."""
        import rerun as rr

        v = np.asarray(values, dtype=np.float64).reshape(len(self.rows), -1)
        if v.shape[1] != len(names):
            raise ValueError(f"{entity}: {v.shape[1]} components for {len(names)} names")
        lines = rr.SeriesLines(names=list(names), colors=np.full(len(names), color, dtype=np.uint32),
                               widths=None if width is None else [width] * len(names))
        rr.log(entity, lines, static=True, recording=self.rec)
        self.columns(entity, rr.Scalars.columns(scalars=v))


# --- the scene -------------------------------------------------------------------------------

def _outline_world(body: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """The body-frame outline (k, 2) at every pose (rows, 3), (rows, k, 2): placed pose by pose
    with :func:`coop.plot._to_world`, as the figures and the animation place it (~10 µs a pose:
    0.07 s of the franchi run's 7 501)."""
    out = np.empty((len(pose), *body.shape))
    for r, p in enumerate(pose):
        out[r] = _to_world(body, p)
    return out


def _payload(w: _Writer, res: Any) -> None:
    import rerun as rr

    pose = _recorded(res.payload, "pose")
    if pose is not None:
        pose = np.asarray(pose, dtype=np.float64)[w.rows]
        body = outline_in_body(res.scenario["payload"]["shape"])
        w.columns("world/payload/outline",
                  rr.LineStrips2D.columns(strips=_outline_world(body, pose), colors=w.fill(PAYLOAD)))
        w.columns("world/payload/origin", rr.Points2D.columns(positions=pose[:, :2], colors=w.fill(PAYLOAD)))
        reach = float(body[:, 0].max())
        heading = reach * np.c_[np.cos(pose[:, 2]), np.sin(pose[:, 2])]
        w.columns("world/payload/heading",
                  rr.Arrows2D.columns(origins=pose[:, :2], vectors=heading, colors=w.fill(HEADING)))
    com = _recorded(res.payload, "com")
    if com is not None:
        w.columns("world/payload/com",
                  rr.Points2D.columns(positions=np.asarray(com, dtype=np.float64)[w.rows], colors=w.fill(COM)))


def _robots(w: _Writer, res: Any, force_scale: float | None) -> None:
    """Robots as points and their forces as arrows: n instances a row, so a column of rows·n
    values partitioned into rows of n."""
    import rerun as rr

    pos = _recorded(res.robots, "pos")
    if pos is None:
        return
    n = res.n
    p = np.asarray(pos, dtype=np.float64)[w.rows].reshape(-1, 2)
    alive = np.asarray(res.robots.alive, dtype=bool)[w.rows]
    colors = _robot_colors(alive).reshape(-1)
    lengths = np.full(len(w.rows), n, dtype=np.int64)
    w.columns("world/robots", rr.Points2D.columns(positions=p, colors=colors).partition(lengths))
    force = _recorded(res.robots, "force")
    if force is None:
        return
    f = np.asarray(force, dtype=np.float64)[w.rows].reshape(-1, 2)
    scale = force_scale
    if scale is None:
        from .animate import _force_scale  # the animation's rule, so that the two draw alike

        body = outline_in_body(res.scenario["payload"]["shape"])
        scale = _force_scale(body, f, alive.reshape(-1)) or 1.0  # 1: every force is zero
    w.columns("world/robots/force",
              rr.Arrows2D.columns(origins=p, vectors=f * scale, colors=colors).partition(lengths))
    w.notes.append(f"force arrows: {scale:.4g} m per N")


def _arms(w: _Writer, res: Any) -> None:
    """Each manipulator as one strip, base to tip. Its joints past the tip are NaN in every
    sample (they depend on its dof only), so the first sample's finite points say its length."""
    import rerun as rr

    points = _recorded(res.arms, "points")
    if points is None:
        return
    pts = np.asarray(points, dtype=np.float64)[w.rows]
    alive = np.asarray(res.robots.alive)[w.rows]
    colors = _robot_colors(alive)
    for i in range(res.n):
        keep = np.isfinite(pts[0, i, :, 0]) if len(w.rows) else np.zeros(pts.shape[2], bool)
        if keep.sum() < 2:
            continue
        w.columns(f"world/arms/robot_{i}",
                  rr.LineStrips2D.columns(strips=pts[:, i, keep], colors=colors[:, i]))


# --- time series -----------------------------------------------------------------------------

def _payload_series(w: _Writer, res: Any) -> None:
    pose = _recorded(res.payload, "pose")
    if pose is not None:
        w.series("payload/pose", np.asarray(pose)[w.rows], ["x", "y", "θ"], PAYLOAD)
    twist = _recorded(res.payload, "twist")
    if twist is not None:
        w.series("payload/twist", np.asarray(twist)[w.rows], ["v_x", "v_y", "ω"], PAYLOAD)
    alive = np.asarray(res.robots.alive)[w.rows]
    w.series("robots/alive", alive.sum(axis=1), ["alive"], PAYLOAD)


def _estimates(w: _Writer, res: Any, ids: list[int]) -> None:
    """Each estimate, (T, n, width), as one entity per robot."""
    T, n = len(res.t), res.n
    for name, a in res.estimates.items():
        a = np.asarray(a)
        if a.ndim == 2:
            a = a[:, :, None]
        if a.ndim != 3 or a.shape[:2] != (T, n):
            raise ValueError(f"estimate {name!r}: shape {a.shape}, expected ({T}, {n}, width)")
        for i in ids:
            w.series(f"estimates/{_part(name)}/robot_{i}", a[w.rows, i],
                     _component_names(f"robot_{i}", a.shape[2]), PALETTE[i % len(PALETTE)])


def _truth(w: _Writer, res: Any, ids: list[int]) -> None:
    """Each truth column: of the team, (T, w) or constant (w,); per robot, (T, n, w) or
    constant (n, w). A constant is repeated on every row, to draw as a line over the run."""
    T, n, rows = len(res.t), res.n, len(w.rows)
    for name, a in res.truth.items():
        a = np.asarray(a, dtype=np.float64)
        base = f"truth/{_part(name)}"
        if a.ndim == 1:
            w.series(base, np.broadcast_to(a, (rows, a.shape[0])), _component_names("truth", a.shape[0]), TRUTH, 2.0)
        elif a.ndim == 2 and a.shape[0] == T:
            w.series(base, a[w.rows], _component_names("truth", a.shape[1]), TRUTH, 2.0)
        elif (a.ndim == 2 and a.shape[0] == n) or (a.ndim == 3 and a.shape[:2] == (T, n)):
            for i in ids:
                v = np.broadcast_to(a[i], (rows, a.shape[1])) if a.ndim == 2 else a[w.rows, i]
                w.series(f"{base}/robot_{i}", v, _component_names(f"robot_{i} truth", a.shape[-1]), TRUTH, 2.0)
        else:
            raise ValueError(f"truth {name!r}: shape {a.shape}, expected (w,), ({T}, w), ({n}, w) or ({T}, {n}, w)")


def _network(w: _Writer, res: Any, ids: list[int]) -> None:
    """Cumulative traffic counters, one entity per counter and robot (channel ``network``)."""
    recorded = _recorded(res.network, "series")
    if recorded is None:
        return
    series = np.asarray(recorded)[w.rows]
    for k, name in enumerate(res.network.fields):
        for i in ids:
            w.series(f"network/{_part(name)}/robot_{i}", series[:, i, k], [f"robot_{i}"], PALETTE[i % len(PALETTE)])


def _info(w: _Writer, res: Any) -> None:
    import rerun as rr

    t = res.t
    groups = sorted({"/".join(e.split("/")[:2]) for e in w.entities})
    lines = [f"# {res.scenario.get('name') or res.algorithm}", "",
             f"- algorithm: `{res.algorithm}`, {res.n} robots",
             f"- samples written: {len(w.rows)} of {len(t)}, t = {t[0]:.6g} … {t[-1]:.6g} s" if len(t) else
             "- no samples",
             *(f"- {note}" for note in w.notes),
             f"- entities: {', '.join(f'`{g}`' for g in groups)}"]
    if res.cancelled:
        lines.append("- the run was cancelled before its end")
    if res.warnings:
        lines += ["", "## Warnings", "", *(f"- `{wr.code}`: {wr}" for wr in res.warnings)]
    rr.log("info", rr.TextDocument("\n".join(lines), media_type=rr.MediaType.MARKDOWN), static=True,
           recording=w.rec)


# --- layout ----------------------------------------------------------------------------------

def _blueprint(res: Any) -> rrb.Blueprint:
    """The scene beside the plots: one per estimate with its truth, then the payload's, the
    team's and the network's. Computed before anything is written (rerun takes the default
    blueprint with the file sink); a view of something not recorded stays empty."""
    import rerun.blueprint as rrb

    names = [*res.estimates, *(k for k in res.truth if k not in res.estimates)]
    estimates = [rrb.TimeSeriesView(name=str(k), origin="/",
                                    contents=[f"estimates/{_part(k)}/**", f"truth/{_part(k)}/**"]) for k in names]
    others = [rrb.TimeSeriesView(name="payload", origin="payload"),
              rrb.TimeSeriesView(name="robots alive", origin="robots")]
    if _recorded(res.network, "series") is not None:
        others += [rrb.TimeSeriesView(name=str(f), origin=f"network/{_part(f)}") for f in res.network.fields]
    plots = [rrb.Tabs(*estimates), rrb.Tabs(*others)] if estimates else [rrb.Tabs(*others)]
    return rrb.Blueprint(rrb.Horizontal(rrb.Vertical(rrb.Spatial2DView(name="scene", origin="world"),
                                                     rrb.TextDocumentView(name="info", origin="info"),
                                                     row_shares=[4, 1]),
                                        rrb.Vertical(*plots), column_shares=[1, 1]),
                         collapse_panels=False)
