"""The franchi fault sweep of docs/reproductions/franchi.md ("Faults") as two studies'
ingredients (docs/studies/franchi-faults-{lossy,crash}.toml): the scenario of one run and the
row it is scored by.

The paper's n = 6 team, noise-free, the defaults (nothing tuned for the channel), 30 s more than
the reproduction so that a repeated identification has time to finish. A crash run has 10 %
drops and a latency of 2 rounds; one robot (id 2) or two (ids 0 and 3, 1.3 s apart) crash-stop
1 s after the start of the phase named (:data:`PHASE_TIMES`, the starts of the reproduction's
phases plus 1 s).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...scenario import Scenario
from .metrics import FRANCHI_VALID_ALL, franchi_truth

#: When a crash happens, by the phase it interrupts (s).
PHASE_TIMES = {"spin": 10.0, "inertia": 25.0, "observe": 40.0, "mass": 52.0, "track": 62.0}
#: The robots that crash: one, or two.
CRASHED = {1: [2], 2: [0, 3]}
EXTRA_S = 30.0


def channel(drop_prob: float, latency_rounds: int, phase: str | None = None, crashed: int = 0) -> dict:
    """The run's channel section, as the fault sweep's rows record it."""
    if phase is None:
        return {"drop_prob": drop_prob, "latency_rounds": latency_rounds}
    if phase not in PHASE_TIMES or crashed not in CRASHED:
        raise ValueError(f"phase must be one of {list(PHASE_TIMES)} and crashed 1 or 2, got {phase!r}, {crashed!r}")
    t = PHASE_TIMES[phase]
    crashes = [{"robot": r, "t_s": t + 1.3 * i} for i, r in enumerate(CRASHED[crashed])]
    return {"crashes": crashes, "drop_prob": drop_prob, "latency_rounds": latency_rounds}


def scenario(drop_prob: float = 0.0, latency_rounds: int = 1, phase: str | None = None, crashed: int = 0,
             seed: int = 1) -> Scenario:
    """One run of the sweep: the lossy case without ``phase``, a crash case with it."""
    from .paper import scenario as paper_scenario

    d = paper_scenario(6).to_dict()
    d["channel"] = channel(drop_prob, latency_rounds, phase, crashed)
    d["seed"] = seed
    d["duration_s"] += EXTRA_S
    return Scenario.from_dict(d)


def row(res: Any) -> dict[str, Any]:
    """The fault sweep's score of a run, at its end: the worst live robot's relative m and J
    error and z_C error (NaN when no live robot holds a valid estimate), how many robots are
    alive and valid, whether a valid estimate is off by more than 5 %, the load's peak speed,
    the number of warnings. Keys prefixed ``fault_`` (beside the summary's own)."""
    tr = franchi_truth(res)
    e = res.estimates
    alive = res.robots.alive[-1]
    valid = np.nan_to_num(e["valid"][-1, :, 0]) == FRANCHI_VALID_ALL
    m_err = np.abs(e["m"][-1, :, 0] / tr.m_kg - 1.0)
    j_err = np.abs(e["J"][-1, :, 0] / tr.J_kg_m2 - 1.0)
    zc = np.linalg.norm(e["z_c"][-1] - tr.z_c[-1], axis=1)
    ok = alive & valid

    def worst(a: np.ndarray) -> float:
        return float(np.max(a[ok])) if ok.any() else float("nan")

    return {
        "fault_alive": int(alive.sum()), "fault_valid": int(ok.sum()),
        "fault_m_rel_err": worst(m_err), "fault_J_rel_err": worst(j_err), "fault_z_C_err_m": worst(zc),
        "fault_wrong_but_valid": bool(np.any(ok & ((m_err > 0.05) | (j_err > 0.05)))),
        "fault_peak_speed_m_s": float(np.abs(res.payload.twist[:, :2]).max()),
        "fault_warnings": len(res.warnings),
    }
