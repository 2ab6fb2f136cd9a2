"""Analysis of results: :func:`summary`, the headline numbers of any run (each algorithm adds its
own through the registry, :mod:`coop.algorithms`), and — under their old names — the metrics
that live in each algorithm's folder (``coop.algorithms.<kind>.metrics``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ._stats import fit_decay_rate, settle_time
from .verdict import flat as verdict_flat
from .algorithms import entry
from .algorithms.el_observer.metrics import el_observer_errors, el_observer_metrics
from .algorithms.franchi.metrics import (
    FRANCHI_PHASES,
    FRANCHI_SETTLE,
    FRANCHI_VALID_ALL,
    FranchiTruth,
    franchi_errors,
    franchi_metrics,
    franchi_phase_times,
    franchi_tracking_rms,
    franchi_truth,
)
from .algorithms.predictive_adaptive.metrics import predictive_adaptive_metrics
from .algorithms.transport_pi.metrics import TransportSeries, berman, berman_geometry, linear_V, transport_metrics

__all__ = [
    "FRANCHI_PHASES", "FRANCHI_SETTLE", "FRANCHI_VALID_ALL", "FranchiTruth", "TransportSeries", "berman",
    "berman_geometry", "el_observer_errors", "el_observer_metrics", "fit_decay_rate", "franchi_errors",
    "franchi_metrics", "franchi_phase_times", "franchi_tracking_rms", "franchi_truth", "linear_V",
    "predictive_adaptive_metrics", "settle_time", "summary", "transport_metrics",
]


def summary(res: Any) -> dict:
    """Headline numbers of a run, JSON-ready: what every run has (team, duration, traffic,
    state, warnings), then the metrics its algorithm registers (none when the channels they
    need were not recorded)."""
    out: dict[str, Any] = {
        "name": res.scenario.get("name", ""),
        "algorithm": res.algorithm,
        "n": res.n,
        "duration_s": float(res.t[-1]),
        "samples": int(len(res.t)),
        "bytes_sent_per_robot_step_mean": float(np.mean(res.network.bytes_per_robot_step())),
        "msgs_dropped": int(res.network.msgs_dropped.sum()),
        "agent_state_bytes_max": int(res.state_bytes.max()) if len(res.state_bytes) else 0,
        "warnings": res.warnings,
    }
    out.update(entry(res.algorithm).summary(res))
    out.update(verdict_flat(res.verdict()))
    return out
