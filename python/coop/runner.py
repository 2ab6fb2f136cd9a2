"""Running scenarios: :func:`run` (GIL released, optional progress bar) and :func:`sweep`."""

from __future__ import annotations

import pathlib
import sys
import time
from collections.abc import Callable, Iterable
from concurrent.futures import Executor
from typing import Any, Union

from . import _coop
from .result import Result
from .scenario import Scenario

ScenarioLike = Union[Scenario, dict, str, pathlib.Path]


def _as_dict(s: ScenarioLike) -> dict:
    if isinstance(s, Scenario):
        return s.to_dict()
    if isinstance(s, (str, pathlib.Path)):
        return Scenario.from_file(s).to_dict()
    return dict(s)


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


def run(scenario: ScenarioLike, progress: Union[bool, Callable[[int, int], Any], None] = None) -> Result:
    """Validates and runs a scenario (a :class:`Scenario`, a dict, or a TOML/JSON file path).

    The GIL is released while the Rust core runs. ``progress``: ``True`` draws a bar on stderr,
    a callable gets ``(done_steps, total_steps)`` and may return ``False`` to cancel, ``None``
    draws the bar only for long runs on a terminal. Ctrl-C cancels cleanly. Bad input raises
    :class:`coop.ScenarioError` before anything runs."""
    d = _as_dict(scenario)
    cb: Callable[[int, int], Any] | None
    if progress is None:
        steps = float(d.get("duration_s", 0)) / float(d.get("dt_s", 1) or 1)
        cb = ProgressBar(d.get("name") or "coop") if sys.stderr.isatty() and steps * len(d.get("robots", [])) > 2e6 else None
    elif progress is True:
        cb = ProgressBar(d.get("name") or "coop")
    elif progress is False:
        cb = None
    else:
        cb = progress
    return Result(_coop.run(d, cb))


def _run_quiet(d: dict) -> Result:
    return Result(_coop.run(d, None))


def sweep(scenarios: Iterable[ScenarioLike], executor: Executor | None = None) -> list[Result]:
    """Runs many scenarios, in order of the input. With an executor (any
    ``concurrent.futures.Executor``: threads work well since the GIL is released; processes or
    Dask's client for many machines) runs them concurrently. Determinism holds per scenario."""
    ds = [_as_dict(s) for s in scenarios]
    for d in ds:  # fail fast, before anything runs
        _coop.normalize(d)
    if executor is None:
        return [_run_quiet(d) for d in ds]
    futures = [executor.submit(_run_quiet, d) for d in ds]
    return [f.result() for f in futures]
