"""franchi under crashes and lossy links (docs/reproductions/franchi.md, "Faults").

The properties: survivors of a crash re-identify the load before they track, or say they
cannot; an estimate reported valid is never far off; the load never runs away; lost messages
with the defaults cost little. Tolerances are several times the worst of 5 seeds measured
with docs/reproductions/franchi_faults.py (noise-free: the errors are the estimator's, not
the sensors')."""

from __future__ import annotations

import numpy as np
import pytest

import coop
import coop.paper.franchi as pf
from coop import analysis

ALL = analysis.FRANCHI_VALID_ALL


def run(channel: dict, seed: int = 1, extra_s: float = 30.0, n: int = 6):
    d = pf.scenario(n).to_dict()
    d["channel"] = channel
    d["seed"] = seed
    d["duration_s"] += extra_s  # room for a repeated identification
    return coop.run(d)


def final(res):
    tr = analysis.franchi_truth(res)
    e = res.estimates
    alive = res.robots.alive[-1]
    valid = e["valid"][-1, :, 0]
    m_err = np.abs(e["m"][-1, :, 0] / tr.m_kg - 1.0)
    j_err = np.abs(e["J"][-1, :, 0] / tr.J_kg_m2 - 1.0)
    zc_err = np.linalg.norm(e["z_c"][-1] - tr.z_c[-1], axis=1)
    return alive, valid, m_err, j_err, zc_err


@pytest.mark.parametrize("t_s", [0.0, 12.0, 25.0, 40.0, 52.0, 62.0])
def test_one_crash_out_of_six_at_any_phase_is_survived(t_s):
    res = run({"crashes": [{"robot": 2, "t_s": t_s}]})
    alive, valid, m_err, j_err, zc_err = final(res)
    assert alive.sum() == 5
    # Every survivor re-identified and tracks with every estimate valid, m and J within 5 %.
    assert np.all(valid[alive] == ALL), valid
    assert np.all(m_err[alive] < 0.05) and np.all(j_err[alive] < 0.05), (m_err, j_err)
    assert np.all(zc_err[alive] < 0.005), zc_err
    # The cause is named: the silent neighbour, and the membership change.
    text = " ".join(res.warnings)
    assert "neighbour(s) 2" in text and "went silent" in text, res.warnings
    assert "membership changed" in text, res.warnings
    # The load never runs away: it coasts through the settle window at the speed it had, and
    # the repeated excitation circles about that drift (measured ≤ 1.01 m/s; 0.53 without a
    # crash; rapier's caps are far above).
    assert np.abs(res.payload.twist[:, :2]).max() < 1.5


@pytest.mark.parametrize("t_s", [5.0, 33.0, 60.0])
def test_a_third_of_the_team_crashing_is_survived(t_s):
    # Robot 0 is the count's anchor before any change: its loss must not lose n.
    res = run({"crashes": [{"robot": 0, "t_s": t_s}, {"robot": 3, "t_s": t_s + 1.3}]})
    alive, valid, m_err, j_err, zc_err = final(res)
    assert alive.sum() == 4
    assert np.all(valid[alive] == ALL), valid
    assert np.all(m_err[alive] < 0.05) and np.all(j_err[alive] < 0.05), (m_err, j_err)
    n_hat = res.estimates["n"][-1, alive, 0]
    assert np.all(n_hat == 4.0), n_hat


def test_a_crash_too_late_to_re_identify_is_said_and_nothing_is_valid():
    # The default run ends 20 s into tracking; a crash at 70 s leaves no time to repeat z_C and
    # m (n̂ and Σ‖ẑ_i‖² are learnt again over the survivors, J is the load's: those stay valid,
    # and right).
    d = pf.scenario(6).to_dict()
    d["channel"] = {"crashes": [{"robot": 4, "t_s": 70.0}]}
    res = coop.run(d)
    alive, valid, *_ = final(res)
    repeated = 8 | 16 | 32  # z_C, m, tracking
    assert np.all(valid[alive].astype(int) & repeated == 0), valid
    assert res.summary()["valid_but_wrong"] == 0
    assert any("did not finish before the run ended" in w for w in res.warnings), res.warnings
    m = analysis.franchi_metrics(res)
    assert m["robots_invalid"] == 5 and m["robots_alive"] == 5
    assert np.abs(res.payload.twist[:, :2]).max() < 1.0


def test_a_robot_that_loses_every_neighbour_stops_and_says_so():
    d = pf.scenario(6).to_dict()
    d["graph"] = {"kind": "ring"}  # robot 1's neighbours are 0 and 2
    d["channel"] = {"crashes": [{"robot": 0, "t_s": 8.0}, {"robot": 2, "t_s": 8.0}]}
    res = coop.run(d)
    assert any("robot 1: lost every neighbour" in w for w in res.warnings), res.warnings
    k = res.t > 9.0
    assert np.all(res.estimates["valid"][k, 1, 0] == 0)
    assert np.all(res.robots.force[k, 1] == 0.0)


@pytest.mark.parametrize("seed", [1, 2, 3, 4, 5])
def test_lost_and_late_messages_with_the_defaults(seed):
    # The case: 10 % drops and latency 2, nothing tuned (delay_steps and
    # silence_steps derived from the channel): m and J within 2 %, z_C within 5 mm.
    d = pf.scenario(6).to_dict()
    d["channel"] = {"drop_prob": 0.1, "latency_rounds": 2}
    d["seed"] = seed
    res = coop.run(d)
    m = analysis.franchi_metrics(res)
    assert m["m_rel_err"] < 0.02 and m["J_rel_err"] < 0.02, m
    assert m["z_C_err_m"] < 0.005 and m["z_i_err_m"] < 0.005, m
    assert m["robots_invalid"] == 0 and res.warnings == [], (m, res.warnings)


def test_heavier_loss_degrades_without_a_wrong_valid_load():
    for drop in (0.2, 0.3, 0.4):
        d = pf.scenario(6).to_dict()
        d["channel"] = {"drop_prob": drop, "latency_rounds": 2}
        res = coop.run(d)
        alive, valid, m_err, j_err, _ = final(res)
        ok = valid == ALL
        assert np.all(m_err[ok] < 0.05) and np.all(j_err[ok] < 0.05), (drop, m_err, j_err, valid)


def test_latency_is_adapted_to_and_an_explicit_short_delay_refused():
    d = pf.scenario(6).to_dict()
    d["channel"] = {"latency_rounds": 3}
    m = analysis.franchi_metrics(coop.run(d))
    assert m["m_rel_err"] < 1e-3 and m["J_rel_err"] < 1e-3, m
    d["algorithm"]["estimator"] = {"delay_steps": 1}
    with pytest.raises(coop.ScenarioError) as e:
        coop.run(d)
    assert e.value.field == "algorithm.estimator.delay_steps"
    assert "derived from the channel" in str(e.value)


def test_metrics_ignore_crashed_robots_and_count_invalid_ones():
    res = run({"crashes": [{"robot": 2, "t_s": 30.0}]})
    m = analysis.franchi_metrics(res)
    # The crashed robot's NaN does not hide the survivors' (small, finite) errors.
    assert np.isfinite(m["m_rel_err"]) and m["m_rel_err"] < 0.01, m
    assert m["robots_alive"] == 5 and m["robots_invalid"] == 0, m
