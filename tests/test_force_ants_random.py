"""The random Force-ANTS study (docs/studies/force-ants-random.toml): its file loads, its cases
are drawn from the class its module states, and its 200 runs (a few seconds in all) meet what
docs/reproductions/force-ants.md reports — the goal within 2 % after up to a third of the
followers crash in mirror pairs, and otherwise a reason: the leader's ``speed_short`` or a
robot's ``spin_runaway``, or, in the two runs the page names, only the verdict's
``goal_missed``."""

import pathlib

import numpy as np
import pandas as pd
import pytest

import coop
from coop.algorithms.force_ants import random as far

STUDY = pathlib.Path(__file__).resolve().parent.parent / "docs" / "studies" / "force-ants-random.toml"
#: The runs in which the goal is missed and no robot says why (the page: an off-centre crash
#: the survivors count, whose torque turns the load while the leader's own point stays within
#: 2 % of v_des — case 132 — or is still recovering at the end — case 92).
ROBOTS_SILENT = {92, 132}


def test_the_draws_stay_in_the_stated_class():
    for case in range(200):
        d = far.draw(case)
        assert 6 <= d["n"] <= 40 and d["n"] % 2 == 0, d
        assert 0 <= d["crashed"] <= (d["n"] - 1) // 3 == d["crashes_max"], d
        crashed = [r for _, r in d["_crashes"]]
        assert d["leader"] not in crashed and len(set(crashed)) == len(crashed), d
        if d["symmetric"]:
            # Whole mirror pairs, crashing together.
            assert sorted(crashed) == sorted({2 * (r // 2) + j for r in crashed for j in (0, 1)}), d
            assert d["leader"] // 2 not in {r // 2 for r in crashed}, d
        p = np.asarray(d["_attach"])
        assert np.allclose(p[0::2], -p[1::2]) and (p**2).sum(axis=1).mean() <= far.GYRATION_SHARE * d["_rho2"], d
    assert far.draw(7) == far.draw(7)


@pytest.fixture(scope="module")
def table():
    study = coop.load_study(STUDY)
    assert len(study) == 200
    study.run()
    t = study.table()
    assert (t["status"] == "ok").all(), t.loc[t["status"] != "ok", "error"].tolist()
    return t


def test_mirror_pair_crashes_without_noise_reach_the_goal(table: pd.DataFrame):
    quiet = table[table["fa_sigma_m_s"] == 0]
    pairs = quiet[quiet["fa_symmetric"]]
    none = table[table["fa_crashed"] == 0]
    assert len(pairs) >= 20 and len(none) >= 20
    for t in (pairs, none):
        assert t["goal_reached"].all() and (t["task_err_velocity"] <= 0.02).all(), t[["case", "task_err_velocity"]]
        assert t["fa_count_right"].all(), t["case"].tolist()


def test_under_noise_a_crash_is_not_counted_and_the_leader_says_so(table: pd.DataFrame):
    noisy = table[(table["fa_sigma_m_s"] > 0) & (table["fa_crashed"] > 0)]
    assert len(noisy) >= 20
    assert not noisy["goal_reached"].any() and (noisy["fa_why"] == "speed_short").all(), noisy["case"].tolist()


def test_every_run_that_misses_says_why_and_the_robots_are_silent_only_where_the_page_says(table: pd.DataFrame):
    missed = table[table["goal_reached"] != True]  # noqa: E712 (None: not judged, is a miss here)
    assert (missed["fa_why"] != "").all(), missed[["case", "fa_codes"]]
    silent = missed[~missed["fa_robots_said_why"]]
    assert set(silent["case"]) == ROBOTS_SILENT, silent[["case", "fa_why", "task_err_velocity"]]
    assert (silent["fa_why"] == "goal_missed").all() and silent["fa_count_right"].all()
    assert not silent["fa_symmetric"].any()
