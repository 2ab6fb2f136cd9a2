"""Communication graphs. Each builder returns the scenario's ``graph`` dict; the native core
builds and validates the graph (self-loops, duplicates and unknown robots are ScenarioErrors)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from .errors import ScenarioError, _number, _whole


def ring() -> dict:
    return {"kind": "ring"}


def circulant(offsets: Sequence[int]) -> dict:
    """Robot i linked to i ± o (mod n) for each offset o: a ring lattice of degree 2·len(offsets)
    (less where o and n − o coincide). ``circulant([1])`` is the ring."""
    if isinstance(offsets, (str, bytes)) or not isinstance(offsets, Iterable):
        raise ScenarioError("graph.offsets", f"must be a list of whole numbers, got {offsets!r}")
    return {"kind": "circulant", "offsets": [_whole(f"graph.offsets[{i}]", o) for i, o in enumerate(offsets)]}


def line() -> dict:
    return {"kind": "line"}


def complete() -> dict:
    return {"kind": "complete"}


def star(center: int = 0) -> dict:
    """Every robot linked to ``center`` (a coordinator)."""
    return {"kind": "star", "center": _whole("graph.center", center)}


def k_nearest(k: int) -> dict:
    """Each robot linked to its ``k`` nearest others by attachment point (symmetrised)."""
    return {"kind": "k_nearest", "k": _whole("graph.k", k)}


def disk(radius_m: float) -> dict:
    """Robots whose attachment points lie within ``radius_m`` of each other."""
    return {"kind": "disk", "radius_m": _number("graph.radius_m", radius_m)}


def random_geometric(radius: float, seed: int = 0) -> dict:
    """n points uniform in the unit square (from ``seed``), linked within ``radius``."""
    return {"kind": "random_geometric", "radius": _number("graph.radius", radius), "seed": _whole("graph.seed", seed)}


def explicit(edges: Iterable[Sequence[int]]) -> dict:
    """An undirected edge list over robots 0..n-1, each edge once."""
    if isinstance(edges, (str, bytes)) or not isinstance(edges, Iterable):
        raise ScenarioError("graph.edges", f"must be a list of (a, b) pairs, got {edges!r}")
    out = []
    for i, e in enumerate(edges):
        f = f"graph.edges[{i}]"
        pair = list(e) if isinstance(e, Iterable) and not isinstance(e, (str, bytes)) else None
        if pair is None or len(pair) != 2:
            raise ScenarioError(f, f"must be a pair of robot ids, got {e!r}")
        out.append([_whole(f, pair[0]), _whole(f, pair[1])])
    return {"kind": "explicit", "edges": out}


def from_networkx(g: Any) -> dict:
    """A networkx graph whose nodes are the integers 0..n-1."""
    nodes = sorted(g.nodes())
    if nodes != list(range(len(nodes))):
        raise ScenarioError("graph", "networkx nodes must be the integers 0..n-1 (use nx.convert_node_labels_to_integers)")
    return explicit((int(a), int(b)) for a, b in g.edges())
