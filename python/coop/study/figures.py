"""The figure a study needs: a metric against one axis, the spread over seeds as the median and
the interquartile band, one line per value of another axis. One style for every study figure:
log scale where a metric spans decades, exact zeros drawn at a floor and said so, runs without
a value counted in the legend and failed runs in the title rather than silently dropped."""

from __future__ import annotations

import math
import pathlib
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..plot import _mpl

#: Where an exact zero is drawn on a log axis (and the legend says so).
FLOOR = 1e-9


def spread(values: Sequence[float]) -> tuple[float, float, float, int]:
    """(median, first quartile, third quartile, runs left out) of one point's runs: NaN (a run
    whose metric could not be computed, e.g. an estimate that never became valid) is left out and
    counted."""
    v = np.asarray(values, dtype=float)
    ok = v[np.isfinite(v)]
    if not len(ok):
        return math.nan, math.nan, math.nan, len(v)
    q1, med, q3 = np.percentile(ok, [25, 50, 75])
    return float(med), float(q1), float(q3), int(len(v) - len(ok))


def metric_vs_axis(table: Any, x: str, y: str | Sequence[str], by: str | None = None, *,
                   logy: bool = True, path: str | pathlib.Path | None = None, title: str | None = None,
                   targets: dict[str, float] | None = None) -> Any:
    """One panel per metric in ``y``: its median over the other axes' runs (seeds) against axis
    ``x``, with the interquartile band, one line per value of axis ``by``. ``table`` is
    :meth:`coop.Study.table` (or the DataFrame read from its ``table.parquet``); NaN metrics
    are left out and counted in the legend, failed runs (``status != "ok"``) left out and
    counted in the title. A panel whose metric no run has is drawn empty, linear, and says so.
    ``targets``: a dashed line per metric. Saved to ``path`` if given; returns the figure."""
    plt = _mpl()
    ys = [y] if isinstance(y, str) else list(y)
    for col in [x, *ys, *([by] if by else [])]:
        if col not in table.columns:
            raise ValueError(f"{col!r}: not a column of the table (columns: {', '.join(map(str, table.columns))})")
    ok = table[table["status"] == "ok"] if "status" in table.columns else table
    failed = len(table) - len(ok)
    groups = [(None, ok)] if by is None else [(v, ok[ok[by] == v]) for v in sorted(ok[by].unique())]
    cols = min(len(ys), 3)
    rows = math.ceil(len(ys) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.6 * rows), squeeze=False)
    for ax, metric in zip(axes.flat, ys):
        floored = False
        # No finite value anywhere (an estimate no run validated): matplotlib cannot log-scale
        # an axis without data, and an empty panel should say why it is empty.
        values = ok[metric].to_numpy(dtype=float, na_value=np.nan) if len(ok) else np.array([])
        nothing = not np.isfinite(values).any()
        if nothing:
            ax.text(0.5, 0.5, "no run has a value", transform=ax.transAxes, ha="center", va="center",
                    fontsize=9, color="0.4")
        for j, (val, g) in enumerate(groups):
            xs = sorted(g[x].unique())
            stats = [spread(g[g[x] == xv][metric].to_numpy()) for xv in xs]
            med = np.array([s[0] for s in stats])
            lo = np.array([s[1] for s in stats])
            hi = np.array([s[2] for s in stats])
            left_out = sum(s[3] for s in stats)
            if logy and not nothing:
                floored |= bool(np.any(med[np.isfinite(med)] <= 0) or np.any(lo[np.isfinite(lo)] <= 0))
                med, lo, hi = (np.maximum(a, FLOOR) for a in (med, lo, hi))
            label = "all runs" if val is None else f"{by} = {val:g}" if isinstance(val, float) else f"{by} = {val}"
            if left_out:
                label += f" ({left_out} runs without a value)"
            color = f"C{j % 10}"
            ax.plot(xs, med, "o-", color=color, ms=3.5, lw=1.3, label=label)
            ax.fill_between(xs, lo, hi, color=color, alpha=0.18, lw=0)
        if targets and metric in targets:
            ax.axhline(targets[metric], color="red", ls="--", lw=1.0, label=f"target {targets[metric]:g}")
        if logy and not nothing:
            ax.set_yscale("log")
        ax.set_xlabel(x)
        ax.set_title(metric + (f"  (0 drawn at {FLOOR:g})" if floored else ""), fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(ys):]:
        ax.set_visible(False)
    n_runs = len(table)
    fig.suptitle((title or "") + f"\nmedian and interquartile band over each point's runs; {n_runs} runs"
                 + (f", {failed} failed (left out)" if failed else ""), fontsize=10)
    fig.tight_layout()
    if path is not None:
        p = pathlib.Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(p, dpi=110)
    return fig
