"""The manipulator fault studies (docs/studies/el-observer-faults.toml, el-observer-random.toml)
load, and a few of their rows, run through the study files' own builders and row functions,
meet what docs/reproductions/el-observer.md and predictive-adaptive.md report: both
algorithms reach their goals on a lossy, late channel without a false stop, and after an arm's
crash stop the team short of the goal, brake the load to rest and say so (``team_stopped``)."""

import pathlib

import numpy as np
import pytest

import coop
from coop.algorithms.el_observer import faults

STUDIES = pathlib.Path(__file__).resolve().parent.parent / "docs" / "studies"


def rows(file: str, pick: list[dict]) -> list[dict]:
    """The study file's rows for the runs whose parameters are ``pick`` (in that order), run
    serially through the study itself (its builder, its metrics)."""
    study = coop.load_study(STUDIES / file)
    chosen = []
    for p in pick:
        match = [r for r in study.runs if all(r.params[k] == v for k, v in p.items())]
        assert len(match) == 1, (p, len(match))
        chosen.append(match[0])
    study.runs = chosen
    study.run()
    out = [r.record() for r in study.rows]
    assert all(r["status"] == "ok" for r in out), [r["error"] for r in out]
    return out


def test_the_study_files_load_and_every_run_validates():
    grid = coop.load_study(STUDIES / "el-observer-faults.toml")
    assert len(grid) == 2 * 3 * 2 * 5
    assert {r.params["algorithm"] for r in grid.runs} == set(faults.ALGORITHMS)
    assert len(coop.load_study(STUDIES / "el-observer-random.toml")) >= 30


@pytest.fixture(scope="module")
def grid_rows():
    lossy = {"drop_prob": 0.1, "latency_rounds": 2}
    return rows("el-observer-faults.toml", [
        {"algorithm": "el_observer", "crash": -1, **lossy},
        {"algorithm": "el_observer", "crash": 2, **lossy},
        {"algorithm": "predictive_adaptive", "crash": -1, **lossy},
        {"algorithm": "predictive_adaptive", "crash": 2, **lossy},
    ])


def test_on_a_lossy_late_channel_both_reach_their_goals_and_nobody_stops(grid_rows):
    for r in (grid_rows[0], grid_rows[2]):
        assert r["goal_reached"] is True and r["goals_missed"] == 0, r
        assert r["task_err_position"] < 1e-3 and r["fault_overshoot_m"] < 1e-3, r
        assert not r["fault_stop_said"] and r["fault_meets_target"], r


def test_the_row_recomputes_the_verdicts_overshoot_at_each_algorithms_load_point(grid_rows):
    """el_observer's goals are at the centre of mass, predictive_adaptive's at the body-frame
    origin (its reference point); the row's overshoot, from the recorded payload, agrees."""
    for r in grid_rows:
        assert r["fault_overshoot_m"] == pytest.approx(r["task_err_overshoot"], abs=1e-12), r
    res = coop.run(faults.scenario("predictive_adaptive").replace(duration_s=0.01))
    assert {g["measure"]["point"] for g in res.verdict()["goals"]} == {"origin"}


def test_el_observer_stops_short_after_an_arms_crash_and_says_so(grid_rows):
    r = grid_rows[1]
    assert r["fault_alive"] == 3 and r["fault_stop_said"] and r["fault_why"] == "team_stopped", r
    assert r["task_err_overshoot"] <= faults.TOLERANCE_M and r["goal_reached"] is False, r
    assert r["fault_at_rest"] and r["fault_meets_target"], r


def test_predictive_adaptive_stops_the_team_after_an_arms_crash_and_says_so(grid_rows):
    r = grid_rows[3]
    assert r["fault_alive"] == 3 and r["fault_stop_said"] and r["fault_why"] == "team_stopped", r
    assert r["goals_missed"] == 1 and r["goal_reached"] is False, r


def test_predictive_adaptive_brakes_the_load_short_of_the_goal_after_an_arms_crash(grid_rows):
    """Arm 2 crashes at 8 s with the load at ≈ 1.28 m, 0.43 m/s, 1.7 m before the goal.
    Overshoot: the target's own bound (the goals' 5 cm; measured 0 — the load stops 1.69 m
    short). Braking distance under 10 cm: the brake decelerates the load at ≈ k_b/2 = 20 s⁻¹
    (robot.rs, BRAKE_RATE), 2.2 cm from 0.43 m/s, plus the 6 steps of the silence bound at 10 %
    drops and latency 2 (0.3 cm); measured 2.8 cm here and at most 5.8 cm over every arm's
    crash in the study (arm 1's). The old law, a zeroed acceleration, went on 2.3-2.9 m (the
    study on the commit before), so 10 cm separates the two with room for the arms' differences.
    At rest: under 1 cm/s over the last second (faults.REST_M_S), and from 2 s after the crash on
    (within 1 s: measured 0.27 s)."""
    r = grid_rows[3]
    assert r["task_err_overshoot"] <= faults.TOLERANCE_M and r["fault_overshoot_m"] <= faults.TOLERANCE_M, r
    assert r["fault_travel_after_crash_m"] < 0.10, r
    assert r["fault_at_rest"] and r["fault_speed_after_crash_m_s"] < faults.REST_M_S, r
    assert r["fault_rest_after_crash_s"] < 1.0 and r["fault_meets_target"], r


def test_random_el_observer_crashes_stop_without_overshoot_and_say_so():
    """Two of the random study's cases with three arms: a kinematic team whose arm 2 crashes at
    5.2 s mid-move (case 14), and an interaction team whose arm 2 crashes at 14.2 s, after
    its 12.6 s move has ended (case 4: the goal was reached before the stop)."""
    for r in rows("el-observer-random.toml", [{"case": 14}, {"case": 4}]):
        assert r["fault_overshoot_m"] <= faults.TOLERANCE_M and r["fault_stop_said"], r
        assert r["fault_meets_target"] and (r["goal_reached"] or r["fault_why"] == "team_stopped"), r
        assert np.isfinite(r["task_err_final_m"]), r
