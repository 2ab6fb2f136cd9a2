"""Where a study's runs go: this process, threads, processes, a Dask cluster, or any object
with ``submit(fn, *args)`` whose futures have ``result()``.

What travels is small: a run's normalised scenario dict out (a few KB for tens of robots), and
back its summary, its wall time and — only when the study keeps or saves results — the
:class:`coop.Result` (its arrays). :func:`run_one` never raises: a failing run comes back as an
error with its message, so one failure does not stop the rest.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import pickle
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from ..errors import ScenarioError

#: Executor names ``Study.run`` takes besides an object.
NAMES = ("serial", "threads", "processes", "dask")


def run_one(scenario: dict, keep: bool, metrics: Callable[[Any], dict] | None = None) -> dict[str, Any]:
    """Runs one scenario (in whatever process the executor chose): its summary as plain
    numbers (and ``metrics(result)``'s, which win over the summary's on a shared name), its
    wall time, the result itself when ``keep``, or the error's text."""
    from ..result import Result  # noqa: F401  (the worker's import of coop)
    from ..runner import _run_quiet

    t0 = time.perf_counter()
    try:
        res = _run_quiet(scenario)
        summary = res.summary()
        summary["warnings"] = [str(w) for w in summary.get("warnings", [])]
        if metrics is not None:
            extra = metrics(res)
            if not isinstance(extra, dict) or not all(isinstance(k, str) for k in extra):
                raise TypeError(f"metrics must return a dict of names to values, got {type(extra).__name__}")
            summary.update(_plain(extra))
        return {"ok": True, "summary": summary, "wall_s": time.perf_counter() - t0,
                "result": res if keep else None, "error": None}
    except Exception as e:  # noqa: BLE001 — reported with the run's parameters, the rest go on
        return {"ok": False, "summary": {}, "wall_s": time.perf_counter() - t0, "result": None,
                "error": f"{type(e).__name__}: {e}"}


def _plain(extra: dict[str, Any]) -> dict[str, Any]:
    """The metrics' values as plain Python (numpy numbers as numbers, arrays as lists), which
    the row's JSON and the table need; a value that cannot be one fails this run, named by its
    key, instead of the study's write of the row."""
    from .spec import _canonical

    out = {}
    for k, v in extra.items():
        try:
            out[k] = _canonical(v, finite=False, what="a metric")
        except TypeError as e:
            raise TypeError(f"metrics[{k!r}]: {e}") from None
    return out


def check_sendable(metrics: Callable[..., Any], executor: Any, scheduler: str | None) -> None:
    """Refuses, before anything runs, a metrics function that cannot travel to the workers (a
    lambda, a function defined inside another) — otherwise every run fails alone with a
    PicklingError. Serial and threads run it here; Dask sends it with cloudpickle."""
    if scheduler is None and (executor in (None, "serial", "threads") or isinstance(executor, cf.ThreadPoolExecutor)):
        return
    dumps: Callable[[Any], bytes] = pickle.dumps
    if scheduler is not None or executor == "dask" or _is_dask_client(executor):
        try:
            import cloudpickle  # type: ignore[import-untyped]

            dumps = cloudpickle.dumps
        except ImportError:
            pass
    try:
        dumps(metrics)
    except Exception as e:  # noqa: BLE001 — PicklingError, AttributeError ("Can't pickle local object"), …
        raise ScenarioError("metrics", f"cannot be sent to the workers of executor {executor!r} "
                            f"({type(e).__name__}: {e}): give a module-level function or 'module:function', "
                            "or run with executor='serial' or 'threads'") from None


class _Serial:
    """Runs each job when asked for its result: streams in order, in this process."""

    class _Job:
        def __init__(self, fn: Callable[..., Any], args: tuple) -> None:
            self.fn, self.args = fn, args

        def result(self) -> Any:
            return self.fn(*self.args)

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any:
        return self._Job(fn, args)


def _workers(workers: int | None) -> int:
    if workers is None:
        return os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ScenarioError("workers", f"must be a whole number ≥ 1, got {workers!r}")
    return workers


def _is_dask_client(x: Any) -> bool:
    return type(x).__module__.startswith("distributed") and hasattr(x, "submit") and hasattr(x, "gather")


def dask_local_client(workers: int) -> Any:
    """A Dask cluster of ``workers`` processes on this machine (one thread each, no dashboard,
    loopback only): zero configuration."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ImportError("executor='dask' needs Dask's distributed: pip install 'coop[dist]'") from None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, host="127.0.0.1")
    return Client(cluster)


@contextmanager
def executor_for(executor: Any, workers: int | None, scheduler: str | None) -> Iterator[Any]:
    """The executor object for ``Study.run``'s arguments; started and shut down here when named
    (``"threads"``, ``"processes"``, ``"dask"``), left running when the caller passed one."""
    if scheduler is not None:
        if executor not in (None, "dask"):
            raise ScenarioError("scheduler", "applies to executor='dask' only")
        try:
            from distributed import Client
        except ImportError:
            raise ImportError("scheduler= needs Dask's distributed: pip install 'coop[dist]'") from None
        client = Client(scheduler)
        try:
            yield client
        finally:
            client.close()
        return
    if executor is None or executor == "serial":
        yield _Serial()
    elif executor == "threads":
        with cf.ThreadPoolExecutor(max_workers=_workers(workers)) as ex:
            yield ex
    elif executor == "processes":
        # spawn: a forked child would inherit the parent's rayon pools mid-state.
        with cf.ProcessPoolExecutor(max_workers=_workers(workers),
                                    mp_context=multiprocessing.get_context("spawn")) as ex:
            yield ex
    elif executor == "dask":
        client = dask_local_client(_workers(workers))
        try:
            yield client
        finally:
            cluster = client.cluster
            client.close()
            if cluster is not None:
                cluster.close()
    elif isinstance(executor, str):
        raise ScenarioError("executor", f"must be one of {', '.join(NAMES)}, a Dask client or an object with "
                            f"submit(), got {executor!r}")
    elif hasattr(executor, "submit"):
        if workers is not None:
            raise ScenarioError("workers", "applies to a named executor only; yours decides its own parallelism")
        yield executor
    else:
        raise ScenarioError("executor", f"must be one of {', '.join(NAMES)}, a Dask client or an object with "
                            f"submit(), got {type(executor).__name__}")


def submit(ex: Any, fn: Callable[..., Any], *args: Any) -> Any:
    if _is_dask_client(ex):
        return ex.submit(fn, *args, pure=False)
    return ex.submit(fn, *args)


def as_completed(ex: Any, futures: list[Any]) -> Iterator[Any]:
    """The futures as they finish (in submission order for executors that cannot say)."""
    if _is_dask_client(ex):
        from distributed import as_completed as dask_as_completed

        yield from dask_as_completed(futures)
    elif futures and all(isinstance(f, cf.Future) for f in futures):
        yield from cf.as_completed(futures)
    else:
        yield from futures
