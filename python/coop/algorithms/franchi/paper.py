"""Franchi et al.: decentralized estimation and control of an unknown load, reproduced.

The issue's load: m = 3 kg, J = 0.5 kg·m² about its centre of mass, the centre of mass 0.1 m from
the contacts' centroid, contacts spread around a ~0.5 m radius; n = 6 and n = 20 massless
robots on a ring graph, σ = 0 and σ = 0.01 m/s on each measured velocity component. Choices
(docs/reproductions/franchi.md): the contact angles and radii are jittered deterministically
(no symmetry helps the estimator), the load starts with a 0.05 rad/s counter-clockwise nudge that
the spin-up amplifies, dt = 0.01 s, and the task is v_C^d = (0.2, 0) m/s with ω^d = 0. The graph
links each robot to those two and three places away around the load (circulant {2, 3}): adjacent
contacts are the closest, and their relative velocity is the first to drown in sensor noise.
Teams of 5 or fewer, where those offsets do not exist, are linked completely.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ... import graph
from ...runner import run
from ...scenario import Noise, Payload, Scenario
from . import FRANCHI_NOISY, Franchi
from .metrics import franchi_metrics

M_KG = 3.0
J_KG_M2 = 0.5
Z_C_M = 0.1
RADIUS_M = 0.5
DT_S = 0.01
TRACK_S = 20.0
SPIN_NUDGE_RAD_S = 0.05
GRAPH_OFFSETS = (2, 3)


def contact_points(n: int) -> list[list[float]]:
    """n contacts around RADIUS_M, angles and radii jittered by fixed irrational sequences."""
    pts = []
    for i in range(n):
        j = math.sin(i * 2.399963)
        a = 2 * math.pi * (i + 0.3 * j) / n
        r = RADIUS_M * (1 + 0.1 * math.cos(i * 1.7))
        pts.append([r * math.cos(a), r * math.sin(a)])
    return pts


def scenario(n: int = 6, sigma: float = 0.0, mode: str = "estimated", seed: int = 1, **overrides: Any) -> Scenario:
    """The reproduction's scenario. ``sigma > 0`` uses :data:`coop.algorithms.FRANCHI_NOISY`."""
    pts = contact_points(n)
    g = np.mean(np.asarray(pts), axis=0)
    d = math.radians(30.0)
    sections: dict[str, dict] = {k: dict(v) for k, v in FRANCHI_NOISY.items()} if sigma > 0 else {}
    # The slides' excitation: fixed amplitudes (the library's default scales them to the load).
    sections.setdefault("excitation", {})["max_speed_m_s"] = 0.0
    for k, v in overrides.items():
        sections.setdefault(k, {}).update(v)
    algo = Franchi(mode=mode, phases=sections.get("phases"), excitation=sections.get("excitation"),
                              estimator=sections.get("estimator"))
    sc = Scenario(
        name=f"franchi-n{n}-sigma{sigma:g}-{mode}",
        payload=Payload.disc(0.6, mass_kg=M_KG, inertia_kg_m2=J_KG_M2,
                             com_offset_m=[float(g[0] - Z_C_M * math.cos(d)), float(g[1] - Z_C_M * math.sin(d))]),
        robots=[{"attach_m": p} for p in pts],
        graph=graph.circulant(GRAPH_OFFSETS) if n > 2 * max(GRAPH_OFFSETS) - 1 else graph.complete(),
        algorithm=algo,
        noise=Noise(velocity_std_m_s=sigma),
        initial={"twist": [0.0, 0.0, SPIN_NUDGE_RAD_S]},
        duration_s=1.0,
        dt_s=DT_S,
        seed=seed,
    )
    return sc.replace(duration_s=identification_s(sc) + TRACK_S)


def identification_s(sc: Scenario | dict) -> float:
    """When tracking starts: the sum of the (default-filled) phase durations."""
    d = sc.validate() if isinstance(sc, Scenario) else sc
    return float(sum(v for k, v in d["algorithm"]["phases"].items() if k.endswith("_s")))


def reproduce(sizes: tuple[int, ...] = (6, 20), sigmas: tuple[float, ...] = (0.0, 0.01), seed: int = 1,
              progress: bool = False, keep_results: bool = False) -> dict[str, Any]:
    """Every (n, σ) pair, ideal and estimated on the same scenario: one row each (case
    ``n6-sigma0``, …), the issue's JSON keys."""
    rows: list[dict] = []
    for n in sizes:
        for sigma in sigmas:
            est = run(scenario(n, sigma, "estimated", seed), progress=progress)
            ideal = run(scenario(n, sigma, "ideal", seed), progress=progress)
            row = franchi_metrics(est, ideal)
            row = {"case": f"n{n}-sigma{sigma:g}", "n": n, "sigma": sigma, **row}
            if keep_results:
                row["_figures"] = {f"franchi-n{n}-sigma{sigma:g}.png": (est, {"ideal": ideal})}
            rows.append(row)
    setup = {"m_kg": M_KG, "J_kg_m2": J_KG_M2, "z_C_m": Z_C_M, "radius_m": RADIUS_M, "dt_s": DT_S,
             "track_s": TRACK_S, "spin_nudge_rad_s": SPIN_NUDGE_RAD_S, "graph_offsets": list(GRAPH_OFFSETS),
             "seed": seed}
    return {"paper": "franchi", "setup": setup, "rows": rows}
