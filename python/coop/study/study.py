"""``coop.Study``: a base scenario, axes and seeds → many runs, on any executor, into one
table. See :mod:`coop.study.spec` for how runs, seeds and keys are derived."""

from __future__ import annotations

import math
import pathlib
import sys
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..errors import ScenarioError
from . import execute
from .spec import RunSpec, _canonical, expand, metrics_ref, resolve_builder
from .store import Store


@dataclass
class Row:
    """One finished run: its parameters, status, summary and timing (what the table holds),
    and its result when the study keeps results in memory."""

    run: RunSpec
    status: str  # "ok", "error" or "cached" (finished in an earlier session of the directory)
    wall_s: float
    summary: dict[str, Any]
    error: str | None = None
    result: Any = field(default=None, repr=False)

    @property
    def ok(self) -> bool:
        return self.status in ("ok", "cached")

    def record(self) -> dict[str, Any]:
        """The row as the table and the directory store it (summary keys flattened in)."""
        out: dict[str, Any] = {"index": self.run.index, "run": self.run.key, "name": self.run.name}
        out.update(self.run.params)
        out["status"] = "ok" if self.ok else "error"
        out["error"] = self.error
        out["wall_s"] = self.wall_s
        for k, v in self.summary.items():
            if k in out:
                k = f"summary.{k}"
            out[k] = "; ".join(v) if k.endswith("warnings") and isinstance(v, list) else v
        return out


class Study:
    """Many runs of one base scenario along axes.

    ``base``: a scenario (a :class:`coop.Scenario`, a dict or a file path) whose fields the
    axes name by dotted path (``"noise.velocity_std_m_s"``, ``"channel.drop_prob"``,
    ``"robots.0.mass_kg"``), or a builder function called with the axes' values and ``fixed``
    as keyword arguments (e.g. ``coop.paper.franchi.scenario`` with axes ``n`` and ``sigma``).
    ``axes``: name → values; a grid (every combination) unless ``zip=True`` (the axes advance
    together). ``seeds``: a count (the base's seed and the next ones) or a list, the innermost
    axis. Every run is derived and validated here, before anything runs: a bad path or value
    raises :class:`coop.ScenarioError` naming the axis or ``runs[i] {params}``. ``metrics``: a
    function of a :class:`coop.Result` returning a dict of numbers, called in the worker beside
    the summary (its keys become columns; module-level, or ``"module:function"``, so that
    processes and Dask workers can import it)."""

    def __init__(self, base: Any, axes: Mapping[str, Sequence[Any]] | None = None, *,
                 seeds: int | Sequence[int] | None = None, zip: bool = False,
                 fixed: Mapping[str, Any] | None = None, metrics: Callable[[Any], dict] | str | None = None,
                 name: str = "study") -> None:
        if not isinstance(name, str) or not name:
            raise ScenarioError("name", "must be a non-empty string")
        self.name = name
        self.axes = dict(axes or {})
        self.zip = bool(zip)
        self.fixed = dict(fixed or {})
        if isinstance(metrics, str):
            metrics = resolve_builder(metrics, "metrics")
        if metrics is not None and not callable(metrics):
            raise ScenarioError("metrics", "must be a function of a Result returning a dict, or 'module:function'")
        self.metrics = metrics
        # In every run's key: another metrics function computes another row.
        self.metrics_ref = metrics_ref(metrics)
        self.runs: list[RunSpec] = expand(base, self.axes, self.zip, seeds, self.fixed, name, self.metrics_ref)
        self.rows: list[Row] = []
        #: Figures to draw after the runs (a study file's [[figures]]; see :meth:`draw`).
        self.figures: list[dict[str, Any]] = []
        self._store: Store | None = None

    def __len__(self) -> int:
        return len(self.runs)

    def __repr__(self) -> str:
        return f"Study({self.name!r}, runs={len(self.runs)}, axes={list(self.axes)})"

    def definition(self) -> dict[str, Any]:
        """What ``study.json`` holds, JSON-ready: axes given as numpy arrays or numpy numbers
        as lists and numbers (the axes' values were checked by :func:`expand`), a ``fixed``
        argument JSON cannot hold by its repr."""
        return {"name": self.name, "axes": {k: [_canonical(v) for v in vs] for k, vs in self.axes.items()},
                "zip": self.zip, "fixed": {str(k): _json_or_repr(v) for k, v in self.fixed.items()},
                "metrics": self.metrics_ref, "runs": [{"index": r.index, "run": r.key, **r.params} for r in self.runs]}

    def stream(self, executor: Any = None, *, workers: int | None = None, scheduler: str | None = None,
               out: str | pathlib.Path | None = None, save_results: bool = False, keep_results: bool = False,
               progress: bool | Callable[[int, int, Row], Any] = False) -> Iterator[Row]:
        """Runs the study and yields each :class:`Row` as its run finishes (see :meth:`run`)."""
        if save_results and out is None:
            raise ScenarioError("save_results", "needs out= (the directory the results go to)")
        store = Store(out) if out is not None else None
        self._store = store
        if store is not None:
            store.write_definition(self.definition())
        report = _progress(progress, len(self.runs), self.name)
        todo: list[RunSpec] = []
        done = 0
        for r in self.runs:
            # keep_results asks for every run's result: a row finished here without its .npz
            # (saved in a session without save_results) runs again rather than come back without.
            cached = store.done(r.key, save_results or keep_results) if store is not None else None
            if cached is None:
                todo.append(r)
                continue
            summary = {k: v for k, v in cached.items() if k not in _ROW_KEYS and k not in r.params}
            row = Row(r, "cached", float(cached.get("wall_s") or 0.0), summary)
            if keep_results:
                assert store is not None
                from ..result import load

                row.result = load(store.result_path(r.key))
            done += 1
            report(done, row)
            yield row
        keep = keep_results or save_results
        if todo and self.metrics is not None:
            execute.check_sendable(self.metrics, executor, scheduler)
        with execute.executor_for(executor, workers, scheduler) as ex:
            futures: dict[int, tuple[Any, RunSpec]] = {}
            for r in todo:
                fut = execute.submit(ex, execute.run_one, r.scenario, keep, self.metrics)
                futures[id(fut)] = (fut, r)
            for f in execute.as_completed(ex, [fut for fut, _ in futures.values()]):
                r = futures[id(f)][1]
                try:
                    got = f.result()
                except Exception as e:  # noqa: BLE001 — the executor lost the run (a dead worker)
                    got = {"ok": False, "summary": {}, "wall_s": math.nan, "result": None,
                           "error": f"{type(e).__name__}: {e}"}
                row = Row(r, "ok" if got["ok"] else "error", float(got["wall_s"]), got["summary"], got["error"],
                          got["result"] if keep_results else None)
                if store is not None:
                    if save_results and got["result"] is not None:
                        store.write_result(r.key, got["result"])
                    store.write_row(row.record())
                done += 1
                report(done, row)
                yield row

    def run(self, executor: Any = None, *, workers: int | None = None, scheduler: str | None = None,
            out: str | pathlib.Path | None = None, save_results: bool = False, keep_results: bool = False,
            progress: bool | Callable[[int, int, Row], Any] = False) -> Study:
        """Runs every run and keeps their rows (``self.rows``, in the study's order).

        ``executor``: ``None``/``"serial"`` (this process, one at a time), ``"threads"`` (the
        GIL is released while each run steps), ``"processes"``, ``"dask"`` (a local cluster of
        ``workers`` processes, started and closed here; or ``scheduler="tcp://host:8786"`` for
        an existing one), a Dask ``Client``, or any object with ``submit(fn, *args)`` whose
        futures have ``result()`` (e.g. a ``concurrent.futures`` executor). ``workers``: for
        the named ones (default: one per core). ``out``: a directory for the rows (one JSON
        each), the table (``table.parquet``) and, with ``save_results``, each run's result
        (``.npz``); runs already finished there are not run again. ``keep_results``: keep each
        :class:`coop.Result` in memory (``row.result``; a run finished in ``out`` comes back with
        its ``.npz``, or runs again without one). A failing run is reported with its
        parameters (``self.failures``) and the rest go on. Results are bit-identical to
        ``coop.run`` of the same scenario, whatever the executor."""
        rows = list(self.stream(executor, workers=workers, scheduler=scheduler, out=out,
                                save_results=save_results, keep_results=keep_results, progress=progress))
        rows.sort(key=lambda row: row.run.index)
        self.rows = rows
        if out is not None:
            try:
                self.table().to_parquet(pathlib.Path(out) / "table.parquet")
            except ImportError as e:
                print(f"coop study: rows written to {out}/runs; no table.parquet ({e})", file=sys.stderr)
        return self

    @property
    def failures(self) -> list[Row]:
        return [r for r in self.rows if not r.ok]

    def table(self) -> Any:
        """A pandas DataFrame, one row per run in the study's order: ``index``, ``run`` (key),
        ``name``, the axes (and ``seed``), ``status``, ``error``, ``wall_s``, then every key of
        the run's summary (:meth:`coop.Result.summary`). Needs pandas (``coop[study]``)."""
        try:
            import pandas as pd  # type: ignore[import-untyped]
        except ImportError:
            raise ImportError("Study.table needs pandas: pip install 'coop[study]'") from None
        if not self.rows:
            raise ValueError("the study has not run yet: call study.run() first")
        return pd.DataFrame([r.record() for r in self.rows])

    def draw(self, out: str | pathlib.Path) -> list[pathlib.Path]:
        """Draws :attr:`figures` into directory ``out`` (:func:`coop.study.figures.metric_vs_axis`)."""
        from .figures import metric_vs_axis

        table = self.table()
        for i, f in enumerate(self.figures):
            _check_columns(i, f, set(table.columns), "the table's")
        paths = []
        for f in self.figures:
            p = pathlib.Path(out) / f["file"]
            fig = metric_vs_axis(table, f["x"], f["y"], f.get("by"), logy=f.get("logy", True), path=p,
                                 title=f.get("title", self.name), targets=f.get("targets"))
            _mpl_close(fig)
            paths.append(p)
        return paths

    def result(self, i: int) -> Any:
        """Run ``i``'s :class:`coop.Result`: kept in memory (``keep_results``) or read from the
        study's directory (``save_results``), on each call."""
        row = next((r for r in self.rows if r.run.index == i), None)
        if row is None:
            raise IndexError(f"run {i}: not finished (the study has {len(self.runs)} runs)")
        if row.result is not None:
            return row.result
        if self._store is not None and self._store.result_path(row.run.key).exists():
            from ..result import load

            return load(self._store.result_path(row.run.key))
        raise ValueError(f"run {i}: its result was not kept; run with keep_results=True or out=… save_results=True")


def _check_columns(i: int, figure: dict[str, Any], columns: set[str], whose: str) -> None:
    for y in figure["y"]:
        if y not in columns:
            raise ScenarioError(f"study.figures[{i}].y", f"{y!r} is not a metric of the study "
                                f"({whose} columns: {', '.join(sorted(map(str, columns)))})")


def _json_or_repr(v: Any) -> Any:
    try:
        return _canonical(v)
    except (TypeError, ValueError):
        return repr(v)


def _mpl_close(fig: Any) -> None:
    import matplotlib.pyplot as plt

    plt.close(fig)


_ROW_KEYS = {"index", "run", "name", "status", "error", "wall_s"}


def _progress(progress: bool | Callable[[int, int, Row], Any], total: int, name: str) -> Callable[[int, Row], None]:
    if callable(progress):
        return lambda done, row: (progress(done, total, row), None)[1]
    if not progress:
        return lambda done, row: None
    t0 = time.monotonic()

    def line(done: int, row: Row) -> None:
        params = ", ".join(f"{k}={v}" for k, v in row.run.params.items())
        what = row.status if row.ok else f"FAILED: {row.error}"
        print(f"{name} [{done}/{total}] {time.monotonic() - t0:6.1f}s  {row.run.name} ({params}): {what}",
              file=sys.stderr, flush=True)

    return line
