"""Communication graphs. Each builder returns the scenario's ``graph`` dict; the native core
builds and validates the graph (self-loops, duplicates and unknown robots are ScenarioErrors)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any


def ring() -> dict:
    return {"kind": "ring"}


def circulant(offsets: Sequence[int]) -> dict:
    """Robot i linked to i ± o (mod n) for each offset o: a ring lattice of degree 2·len(offsets)
    (less where o and n − o coincide). ``circulant([1])`` is the ring."""
    return {"kind": "circulant", "offsets": [int(o) for o in offsets]}


def line() -> dict:
    return {"kind": "line"}


def complete() -> dict:
    return {"kind": "complete"}


def star(center: int = 0) -> dict:
    """Every robot linked to ``center`` (a coordinator)."""
    return {"kind": "star", "center": int(center)}


def k_nearest(k: int) -> dict:
    """Each robot linked to its ``k`` nearest others by attachment point (symmetrised)."""
    return {"kind": "k_nearest", "k": int(k)}


def disk(radius_m: float) -> dict:
    """Robots whose attachment points lie within ``radius_m`` of each other."""
    return {"kind": "disk", "radius_m": float(radius_m)}


def random_geometric(radius: float, seed: int = 0) -> dict:
    """n points uniform in the unit square (from ``seed``), linked within ``radius``."""
    return {"kind": "random_geometric", "radius": float(radius), "seed": int(seed)}


def explicit(edges: Iterable[Sequence[int]]) -> dict:
    """An undirected edge list over robots 0..n-1, each edge once."""
    return {"kind": "explicit", "edges": [[int(a), int(b)] for a, b in edges]}


def from_networkx(g: Any) -> dict:
    """A networkx graph whose nodes are the integers 0..n-1."""
    nodes = sorted(g.nodes())
    if nodes != list(range(len(nodes))):
        from .errors import ScenarioError

        raise ScenarioError("graph", "networkx nodes must be the integers 0..n-1 (use nx.convert_node_labels_to_integers)")
    return explicit((int(a), int(b)) for a, b in g.edges())
