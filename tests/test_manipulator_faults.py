"""The manipulator fault studies (docs/studies/el-observer-faults.toml, el-observer-random.toml)
load, and a few of their rows, run through the study files' own builders and row functions,
meet what docs/reproductions/el-observer.md and predictive-adaptive.md report: el_observer
reaches its goals on a lossy, late channel without a false stop, and after an arm's crash
stops the team short of the goal and says so (``team_stopped``); predictive_adaptive reaches
its goals on the same channel, and after an arm's crash says so (``coordinator_stale``) but
overshoots the goal by decimetres (a known failure, reported; strict xfail below)."""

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


def test_predictive_adaptive_says_its_answers_went_stale_after_an_arms_crash(grid_rows):
    r = grid_rows[3]
    assert r["fault_stop_said"] and r["fault_why"] == "coordinator_stale", r
    assert r["goals_missed"] == 2 and r["goal_reached"] is False, r


@pytest.mark.xfail(strict=True, reason="predictive_adaptive's 'held still' zeroes the commanded acceleration: "
                   "the load coasts on, 0.58-1.23 m past the goal in the study (docs/reproductions/predictive-adaptive.md)")
def test_predictive_adaptive_holds_the_load_short_of_the_goal_after_an_arms_crash(grid_rows):
    assert grid_rows[3]["task_err_overshoot"] <= faults.TOLERANCE_M


def test_random_el_observer_crashes_stop_without_overshoot_and_say_so():
    """Two of the random study's cases with three arms: a kinematic team whose arm 2 crashes at
    5.2 s mid-move (case 14), and an interaction team whose arm 2 crashes at 14.2 s, after
    its 12.6 s move has ended (case 4: the goal was reached before the stop)."""
    for r in rows("el-observer-random.toml", [{"case": 14}, {"case": 4}]):
        assert r["fault_overshoot_m"] <= faults.TOLERANCE_M and r["fault_stop_said"], r
        assert r["fault_meets_target"] and (r["goal_reached"] or r["fault_why"] == "team_stopped"), r
        assert np.isfinite(r["task_err_final_m"]), r
