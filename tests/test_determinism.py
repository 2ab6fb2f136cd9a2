"""Same scenario and seed ⇒ bit-identical; serial vs parallel ⇒ bit-identical; sweeps too."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np

import coop


def noisy(threads, seed=3):
    sc = coop.Scenario(
        payload=coop.Payload.box(half_extents_m=(1.0, 0.5), mass_kg=2.0, com_offset_m=(0.1, 0.05)),
        robots=coop.robots.on_circle(n=400, radius_m=0.45, mass_kg=0.01),
        graph=coop.graph.k_nearest(3),
        algorithm=coop.algorithms.TransportPI(k=0.05, k_i=0.002, v_des_m_s=0.2, direction_rad=0.4),
        noise=coop.Noise(velocity_std_m_s=0.02), duration_s=1.0, dt_s=0.01, seed=seed,
        channel=coop.Channel(drop_prob=0.1),
        execution={"threads": threads, "parallel_min_robots": 0})
    return sc


def same(a, b):
    for x, y in [(a.payload.pose, b.payload.pose), (a.robots.force, b.robots.force), (a.robots.vel, b.robots.vel)]:
        if not np.array_equal(x.view(np.uint64), y.view(np.uint64)):
            return False
    return True


def test_same_seed_same_bits_other_seed_differs():
    assert same(coop.run(noisy(1)), coop.run(noisy(1)))
    assert not same(coop.run(noisy(1, seed=3)), coop.run(noisy(1, seed=4)))


def test_one_and_two_threads_are_identical():
    assert same(coop.run(noisy(1)), coop.run(noisy(2)))


def test_sweep_with_executor_matches_serial():
    scs = [noisy(1, seed=s) for s in range(4)]
    serial = coop.sweep(scs)
    with ThreadPoolExecutor(2) as ex:
        par = coop.sweep(scs, executor=ex)
    assert all(same(a, b) for a, b in zip(serial, par))
