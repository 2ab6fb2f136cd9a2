"""A study file (TOML): what ``python -m coop study`` runs.

.. code-block:: toml

    name = "franchi-noise-drops"     # default: the file's stem
    base = "franchi-n6.toml"         # a scenario file, relative to this one …
    # builder = "coop.paper.franchi:scenario"   # … or a function called with the axes (and [fixed])
    seeds = 10                       # or a list: [1, 2, 3]
    zip = false                      # true: the axes advance together instead of a grid
    metrics = "mypkg.metrics:row"    # optional: a function of a Result → dict, extra columns

    [axes]
    "noise.velocity_std_m_s" = [0.0, 0.01, 0.02]
    "channel.drop_prob" = [0.0, 0.1]

    [fixed]                          # a builder's other arguments
    n = 6

    [scenario]                       # the base scenario inline, instead of `base`
    # … the scenario format's tables (docs/scenario.md)

    [[figures]]                      # drawn into the output directory after the runs
    file = "z_C-vs-noise.png"
    x = "noise.velocity_std_m_s"     # an axis
    y = ["z_C_err_m", "m_rel_err"]   # summary keys (columns of the table)
    by = "channel.drop_prob"         # optional: a line per value of another axis
    logy = true                      # optional (default true)
    title = "…"                      # optional
    targets = { z_C_err_m = 0.005 }  # optional: a dashed line per metric

Exactly one of ``base``, ``builder`` and ``[scenario]``. Unknown keys are errors. With a
builder, an axis without a dot in its name is the builder's argument and one with a dot a field
of the scenario it built (:mod:`coop.study.spec`).
"""

from __future__ import annotations

import pathlib
import sys
from typing import Any

from ..errors import ScenarioError
from .spec import resolve_builder
from .study import Study

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover — Python 3.10
    import tomli as tomllib

KEYS = {"name", "base", "builder", "seeds", "zip", "axes", "fixed", "scenario", "figures", "metrics"}
FIGURE_KEYS = {"file", "x", "y", "by", "logy", "title", "targets"}


def read_study_file(path: str | pathlib.Path) -> dict[str, Any]:
    p = pathlib.Path(path)
    try:
        d = tomllib.loads(p.read_text())
    except OSError as e:
        raise ScenarioError("study", f"cannot read {p}: {e.strerror or e}") from None
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError("study", f"{p} is not valid TOML: {e}") from None
    unknown = sorted(set(d) - KEYS)
    if unknown:
        raise ScenarioError(f"study.{unknown[0]}", f"unknown key (expected one of {', '.join(sorted(KEYS))})")
    return d


def load_study(path: str | pathlib.Path, seeds: int | list[int] | None = None) -> Study:
    """The :class:`Study` a study file defines (every run derived and validated); ``seeds``
    replaces the file's."""
    from ..scenario import Scenario

    p = pathlib.Path(path)
    d = read_study_file(p)
    given = [k for k in ("base", "builder", "scenario") if k in d]
    if len(given) != 1:
        raise ScenarioError("study.base", "give exactly one of `base` (a scenario file), `builder` "
                            f"('module:function') and [scenario], got {given or 'none'}")
    base: Any
    if "base" in d:
        if not isinstance(d["base"], str):
            raise ScenarioError("study.base", "must be a scenario file's path")
        base = Scenario.from_file(p.parent / d["base"])
    elif "builder" in d:
        if not isinstance(d["builder"], str):
            raise ScenarioError("study.builder", "must be 'module:function'")
        base = resolve_builder(d["builder"])
    else:
        if not isinstance(d["scenario"], dict):
            raise ScenarioError("study.scenario", "must be a table")
        base = d["scenario"]
    for k, kind in (("axes", dict), ("fixed", dict)):
        if k in d and not isinstance(d[k], kind):
            raise ScenarioError(f"study.{k}", "must be a table")
    if "zip" in d and not isinstance(d["zip"], bool):
        raise ScenarioError("study.zip", "must be true or false")
    name = d.get("name", p.stem)
    if not isinstance(name, str) or not name:
        raise ScenarioError("study.name", "must be a non-empty string")
    study = Study(base, d.get("axes", {}), seeds=d.get("seeds") if seeds is None else seeds, zip=d.get("zip", False),
                  fixed=d.get("fixed"), metrics=_metrics(d.get("metrics")), name=name)
    study.figures = _figures(d.get("figures", []), study)
    return study


def _metrics(ref: Any) -> Any:
    if ref is None:
        return None
    if not isinstance(ref, str):
        raise ScenarioError("study.metrics", "must be 'module:function'")
    return resolve_builder(ref, "metrics")


def _figures(figs: Any, study: Study) -> list[dict[str, Any]]:
    """The [[figures]] tables, checked against the study's axes and for their types before
    anything runs (the metrics' names are checked against the first run that finishes well:
    :meth:`Study._check_figures`)."""
    if not isinstance(figs, list):
        raise ScenarioError("study.figures", "must be an array of tables ([[figures]])")
    axes = set(study.axes) | ({"seed"} if study.runs and "seed" in study.runs[0].params else set())
    out = []
    for i, f in enumerate(figs):
        at = f"study.figures[{i}]"
        if not isinstance(f, dict):
            raise ScenarioError(at, "must be a table")
        unknown = sorted(set(f) - FIGURE_KEYS)
        if unknown:
            raise ScenarioError(f"{at}.{unknown[0]}", f"unknown key (expected one of {', '.join(sorted(FIGURE_KEYS))})")
        for k in ("file", "x", "y"):
            if k not in f:
                raise ScenarioError(f"{at}.{k}", "missing")
        if not isinstance(f["file"], str) or pathlib.Path(f["file"]).suffix.lower() not in (".png", ".pdf", ".svg"):
            raise ScenarioError(f"{at}.file", "must be a file name ending in .png, .pdf or .svg")
        for k in ("x", "by"):
            if k in f and f[k] not in axes:
                raise ScenarioError(f"{at}.{k}", f"must be one of the study's axes ({', '.join(sorted(axes))}), got {f[k]!r}")
        ys = [f["y"]] if isinstance(f["y"], str) else f["y"]
        if not isinstance(ys, list) or not ys or not all(isinstance(y, str) for y in ys):
            raise ScenarioError(f"{at}.y", "must be a metric's name or a list of them")
        # TOML gives these their types: refused here, not by matplotlib after the runs (and
        # logy = "no" is not true).
        if "logy" in f and not isinstance(f["logy"], bool):
            raise ScenarioError(f"{at}.logy", f"must be true or false, got {f['logy']!r}")
        if "title" in f and not isinstance(f["title"], str):
            raise ScenarioError(f"{at}.title", f"must be a string, got {f['title']!r}")
        targets = f.get("targets", {})
        if not isinstance(targets, dict):
            raise ScenarioError(f"{at}.targets", f"must be a table of metric = number, got {targets!r}")
        for m, v in targets.items():
            if m not in ys:
                raise ScenarioError(f"{at}.targets.{m}", f"is not one of the figure's y ({', '.join(ys)})")
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ScenarioError(f"{at}.targets.{m}", f"must be a number, got {v!r}")
        out.append({**f, "y": ys})
    return out
