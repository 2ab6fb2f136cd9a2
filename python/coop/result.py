"""A run's result: numpy arrays with documented shapes, plus the scenario and metadata.

Every recorded array is a column of the core's table (``coop_core::record::columns``, listed
by :func:`record_columns` and in :class:`Result`'s help): ``res.<group>.<field>``, shaped
(T samples, …). Beside them, ``res.estimates[name]`` is each agent's probe, (T, n, width), and
``res.truth[name]`` the plant's value of what the algorithm estimates (channel ``truth``:
(T, width), (T, n, width), or without T when constant), computed in the core.
"""

from __future__ import annotations

import copy
import json
import pathlib
import zipfile
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _coop
from .errors import NotRecorded, ResultFormatError

if TYPE_CHECKING:
    from ._coop import _RecordColumn


def record_columns() -> list[_RecordColumn]:
    """The recorder's columns, in the core's order: ``key`` (the array's name in a saved
    file), ``group`` and ``field`` (``res.<group>.<field>``), ``channel`` (``record.channels``
    entry that records it; None: always), ``shape`` of one sample (``"n"``: the team's size),
    ``dtype`` and ``doc`` (meaning, frame, unit)."""
    return _coop.record_columns()


_COLUMNS: tuple[_RecordColumn, ...] = tuple(_coop.record_columns())
#: What a result's data and a saved file hold besides the estimates and the truth.
_ARRAYS = ("t", *(c["key"] for c in _COLUMNS), "net_totals", "state_bytes")



class RunWarning(str):
    """One warning of a run. It is its sentence (a ``str``, so ``"mirrored" in w`` and
    ``res.warnings == []`` work), with a stable ``code`` to filter on (``snake_case``; the text
    may change between versions, the code does not) and the ``robots`` it concerns (ids, in
    order; empty when it is about the scenario or the run as a whole)::

        [w.robots for w in res.warnings if w.code == "never_valid_m"]
    """

    code: str
    robots: tuple[int, ...]

    def __new__(cls, text: str, code: str = "", robots: Any = ()) -> RunWarning:
        self = super().__new__(cls, text)
        self.code = str(code)
        self.robots = tuple(int(r) for r in robots)
        return self

    def __reduce__(self) -> tuple:
        return (RunWarning, (str(self), self.code, self.robots))

    def __repr__(self) -> str:
        return f"RunWarning({str(self)!r}, code={self.code!r}, robots={self.robots!r})"

    @classmethod
    def of(cls, w: Any) -> RunWarning:
        """From the core's (code, robots, text), a saved dict, or a plain string (results saved
        before warnings had codes: code "")."""
        if isinstance(w, RunWarning):
            return w
        if isinstance(w, dict):
            return cls(w["text"], w.get("code", ""), w.get("robots", ()))
        if isinstance(w, (tuple, list)):
            code, robots, text = w
            return cls(text, code, robots)
        return cls(str(w))

class _Channel(SimpleNamespace):
    def __getattr__(self, name: str) -> Any:  # only called for missing attributes
        if name.startswith("__"):
            raise AttributeError(name)  # protocol look-ups (pickle, copy) must see a plain miss
        raise NotRecorded(f"'{name}' was not recorded: add its channel to the scenario's record.channels")


def _network_not_recorded() -> NotRecorded:
    return NotRecorded("'network' was not recorded: add it to the scenario's record.channels")


class NetworkStats:
    """Per-robot traffic: message and wire-byte counters (postcard-encoded envelopes)."""

    def __init__(self, totals: np.ndarray, fields: list[str], series: np.ndarray | None, steps: int, rounds: int) -> None:
        self.totals = totals
        self.fields = list(fields)
        self._series = series
        self.steps = steps
        self.rounds_per_step = rounds

    def __getattr__(self, name: str) -> np.ndarray:
        """One counter of every robot, (n,): ``bytes_sent``, ``msgs_dropped``, … (see ``fields``).
        Sliced when asked: a sweep of many small runs should not pay for eight views each."""
        if name == "series" and "_series" in self.__dict__ and self._series is None:
            # The property below raised NotRecorded, an AttributeError, so Python asked here:
            # raising a plain AttributeError('series') would hide which channel to add.
            raise _network_not_recorded()
        fields = self.__dict__.get("fields")
        if fields is None or name not in fields:
            raise AttributeError(name)
        return self.totals[:, fields.index(name)]

    @property
    def series(self) -> np.ndarray:
        """The cumulative counters at every sample, (T, n, len(fields)) (channel ``network``)."""
        if self._series is None:
            raise _network_not_recorded()
        return self._series

    def bytes_per_robot_step(self) -> np.ndarray:
        """Wire bytes each robot sent per control step, (n,)."""
        return self.totals[:, self.fields.index("bytes_sent")] / max(self.steps + 1, 1)


class Result:
    """What :func:`coop.run` returns. Arrays are the ones the native core produced (moved into
    numpy without a copy). ``meta`` and ``scenario`` (the normalised scenario that ran, as a
    dict) are built on first access: for a large team they cost more to hand over than the run's
    set-up, and most uses never read them."""

    def __init__(self, data: dict) -> None:
        self._data = data
        src = data["meta"]
        # The native run's metadata object, or (from a file, a pickle, older callers) the
        # metadata itself as a dict or as its JSON text.
        self._meta_src: Any = None
        self._meta: dict | None = None
        if isinstance(src, str):
            self._meta = json.loads(src)
        elif isinstance(src, dict):
            self._meta = src
        else:
            self._meta_src = src
        self.warnings: list[RunWarning] = [RunWarning.of(w) for w in data.get("warnings", [])]
        self.cancelled: bool = bool(data.get("cancelled", False))
        self.t: np.ndarray = data["t"]
        self.n: int = int(self._cheap("n"))
        self.estimates: dict[str, np.ndarray] = dict(data.get("estimates", {}))
        self.truth: dict[str, np.ndarray] = dict(data.get("truth", {}))
        groups: dict[str, dict[str, np.ndarray]] = {"payload": {}, "robots": {}, "arms": {}, "network": {}}
        for c in _COLUMNS:
            if c["key"] in data:
                groups.setdefault(c["group"], {})[c["field"]] = data[c["key"]]
        alive = groups["robots"]["alive"]
        # The core's 0/1 bytes seen as booleans, without a copy.
        groups["robots"]["alive"] = alive.view(bool) if alive.dtype == np.uint8 else alive.astype(bool, copy=False)
        self.payload = _Channel(**groups["payload"])
        self.robots = _Channel(**groups["robots"])
        self.arms = _Channel(**groups["arms"])
        self.network = NetworkStats(data["net_totals"], list(data["net_fields"]), groups["network"].get("series"),
                                    int(self._cheap("steps")), int(self._cheap("rounds_per_step")))
        self.state_bytes: np.ndarray = data["state_bytes"]

    def _cheap(self, key: str) -> Any:
        """A figure of the metadata, without building the rest of it when it is still native."""
        if self._meta is None:
            return getattr(self._meta_src, key)
        if key == "rounds_per_step":
            return self._meta["scenario"].get("rounds_per_step", 1)
        if key == "algorithm":
            return self._meta["scenario"]["algorithm"]["kind"]
        return self._meta[key]

    @property
    def meta(self) -> dict:
        """The run's metadata: ``scenario`` (normalised), ``n``, ``steps``, ``total_mass_kg``,
        ``total_inertia_kg_m2``, ``runtime_bytes``, ``graph_edges``, ``graph_connected``,
        ``coop_version``, ``wire_version``."""
        if self._meta is None:
            self._meta = json.loads(self._meta_src.json())
            self._meta_src = None
        return self._meta

    @property
    def scenario(self) -> dict:
        """The scenario that ran, normalised (every default filled in, robots as a list of dicts)."""
        return self.meta["scenario"]

    @property
    def runtime_bytes(self) -> int | None:
        """Bytes the runtime held for the team besides the agents (None for results saved by
        older versions)."""
        if self._meta is None:
            return int(self._meta_src.runtime_bytes)
        v = self._meta.get("runtime_bytes")
        return None if v is None else int(v)

    def __getstate__(self) -> dict:
        # The native metadata object does not pickle: send the metadata itself.
        state = dict(self.__dict__)
        state["_meta"], state["_meta_src"] = self.meta, None
        state["_data"] = {**self._data, "meta": self.meta}
        return state

    @property
    def algorithm(self) -> str:
        return str(self._cheap("algorithm"))

    def __repr__(self) -> str:
        return f"Result(algorithm={self.algorithm!r}, n={self.n}, samples={len(self.t)}, t_end={self.t[-1]:.3g} s)"

    def verdict(self, tolerances: dict[str, float] | None = None) -> dict:
        """Every estimate a robot reported valid against its truth, at every recorded sample, and
        the task against its goals (:mod:`coop.verdict`): ``checks`` (per estimate its tolerance
        and, per robot, ``first_valid_s``, ``valid_samples``, ``wrong_samples`` — wrong while
        valid —, ``in_detection_samples`` — wrong within the detection delay after a fault —,
        ``first_wrong_s``, ``worst_error``), ``goals`` (``reached``: True, False, or None when not
        judged, ``error``, ``why``) and ``detection_s``. ``tolerances`` (by estimate or
        ``task_<goal>``) judges the arrays again with those instead of the run's."""
        v = self._data.get("verdict")
        if tolerances is None and v is not None:
            return copy.deepcopy(v)
        from . import verdict

        return verdict.judge(self, tolerances)

    def summary(self) -> dict:
        """Headline figures of the run, as plain Python numbers (JSON-ready)."""
        from . import analysis

        return analysis.summary(self)

    def plot(self, path: str | pathlib.Path | None = None, **kw: Any):
        """The algorithm's standard figure (see :mod:`coop.plot`); saved to ``path`` if given."""
        from . import plot

        return plot.plot_result(self, path=path, **kw)

    def animate(self, path: str | pathlib.Path, every: int = 1, fps: float | None = None, **kw: Any) -> pathlib.Path:
        """Writes the run as an animation (GIF with Pillow, or MP4 when ffmpeg is on the PATH,
        chosen by the suffix of ``path``): one frame every ``every`` recorded samples. See
        :func:`coop.animate.animate`."""
        from . import animate

        return animate.animate(self, path, every=every, fps=fps, **kw)

    def to_rerun(self, path: str | pathlib.Path, **kw: Any) -> pathlib.Path:
        """Writes the run as a rerun recording (``.rrd``, headless) for the rerun viewer; needs
        the ``viewer`` extra (``pip install 'coop[viewer]'``). See :func:`coop.viewer.to_rerun`."""
        from . import viewer

        return viewer.to_rerun(self, path, **kw)

    def save(self, path: str | pathlib.Path) -> pathlib.Path:
        """Writes every array and the metadata to one ``.npz`` (lossless: dtypes and values
        round-trip exactly); read it back with :func:`coop.load`."""
        p = pathlib.Path(path)
        arrays = {k: self._data[k] for k in _ARRAYS if k in self._data}
        for name, a in self.estimates.items():
            arrays[f"estimate__{name}"] = a
        for name, a in self.truth.items():
            arrays[f"truth__{name}"] = a
        warnings = [{"code": w.code, "robots": list(w.robots), "text": str(w)} for w in self.warnings]
        extra = {"meta": self.meta, "warnings": warnings, "cancelled": self.cancelled,
                 "verdict": self._data.get("verdict"),
                 "net_fields": list(self.network.fields), "format": "coop-result-1"}
        arrays["__json__"] = np.frombuffer(json.dumps(extra).encode(), dtype=np.uint8)
        with p.open("wb") as f:
            np.savez_compressed(f, **arrays)
        return p


#: What a saved result must hold besides its JSON record (the arrays every run has).
_REQUIRED = ("t", "alive", "net_totals", "state_bytes")


def load(path: str | pathlib.Path) -> Result:
    """Reads a result written by :meth:`Result.save`. A file that is not one (not an ``.npz``,
    or an archive without coop's record and arrays) raises :class:`coop.ResultFormatError` (a
    ``ValueError``) naming the file and what is missing; a missing file is a
    ``FileNotFoundError``."""
    p = pathlib.Path(path)

    def bad(why: str) -> ResultFormatError:
        return ResultFormatError(f"{p}: not a coop result file ({why}); coop.load reads what Result.save wrote")

    if p.is_file() and not zipfile.is_zipfile(p):
        with p.open("rb") as f:
            head = f.read(6)
        raise bad("a single .npy array, not an .npz archive" if head == b"\x93NUMPY" else "not an .npz (zip) archive")
    try:
        z = np.load(p, allow_pickle=False)
    except (FileNotFoundError, IsADirectoryError, PermissionError):
        raise
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as e:
        raise bad(f"not an .npz archive: {e}") from None
    if not isinstance(z, np.lib.npyio.NpzFile):
        raise bad("a single .npy array, not an .npz archive")
    with z:
        if "__json__" not in z.files:
            raise bad(f"no '__json__' record among its arrays {sorted(z.files)[:8]}")
        try:
            extra = json.loads(z["__json__"].tobytes().decode())
        except (ValueError, UnicodeDecodeError) as e:
            raise bad(f"its '__json__' record is not JSON: {e}") from None
        if not isinstance(extra, dict) or extra.get("format") != "coop-result-1":
            fmt = extra.get("format") if isinstance(extra, dict) else None
            raise bad(f"format {fmt!r}, expected 'coop-result-1'")
        missing = [k for k in ("meta", "warnings", "cancelled", "net_fields") if k not in extra]
        missing += [k for k in _REQUIRED if k not in z.files]
        if missing:
            raise bad(f"missing {', '.join(missing)}")
        try:
            data: dict[str, Any] = {k: z[k] for k in z.files if k in _ARRAYS}
            data["estimates"] = {k[len("estimate__"):]: z[k] for k in z.files if k.startswith("estimate__")}
            data["truth"] = {k[len("truth__"):]: z[k] for k in z.files if k.startswith("truth__")}
        except (ValueError, OSError, zipfile.BadZipFile) as e:
            raise bad(f"an array cannot be read: {e}") from None
    data.update(meta=extra["meta"], warnings=extra["warnings"], cancelled=extra["cancelled"], net_fields=extra["net_fields"],
                verdict=extra.get("verdict"))
    try:
        return Result(data)
    except (KeyError, TypeError, ValueError) as e:
        raise bad(f"its metadata is incomplete: {e!r}") from None


def _columns_help() -> str:
    def shape(c: _RecordColumn) -> str:
        return "(" + ", ".join(["T", *(str(d) for d in c["shape"])]) + ")"
    rows = [f"- ``{c['group']}.{c['field']}`` {shape(c)} {c['dtype']}"
            + (f" [channel ``{c['channel']}``]" if c["channel"] else "") + f": {c['doc']}" for c in _COLUMNS]
    return "\n\nColumns (from the core's table; n robots, T samples):\n\n" + "\n".join(rows) + "\n"


Result.__doc__ = (Result.__doc__ or "") + _columns_help()
