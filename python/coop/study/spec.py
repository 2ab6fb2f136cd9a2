"""A study's runs, derived from its definition before anything runs: the axes (field paths of
the scenario, or keyword arguments of a builder), grid or zipped, seeds as an axis, each run's
parameters, key and scenario.

Derived names and seeds:

* **Order.** Grid axes vary like nested loops in the order given, the last fastest; zipped axes
  advance together; the seed axis is always innermost. Run ``i`` is the i-th of that order.
* **Seeds.** ``seeds=k`` (an int) is the seeds ``s0, s0 + 1, …, s0 + k − 1`` where ``s0`` is the
  base scenario's own seed (default 1), so ``seeds=1`` reproduces the base run; a list gives the
  seeds themselves. The seed is the scenario's ``seed`` field (or the builder's ``seed``
  argument): the run is bit-identical to ``coop.run`` of that scenario, on any executor.
* **Key.** A run's key is the first 12 hex digits of the SHA-1 of its parameters, its normalised
  scenario and its metrics' reference (``module:qualified name``) as canonical JSON (sorted
  keys): the same parameters, scenario and metrics give the same key in every study and on
  every machine, which is what resuming a study in a directory relies on, and a change to what
  a run computes (the base scenario's ``duration_s``, another metrics function) changes its key,
  so a resumed study does not return the rows of what it no longer asks for. Its name is
  ``{study name}-{index:04d}``.
"""

from __future__ import annotations

import copy
import hashlib
import importlib
import inspect
import itertools
import json
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from .. import _coop
from ..errors import ScenarioError, _whole

#: The name of the seed axis, in parameters and table columns.
SEED = "seed"


@dataclass(frozen=True)
class RunSpec:
    """One run of a study: its place, its parameters (axis name → value) and its scenario."""

    index: int
    name: str
    key: str
    params: dict[str, Any]
    scenario: dict = field(repr=False)


def _canonical(v: Any, finite: bool = True, what: str = "a parameter") -> Any:
    """A JSON-ready copy of a parameter value (tuples as lists, numpy scalars and arrays as
    numbers and lists). ``finite=False`` lets NaN and ±∞ through (a metric may be NaN; the
    store writes it as null)."""
    if isinstance(v, Mapping):
        return {str(k): _canonical(x, finite, what) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_canonical(x, finite, what) for x in v]
    # Through _canonical again: a numpy NaN is refused like a Python one, an object array too.
    if hasattr(v, "item") and callable(v.item) and getattr(v, "shape", None) == ():
        return _canonical(v.item(), finite, what)
    if hasattr(v, "tolist") and callable(v.tolist):
        return _canonical(v.tolist(), finite, what)
    if finite and isinstance(v, float) and not math.isfinite(v):
        raise ValueError(f"not finite: {v}")
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    raise TypeError(f"{what} must be a number, a string, a list or a table, got {type(v).__name__}")


def metrics_ref(metrics: Callable[..., Any] | None) -> str | None:
    """What names a metrics function in a run's key: ``module:qualified name`` (the same for the
    function and for its ``"module:function"`` string)."""
    if metrics is None:
        return None
    fn: Any = metrics if hasattr(metrics, "__qualname__") else type(metrics)  # a callable object: its class
    return f"{getattr(fn, '__module__', '?')}:{fn.__qualname__}"


def run_key(params: Mapping[str, Any], scenario: Mapping[str, Any], metrics: str | None = None) -> str:
    """The key of the run of ``scenario`` (normalised) with these parameters and metrics (see
    :func:`metrics_ref`): what it computes, not only its place in a study."""
    what = {"params": _canonical(dict(params)), "scenario": _canonical(dict(scenario), finite=False),
            "metrics": metrics}
    text = json.dumps(what, sort_keys=True, separators=(",", ":"))
    return hashlib.sha1(text.encode()).hexdigest()[:12]


def _segments(path: str) -> list[str | int]:
    return [int(s) if s.isdigit() else s for s in path.split(".")]


def get_path(d: Any, path: str) -> Any:
    """The value at a dotted field path (``noise.velocity_std_m_s``, ``robots.3.mass_kg``)."""
    cur = d
    for s in _segments(path):
        if isinstance(s, int):
            if not isinstance(cur, list) or s >= len(cur):
                raise KeyError(s)
            cur = cur[s]
        else:
            if not isinstance(cur, dict) or s not in cur:
                raise KeyError(s)
            cur = cur[s]
    return cur


def set_path(d: dict, path: str, value: Any) -> None:
    """Sets the field at a dotted path of a normalised scenario (every field exists there)."""
    *head, last = _segments(path)
    cur: Any = d
    for s in head:
        cur = cur[s]
    cur[last] = value


def is_path(name: str) -> bool:
    """Whether an axis names a field of the scenario (a dotted path) rather than a builder's
    argument: with a builder, ``sigma`` is its argument and ``channel.drop_prob`` the field of
    the scenario it built (set after it)."""
    return "." in name


def resolve_builder(ref: str, what: str = "builder") -> Callable[..., Any]:
    """``"package.module:function"`` → the function (a study file's ``builder`` or ``metrics``)."""
    mod, sep, attr = ref.partition(":")
    if not sep or not mod or not attr:
        raise ScenarioError(f"study.{what}", f"must be 'module:function', got {ref!r}")
    try:
        fn = getattr(importlib.import_module(mod), attr)
    except (ImportError, AttributeError) as e:
        raise ScenarioError(f"study.{what}", f"{ref!r} cannot be imported: {e}") from None
    if not callable(fn):
        raise ScenarioError(f"study.{what}", f"{ref!r} is not callable")
    return fn


def _values(name: str, vs: Any) -> list[Any]:
    if isinstance(vs, (str, bytes, Mapping)) or not isinstance(vs, Iterable):
        raise ScenarioError(f"axes.{name}", "must be a list of values")
    out = list(vs)
    if not out:
        raise ScenarioError(f"axes.{name}", "has no values")
    for v in out:
        try:
            _canonical(v)
        except (TypeError, ValueError) as e:
            raise ScenarioError(f"axes.{name}", str(e)) from None
    return out


def _seeds(seeds: Any, base_seed: int) -> list[int] | None:
    """A count (an int, numpy's, a float with no fraction) or a sequence of seeds (a list, an
    array); anything else a ScenarioError naming ``seeds``, not a bare TypeError."""
    if seeds is None:
        return None
    if isinstance(seeds, (str, bytes, Mapping)) or not isinstance(seeds, Iterable) or getattr(seeds, "shape", None) == ():
        return [base_seed + i for i in range(_whole("seeds", seeds, 1))]
    out = [_whole(f"seeds[{i}]", s, 0) for i, s in enumerate(seeds)]
    if not out:
        raise ScenarioError("seeds", "must be a count ≥ 1 or a non-empty list of non-negative integers")
    if len(set(out)) != len(out):
        raise ScenarioError("seeds", "lists a seed twice")
    return out


def _check_arguments(builder: Callable[..., Any], axes: list[str], seeded: bool, fixed: Mapping[str, Any]) -> str:
    """The arguments a study passes its builder (the axes without a dot, ``seed`` when it has
    ``seeds``, ``fixed``) against its signature: a typo (``sgima``) is named here rather than by
    a TypeError in every run. A builder with ``**kwargs`` takes any name: what it was given
    beyond its named arguments comes back as a note for the error of a run it fails."""
    try:
        sig = inspect.signature(builder)
    except (TypeError, ValueError):  # no signature to read (a builtin): its runs will say
        return ""
    ps = list(sig.parameters.values())
    known = [p.name for p in ps if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    given = [(f"axes.{n}", n) for n in axes if not is_path(n)] + [(f"fixed.{k}", str(k)) for k in fixed]
    if seeded:
        given.append(("seeds", SEED))
    unknown = [(at, n) for at, n in given if n not in known]
    if not unknown:
        return ""
    name = getattr(builder, "__qualname__", type(builder).__name__)
    var = next((p.name for p in ps if p.kind is p.VAR_KEYWORD), None)
    if var is None:
        at, n = unknown[0]
        raise ScenarioError(at, f"{n!r} is not an argument of the builder {name} "
                            f"(its arguments: {', '.join(known) or 'none'})")
    return (f" ({', '.join(repr(n) for _, n in unknown)} not among its named arguments "
            f"{', '.join(known)}: passed in **{var})")


def expand(base: Any, axes: Mapping[str, Any], zip_axes: bool, seeds: Any,
           fixed: Mapping[str, Any], name: str, metrics: str | None = None) -> list[RunSpec]:
    """Every run of a study, validated (each scenario normalised) before anything runs.

    ``base``: a scenario (its fields are the axes' paths) or a builder called with the values of
    the axes without a dot in their name (and ``fixed``) as keyword arguments, returning a
    scenario whose fields the dotted axes then set. ``metrics``: the metrics' reference, part of
    each run's key (:func:`metrics_ref`)."""
    from ..runner import _as_dict

    names = list(axes)
    if SEED in names and seeds is not None:
        raise ScenarioError("seeds", "given both as `seeds` and as an axis named 'seed'")
    values = {n: _values(n, axes[n]) for n in names}
    builder = base if callable(base) and not isinstance(base, Mapping) else None
    note = ""
    if builder is None:
        if fixed:
            raise ScenarioError("fixed", "applies to a builder only; set the fields in the base scenario")
        try:
            base_n = _coop.normalize(_as_dict(base))
        except ScenarioError as e:
            raise ScenarioError(f"base.{e.field}", e.reason) from None
        for n in names:
            try:
                get_path(base_n, n)
            except (KeyError, IndexError, TypeError):
                raise ScenarioError(f"axes.{n}", "no such field in the scenario (a dotted path of "
                                    "its normalised form, e.g. 'noise.velocity_std_m_s')") from None
        base_seed = int(base_n["seed"])
    else:
        base_n = None
        base_seed = _whole("fixed.seed", fixed.get(SEED, 1))
        note = _check_arguments(builder, names, seeds is not None, fixed)
    seed_list = _seeds(seeds, base_seed)
    if zip_axes and names:
        lengths = {n: len(values[n]) for n in names}
        if len(set(lengths.values())) != 1:
            raise ScenarioError("axes", f"zipped axes must have equal lengths, got {lengths}")
        combos: Iterable[tuple] = zip(*(values[n] for n in names))
    else:
        combos = itertools.product(*(values[n] for n in names))
    grid = [dict(zip(names, c)) for c in combos]
    if seed_list is not None:
        names = names + [SEED]
        grid = [{**p, SEED: s} for p in grid for s in seed_list]
    runs: list[RunSpec] = []
    seen: dict[str, int] = {}
    for i, params in enumerate(grid):
        same = json.dumps(_canonical(params), sort_keys=True)
        if same in seen:
            raise ScenarioError("axes", f"runs {seen[same]} and {i} have the same parameters {params}")
        seen[same] = i
        if builder is not None:
            kwargs = {k: v for k, v in params.items() if not is_path(k)}
            try:
                d = _as_dict(builder(**{**fixed, **kwargs}))
                d = copy.deepcopy(d)
                paths = {k: v for k, v in params.items() if is_path(k)}
                if paths:
                    d = _coop.normalize(d)
                    for n, v in paths.items():
                        try:
                            get_path(d, n)
                        except (KeyError, IndexError, TypeError):
                            raise ScenarioError(f"axes.{n}", "no such field in the scenario the builder made "
                                                "(a dotted path of its normalised form)") from None
                        set_path(d, n, _canonical(v))
            except ScenarioError as e:
                if e.field.startswith("axes."):
                    raise
                raise ScenarioError(f"runs[{i}] {params}: {e.field}", e.reason) from None
            except Exception as e:  # noqa: BLE001 — any builder's failure (an IndexError for n=0), named by its run
                raise ScenarioError(f"runs[{i}] {params}",
                                    f"the builder failed: {type(e).__name__}: {e}{note}") from None
        else:
            assert base_n is not None
            d = copy.deepcopy(base_n)
            for n, v in params.items():
                set_path(d, n, _canonical(v))
        try:
            d = _coop.normalize(d)
        except ScenarioError as e:
            raise ScenarioError(f"runs[{i}] {params}: {e.field}", e.reason) from None
        p = {n: _canonical(params[n]) for n in names}
        runs.append(RunSpec(i, f"{name}-{i:04d}", run_key(p, d, metrics), p, d))
    return runs
