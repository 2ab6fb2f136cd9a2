"""The el_observer reproduction from Python and the CLI: the issue's JSON keys, the targets
of the done-when under the stated noise, the geometry error's internal forces, the figure,
warnings for sufficient-only conditions, and bad input refused naming the field."""

import json
import subprocess
import sys

import numpy as np
import pytest

import coop
from coop import analysis
from coop.paper import el_observer

from reproduction import assert_reproduction

KEYS = ["case", "observer_err_final", "observer_err_peak", "task_err_final_m", "centroid_err_final_m",
        "task_vel_err_final", "internal_force_rel_err_final", "param_rel_err_final", "bytes_per_step", "n"]


@pytest.fixture(scope="module")
def rep():
    r = subprocess.run([sys.executable, "-m", "coop", "reproduce", "el-observer", "--json"], capture_output=True,
                       text=True, check=True)
    doc = json.loads(r.stdout)
    assert_reproduction(doc, "el-observer")
    return {row["case"]: row for row in doc["rows"]}


def test_json_lists_every_case_with_every_key(rep):
    assert list(rep) == ["kinematic", "kinematic_geometry_error", "interaction"]
    for row in rep.values():
        for k in KEYS:
            assert k in row, k
        assert row["n"] == 4
        for k in ("internal_force_rel_err_final", "param_rel_err_final", "bytes_per_step"):
            assert len(row[k]) == 4, k


def test_the_reference_estimate_converges_in_finite_time(rep):
    # max_i ‖ζ_i − ζ_d‖ stays below 1e-2 from ≈ 0.5 s on (k₁ = 4 with max |ζ̈_d| = 0.40); the
    # boundary layer ε_s = 1e-3 leaves a floor far below that (measured 3e-9 at rest).
    for row in rep.values():
        assert row["reference_settle_s"] < 2.0, row
        assert row["reference_err_final"] < 1e-4, row


def test_interaction_case_meets_the_issue(rep):
    r = rep["interaction"]
    assert r["centroid_err_final_m"] < 1e-3, r
    assert max(r["internal_force_rel_err_final"]) < 0.05, r
    # The observer's error peaks while the load moves (the estimates lag the motion; 3.1 cm
    # measured) and decays to a floor set by the joint noise (σ = 0.002): ‖x̃*‖ over 16 blocks.
    assert r["observer_err_final"] < 0.25 * r["observer_err_peak"], r
    assert r["observer_err_final"] < 5 * 0.002, r


def test_kinematic_case_keeps_the_centroid_and_shows_the_geometry_error(rep):
    ok, bent = rep["kinematic"], rep["kinematic_geometry_error"]
    assert ok["centroid_err_final_m"] < 1e-3 and bent["centroid_err_final_m"] < 1e-3
    # A 2 mm error in robot 0's grasp geometry squeezes the load (Theorem 5.1's law cancels the
    # wrist wrench, so nothing opposes it): robot 0's internal force is several times the
    # noise-only case's.
    assert bent["internal_force_final_n"][0] > 3 * ok["internal_force_final_n"][0], (ok, bent)
    assert bent["internal_force_final_n"][0] > 5.0, bent


def test_parameter_estimates_stay_bounded(rep):
    for row in rep.values():
        for e in row["param_rel_err_final"]:
            assert np.isfinite(e) and e < 1.0, row


def test_bytes_grow_with_the_team_and_the_task():
    rows = el_observer.traffic(sizes=(2, 4, 8), steps=5)
    b = [r["bytes_per_robot_step_max"] for r in rows]
    # Two neighbours each on a ring (one at n = 2): 24 bytes per extra robot per neighbour.
    assert b[2] - b[1] == pytest.approx(2 * 24 * 4, abs=4)
    assert rows[2]["state_bytes_max"] > rows[1]["state_bytes_max"] > rows[0]["state_bytes_max"]


def test_the_sufficient_condition_is_a_warning(rep):
    assert any("(42)" in w for w in rep["interaction"]["warnings"])
    assert any("(31)" in w for w in rep["kinematic"]["warnings"])


def test_figure_has_the_papers_panels(tmp_path):
    res = coop.run(el_observer.scenario("interaction", duration_s=0.5))
    fig = res.plot(tmp_path / "el.png")
    assert (tmp_path / "el.png").stat().st_size > 10_000
    titles = " ".join(a.get_title() for a in fig.axes)
    for word in ("observer", "task error", "velocity", "internal", "κ", "τ"):
        assert word in titles, word
    assert res.arms.q.shape == (len(res.t), 4, 5)
    assert res.arms.points.shape == (len(res.t), 4, 4, 2)
    e = analysis.el_observer_errors(res)
    assert e["internal"].shape == (len(res.t), 4, 3)


def test_bad_input_names_the_field():
    sc = el_observer.scenario("interaction", duration_s=0.1)
    d = sc.to_dict()
    d["algorithm"]["leaders"] = []
    with pytest.raises(coop.ScenarioError, match="algorithm.leaders"):
        coop.run(coop.Scenario.from_dict(d))
    d = sc.to_dict()
    d["robots"][1]["arm"]["base_m"] = [4.0, 4.0]
    with pytest.raises(coop.ScenarioError, match=r"robots\[1\]\.arm.*cannot reach"):
        coop.run(coop.Scenario.from_dict(d))
    d = sc.to_dict()
    d["graph"] = {"kind": "explicit", "edges": [[0, 1], [2, 3]]}
    with pytest.raises(coop.ScenarioError, match="graph.*connected"):
        coop.run(coop.Scenario.from_dict(d))
    d = sc.to_dict()
    d["algorithm"]["internal_wrench_desired"][0] = [1.0, 0.0, 0.0]
    with pytest.raises(coop.ScenarioError, match="sum to zero"):
        coop.run(coop.Scenario.from_dict(d))
    d = sc.to_dict()
    d["algorithm"]["gains"] = {"k_q": 80.0}
    with pytest.raises(coop.ScenarioError, match="algorithm.gains.k_q"):
        coop.run(coop.Scenario.from_dict(d))
    with pytest.raises(coop.ScenarioError, match="case"):
        el_observer.scenario("nope")


def test_validation_refuses_a_disconnected_graph_before_the_run():
    # Checked once only when the run started (see test_predictive_adaptive).
    d = el_observer.scenario("kinematic", duration_s=0.1).to_dict()
    d["graph"] = coop.graph.explicit([(0, 1), (2, 3)])
    with pytest.raises(coop.ScenarioError) as e:
        coop.Scenario.from_dict(d).validate()
    assert e.value.field == "graph" and "connected" in e.value.reason, e.value


@pytest.mark.parametrize("robot", [0, 3])
def test_a_crashed_arm_is_noticed_and_the_team_stops_without_overshoot(robot):
    """Arm ``robot`` crash-stops at 8 s, mid-move (robot 0 is the only one that knows the
    reference). Its neighbour notices the silence within the bound derived from the channel,
    the stop floods the team, and every survivor brakes its arm to rest and holds it: never more
    than 5 cm past the goal (the verdict's overshoot goal holds; it went to 3.8 m before), the move
    unfinished and said so (``team_stopped``, and the verdict's ``goal_missed`` for the
    position), the summary's metrics finite over the live robots."""
    from coop.algorithms.el_observer.metrics import summary
    from coop.paper import el_observer as el

    d = el.scenario("interaction").to_dict()
    d["channel"] = {"crashes": [{"robot": robot, "t_s": 8.0}]}
    res = coop.run(d)
    codes = [w.code for w in res.warnings]
    assert "team_stopped" in codes and "goal_missed" in codes, codes
    assert res.payload.com[:, 0].max() < 3.0 + 0.05
    goals = {g["name"]: g["reached"] for g in res.verdict()["goals"]}
    assert goals == {"position": False, "overshoot": True}, goals
    # It stopped: under 1 cm/s over the last second (measured 0.4 mm/s; under 1 cm/s from
    # ≈ 0.2 s after the crash, 3.3-3.5 cm on), against 0.44 m/s at the crash. The brake
    # (BRAKE_RATE = 20 s⁻¹) takes 2.2 cm from that speed, the silence bound 4 steps more; under
    # 10 cm leaves room for the limp arm and is far below the 0.37 m the frozen reference went.
    assert np.abs(res.payload.twist[-1000:, 0]).max() < 1e-2
    assert res.payload.com[:, 0].max() < res.payload.com[np.searchsorted(res.t, 8.0), 0] + 0.10
    s = summary(res)
    assert np.isfinite(s["task_err_final_m"]) and np.isfinite(s["observer_err_final"]), s


def test_a_run_without_faults_reaches_both_goals():
    from coop.paper import el_observer as el

    res = coop.run(el.scenario("interaction"))
    assert {g["name"]: g["reached"] for g in res.verdict()["goals"]} == {"position": True, "overshoot": True}
    assert "team_stopped" not in [w.code for w in res.warnings]
