"""coop.sweep in one native call: each result bit-identical to its own coop.run, bad input named
by its scenario's index before anything runs, Ctrl-C honoured, executors still accepted."""

import os
import signal
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import coop
from coop.paper import berman, el_observer, franchi

from test_robot_arrays import ALL, assert_same_bits


def scenarios():
    fr = franchi.scenario(6, 0.01).replace(duration_s=3.0, record=ALL)
    cons = coop.Scenario(
        payload=coop.Payload.disc(radius_m=1.0, mass_kg=1.0),
        robots=coop.robots.on_circle(n=12, radius_m=1.0, as_arrays=True),
        graph=coop.graph.k_nearest(3), algorithm=coop.algorithms.Consensus(),
        channel=coop.Channel(drop_prob=0.2, latency_rounds=2), duration_s=2.0, dt_s=0.01, seed=5, record=ALL)
    tr = berman.scenario(3, duration_s=1.0).replace(noise=coop.Noise(velocity_std_m_s=0.01), record=ALL,
                                                    execution={"threads": 2, "parallel_min_robots": 0})
    arms = el_observer.scenario("interaction", duration_s=0.05)
    return [fr, cons, tr, arms] + [fr.replace(seed=s) for s in (2, 3)]


@pytest.mark.parametrize("threads", [None, 1, 2])
def test_native_sweep_is_bit_identical_to_each_run(threads):
    scs = scenarios()
    alone = [coop.run(s) for s in scs]
    batch = coop.sweep(scs, threads=threads)
    assert len(batch) == len(scs)
    for a, b in zip(alone, batch):
        assert_same_bits(a, b)
    # A batch runs each scenario serially, but the scenario is reported as written.
    assert batch[2].scenario["execution"]["threads"] == 2


def test_executor_sweep_matches_native():
    scs = scenarios()[:3]
    with ThreadPoolExecutor(2) as ex:
        pooled = coop.sweep(scs, executor=ex)
    for a, b in zip(coop.sweep(scs), pooled):
        assert_same_bits(a, b)
    with pytest.raises(TypeError):
        coop.sweep(scs, executor=ThreadPoolExecutor(1), threads=2)


@pytest.mark.parametrize("native", [True, False])
def test_bad_scenario_is_named_by_index(small, native):
    bad = small.replace(dt_s=-1.0)
    kw = {} if native else {"executor": ThreadPoolExecutor(1)}
    with pytest.raises(coop.ScenarioError) as e:
        coop.sweep([small, small, bad], **kw)
    assert e.value.field == "scenarios[2].dt_s", str(e.value)
    cols = dict(small.to_dict(), robots={"attach_m": np.zeros((6, 3))})
    with pytest.raises(coop.ScenarioError) as e:
        coop.sweep([cols, small], **kw)
    assert e.value.field == "scenarios[0].robots.attach_m", str(e.value)


def test_empty_sweep():
    assert coop.sweep([]) == []


def test_ctrl_c_stops_a_batch_promptly(small):
    long = small.replace(duration_s=1e5, record=coop.Record(every=10**9, channels=[]),
                         execution={"physics": False})
    # Ctrl-C every 0.3 s until the sweep stops: a single SIGINT can land while the interpreter
    # runs a finalizer (the garbage of earlier tests), where its KeyboardInterrupt is printed
    # and dropped; a user presses again. Presses after the sweep stopped are ignored.
    stop = threading.Event()

    def on_sigint(signum, frame):
        if not stop.is_set():
            raise KeyboardInterrupt

    def press():
        while not stop.wait(0.3):
            os.kill(os.getpid(), signal.SIGINT)

    previous = signal.signal(signal.SIGINT, on_sigint)
    presser = threading.Thread(target=press, daemon=True)
    t0 = time.perf_counter()
    presser.start()
    interrupted = False
    try:
        coop.sweep([long] * 4, threads=2)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        stop.set()
        presser.join()
        signal.signal(signal.SIGINT, previous)
    assert interrupted, "the sweep ran to its end"
    assert time.perf_counter() - t0 < 5.0
