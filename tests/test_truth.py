"""The truth columns (record channel ``truth``): what the plant says each estimated quantity
is, computed in the core beside the estimates so that no analysis re-derives the physics.

Each is checked against its definition, evaluated here from the recorded state (franchi: the
centroid of the live contact points, Σ‖z_i‖², the system's centre of mass and twist; arms:
π from the scenario's link parameters, the septic reference law), and the recording's table
of columns against what a run hands over."""

from __future__ import annotations

import numpy as np
import pytest

import coop
import coop.paper.el_observer as pe
import coop.paper.franchi as pf
from coop import analysis, arms


@pytest.fixture(scope="module")
def franchi_crash():
    d = pf.scenario(6).to_dict()
    d["duration_s"] = 30.0
    d["channel"] = {"crashes": [{"robot": 2, "t_s": 12.0}]}
    return coop.run(d)


def test_franchi_truth_is_its_definition_on_the_recorded_state(franchi_crash):
    res = franchi_crash
    tr = res.truth
    pos, alive = res.robots.pos, res.robots.alive
    n_alive = alive.sum(axis=1)
    g = (pos * alive[..., None]).sum(axis=1) / np.maximum(n_alive, 1)[:, None]
    z_i = pos - g[:, None, :]
    # The same sums in the same (id) order: equal to the last bit, not just close…
    assert np.array_equal(tr["z_i"], z_i)
    # …except where numpy sums a contiguous axis pairwise (8 partial sums once n ≥ 8) and the
    # core in id order: then to rounding.
    np.testing.assert_allclose(tr["S"][:, 0], ((z_i**2).sum(axis=2) * alive).sum(axis=1), rtol=1e-15 * res.n, atol=0)
    assert np.array_equal(tr["z_c"], g - res.payload.com)
    assert np.array_equal(tr["omega"][:, 0], res.payload.twist[:, 2])
    assert np.array_equal(tr["v_c"], res.payload.twist[:, :2])
    assert np.array_equal(tr["n"][:, 0], n_alive)
    # The crash shows: 6 robots, then 5.
    assert tr["n"][0, 0] == 6 and tr["n"][-1, 0] == 5
    # m and J are recorded once, as the physics engine has them.
    assert tr["m"].shape == (1,) and tr["m"][0] == res.meta["total_mass_kg"]
    assert tr["J"].shape == (1,) and tr["J"][0] == res.meta["total_inertia_kg_m2"]
    # Every truth column is the shape of its estimate (constant ones without the time axis).
    for name, a in tr.items():
        e = res.estimates[name]
        want = e.shape if a.ndim == 3 else (e.shape[0], e.shape[2]) if a.ndim == 2 else (e.shape[2],)
        assert a.shape == want, (name, a.shape, e.shape)


def test_franchi_truth_feeds_the_analysis_and_survives_save_and_load(franchi_crash, tmp_path):
    res = franchi_crash
    back = coop.load(res.save(tmp_path / "run.npz"))
    for k, v in res.truth.items():
        assert np.array_equal(back.truth[k], v), k
    assert analysis.franchi_errors(back).keys() == analysis.franchi_errors(res).keys()
    tr = analysis.franchi_truth(back)
    assert tr.m_kg == res.meta["total_mass_kg"] and tr.n_alive[-1] == 5


def test_without_the_truth_channel_the_analysis_says_what_to_record():
    d = pf.scenario(4).to_dict()
    d["duration_s"] = 1.0
    d["record"] = {"channels": ["payload", "robots", "estimates"]}
    res = coop.run(d)
    assert res.truth == {}
    with pytest.raises(coop.NotRecorded, match="truth"):
        analysis.franchi_truth(res)


def test_manipulator_truth_is_the_arm_parameters_and_the_reference_law():
    res = coop.run(pe.scenario("interaction", duration_s=4.0))
    alg = res.scenario["algorithm"]
    # π from the scenario's links: per link (m, m c, I + m c²), the base, one friction each.
    for i, robot in enumerate(res.scenario["robots"]):
        arm = robot["arm"]
        want: list[float] = []
        for link in arm["links"]:
            m, c, inertia = link["mass_kg"], link["com_m"], link["inertia_kg_m2"]
            want += [m, m * c, inertia + m * c * c]
        if arm["base"] == "free":
            b = arm["base_friction_n_s_m"]
            want += [arm["base_mass_kg"], b, b]
        want += [link["friction_n_m_s"] for link in arm["links"]]
        assert np.array_equal(arms.true_params(res, i), np.asarray(want)), i
    # The reference: the septic rest-to-rest law σ_d = a + s(τ)(b − a), its rate and acceleration.
    ref = alg["reference"]
    pos, vel, acc = arms.reference(res)
    T, t0 = float(ref["duration_s"]), float(ref["t0_s"])
    tau = np.clip((res.t - t0) / T, 0.0, 1.0)
    inside = ((res.t > t0) & (res.t < t0 + T))[:, None]
    d = np.asarray(ref["to"], float) - np.asarray(ref["from"], float)
    s = tau**4 * (35 - 84 * tau + 70 * tau**2 - 20 * tau**3)
    ds = (140 * tau**3 - 420 * tau**4 + 420 * tau**5 - 140 * tau**6) / T
    dds = (420 * tau**2 - 1680 * tau**3 + 2100 * tau**4 - 840 * tau**5) / T**2
    # Polynomials evaluated in another order: equal to rounding (|σ| ≤ 3 m, σ̈ ~ 0.1 m/s²).
    np.testing.assert_allclose(pos, np.asarray(ref["from"], float) + s[:, None] * d, rtol=0, atol=1e-13)
    np.testing.assert_allclose(vel, np.where(inside, ds[:, None] * d, 0.0), rtol=0, atol=1e-13)
    np.testing.assert_allclose(acc, np.where(inside, dds[:, None] * d, 0.0), rtol=0, atol=1e-13)
    assert res.truth["pi"].shape[0] == res.n and res.truth["ref_pos"].shape == (len(res.t), 3)


def test_the_column_table_is_what_a_run_hands_over(small):
    cols = coop.record_columns()
    keys = [c["key"] for c in cols]
    assert len(set(keys)) == len(keys)
    res = coop.run(small)
    n, T = res.n, len(res.t)
    recorded = set(small.to_dict().get("record", {}).get("channels", ["payload", "robots", "forces", "velocities"]))
    for c in cols:
        if c["key"] not in res._data:
            # Only a column of a channel not recorded (or a manipulator's, for force robots) is absent.
            assert c["channel"] is not None and (c["channel"] not in recorded or c["group"] == "arms"), c
            continue
        a = res._data[c["key"]]
        shape = (T, *(n if d == "n" else d for d in c["shape"]))
        assert a.shape == shape and a.dtype == np.dtype(c["dtype"]), (c["key"], a.shape, shape, a.dtype)
        group = res.network if c["group"] == "network" else getattr(res, c["group"])
        assert getattr(group, c["field"]) is not None
    # Every column is documented in Result's help, with its shape.
    for c in cols:
        assert f"``{c['group']}.{c['field']}``" in coop.Result.__doc__, c["key"]
