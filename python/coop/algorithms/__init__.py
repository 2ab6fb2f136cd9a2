"""Algorithm selectors — each returns the scenario's ``algorithm`` dict — and the registry.

Each algorithm has a folder here (``coop.algorithms.<kind>``): its builder, its metrics, its
standard figure and its paper's reproduction, registered with :func:`register`. The imports
below are the one list of them (``docs/adding-an-algorithm.md``)."""

from ._common import Move
from ._registry import Entry, Paper, entries, entry, papers, register

# The registry: one line per algorithm.
from .transport_pi import TransportPI
from .consensus import Consensus
from .franchi import FRANCHI_NOISY, Franchi
from .el_observer import ElObserver
from .predictive_adaptive import PredictiveAdaptive
from .force_ants import ForceAnts
from .python import Python

__all__ = [
    "FRANCHI_NOISY", "Consensus", "ElObserver", "Entry", "ForceAnts", "Franchi", "Move", "Paper", "PredictiveAdaptive",
    "Python", "TransportPI", "entries", "entry", "papers", "register",
]
