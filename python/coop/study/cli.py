"""``python -m coop study study.toml --workers N --out DIR``: a study file's runs, resumable (runs
already finished in DIR are not run again), a line per run on stderr, then a JSON summary on
stdout (runs, failures, wall time, where the table is)."""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
import time

from ..errors import CoopError, ScenarioError
from .execute import NAMES


def add_parser(sub: argparse._SubParsersAction) -> None:
    s = sub.add_parser("study", help="run a study file (axes × seeds) into a table; resumable")
    s.add_argument("file", help="the study's TOML file (see coop.study.file)")
    s.add_argument("--out", required=True, help="directory for the rows, the table (table.parquet) and results")
    s.add_argument("--workers", type=int, help="worker processes or threads (default: without --executor, the runs "
                   "go one at a time in this process; with --executor threads, processes or dask, one per core)")
    s.add_argument("--executor", choices=NAMES, help="where the runs go (default: dask with --scheduler, "
                   "else processes with --workers > 1, else serial)")
    s.add_argument("--scheduler", help="an existing Dask scheduler's address, e.g. tcp://10.0.0.5:8786")
    s.add_argument("--save-results", action="store_true", help="also save each run's result (.npz) in OUT/runs")
    s.add_argument("--quiet", action="store_true", help="no line per run on stderr")
    s.set_defaults(func=cmd_study)


def cmd_study(args: argparse.Namespace) -> int:
    """Bad input raises a :class:`coop.CoopError` (exit 2 in ``coop.cli.main``); a missing
    extra (pandas, Dask, matplotlib) becomes one here."""
    try:
        return _study(args)
    except ImportError as e:
        raise CoopError(str(e)) from None


def _study(args: argparse.Namespace) -> int:
    from .file import load_study

    if args.workers is not None and args.workers < 1:
        raise ScenarioError("--workers", f"must be at least 1, got {args.workers}")
    out = pathlib.Path(args.out)
    study = load_study(args.file)  # every run derived and validated before anything runs
    executor = args.executor
    if executor is None:
        executor = "dask" if args.scheduler else ("processes" if (args.workers or 1) > 1 else "serial")
    t0 = time.perf_counter()
    study.run(executor, workers=None if args.scheduler else args.workers, scheduler=args.scheduler, out=out,
              save_results=args.save_results, progress=not args.quiet)
    # A figure that cannot be drawn fails the command after its report, not instead of it:
    # the runs are done and their rows written.
    figure_error: Exception | None = None
    try:
        figures = [str(p) for p in study.draw(out)] if study.figures else []
    except (CoopError, ValueError, ImportError, OSError) as e:
        figures, figure_error = [], e
    report = {
        "study": study.name, "runs": len(study.runs), "failed": len(study.failures),
        "cached": sum(r.status == "cached" for r in study.rows), "executor": executor,
        "wall_s": round(time.perf_counter() - t0, 3), "out": str(out),
        "table": str(out / "table.parquet") if (out / "table.parquet").exists() else None,
        "figures": figures,
        "failures": [{"run": r.run.name, "params": r.run.params, "error": r.error} for r in study.failures],
    }
    if figure_error is not None:
        report["figure_error"] = f"{type(figure_error).__name__}: {figure_error}"
    print(json.dumps(report, indent=1))
    if figure_error is not None:
        raise figure_error if isinstance(figure_error, CoopError) else CoopError(f"figures: {figure_error}")
    if study.failures:
        print(f"coop study: {len(study.failures)} of {len(study.runs)} runs failed (listed above)", file=sys.stderr)
        return 1
    return 0
