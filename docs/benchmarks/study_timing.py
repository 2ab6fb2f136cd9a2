"""Time one study from the command line on threads, a local Dask cluster and processes.

    python docs/benchmarks/study_timing.py [ROUNDS] [STUDY_FILE]

Runs ``python -m coop study STUDY_FILE --workers 2 --executor E --quiet`` for each executor in
turn, round after round (this VM's speed drifts by tens of percent over seconds: interleaving
puts every executor at the same moments), each into a fresh directory so no run is skipped.
Each round checks that every run succeeded, that ``table.parquet`` and the study's figures were
written, and that the tables agree across executors in every column but the run's own
``wall_s`` (NaN equal to NaN). It prints each executor's wall time (the whole command: start-up,
the cluster, 200 runs, the table and the figures) and the ratio to threads, then a JSON line.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

EXECUTORS = ("threads", "dask", "processes")
DEFAULT_STUDY = Path(__file__).resolve().parents[1] / "studies" / "franchi-noise-drops.toml"


def run_once(study: Path, executor: str, out: Path) -> float:
    cmd = [sys.executable, "-m", "coop", "study", str(study), "--out", str(out),
           "--workers", "2", "--executor", executor, "--quiet"]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def check_out(out: Path, figures: list[str]) -> pd.DataFrame:
    table = pd.read_parquet(out / "table.parquet")
    failed = table[table["status"] != "ok"]
    if len(failed):
        raise SystemExit(f"{out}: {len(failed)} failed runs: {failed['error'].tolist()[:3]}")
    for name in figures:
        if not (out / name).is_file():
            raise SystemExit(f"{out}: figure {name} not written")
    return table.drop(columns=["wall_s"])


def same_table(a: pd.DataFrame, b: pd.DataFrame) -> bool:
    if list(a.columns) != list(b.columns) or len(a) != len(b):
        return False
    for col in a.columns:
        x, y = a[col].to_numpy(), b[col].to_numpy()
        if x.dtype.kind == "f" and y.dtype.kind == "f":
            if not np.array_equal(x, y, equal_nan=True):
                return False
        elif not (x == y).all():
            return False
    return True


def main() -> None:
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    study = Path(sys.argv[2]) if len(sys.argv) > 2 else DEFAULT_STUDY
    from coop.study.file import read_study_file

    figures = [f["file"] for f in read_study_file(study).get("figures", [])]
    times: dict[str, list[float]] = {e: [] for e in EXECUTORS}
    n_runs = 0
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(rounds):
            tables = {}
            for e in EXECUTORS:
                out = Path(tmp) / f"{e}-{r}"
                times[e].append(run_once(study, e, out))
                tables[e] = check_out(out, figures)
                n_runs = len(tables[e])
            for e in EXECUTORS[1:]:
                if not same_table(tables["threads"], tables[e]):
                    raise SystemExit(f"round {r}: the {e} table differs from the threads table")
            line = ", ".join(f"{e} {times[e][-1]:.1f} s" for e in EXECUTORS)
            ratio = times["dask"][-1] / times["threads"][-1]
            print(f"round {r}: {line}; dask/threads {ratio:.2f}x", flush=True)
    best = {e: min(v) for e, v in times.items()}
    print(json.dumps({"study": study.name, "runs": n_runs, "rounds": rounds,
                      "wall_s": times, "best_s": best,
                      "dask_over_threads_best": best["dask"] / best["threads"],
                      "tables_identical": True}))


if __name__ == "__main__":
    main()
