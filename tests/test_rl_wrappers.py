"""coop.envs' ecosystem wrappers pass the ecosystems' own checkers — PettingZoo's parallel API,
seed, AEC API and state tests, Gymnasium's env checker — and keep coop.Env's meaning: a crashed
robot leaves the agents exactly once, everyone is truncated at the duration, messages land in
the neighbour's slot, seeds reproduce, the vector env autoresets on the next step."""

import subprocess
import sys
import warnings

import numpy as np
import pytest

import coop
from coop.paper import berman

pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

import gymnasium  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, state_test  # noqa: E402
from pettingzoo.utils.conversions import parallel_to_aec  # noqa: E402

# What the checkers advise about on purpose: sensors (velocities, forces) are unbounded, actions
# are in N rather than normalized, a crashed robot's observation is zeros, and no spec (nothing
# is registered with gymnasium.make).
EXPECTED = ("infinity", "symmetric and normalized", "not having a spec", "all zeros")


def scenario(n=4, duration_s=0.3, width=2, **kw):
    kw.setdefault("rounds_per_step", 1 if width else 0)
    kw.setdefault("noise", coop.Noise(velocity_std_m_s=0.01))  # so that the seed matters
    return coop.Scenario(
        payload=coop.Payload.ring(mass_kg=1.0, inertia_kg_m2=0.33),
        robots=coop.robots.on_circle(n=n, radius_m=0.574, mass_kg=0.05),
        algorithm=coop.algorithms.Python(message_width=width),
        duration_s=duration_s, dt_s=0.01, seed=5, **kw)


def crash(robot=2, t_s=0.1):
    return coop.Channel(crashes=[coop.Crash(robot=robot, t_s=t_s)])


class strict_warnings:
    """Records warnings and fails on any not in EXPECTED."""

    def __enter__(self):
        self._cm = warnings.catch_warnings(record=True)
        self.caught = self._cm.__enter__()
        warnings.simplefilter("always")
        return self

    def __exit__(self, *exc):
        self._cm.__exit__(*exc)
        bad = [str(w.message) for w in self.caught if not any(e in str(w.message) for e in EXPECTED)]
        assert not bad, bad


# -- import hygiene --------------------------------------------------------------------------


def test_import_coop_imports_neither_ecosystem():
    code = "import sys, coop, coop.envs; assert 'gymnasium' not in sys.modules and 'pettingzoo' not in sys.modules"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_a_missing_package_names_the_extra(monkeypatch):
    monkeypatch.delitem(sys.modules, "coop.envs.pettingzoo", raising=False)
    monkeypatch.setitem(sys.modules, "pettingzoo", None)
    with pytest.raises(ImportError, match=r"pip install 'coop\[rl\]'"):
        coop.envs.parallel_env(scenario())
    monkeypatch.delitem(sys.modules, "coop.envs.gymnasium", raising=False)
    monkeypatch.setitem(sys.modules, "gymnasium", None)
    with pytest.raises(ImportError, match=r"needs gymnasium.*pip install 'coop\[rl\]'"):
        coop.envs.vector_env(scenario(), 2)


# -- PettingZoo ------------------------------------------------------------------------------


@pytest.mark.parametrize("options", [{}, {"per_neighbor_messages": True}, {"message_width": 0}])
def test_parallel_api_and_seed_tests(options):
    sc = scenario(channel=crash())
    with strict_warnings():
        parallel_api_test(coop.envs.parallel_env(sc, **options), num_cycles=100)
        parallel_seed_test(lambda: coop.envs.parallel_env(sc, **options))
        api_test(parallel_to_aec(coop.envs.parallel_env(sc, **options)), num_cycles=50)
        state_test(parallel_to_aec(coop.envs.parallel_env(sc, **options)), coop.envs.parallel_env(sc, **options))


def test_parallel_spaces_hold_what_the_env_returns():
    env = coop.envs.parallel_env(scenario(), per_neighbor_messages=True, max_command=2.0)
    assert env.possible_agents == [f"robot_{i}" for i in range(4)]
    assert env.metadata["name"] == "coop_v0" and env.metadata["is_parallelizable"]
    a = env.possible_agents[0]
    assert env.observation_space(a).shape == (4 + 2 * 2 + 2,)  # S + K·W + K
    assert env.action_space(a).shape == (2 + 2 * 2,)  # C + K·W
    assert env.observation_space(a).dtype == np.float64
    obs, infos = env.reset(seed=3)
    for a in env.possible_agents:
        env.action_space(a).seed(1)
    while env.agents:
        assert all(obs[a] in env.observation_space(a) for a in obs)
        assert env.state() in env.state_space
        obs, *_ = env.step({a: 10 * env.action_space(a).sample() for a in env.agents})  # clipped, not refused
    assert np.all(np.abs(env.coop_env.state()["command"]) <= 2.0)


def test_parallel_seeds_matter():
    def first_obs(seed):
        env = coop.envs.parallel_env(scenario())
        obs, _ = env.reset(seed=seed)
        return np.stack(list(obs.values()))

    assert np.array_equal(first_obs(1), first_obs(1))
    assert not np.array_equal(first_obs(1), first_obs(2))
    # The constructor's seed is the first unseeded reset's; none: the scenario's own.
    env = coop.envs.parallel_env(scenario(), seed=2)
    assert np.array_equal(np.stack(list(env.reset()[0].values())), first_obs(2))
    env = coop.envs.parallel_env(scenario())
    assert np.array_equal(np.stack(list(env.reset()[0].values())), first_obs(5))


def test_a_crashed_robot_leaves_the_agents_terminated_exactly_once():
    env = coop.envs.parallel_env(scenario(duration_s=0.3, channel=crash(2, 0.1)))
    obs, _ = env.reset()
    ended, steps = [], 0
    while env.agents:
        agents = list(env.agents)
        obs, rew, term, trunc, infos = env.step({a: env.action_space(a).sample() for a in agents})
        steps += 1
        assert set(obs) == set(rew) == set(term) == set(trunc) == set(infos) == set(agents)
        ended += [(a, infos[a]["t_s"]) for a in agents if term[a]]
        if term.get("robot_2"):
            assert "robot_2" not in env.agents and np.all(obs["robot_2"] == 0)
    assert ended == [("robot_2", pytest.approx(0.1))]
    assert steps == 30 and all(trunc.values()) and set(trunc) == {"robot_0", "robot_1", "robot_3"}
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})
    obs, _ = env.reset()  # a new episode brings robot 2 back until its crash
    assert env.agents == env.possible_agents


def test_truncation_at_the_duration_empties_the_agents():
    env = coop.envs.parallel_env(scenario(duration_s=0.05))
    env.reset(seed=0)
    for k in range(5):
        _, _, term, trunc, infos = env.step({a: np.zeros(4) for a in env.agents})
        assert not any(term.values()) and all(v == (k == 4) for v in trunc.values())
    assert env.agents == [] and infos["robot_0"] == {"step": 5, "t_s": pytest.approx(0.05)}


def test_parallel_messages_reach_the_neighbours_slot():
    env = coop.envs.parallel_env(scenario(n=5, graph=coop.graph.ring()))
    nb = env.neighbors
    env.reset()
    # robot i broadcasts (i, -i / 10); force 0
    obs, rew, *_ = env.step({f"robot_{i}": np.array([0.0, 0.0, i / 10, -i / 10]) for i in range(5)})
    assert len(set(rew.values())) == 1  # velocity_tracking: the team's reward
    for i in range(5):
        o = obs[f"robot_{i}"]
        inbox, mask = o[4:8].reshape(2, 2), o[8:]
        assert np.all(mask == 1)
        for j in range(2):
            assert np.allclose(inbox[j], [nb[i, j] / 10, -nb[i, j] / 10])
    # an agent left out sends nothing and pushes nothing
    obs, *_ = env.step({f"robot_{i}": np.ones(4) for i in range(1, 5)})
    for i in range(5):
        for j in range(2):
            assert obs[f"robot_{i}"][8 + j] == (nb[i, j] != 0)
    with pytest.raises(ValueError, match="unknown agents"):
        env.step({"robot_9": np.zeros(4)})
    with pytest.raises(ValueError, match=r"expected shape \(4,\)"):
        env.step({"robot_0": np.zeros(2)})


def test_parallel_render_and_any_scenario_with_message_width():
    sc = berman.scenario(1, duration_s=0.05)  # a built-in algorithm: replaced by Python(W)
    env = coop.envs.parallel_env(sc, message_width=1, render_mode="rgb_array")
    env.reset()
    frame = env.render()
    assert frame.shape[2] == 3 and frame.dtype == np.uint8
    assert env.action_space(env.agents[0]).shape == (3,)
    assert sc.to_dict()["algorithm"]["kind"] != "python"  # the caller's scenario is left alone
    with pytest.raises(ValueError, match="render_mode"):
        coop.envs.parallel_env(scenario(), render_mode="human")


# -- Gymnasium -------------------------------------------------------------------------------


@pytest.mark.parametrize("options", [{}, {"per_neighbor_messages": True}, {"message_width": 0}])
def test_single_env_passes_gymnasiums_env_checker(options):
    with strict_warnings():
        check_env(coop.envs.single_env(scenario(channel=crash()), render_mode="rgb_array", **options))


def test_single_env_episode_end():
    env = coop.envs.single_env(scenario(duration_s=0.05))
    assert isinstance(env, gymnasium.Env)
    env.reset(seed=0)
    for k in range(5):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        assert obs in env.observation_space and isinstance(r, float) and term is False and trunc is (k == 4)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(env.action_space.sample())
    sc = scenario(n=2, channel=coop.Channel(crashes=[coop.Crash(robot=0, t_s=0.02), coop.Crash(robot=1, t_s=0.03)]))
    env = coop.envs.single_env(sc)
    env.reset()
    dones = [env.step(np.zeros(env.action_space.shape))[2] for _ in range(3)]
    assert dones == [False, False, True]  # every robot crashed


def test_vector_env_shapes_and_layout():
    env = coop.envs.vector_env(scenario(n=4, width=2), 3)
    assert isinstance(env, gymnasium.vector.VectorEnv)
    assert env.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    d = 4 + 2 * 2 + 2 + 1  # S + K·W + K + alive
    assert env.single_observation_space.shape == (4 * d,) and env.observation_space.shape == (3, 4 * d)
    assert env.single_action_space.shape == (4 * (2 + 2),) and env.action_space.shape == (3, 16)
    obs, infos = env.reset(seed=0)
    assert obs in env.observation_space and set(infos) == {"step", "t_s", "reset"}
    a = np.zeros((3, 4, 4))
    a[:, :, :2] = [0.5, 0.0]  # every robot pushes 0.5 N along +x, sends (1, -1)
    a[:, :, 2:] = [1.0, -1.0]
    obs, rew, term, trunc, infos = env.step(a.reshape(3, 16))
    assert obs in env.observation_space and rew.shape == term.shape == trunc.shape == (3,)
    rows = obs.reshape(3, 4, d)
    assert np.allclose(rows[:, :, 2:4], [0.5, 0.0])  # applied force, N
    assert np.allclose(rows[:, :, 4:8], np.tile([1.0, -1.0], 2)) and np.all(rows[:, :, 8:] == 1)
    assert env.state().shape == (3, 6 + 8)
    with pytest.raises(ValueError, match="actions: expected shape"):
        env.step(np.zeros((3, 8)))


def test_vector_env_is_deterministic_per_seed():
    def trace(seed):
        env = coop.envs.vector_env(scenario(), 2, threads=1)
        env.action_space.seed(0)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(20):
            obs, *_ = env.step(env.action_space.sample())
            out.append(obs)
        return np.stack(out)

    a = trace(7)
    assert np.array_equal(a, trace(7))
    assert not np.array_equal(a, trace(8))
    assert not np.array_equal(a[:, 0], a[:, 1])  # each copy its own noise


def test_vector_copy_0_is_the_single_env():
    v = coop.envs.vector_env(scenario(), 3)
    s = coop.envs.single_env(scenario())
    ov, _ = v.reset(seed=4)
    os_, _ = s.reset(seed=4)
    assert np.array_equal(ov[0], os_)
    rng = np.random.default_rng(0)
    for _ in range(10):
        a = rng.uniform(-1, 1, v.action_space.shape)
        ov, rv, *_ = v.step(a)
        os_, rs, *_ = s.step(a[0])
        assert np.array_equal(ov[0], os_) and rv[0] == rs


def test_a_random_policy_runs_episodes_with_next_step_autoreset():
    env = coop.envs.vector_env(scenario(duration_s=0.1), 4)
    env = gymnasium.wrappers.vector.RecordEpisodeStatistics(env)
    env.action_space.seed(0)
    env.reset(seed=0)
    episodes, prev_done = 0, np.zeros(4, dtype=bool)
    for _ in range(3 * 11):
        obs, rew, term, trunc, infos = env.step(env.action_space.sample())
        assert np.array_equal(infos["reset"], prev_done)  # the step after a done starts a new episode
        assert np.all(rew[prev_done] == 0)
        if "episode" in infos:
            assert np.all(infos["episode"]["l"][infos["_episode"]] == 10)
            episodes += int(infos["_episode"].sum())
        prev_done = term | trunc
    assert episodes == 3 * 4


def test_a_copy_whose_robots_all_crashed_terminates_and_resets_at_the_next_step():
    sc = scenario(n=2, duration_s=0.06, channel=coop.Channel(crashes=[coop.Crash(robot=0, t_s=0.02),
                                                                        coop.Crash(robot=1, t_s=0.02)]))
    env = coop.envs.vector_env(sc, 1)
    env.reset()
    out = [env.step(np.zeros((1, 8))) for _ in range(4)]
    term = [bool(o[2][0]) for o in out]
    assert term == [False, True, False, False]  # step 3 is the autoreset: a new episode
    assert [bool(o[4]["reset"][0]) for o in out] == [False, False, True, False]
    assert [int(o[4]["step"][0]) for o in out] == [1, 2, 0, 1]
    assert out[2][1][0] == 0  # the reset step's reward
    assert not any(bool(o[3][0]) for o in out)


def test_vector_render():
    env = coop.envs.vector_env(scenario(), 2, render_mode="rgb_array")
    env.reset()
    frames = env.render()
    assert len(frames) == 2 and frames[0].shape[2] == 3
    with pytest.warns(UserWarning, match="render_mode"):
        assert coop.envs.vector_env(scenario(), 1).render() is None
