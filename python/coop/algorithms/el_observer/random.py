"""Random el_observer runs, each with one arm's crash (issue 22, part 6): the study of
``docs/studies/el-observer-random.toml``, scored against the issue's target — the load point
never more than 5 cm past the move's end after any one crash, and either the goal reached or
a stop that says so (``team_stopped``).

The class drawn, around the reproduction's task (``docs/reproductions/el-observer.md``: its
arms, wrists, gains, a 0.4 m square load): 3–6 arms around the load, the interaction case (the
squeeze of the reproduction, scaled to the team) or the kinematic one (1 in 3), a load of
1.5–6 kg (log-uniform) and 0.03–0.2 kg·m², a rest-to-rest move of 1–3 m in any direction with a
turn of up to ±0.3 rad, over 8–15 s (its peak speed at most 0.45 m/s) from t = 1 s; one or two
leaders; a line or a ring; the papers' noise or none; drops of 0–10 % in half the runs and a
latency of 1 or 2 rounds. Then one arm (any, leaders included) crash-stops at a time drawn over
the move and the 2 s after it. Each run holds 4 s after its move.

Every draw comes from ``case`` alone (numpy's PCG64 seeded with it); ``seed`` is the run's own.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ... import graph as graphs
from ... import robots
from ...errors import ScenarioError
from ...scenario import Noise, Payload, Scenario
from .. import Move
from . import ElObserver
from . import faults
from .paper import DT_S, GRASP, JOINT_STD, SUBSTEPS, WRENCH_STD, squeeze

TEAM = (3, 6)
MASS_KG = (1.5, 6.0)
INERTIA_KG_M2 = (0.03, 0.2)
DISTANCE_M = (1.0, 3.0)
TURN_RAD = 0.3
MOVE_S = (8.0, 15.0)
PEAK_M_S = 0.45
#: The septic rest-to-rest law's peak speed is this times distance / duration.
SEPTIC_PEAK = 35.0 / 16.0
T0_S = 1.0
HOLD_S = 4.0
DROPS = (0.0, 0.1)


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def draw(case: int) -> dict[str, Any]:
    """The parameters of case ``case``, as plain values."""
    rng = np.random.default_rng([22, 61, int(case)])
    n = int(rng.integers(TEAM[0], TEAM[1] + 1))
    mode = "kinematic" if rng.uniform() < 1.0 / 3.0 else "interaction"
    mass, inertia = _log_uniform(rng, *MASS_KG), _log_uniform(rng, *INERTIA_KG_M2)
    dist, heading = rng.uniform(*DISTANCE_M), rng.uniform(0.0, 2 * math.pi)
    turn = rng.uniform(-TURN_RAD, TURN_RAD)
    # Whole tenths of a second, so the run is a whole number of steps.
    move_s = math.ceil(10 * rng.uniform(max(MOVE_S[0], SEPTIC_PEAK * dist / PEAK_M_S), MOVE_S[1])) / 10
    leaders = sorted(int(i) for i in rng.choice(n, size=int(rng.integers(1, 3)), replace=False))
    drops = float(rng.uniform(*DROPS)) if rng.uniform() < 0.5 else 0.0
    return {
        "case": int(case), "n": n, "mode": mode, "mass_kg": mass, "inertia_kg_m2": inertia,
        "to": [dist * math.cos(heading), dist * math.sin(heading), turn], "distance_m": dist,
        "move_s": move_s, "leaders": leaders, "graph": str(rng.choice(["line", "ring"])),
        "noise": float(rng.choice([0.0, 1.0])), "drop_prob": drops,
        "latency_rounds": int(rng.integers(1, 3)), "crash_robot": int(rng.integers(0, n)),
        "crash_t_s": float(rng.uniform(T0_S, T0_S + move_s + 2.0)),
    }


def scenario(case: int = 0, seed: int = 1) -> Scenario:
    """Case ``case`` of the class as a scenario."""
    d = draw(case)
    n = d["n"]
    interaction = d["mode"] == "interaction"
    algo = ElObserver(reference=Move([0.0, 0.0, 0.0], d["to"], d["move_s"], T0_S), mode=d["mode"],
                      leaders=d["leaders"], internal_wrench_desired=squeeze(n) if interaction else None)
    sc = Scenario(
        name=f"el-observer-random-{case}",
        payload=Payload.box([0.2, 0.2], mass_kg=d["mass_kg"], inertia_kg_m2=d["inertia_kg_m2"]),
        robots=robots.manipulators(n),
        graph=graphs.line() if d["graph"] == "line" else graphs.ring(),
        algorithm=algo,
        grasp=GRASP,
        noise=Noise(joint_pos_std=JOINT_STD * d["noise"], joint_vel_std=JOINT_STD * d["noise"],
                    wrench_std=WRENCH_STD * d["noise"]),
        channel={"drop_prob": d["drop_prob"], "latency_rounds": d["latency_rounds"],
                 "crashes": [{"robot": d["crash_robot"], "t_s": d["crash_t_s"]}]},
        duration_s=T0_S + d["move_s"] + HOLD_S,
        dt_s=DT_S,
        seed=seed,
        execution={"physics_substeps": SUBSTEPS},
    )
    try:
        sc.validate()
    except ScenarioError as e:
        # Many wrists on a light, low-inertia load stiffen its side of the springs: validation
        # asks for 5–7 sub-steps in some draws; those get twice the reproduction's.
        if e.field != "execution.physics_substeps":
            raise
        sc = sc.replace(execution={"physics_substeps": 2 * SUBSTEPS})
    return sc


def case_of(res: Any) -> int:
    """The case a run of this study was built from (its scenario's name)."""
    return int(str(res.scenario["name"]).rsplit("-", 1)[-1])


def row(res: Any) -> dict[str, Any]:
    """The fault study's score (:func:`coop.algorithms.el_observer.faults.row`: overshoot, rest,
    ``team_stopped``, ``fault_why``, ``fault_meets_target``) beside the drawn parameters
    (``el_`` + their names), and whether the crash came during the move or after it."""
    d = draw(case_of(res))
    out = {f"el_{k}": v for k, v in d.items() if k != "case"}
    out["el_crash_in_move"] = bool(d["crash_t_s"] < T0_S + d["move_s"])
    out.update(faults.row(res))
    return out
