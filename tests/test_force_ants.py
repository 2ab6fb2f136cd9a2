"""Force-ANTS: the claims the papers state, on the scenarios of ``coop.paper.force_ants``.

Tolerances: the sampled consensus is exact algebra on a translating load (the disagreement
shrinks by 1 − γ N dt per step), so its rate is checked to 1 %; what the fit of ln d adds is
the rounding floor it stops above. Steady values (speed, amplification) are checked to 1 % at
the end of runs that last several time constants of their loops."""

import json
import subprocess
import sys

import numpy as np
import pytest

import coop
from coop.algorithms.force_ants.metrics import disagreement, summary
from coop.paper import force_ants as fa

from reproduction import assert_reproduction


@pytest.mark.parametrize("n", [4, 16, 64])
def test_forces_synchronise_exponentially_at_a_rate_linear_in_n(n):
    s = summary(coop.run(fa.sync_scenario(n, duration_s=1.5)))
    assert s["sync_rate_per_s"] == pytest.approx(s["sync_rate_predicted_per_s"], rel=0.01), s
    # Linear in N, in its sampled form: the per-step contraction 1 − e^(−rate·dt) is γ N dt
    # (the continuous rate γ N = 2, 8, 32 s⁻¹; sampled 2.02, 8.34, 38.6 s⁻¹).
    dt = fa.DT_S
    assert (1 - np.exp(-s["sync_rate_per_s"] * dt)) / (n * dt) == pytest.approx(0.5, rel=0.01)


@pytest.mark.parametrize("n", [4, 64])
def test_the_kinematic_law_synchronises_at_a_rate_that_does_not_grow_with_n(n):
    s = summary(coop.run(fa.sync_scenario(n, "kinematic", duration_s=1.5)))
    assert s["sync_rate_per_s"] == pytest.approx(1 / 0.25, rel=0.01), s


def test_the_leader_steers_the_synchronised_plank_to_its_goal_without_a_message():
    res = coop.run(fa.plank_scenario("consensus"))
    s = summary(res)
    assert res.warnings == []
    assert s["bytes_per_robot_step"] == 0.0
    assert s["speed_m_s"] == pytest.approx(np.linalg.norm(fa.V_DES_M_S), rel=0.01), s
    assert abs(s["heading_err_deg"]) < 0.5 and s["alignment_final_deg"] < 0.5, s
    # Every robot carries 1/N of the team's force: the leader's amplified N times.
    assert s["amplification"] == pytest.approx(res.n, rel=0.01), s
    assert disagreement(res)[-1] < 1e-6 * disagreement(res)[0]


def test_the_transport_pi_team_needs_the_goal_at_every_robot_and_keeps_a_speed_error():
    """Side by side on the same plank: Farivarnejad & Berman's P law settles faster (every robot
    knows v_des) but at N k v_des / (c + N k), below v_des; Force-ANTS' steering integrates."""
    pi = fa.transport(coop.run(fa.plank_scenario("transport_pi")))
    ants = fa.transport(coop.run(fa.plank_scenario("consensus")))
    n, k, c = 20, 2.0, fa.FRICTION_PER_KG * fa.PLANK_KG
    assert pi["speed_m_s"] == pytest.approx(n * k * 0.2 / (c + n * k), rel=1e-3)
    assert ants["speed_m_s"] > pi["speed_m_s"]
    assert pi["robots_knowing_goal"] == 20 and ants["robots_knowing_goal"] == 1


def test_robots_beyond_the_radius_of_gyration_are_warned_that_rotation_grows():
    d = fa.plank_scenario("consensus", duration_s=1.0).to_dict()
    d["robots"] = [{"attach_m": [x, y]} for y in (-0.1, 0.1) for x in np.linspace(-1.5, 1.5, 10)]
    res = coop.run(d)
    assert any("amplifies rotation" in w for w in res.warnings), res.warnings
    assert not any("amplifies rotation" in w for w in coop.run(fa.plank_scenario(duration_s=1.0)).warnings)


@pytest.mark.parametrize("sigma, warned", [(1e-3, True), (1e-4, False)])
def test_velocity_noise_spreads_the_forces_as_predicted_and_is_warned_about(sigma, warned):
    """The consensus law differences the measured velocity: each force carries an independent
    noise of std γ M σ √(2/(2 − γ N dt)) per axis (the spread about the team's mean is that
    times √((N−1)/N)); the run warns once it reaches 5 % of a robot's share c‖v_des‖/N (10 %
    at 1 mm/s on the plank, 1 % at 0.1 mm/s). 10 %: the std over the last 5 s of 20 robots,
    time-correlated (a = 1 − γ N dt = 0.8), is known to a few per cent."""
    d = fa.plank_scenario().to_dict()
    d["noise"] = {"velocity_std_m_s": sigma}
    res = coop.run(d)
    alg = res.scenario["algorithm"]
    gamma, n, dt = alg["sync_gain_per_s"], res.n, res.scenario["dt_s"]
    mass = alg.get("model_mass_kg") or res.meta["total_mass_kg"]
    k = res.t > res.t[-1] - 5.0
    f = res.robots.force[k]
    spread = (f - f.mean(axis=1, keepdims=True)).std()
    predicted = gamma * mass * sigma * np.sqrt(2.0 / (2.0 - gamma * n * dt)) * np.sqrt((n - 1) / n)
    assert abs(spread / predicted - 1.0) < 0.1, (spread, predicted)
    assert ("velocity_noise_amplified" in [w.code for w in res.warnings]) == warned, res.warnings


def test_an_overshooting_consensus_is_refused_before_anything_runs():
    d = fa.sync_scenario(64).to_dict()
    d["algorithm"]["sync_gain_per_s"] = 2.0  # γ N dt = 1.28
    with pytest.raises(coop.ScenarioError) as e:
        coop.Scenario.from_dict(d).validate()
    assert e.value.field == "algorithm.sync_gain_per_s"


def test_each_follower_draws_its_own_start_from_the_seed():
    a = coop.run(fa.sync_scenario(8, duration_s=0.05))
    b = coop.run(fa.sync_scenario(8, duration_s=0.05))
    c = coop.run(fa.sync_scenario(8, seed=2, duration_s=0.05))
    f = lambda r: r.estimates["force"][0]  # noqa: E731
    assert np.array_equal(f(a), f(b)) and not np.array_equal(f(a), f(c))
    assert np.allclose(np.linalg.norm(f(a)[1:], axis=1), fa.INITIAL_FORCE_N)


@pytest.fixture(scope="module")
def rows():
    r = subprocess.run([sys.executable, "-m", "coop", "reproduce", "force-ants", "--json"], capture_output=True,
                       text=True, check=True)
    doc = json.loads(r.stdout)
    assert_reproduction(doc, "force-ants")
    return {row["case"]: row for row in doc["rows"]}


def test_the_reproduction_shows_the_rate_growing_with_n(rows):
    sync = [rows[f"sync-n{n}"] for n in fa.SYNC_SIZES]
    rates = [r["sync_rate_per_s"] for r in sync]
    assert rates == sorted(rates) and rates[-1] > 15 * rates[0], rates
    for r in sync:
        assert r["sync_rate_per_s"] == pytest.approx(r["sync_rate_predicted_per_s"], rel=0.01), r["case"]


def test_a_thousand_robots_carry_the_piano(rows):
    r = rows["transport-1000"]
    assert r["n"] == 1000 and r["bytes_per_robot_step"] == 0.0 and r["warnings"] == []
    assert r["speed_m_s"] == pytest.approx(0.2, rel=0.01), r
    assert r["amplification"] == pytest.approx(1000, rel=0.01), r


def test_per_robot_state_and_traffic_do_not_grow_with_the_team():
    """Decentralized in the measured sense: the same bytes of state per robot at N = 4 and 1 000
    (the team's constants are held once, behind one shared pointer), and none sent."""
    small = coop.run(fa.sync_scenario(4, duration_s=0.05))
    large = coop.run(fa.piano_scenario(duration_s=0.01))
    assert small.state_bytes.max() == large.state_bytes.max() == large.state_bytes.min()
    assert small.network.bytes_per_robot_step().max() == large.network.bytes_per_robot_step().max() == 0


def _crashed_plank(robots, n=20, duration_s=40.0, t_s=10.0, noise=0.0):
    d = fa.plank_scenario(n=n, duration_s=duration_s).to_dict()
    d["channel"] = {"crashes": [{"robot": r, "t_s": t_s} for r in robots]}
    if noise:
        d["noise"] = {"velocity_std_m_s": noise}
    return coop.run(d)


@pytest.mark.parametrize("robots", [[3, 16], [2, 17, 4, 15], [1, 18, 3, 16, 5, 14]])
def test_after_a_third_of_the_followers_crash_the_survivors_recount_and_reach_the_goal(robots):
    """The survivors see the crashed robots' shares leave the total in one step and count them:
    the speed is back at v_des (2 %, the verdict's goal), the amplification is the live team's,
    and every number of the summary is finite. The crashed robots come in pairs i, 19 − i,
    mirror images through the plank's centre, so the survivors still stand balanced about the
    centre of mass (up to 6 of the 19 followers: a third)."""
    res = _crashed_plank(robots)
    s = summary(res)
    n_live = 20 - len(robots)
    assert s["count_final"] == n_live and s["robots_alive"] == n_live, s
    assert s["speed_m_s"] == pytest.approx(0.2, rel=0.02), s
    assert s["amplification"] == pytest.approx(n_live, rel=0.02), s
    assert np.isfinite(s["sync_rate_per_s"]) and s["sync_rate_per_s"] > 0, s
    goal = [g for g in res.verdict()["goals"] if g["name"] == "velocity"][0]
    assert goal["reached"] is True, goal


def test_survivors_unbalanced_about_the_centre_of_mass_turn_the_load_and_are_warned():
    """One crash off-centre: counted, but the survivors' equal shares now make a torque, and
    robots that apply no torque cannot hold the heading, and the CoM's velocity misses the goal.
    No robot can tell (the leader holds its own point at v_des; the turn is slow): only the
    verdict, which sees the truth, says so (``goal_missed``) — a known limit, on the page."""
    res = _crashed_plank([3])
    assert summary(res)["count_final"] == 19
    codes = [w.code for w in res.warnings]
    assert "goal_missed" in codes, codes


def test_without_the_recount_a_stale_team_size_is_what_leaks():
    """The same crash under velocity noise (1 mm/s): the impulse is buried in the differenced
    noise, nobody counts, the survivors divide by 20 and the speed settles short, as the leak
    predicts; the leader says so (``speed_short``)."""
    res = _crashed_plank([1, 18, 3, 16, 5, 14], noise=1e-3)
    assert summary(res)["count_final"] == 20
    speed = float(np.linalg.norm(res.payload.twist[-200:, :2], axis=1).mean())
    assert speed < 0.19, speed
    assert "speed_short" in [w.code for w in res.warnings], res.warnings


def test_a_spin_that_runs_away_is_stopped_by_the_robots_and_reported():
    """Robots spread to the plank's ends amplify rotation (warned before the run); without the
    guard the spin grows to ≈ 300 rad/s within 20 s. Each robot sees the velocity at its own
    point turn past half a turn and stops pushing: the spin dies under the ground's friction."""
    d = fa.plank_scenario("consensus", duration_s=20.0).to_dict()
    d["robots"] = [{"attach_m": [x, y]} for y in (-0.1, 0.1) for x in np.linspace(-1.5, 1.5, 10)]
    res = coop.run(d)
    codes = [w.code for w in res.warnings]
    assert "rotation_amplified" in codes and "spin_runaway" in codes, codes
    w = res.payload.twist[:, 2]
    assert np.abs(w).max() < 30.0 and abs(w[-1]) < 1e-3, (np.abs(w).max(), w[-1])
    assert res.estimates["stopped"][-1].all()


def test_the_guard_and_the_recount_leave_a_run_without_faults_alone():
    res = coop.run(fa.plank_scenario("consensus"))
    assert not res.estimates["stopped"].any()
    assert (res.estimates["count"] == 20).all()


def test_an_independent_simulation_of_the_law_agrees_with_the_run():
    """The consensus law re-computed in numpy from each robot's recorded velocity readings
    (``res.robots.vel``, what it measured) and the scenario alone — the reading of the total,
    the count with its rule (an impulse of whole shares standing 6σ out of its running mean
    square, after 1 s of it), the consensus step and the leader's steering: every live robot's
    force agrees with the run's to 5e-12 N at every step, through a crash of 2 of 8 robots that
    every survivor counts."""
    d = fa.sync_scenario(8, duration_s=3.0).to_dict()
    d["algorithm"]["steer_gain_n_per_m"] = 4.0
    d["channel"] = {"crashes": [{"robot": 3, "t_s": 1.5}, {"robot": 6, "t_s": 1.5}]}
    res = coop.run(d)
    a, dt = res.scenario["algorithm"], res.scenario["dt_s"]
    m, c = res.meta["total_mass_kg"], res.scenario["friction"]["viscous_n_s_per_m"]
    gamma, k_s, v_des = a["sync_gain_per_s"], a["steer_gain_n_per_m"], np.asarray(a["v_des_m_s"])
    vel, alive = res.robots.vel, res.robots.alive
    n = res.n
    f = res.estimates["force"][0].copy()
    count = np.full(n, 8)
    prev = [None] * n
    change = [None] * n
    jitter, samples, skip = np.zeros(n), np.zeros(n, int), np.zeros(n, bool)
    w = dt / 1.0
    for k in range(1, len(res.t)):
        for i in np.nonzero(alive[k])[0]:
            seen = m * (vel[k, i] - vel[k - 1, i]) / dt + c * vel[k - 1, i]
            if prev[i] is not None:
                if change[i] is not None:
                    drop = -((seen - prev[i]) - change[i]) @ prev[i] / np.linalg.norm(prev[i])
                    dd = drop * count[i] / np.linalg.norm(prev[i])
                    warm = samples[i] * dt >= 1.0
                    if warm and abs(dd - round(dd)) <= 0.25 and dd > 0.5 and drop * drop > 36 * jitter[i]:
                        count[i] = max(count[i] - round(dd), 1)
                        skip[i] = True
                    elif skip[i]:
                        skip[i] = False
                    else:
                        jitter[i] += w * (drop * drop - jitter[i])
                        samples[i] += 1
                change[i] = seen - prev[i]
            prev[i] = seen
            f[i] = f[i] + gamma * dt * (seen - count[i] * f[i])
            if i == 0:
                f[i] += k_s * (v_des - vel[k, i]) * dt
        live = alive[k]
        err = np.abs(res.estimates["force"][k][live] - f[live]).max()
        assert err < 5e-12, (k, err)
    assert (count[alive[-1]] == 6).all(), count
