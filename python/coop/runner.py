"""Running scenarios: :func:`run` (GIL released, optional progress bar) and :func:`sweep`."""

from __future__ import annotations

import pathlib
import sys
import time
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import Executor
from typing import Any, Union

from . import _coop
from .errors import ScenarioError, _whole
from .result import Result
from .robots import count
from .scenario import Scenario

ScenarioLike = Union[Scenario, dict, str, pathlib.Path]


def _as_dict(s: ScenarioLike) -> dict:
    """The scenario's dict itself, not a copy: the native core only reads it (a deep copy of a
    large team's robot dicts used to cost more than the run's whole set-up)."""
    if isinstance(s, Scenario):
        return s._d
    if isinstance(s, (str, pathlib.Path)):
        return Scenario.from_file(s)._d
    if isinstance(s, dict):
        return s
    if isinstance(s, Mapping):
        return dict(s)
    raise ScenarioError("scenario", f"must be a coop.Scenario, a dict or a scenario file's path, got {type(s).__name__}")


def _robot_steps(d: dict) -> float:
    """Robot-steps of a scenario, for deciding whether to draw a bar: 0 when its fields are not
    yet numbers (validation, which runs next, names the bad one)."""
    try:
        return float(d["duration_s"]) / float(d["dt_s"]) * count(d["robots"])
    except (KeyError, TypeError, ValueError, ZeroDivisionError, IndexError, AttributeError):
        return 0.0


class ProgressBar:
    """A one-line text bar on stderr, redrawn at most ten times a second."""

    def __init__(self, label: str = "coop", stream=None) -> None:
        self.label = label
        self.stream = stream or sys.stderr
        self._last = 0.0
        self._t0 = time.monotonic()

    def __call__(self, done: int, total: int) -> bool:
        now = time.monotonic()
        if now - self._last < 0.1 and done < total:
            return True
        self._last = now
        frac = done / total if total else 1.0
        bar = "#" * int(30 * frac)
        el = now - self._t0
        eta = el / frac - el if frac > 0 else float("nan")
        self.stream.write(f"\r{self.label} [{bar:<30}] {100 * frac:5.1f}%  {el:6.1f}s elapsed, ~{eta:5.1f}s left")
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()
        return True


def run(scenario: ScenarioLike, progress: Union[bool, Callable[[int, int], Any], None] = None,
        agents: Any = None) -> Result:
    """Validates and runs a scenario (a :class:`Scenario`, a dict, or a TOML/JSON file path).

    ``agents``: run :class:`coop.Agent` objects written in Python instead of the scenario's
    algorithm (a list of n agents, an Agent class, or a callable ``context -> agent``; see
    :mod:`coop.agents`); a scenario whose algorithm is ``python`` runs its ``algorithm.agent``
    class without this argument. ``progress`` does not apply to them.

    The GIL is released while the Rust core runs. ``progress``: ``True`` draws a bar on stderr,
    a callable gets ``(done_steps, total_steps)`` and may return ``False`` to cancel, ``None``
    draws the bar only for long runs on a terminal. Ctrl-C cancels cleanly. Bad input raises
    :class:`coop.ScenarioError` before anything runs."""
    d = _as_dict(scenario)
    from .agents import is_outside, run_agents

    if agents is not None or is_outside(d):
        return run_agents(d, agents)
    cb: Callable[[int, int], Any] | None
    if progress is None:
        cb = ProgressBar(str(d.get("name") or "coop")) if sys.stderr.isatty() and _robot_steps(d) > 2e6 else None
    elif progress is True:
        cb = ProgressBar(str(d.get("name") or "coop"))
    elif progress is False:
        cb = None
    else:
        cb = progress
    return Result(_coop.run(d, cb))


def _run_quiet(d: dict) -> Result:
    from .agents import is_outside, run_agents

    return run_agents(d) if is_outside(d) else Result(_coop.run(d, None))


def sweep(scenarios: Iterable[ScenarioLike], executor: Executor | Any = None, threads: int | None = None) -> list[Result]:
    """Runs many scenarios and returns their results in the order of the input; each result is
    bit-identical to that scenario's own :func:`run`.

    Without an executor the whole list runs in one native call: every scenario is read and
    validated first (a bad one raises :class:`coop.ScenarioError` whose field starts with
    ``scenarios[i].``, before anything runs), then they run with the GIL released, ``threads``
    at a time (default: one per core), each serially inside (its ``execution.threads`` does not
    apply in a batch; for a few large teams, :func:`run` them one by one instead). Ctrl-C stops
    the batch within a progress tick of every running scenario.

    With an executor (a ``concurrent.futures.Executor``, a Dask ``Client`` — no
    ``get_executor()`` needed —, or any object with ``submit(fn, *args)`` whose futures have
    ``result()``) each scenario is submitted to it as its own :func:`run`; ``threads`` must then
    be left out. For many runs along axes, with a table, failures kept and resuming,
    :class:`coop.Study`."""
    ds = []
    for i, s in enumerate(scenarios):
        try:
            ds.append(_as_dict(s))
        except ScenarioError as e:
            raise ScenarioError(f"scenarios[{i}].{e.field}", e.reason) from None
    if threads is not None:
        threads = _whole("threads", threads)
        if threads > _coop.MAX_THREADS:
            raise ValueError(f"threads: must be at most {_coop.MAX_THREADS} (0: one per core), got {threads}")
    from .agents import is_outside

    if executor is None and any(is_outside(d) for d in ds):
        # Python agents run in this process, one scenario at a time; the rest in one batch.
        native = [d for d in ds if not is_outside(d)]
        done = iter(sweep(native, threads=threads) if native else [])
        return [_run_quiet(d) if is_outside(d) else next(done) for d in ds]
    if executor is None:
        return [Result(r) for r in _coop.run_batch(ds, 0 if threads is None else int(threads))]
    if threads is not None:
        raise TypeError("threads applies to native batches only; the executor decides its own parallelism")
    for i, d in enumerate(ds):  # fail fast, before anything runs
        try:
            _coop.normalize(d)
        except ScenarioError as e:
            raise ScenarioError(f"scenarios[{i}].{e.field}", e.reason) from None
    from .study import execute

    futures = [execute.submit(executor, _run_quiet, d) for d in ds]
    return [f.result() for f in futures]
