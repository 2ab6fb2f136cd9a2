"""The verdict (`coop_core::verdict`, `coop.Result.verdict`): every estimate a robot vouches for
against the plant's truth, and the task against its goals — checked against an independent
computation from the recorded arrays of 20 saved random franchi runs, and for its inputs."""

from __future__ import annotations

import numpy as np
import pytest

import coop
from coop.algorithms.franchi import random as franchi_random
from coop.paper import franchi

#: franchi's checks as its page states them: (truth, measure, bit of `valid`, tolerance).
FRANCHI = {"m": ("rel", 16, 0.05), "J": ("rel", 4, 0.05), "z_c": ("dist", 8, 0.01),
           "S": ("rel", 2, 0.05), "n": ("dist", 2, 0.5), "z_i": ("dist", 1, 0.03)}


def _truth_like(res, name):
    """The truth of `name` broadcast to the estimate's (T, n, width)."""
    tr = np.asarray(res.truth[name], float)
    est = res.estimates[name]
    if tr.ndim == 1:  # constant, team-wide: (width,)
        return np.broadcast_to(tr, est.shape)
    if tr.ndim == 2:  # team-wide over time: (T, width)
        return np.broadcast_to(tr[:, None, :], est.shape)
    return tr  # per robot (T, n, width)


def independent_verdict(res, tolerances=None, detection_s=0.0):
    """Per estimate and robot (valid, wrong, in_detection, worst), from the arrays alone."""
    tol = {k: v[2] for k, v in FRANCHI.items()} | dict(tolerances or {})
    faults = [c["t_s"] for c in res.scenario["channel"]["crashes"]]
    faults += [t for f in res.scenario["channel"]["link_failures"] for t in (f["t0_s"], f["t1_s"])]
    window = np.zeros(len(res.t), bool)
    for tf in faults:
        window |= (res.t >= tf) & (res.t <= tf + detection_s)
    bits = np.nan_to_num(res.estimates["valid"][..., 0]).astype(np.int64)
    out = {}
    for name, (measure, bit, _) in FRANCHI.items():
        est, tr = res.estimates[name], _truth_like(res, name)
        with np.errstate(invalid="ignore", divide="ignore"):
            err = np.abs(est[..., 0] / tr[..., 0] - 1.0) if measure == "rel" else np.linalg.norm(est - tr, axis=2)
        vouched = res.robots.alive & ((bits & bit) != 0)
        wrong = vouched & ~(err <= tol[name])
        outside = vouched & ~(wrong & window[:, None])
        worst = np.where(outside, np.where(np.isnan(err), np.inf, err), -np.inf).max(axis=0)
        out[name] = {"valid": vouched.sum(axis=0), "wrong": (wrong & ~window[:, None]).sum(axis=0),
                     "in_detection": (wrong & window[:, None]).sum(axis=0),
                     "worst": np.where(np.isneginf(worst), np.nan, worst)}
    return out


def _compare(v, ind):
    for c in v["checks"]:
        mine = ind[c["name"]]
        got = {k: np.array([r[key] for r in c["robots"]], float) for k, key in
               (("valid", "valid_samples"), ("wrong", "wrong_samples"), ("in_detection", "in_detection_samples"),
                ("worst", "worst_error"))}
        for k in ("valid", "wrong", "in_detection"):
            np.testing.assert_array_equal(got[k], mine[k], err_msg=f"{c['name']} {k}")
        np.testing.assert_allclose(got["worst"], mine["worst"], rtol=1e-12, equal_nan=True,
                                   err_msg=f"{c['name']} worst")


def _saved_runs(tmp_path, count=20):
    for case in range(count):
        sc = franchi_random.scenario(case)
        d = sc.to_dict()
        d["record"] = {"every": 20}
        res = coop.run(coop.Scenario.from_dict(d))
        yield case, coop.load(res.save(tmp_path / f"run{case}.npz"))


def test_the_verdict_agrees_with_an_independent_check_on_20_saved_runs(tmp_path):
    """Decimated recordings (every 20th step), crashes and splits among them: the counts of
    valid, wrong and in-detection samples and the worst error of every robot's every estimate
    agree exactly with numpy's reading of the same arrays — with the default tolerances and with
    others, given after the run."""
    judged = 0
    for _, res in _saved_runs(tmp_path):
        v = res.verdict()
        assert v["estimates_not_judged"] is None
        _compare(v, independent_verdict(res, detection_s=v["detection_s"]))
        tighter = {"m": 0.001, "z_c": 0.002, "z_i": 0.5}
        _compare(res.verdict(tighter), independent_verdict(res, tighter, v["detection_s"]))
        # The warnings say what the verdict found, naming the robots.
        for c in v["checks"]:
            bad = [r["robot"] for r in c["robots"] if r["wrong_samples"]]
            w = [w for w in res.warnings if w.code == "valid_but_wrong" and f" {c['name']} was" in w]
            assert bool(bad) == bool(w) and (not w or list(w[0].robots) == bad)
        judged += sum(r["valid_samples"] > 0 for c in v["checks"] for r in c["robots"])
    assert judged > 100


def test_the_reproductions_task_is_reached_and_judged_from_its_goals():
    res = coop.run(franchi.scenario(6))
    goals = {g["name"]: g for g in res.verdict()["goals"]}
    assert goals["velocity"]["reached"] and goals["spin"]["reached"]
    assert goals["velocity"]["error"] < 0.005
    s = res.summary()
    assert s["goal_reached"] is True and s["goals_missed"] == 0
    # Too short to track: not judged, and it says why.
    short = coop.run(franchi.scenario(6).replace(duration_s=30.0))
    g = short.verdict()["goals"][0]
    assert g["reached"] is None and "before the task was due" in g["why"]
    assert short.summary()["goal_reached"] is None
    # An impossible tolerance misses, with a warning.
    sc = franchi.scenario(6).to_dict()
    sc["verdict"] = {"tolerances": {"task_velocity": 1e-12}}
    missed = coop.run(coop.Scenario.from_dict(sc))
    assert [w.code for w in missed.warnings].count("goal_missed") == 1
    assert missed.summary()["goal_reached"] is False


def test_tolerances_are_checked_before_anything_runs():
    sc = franchi.scenario(6).to_dict()
    sc["verdict"] = {"tolerances": {"mass": 0.1}}
    with pytest.raises(coop.ScenarioError, match=r"verdict\.tolerances\.mass.*known: m, J, z_c"):
        coop.Scenario.from_dict(sc).validate()
    sc["verdict"] = {"tolerances": {"m": -1.0}}
    with pytest.raises(coop.ScenarioError, match=r"verdict\.tolerances\.m.*> 0"):
        coop.Scenario.from_dict(sc).validate()
    res = coop.run(franchi.scenario(6).replace(duration_s=2.0))
    with pytest.raises(coop.ScenarioError, match=r"tolerances\.nope"):
        res.verdict({"nope": 0.1})
    with pytest.raises(coop.ScenarioError, match=r"tolerances\.m.*number"):
        res.verdict({"m": "0.1"})


def test_without_the_truth_the_estimates_are_not_judged_and_it_says_so():
    sc = franchi.scenario(6).to_dict()
    sc["duration_s"] = 2.0
    sc["record"] = {"channels": ["payload", "estimates"]}
    v = coop.run(coop.Scenario.from_dict(sc)).verdict()
    assert v["checks"] == [] and "truth" in v["estimates_not_judged"]
