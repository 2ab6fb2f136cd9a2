"""Robots as numpy columns: the same run as the list of dicts, bit for bit; bad columns are
ScenarioErrors naming robots; coop.run neither copies nor changes its input."""

import copy
import math

import numpy as np
import pytest

import coop
from coop.paper import berman, franchi
from coop.result import _ARRAYS


def columns(robots):
    return {"attach_m": np.array([r["attach_m"] for r in robots], dtype=float),
            "mass_kg": np.array([r.get("mass_kg", 0.0) for r in robots], dtype=float)}


def every_array(r):
    out = {k: r._data[k] for k in _ARRAYS if k in r._data}
    out.update({f"estimate {k}": v for k, v in r.estimates.items()})
    return out


def assert_same_bits(a, b):
    xa, xb = every_array(a), every_array(b)
    assert xa.keys() == xb.keys()
    for k in xa:
        assert xa[k].dtype == xb[k].dtype and xa[k].shape == xb[k].shape, k
        assert np.array_equal(xa[k].view(np.uint8), xb[k].view(np.uint8)), k
    assert a.warnings == b.warnings and a.meta == b.meta


ALL = coop.Record(channels=["payload", "robots", "forces", "velocities", "estimates", "network"])


@pytest.mark.parametrize("make", [
    lambda: berman.scenario(2, duration_s=1.0).to_dict(),
    lambda: franchi.scenario(6, 0.01).replace(duration_s=3.0).to_dict(),
])
def test_arrays_run_bit_for_bit_like_dicts(make):
    d = make()
    d["record"] = ALL
    d["robots"] = [dict(r, mass_kg=0.01 * (i + 1)) for i, r in enumerate(d["robots"])]
    cols = dict(d, robots=columns(d["robots"]))
    assert_same_bits(coop.run(d), coop.run(cols))


def test_builders_give_the_same_points_either_way():
    for kw in ({"n": 7, "radius_m": 0.4, "mass_kg": 0.2}, {"angles_deg": [0, 33.3, 91, 200], "mass_kg": [1, 2, 3, 4]}):
        dicts = coop.robots.on_circle(**kw)
        cols = coop.robots.on_circle(**kw, as_arrays=True)
        assert np.array_equal(cols["attach_m"], columns(dicts)["attach_m"])
        assert np.array_equal(cols["mass_kg"], columns(dicts)["mass_kg"])
    arc = coop.robots.on_arc(5, 0.5, 10, 100, as_arrays=True)
    assert coop.robots.as_list(arc) == coop.robots.on_arc(5, 0.5, 10, 100)
    pts = coop.robots.at_points([(0, 0), (1, 0), (0, 1)], mass_kg=0.5, as_arrays=True)
    assert pts["attach_m"].dtype == np.float64 and pts["mass_kg"].tolist() == [0.5] * 3


def test_scenario_accepts_columns_and_gives_dicts_back():
    sc = berman.scenario(2, duration_s=0.5)
    d = sc.to_dict()
    cols = coop.Scenario.from_dict(dict(d, robots=columns(d["robots"])))
    assert cols.n == sc.n == 6
    assert cols.validate() == sc.validate()
    res = coop.run(cols)
    assert [r["attach_m"] for r in res.scenario["robots"]] == [list(r["attach_m"]) for r in d["robots"]]
    assert coop.analysis.berman(cols) == coop.analysis.berman(sc)


def test_integer_columns_and_a_scalar_mass():
    d = berman.scenario(2, duration_s=0.2).to_dict()
    pts = [[2, 0], [0, 2], [-2, 0], [0, -2]]
    a = coop.run(dict(d, robots={"attach_m": np.array(pts), "mass_kg": 1}))
    b = coop.run(dict(d, robots=[{"attach_m": p, "mass_kg": 1} for p in pts]))
    assert_same_bits(a, b)


def bad_column_cases():
    n = 6
    good = np.stack([np.cos(np.arange(n)), np.sin(np.arange(n))], axis=1)
    nan = good.copy()
    nan[2, 0] = math.nan
    same = good.copy()
    same[4] = same[1]
    return [
        ("robots.attach_m", {"attach_m": good[:, :1]}),
        ("robots.attach_m", {"attach_m": good.ravel()}),
        ("robots.attach_m", {"attach_m": good.astype(complex)}),
        ("robots.attach_m", {"attach_m": good.astype(str)}),
        ("robots.attach_m", {"attach_m": np.ones((n, 2), dtype=bool)}),
        ("robots.attach_m", {"mass_kg": np.zeros(n)}),
        ("robots.mass_kg", {"attach_m": good, "mass_kg": np.zeros(n - 1)}),
        ("robots.mass_kg", {"attach_m": good, "mass_kg": "heavy"}),
        ("robots.colour", {"attach_m": good, "colour": np.zeros(n)}),
        ("robots.arm", {"attach_m": good, "arm": [{}] * n}),
        ("robots[2].attach_m[0]", {"attach_m": nan}),
        ("robots[1].mass_kg", {"attach_m": good, "mass_kg": np.array([0, -1.0, 0, 0, 0, 0])}),
        ("robots[4].attach_m", {"attach_m": same}),
        ("robots", {"attach_m": good[:1]}),
    ]


@pytest.mark.parametrize("field,robots", bad_column_cases())
def test_bad_columns_name_robots(small, field, robots):
    with pytest.raises(coop.ScenarioError) as e:
        coop.run(dict(small.to_dict(), robots=robots))
    assert e.value.field == field, str(e.value)
    assert e.value.reason


def test_the_builder_checks_shapes_too():
    with pytest.raises(coop.ScenarioError, match="robots.attach_m"):
        coop.robots.arrays(np.zeros((3, 3)))
    with pytest.raises(coop.ScenarioError, match="robots.mass_kg"):
        coop.robots.arrays(np.zeros((3, 2)), mass_kg=[1.0, 2.0])
    with pytest.raises(coop.ScenarioError, match="robots.attach_m"):
        coop.robots.arrays(np.zeros((3, 2), dtype=complex))


def test_run_neither_copies_nor_changes_its_input(small):
    d = small.to_dict()
    d["robots"] = columns(d["robots"])
    before = copy.deepcopy(d)
    coop.run(d)
    coop.run(small)
    assert d.keys() == before.keys() and d["robots"].keys() == before["robots"].keys()
    for k in d["robots"]:
        assert np.array_equal(d["robots"][k], before["robots"][k])
    assert {k: v for k, v in d.items() if k != "robots"} == {k: v for k, v in before.items() if k != "robots"}
    assert small.to_dict() == berman.scenario(2, duration_s=2.0).to_dict()


def test_metadata_is_built_when_asked(small):
    r = coop.run(small)
    assert r._meta is None  # nothing parsed yet
    assert r.n == 6 and r.algorithm == "transport_pi" and r.network.steps == 200
    assert r.runtime_bytes and r.runtime_bytes > 0
    assert r.scenario["robots"][0]["attach_m"] == list(small.to_dict()["robots"][0]["attach_m"])
    assert r.meta["runtime_bytes"] == r.runtime_bytes and r.meta["n"] == 6
