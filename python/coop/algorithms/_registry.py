"""The algorithm registry: what the package knows of each algorithm besides its builder — the
metrics :func:`coop.analysis.summary` adds, its standard figure, and the papers ``python -m coop
reproduce`` runs. Each algorithm's folder registers itself with one :func:`register` call; the
entries name their functions as ``"module:function"`` strings, imported when first used (so
``import coop`` loads no plotting or reproduction code)."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any


def _resolve(ref: str) -> Callable[..., Any]:
    module, _, name = ref.partition(":")
    return getattr(importlib.import_module(module), name)


@dataclass(frozen=True)
class Paper:
    """A reproduction: ``python -m coop reproduce <name>``.

    ``reproduce`` (``"module:function"``) takes ``progress`` and ``keep_results`` and returns a
    :class:`Reproduction`-shaped dict; ``columns`` are the row keys the CLI's table shows."""

    name: str
    reproduce: str
    columns: tuple[str, ...]
    title: str = ""

    def run(self, progress: bool = False, keep_results: bool = False) -> dict[str, Any]:
        return _resolve(self.reproduce)(progress=progress, keep_results=keep_results)


@dataclass(frozen=True)
class Entry:
    """One algorithm. ``metrics(res) -> dict`` gives the headline numbers of a run (an empty
    dict when the channels it needs were not recorded); ``figure(res, fig=None, **kw)`` draws
    its standard figure. ``points(res) -> (T, n, 2) array`` (optional) gives where each robot's
    estimates put the load's centre of mass, world frame, metres (NaN where a robot has none):
    animations draw them beside the true C, labelled ``points_label``."""

    kind: str
    metrics: str | None = None
    figure: str | None = None
    papers: tuple[Paper, ...] = field(default_factory=tuple)
    points: str | None = None
    points_label: str = "estimates of C"

    def summary(self, res: Any) -> dict[str, Any]:
        return dict(_resolve(self.metrics)(res)) if self.metrics else {}

    def plot(self, res: Any, **kw: Any) -> Any:
        if self.figure is None:
            raise ValueError(f"no standard figure for algorithm {self.kind!r}")
        return _resolve(self.figure)(res, **kw)

    def estimated_points(self, res: Any) -> Any:
        """Each robot's estimate of C, (T, n, 2), or None when the algorithm has none."""
        return _resolve(self.points)(res) if self.points else None


_ENTRIES: dict[str, Entry] = {}


def register(entry: Entry) -> Entry:
    """Adds an algorithm (its ``kind`` must be the Rust table's, and new)."""
    if entry.kind in _ENTRIES:
        raise ValueError(f"algorithm {entry.kind!r} is registered twice")
    taken = {p.name for e in _ENTRIES.values() for p in e.papers}
    for p in entry.papers:
        if p.name in taken:
            raise ValueError(f"paper {p.name!r} is registered twice")
    _ENTRIES[entry.kind] = entry
    return entry


def entry(kind: str) -> Entry:
    """The registered algorithm ``kind``."""
    try:
        return _ENTRIES[kind]
    except KeyError:
        raise ValueError(f"unknown algorithm {kind!r} (registered: {', '.join(_ENTRIES)})") from None


def entries() -> list[Entry]:
    """Every registered algorithm, in registration order."""
    return list(_ENTRIES.values())


def papers() -> dict[str, Paper]:
    """Every reproduction by its CLI name."""
    return {p.name: p for e in _ENTRIES.values() for p in e.papers}
