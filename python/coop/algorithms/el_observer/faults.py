"""Both manipulator algorithms under channel faults and an arm's crash (issue 22, part 4), as a
study's ingredients (``docs/studies/el-observer-faults.toml``): the scenario of one run and the
row it is scored by. The row is shared with ``predictive_adaptive`` (its scenario is in
:mod:`coop.algorithms.predictive_adaptive.faults`), so that both are scored by one rule.

Each algorithm on its own reproduction's interaction case (four arms, the 3 kg load carried
3 m in 15 s from t = 1 s, the papers' noise, models 15 % off), with the channel's Bernoulli
drops and latency, and optionally one arm's crash-stop at :data:`CRASH_T_S`, mid-move.

The target (issue 22): the load point never more than 5 cm past the move's end after any one
crash, and either the goal reached or a robot saying that the team stopped
(:data:`STOP_CODES`). A run that misses it should still say why: the row separates what the
robots reported from what only the verdict (which sees the truth) says.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...scenario import Scenario

#: When an arm crashes (s): mid-move (the move runs 1–16 s; the load is then ≈ 1.25 m along,
#: at ≈ 0.43 m/s, its fastest).
CRASH_T_S = 8.0
#: The ``crash`` axis' value for a run without a crash.
NO_CRASH = -1
ALGORITHMS = ("el_observer", "predictive_adaptive")
#: The warning with which a robot of each algorithm says it stopped the team (el_observer: a
#: silent neighbour taken as crashed, the stop flooded; predictive_adaptive: a silent leaf taken
#: as crashed by the coordinator, which tells the others to stop, or a silent coordinator taken
#: as crashed by a leaf).
STOP_CODES = {"el_observer": "team_stopped", "predictive_adaptive": "team_stopped"}
#: Warnings the verdict gives from the truth: no robot said them.
VERDICT_CODES = frozenset({"goal_missed", "valid_but_wrong"})
#: The goals' tolerance (m), as ``manipulation::move_goals`` sets it.
TOLERANCE_M = 0.05
#: The load is at rest when its speed stays under this over the last second (m/s).
REST_M_S = 0.01
#: How long after a crash the load's speed is watched from (s): the team has noticed the
#: silence and braked by then (the row's ``fault_rest_after_crash_s``: 0.9 s at most in the
#: study, docs/reproductions/el-observer.md).
AFTER_CRASH_S = 2.0


def channel(drop_prob: float = 0.0, latency_rounds: int = 1, crash: int = NO_CRASH) -> dict:
    """The run's channel section: drops, latency, and arm ``crash``'s crash-stop at
    :data:`CRASH_T_S` (none for :data:`NO_CRASH`)."""
    out: dict = {"drop_prob": float(drop_prob), "latency_rounds": int(latency_rounds)}
    if int(crash) != NO_CRASH:
        out["crashes"] = [{"robot": int(crash), "t_s": CRASH_T_S}]
    return out


def el_observer_scenario(drop_prob: float = 0.0, latency_rounds: int = 1, crash: int = NO_CRASH,
                         seed: int = 1) -> Scenario:
    """el_observer's interaction case (``coop.paper.el_observer``) on this channel."""
    from .paper import scenario as paper_scenario

    d = paper_scenario("interaction", seed=seed).to_dict()
    d["channel"] = channel(drop_prob, latency_rounds, crash)
    d["name"] = f"{d['name']}-faults"
    return Scenario.from_dict(d)


def scenario(algorithm: str = "el_observer", drop_prob: float = 0.0, latency_rounds: int = 1,
             crash: int = NO_CRASH, seed: int = 1) -> Scenario:
    """One run of the study: ``algorithm`` (one of :data:`ALGORITHMS`) on its reproduction's
    interaction case with this channel and crash (``crash`` an arm's id, or
    :data:`NO_CRASH`)."""
    if algorithm == "el_observer":
        return el_observer_scenario(drop_prob, latency_rounds, crash, seed)
    if algorithm == "predictive_adaptive":
        from ..predictive_adaptive.faults import scenario as pa_scenario

        return pa_scenario(drop_prob, latency_rounds, crash, seed)
    from ...errors import ScenarioError

    raise ScenarioError("algorithm", f"must be one of {', '.join(ALGORITHMS)}, got {algorithm!r}")


def load_point(res: Any) -> np.ndarray:
    """(T, 2) the point the algorithm's reference moves, as the plant has it: the centre of mass
    (el_observer), the body-frame origin (predictive_adaptive)."""
    return res.payload.com if res.algorithm == "el_observer" else res.payload.pose[:, :2]


def _along(res: Any) -> np.ndarray:
    """The move's direction (unit, world frame)."""
    ref = res.scenario["algorithm"]["reference"]
    d = np.asarray(ref["to"][:2], float) - np.asarray(ref["from"][:2], float)
    return d / np.linalg.norm(d)


def overshoot_m(res: Any) -> float:
    """How far the load point went past the move's end along the move (m, 0 if never): the
    verdict's overshoot measure, recomputed here from the recorded payload."""
    b = np.asarray(res.scenario["algorithm"]["reference"]["to"][:2], float)
    return float(max(0.0, float(((load_point(res) - b) @ _along(res)).max())))


def _after_crash(res: Any, p: np.ndarray) -> tuple[float, float, float]:
    """The load's largest speed from :data:`AFTER_CRASH_S` after the first crash on (m/s), how
    far its point went on along the move after the crash (m), and how long after the crash its
    speed fell under :data:`REST_M_S` for good (s; NaN if it never did); NaN without a crash."""
    nan = float("nan")
    crashes = res.scenario.get("channel", {}).get("crashes", [])
    if not crashes:
        return nan, nan, nan
    t_crash = min(float(c["t_s"]) for c in crashes)
    later, since = res.t >= t_crash + AFTER_CRASH_S, res.t >= t_crash
    speed = np.linalg.norm(res.payload.twist[:, :2], axis=1)
    after = float(speed[later].max()) if later.any() else nan
    travel = float(((p[since] - p[since][0]) @ _along(res)).max()) if since.any() else nan
    moving = np.nonzero(speed[since] >= REST_M_S)[0]
    t_since = res.t[since]
    if not since.any() or (len(moving) and moving[-1] + 1 >= len(t_since)):
        rest = nan
    else:
        rest = float(t_since[moving[-1] + 1] - t_crash) if len(moving) else 0.0
    return after, travel, rest


def row(res: Any) -> dict[str, Any]:
    """A run's score at its end, beside the summary's own keys (the verdict's ``goal_reached``,
    ``goals_missed``, ``task_err_position``, ``task_err_overshoot``, and the algorithm's
    ``task_err_final_m``, over the live robots' readings for el_observer, from the truth for
    predictive_adaptive): robots alive; the overshoot and the load point's distance from the
    move's end at the end (m); its largest speed over the last second and whether that is rest,
    and from :data:`AFTER_CRASH_S` after the first crash on; how far it went on along the move
    after that crash (its braking distance, m) and how long after it the load came to rest (s,
    under :data:`REST_M_S` for good; all three NaN without a crash);
    whether a robot said the team stopped (:data:`STOP_CODES`); the robots' own warning codes;
    ``fault_why`` — for a run that missed a goal, the robots' stop code if they gave it, else
    ``goal_missed`` if only the verdict said so, else empty (silent); and whether the run met
    the target (overshoot ≤ 5 cm, and the goal reached or the stop said)."""
    from ... import arms

    codes = sorted({w.code for w in res.warnings})
    said = [c for c in codes if c not in VERDICT_CODES]
    stop = STOP_CODES[res.algorithm]
    goals = [g for g in res.verdict()["goals"] if g["reached"] is not None]
    reached = bool(goals) and all(g["reached"] for g in goals)
    to = np.asarray(res.scenario["algorithm"]["reference"]["to"][:2], float)
    p = load_point(res)
    last = arms.last_second(res)
    speed = float(np.linalg.norm(res.payload.twist[last, :2], axis=1).max())
    over = overshoot_m(res)
    after, travel, rest = _after_crash(res, p)
    stop_said = stop in codes
    why = "" if reached else stop if stop_said else "goal_missed" if "goal_missed" in codes else ""
    return {
        "fault_alive": int(np.asarray(res.robots.alive[-1], bool).sum()),
        "fault_overshoot_m": over,
        "fault_end_err_m": float(np.linalg.norm(p[-1] - to)),
        "fault_speed_final_m_s": speed,
        "fault_at_rest": speed < REST_M_S,
        "fault_speed_after_crash_m_s": after,
        "fault_travel_after_crash_m": travel,
        "fault_rest_after_crash_s": rest,
        "fault_stop_said": stop_said,
        "fault_codes": ",".join(said),
        "fault_why": why,
        "fault_meets_target": bool(over <= TOLERANCE_M and (reached or stop_said)),
    }
