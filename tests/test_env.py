"""coop.Env: the step API over the Rust loop — observations are a robot's own, messages go
through the scenario's channel, batches are their copies, seeds reproduce, bad actions are
refused before anything moves."""

import numpy as np
import pytest

import coop
from coop.paper import el_observer


def scenario(n=4, duration_s=0.5, width=0, **kw):
    kw.setdefault("rounds_per_step", 1 if width else 0)
    return coop.Scenario(
        payload=coop.Payload.ring(mass_kg=1.0, inertia_kg_m2=0.33),
        robots=coop.robots.on_circle(n=n, radius_m=0.574, mass_kg=0.05),
        algorithm=coop.algorithms.Python(message_width=width),
        duration_s=duration_s, dt_s=0.01, seed=5, **kw)


def test_shapes_steps_and_episode_end():
    env = coop.Env(scenario(duration_s=0.05, width=3), num_envs=2, reward="velocity_tracking")
    obs, info = env.reset(seed=1)
    assert obs["sensors"].shape == (2, 4, 4) and obs["inbox"].shape == (2, 4, 2, 3)
    assert obs["inbox_mask"].shape == (2, 4, 2) and obs["alive"].all()
    assert set(obs) == {"sensors", "inbox", "inbox_mask", "alive"}  # no global truth in there
    assert not obs["inbox_mask"].any()  # nothing was sent before step 0
    for k in range(1, 6):
        obs, rew, term, trunc, info = env.step(np.ones((2, 4, 2)) * 0.1)
        assert rew.shape == (2, 4) and np.all(rew <= 0) and not term.any()
        assert np.all(info["step"] == k) and np.all(trunc == (k == 5))
    obs, rew, term, trunc, info = env.step(np.zeros((2, 4, 2)))  # next-step autoreset
    assert info["reset"].all() and np.all(info["step"] == 0) and np.all(rew == 0)
    st = env.state()
    assert st["pose"].shape == (2, 3) and st["points"].shape == (2, 4, 2) and st["command"].shape == (2, 4, 2)


def test_a_policy_reproduces_coop_run():
    """transport_pi's eq. (39) as a policy over the observations: payload.pose exactly."""
    sc = scenario(n=5, duration_s=2.0, noise=coop.Noise(velocity_std_m_s=0.002))
    d = sc.to_dict()
    d["algorithm"] = coop.algorithms.TransportPI(k=1.5, k_i=0.4, v_des_m_s=0.1)
    rust = coop.run(d)
    env = coop.Env(sc, record=True, autoreset=False)
    obs, info = env.reset()
    integral = np.zeros((5, 2))
    v_des = np.array([0.1, 0.0])
    while env.running(0):
        e = v_des - obs["sensors"][0, :, :2]
        integral = integral + e * 0.01
        obs, *_ = env.step(1.5 * e + 0.4 * integral)
    res = env.result()
    assert np.array_equal(rust.payload.pose, res.payload.pose)
    assert np.array_equal(rust.robots.force, res.robots.force)


def test_messages_per_neighbour_arrive_in_the_senders_slot_after_the_latency():
    env = coop.Env(scenario(n=6, width=2, graph=coop.graph.ring(), channel=coop.Channel(latency_rounds=2)))
    nb = env.neighbors
    assert nb.shape == (6, 2) and list(nb[0]) == [1, 5]
    obs, _ = env.reset()
    msg = np.zeros((1, 6, 2, 2))
    for i in range(6):
        for s in range(2):
            msg[0, i, s] = (i, nb[i, s])
    seen = []
    for k in range(4):
        obs, *_ = env.step({"command": np.zeros((1, 6, 2)), "message": msg * (k + 1)})
        seen.append(obs)
    assert not seen[0]["inbox_mask"].any()  # latency 2: what step 0 sent is read at step 2
    got = seen[1]
    assert got["inbox_mask"].all()
    for j in range(6):
        for s in range(2):
            sender, to = got["inbox"][0, j, s]
            assert sender == nb[j, s] and to == j


def test_crashed_robots_are_terminated_and_see_nothing():
    env = coop.Env(scenario(width=1, channel=coop.Channel(crashes=[coop.Crash(robot=2, t_s=0.1)])))
    env.reset()
    for k in range(15):
        obs, rew, term, trunc, info = env.step({"command": np.full((1, 4, 2), 0.2), "message": np.ones((1, 4, 1))})
    assert term[0, 2] and not term[0, [0, 1, 3]].any()
    assert not obs["alive"][0, 2] and np.all(obs["sensors"][0, 2] == 0)
    i_nb = [i for i in range(4) if 2 in env.neighbors[i]]
    for i in i_nb:
        s = list(env.neighbors[i]).index(2)
        assert not obs["inbox_mask"][0, i, s]


def test_batches_are_their_copies_and_seeds_reproduce():
    sc = scenario(duration_s=0.2, noise=coop.Noise(velocity_std_m_s=0.01))

    def trace(num_envs, threads, seed=7):
        env = coop.Env(sc, num_envs=num_envs, threads=threads)
        obs, _ = env.reset(seed=seed)
        out = [obs["sensors"]]
        rng = np.random.default_rng(0)
        for _ in range(25):
            obs, *_ = env.step(rng.normal(size=(num_envs, 4, 2)))
            out.append(obs["sensors"])
        return np.stack(out)

    a = trace(8, 1)
    assert np.array_equal(a, trace(8, 2))
    assert np.array_equal(a, trace(8, 0))
    assert not np.array_equal(a[:, 0], a[:, 1])  # each copy its own noise
    assert not np.array_equal(a, trace(8, 1, seed=8))


def test_manipulators():
    d = el_observer.scenario(duration_s=0.05).to_dict()
    d["algorithm"] = coop.algorithms.Python()
    d["rounds_per_step"] = 0
    env = coop.Env(d, num_envs=3)
    assert env.dof >= 3 and env.command_width == env.dof and env.sensor_width == 3 * env.dof + 3
    obs, _ = env.reset()
    obs, *_ = env.step(np.zeros((3, env.n, env.dof)))
    assert np.isfinite(obs["sensors"]).all() and obs["sensors"].shape == (3, env.n, 3 * env.dof + 3)


def test_bad_input_is_refused_with_its_name():
    with pytest.raises(ValueError, match="algorithm.kind"):
        coop.Env(coop.paper.berman.scenario(1, duration_s=0.1))
    with pytest.raises(ValueError, match="num_envs"):
        coop.Env(scenario(), num_envs=0)
    with pytest.raises(coop.ScenarioError, match="num_envs: 1000000000 copies need"):
        coop.Env(scenario(), num_envs=10**9)  # refused before anything is built
    with pytest.raises(coop.ScenarioError, match="rounds_per_step"):
        coop.Env(scenario(width=1, rounds_per_step=2))
    with pytest.raises(ValueError, match="threads"):
        coop.Env(scenario(), threads=2**33)
    env = coop.Env(scenario(width=1), num_envs=2)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros((2, 4, 2)))
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=2**64)
    env.reset()
    with pytest.raises(ValueError, match=r"command: expected shape"):
        env.step(np.zeros((2, 4, 3)))
    with pytest.raises(ValueError, match=r"message: expected shape"):
        env.step({"command": np.zeros((2, 4, 2)), "message": np.zeros((2, 4, 5))})
    bad = np.zeros((2, 4, 2))
    bad[1, 3, 0] = np.inf
    with pytest.raises(ValueError, match="actions.command: not finite .* copy 1, robot 3"):
        env.step(bad)
    with pytest.raises(ValueError, match="unknown keys"):
        env.step({"command": np.zeros((2, 4, 2)), "force": 1})
    with pytest.raises(ValueError, match="reward"):
        coop.Env(scenario(), reward="no_such_reward")


def test_render_is_headless_and_shows_motion():
    env = coop.Env(scenario(duration_s=3.0))
    env.reset()
    a = env.render()
    for _ in range(200):
        env.step(np.full((1, 4, 2), [1.0, 0.0]))
    b = env.render()
    assert a.shape == b.shape == (320, 320, 3) and a.dtype == np.uint8
    assert not np.array_equal(a, b)


def test_named_rewards():
    env = coop.Env(scenario(), num_envs=1, reward="internal_force")
    env.reset()
    f = np.array([[[1.0, 0.0], [-1.0, 0.0], [0.0, 0.0], [0.0, 0.0]]])
    _, r, *_ = env.step(f)
    assert np.allclose(r, -2.0)
    env = coop.Env(scenario(), reward="energy")
    env.reset()
    _, r, *_ = env.step(f)
    assert np.allclose(r[0], [-0.01, -0.01, 0, 0])
    env = coop.Env(scenario(), reward=lambda env, state, command: state["twist"][:, 0])
    env.reset()
    _, r, *_ = env.step(np.full((1, 4, 2), [1.0, 0.0]))
    assert np.all(r > 0)


def test_the_example_loops(root):
    """examples/env_loop.py: transport_pi through the env is coop.run exactly, and random search
    improves its linear policy's return by an order of magnitude."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("env_loop", root / "examples/env_loop.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.transport_pi_as_a_policy() == 0.0
    h = mod.random_search()
    assert h[0] == pytest.approx(-1.0, rel=0.05)  # θ = 0: the load stays at rest, 100 steps of −(0.1 m/s)²
    assert h[-1] > h[0] / 10  # at least ten times closer to the goal velocity (measured: −1.0 → −0.017)


@pytest.mark.parametrize("autoreset", [True, False])
def test_copy_false_reuses_the_arrays_and_says_the_same(autoreset):
    """copy=False returns the same arrays every call, holding what copy=True returns — also
    at the step after t = duration without autoreset, which shows the last observation again."""
    sc = scenario(width=2, duration_s=0.2, noise=coop.Noise(velocity_std_m_s=0.01))
    a = coop.Env(sc, num_envs=3, autoreset=autoreset)
    b = coop.Env(sc, num_envs=3, copy=False, autoreset=autoreset)
    oa, ia = a.reset(seed=2)
    ob, ib = b.reset(seed=2)
    first = ob["sensors"]
    rng = np.random.default_rng(0)
    for _ in range(25 if autoreset else 21):
        act = {"command": rng.normal(size=(3, 4, 2)), "message": rng.normal(size=(3, 4, 2))}
        ra, rb = a.step(act), b.step(act)
        for x, y in zip(ra[1:4], rb[1:4]):
            assert np.array_equal(x, y)
        for k in ra[0]:
            assert np.array_equal(ra[0][k], rb[0][k]), k
        for k in ra[4]:
            assert np.array_equal(ra[4][k], rb[4][k]), k
    assert rb[0]["sensors"] is first and rb[4]["step"].dtype == np.int64
    if not autoreset:  # the 21st step played t = duration again: same observation, same step
        assert np.all(rb[4]["step"] == 20) and rb[3].all() and not rb[2].any()
        with pytest.raises(ValueError, match="reset"):
            b.step(act)
    else:
        before = {k: v.copy() for k, v in b._obs.items()}
        k = rb[4]["step"].copy()
        with pytest.raises(ValueError, match="also an input"):
            b.step({"command": np.zeros((3, 4, 2)), "message": b._obs["inbox"]})
        for key, v in before.items():  # refused before anything ran: nothing changed
            assert np.array_equal(b._obs[key], v), key
        assert np.array_equal(b.step(act)[4]["step"], k + 1)


def test_two_threads_on_one_env_do_not_deadlock():
    import threading

    env = coop.Env(scenario(duration_s=100.0), num_envs=128)
    env.reset()
    a = np.full((128, 4, 2), 0.05)

    def work():
        for _ in range(20):
            env.step(a)

    ts = [threading.Thread(target=work) for _ in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join(timeout=60)
    assert not any(t.is_alive() for t in ts)


def test_results_name_their_copys_seed_and_need_recording():
    env = coop.Env(scenario(duration_s=0.05), num_envs=2, record=True, autoreset=False)
    env.reset(seed=7)
    while env.running(0):
        env.step(np.zeros((2, 4, 2)))
    r0, r1 = env.result(0), env.result(1)
    assert r0.scenario["seed"] == 7 and r1.scenario["seed"] != 7
    with pytest.raises(coop.NotRecorded, match="record=True"):
        coop.Env(scenario()).result()
    with pytest.raises(ValueError, match="copy"):
        env.render(copy=2)
