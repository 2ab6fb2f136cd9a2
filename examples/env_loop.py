"""The step API in three short loops (seconds on a laptop; ``python examples/env_loop.py``).

1. A random policy on a batch of 4-robot transport tasks.
2. The built-in ``transport_pi`` controller re-expressed as a policy over the observations: its
   run through :class:`coop.Env` gives ``coop.run``'s ``payload.pose`` exactly.
3. A tiny learning loop: a linear policy, shared by the four robots and fed only each robot's own
   measured velocity, improved by random search (Mania et al.'s basic random search) on the
   velocity-tracking reward — the load learns to move at 0.1 m/s along +x.
"""

from __future__ import annotations

import time

import numpy as np

import coop

V_GOAL = np.array([0.1, 0.0])


def transport(duration_s: float = 2.0, seed: int = 1, noise: float = 0.002) -> coop.Scenario:
    """Four 0.05 kg robots at the corners of a 0.5 m, 1 kg square load; agents from outside."""
    return coop.Scenario(
        payload=coop.Payload.box(half_extents_m=(0.25, 0.25), mass_kg=1.0),
        robots=[{"attach_m": [sx * 0.25, sy * 0.25], "mass_kg": 0.05} for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))],
        algorithm=coop.algorithms.Python(message_width=0),
        noise=coop.Noise(velocity_std_m_s=noise),
        duration_s=duration_s, dt_s=0.01, seed=seed, rounds_per_step=0)


def random_policy(num_envs: int = 64, steps: int = 200) -> float:
    env = coop.Env(transport(), num_envs=num_envs, reward="velocity_tracking")
    rng = np.random.default_rng(0)
    obs, info = env.reset(seed=0)
    total = np.zeros(num_envs)
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(rng.normal(scale=0.2, size=(num_envs, env.n, 2)))
        total += reward.mean(axis=1)
    return float(total.mean())


def transport_pi_as_a_policy(k: float = 1.5, k_i: float = 0.4) -> float:
    """Eq. (39) of Farivarnejad & Berman from each robot's own observation; returns the largest
    difference to coop.run's payload.pose (0.0: bit-identical)."""
    sc = transport()
    built_in = sc.to_dict()
    built_in["algorithm"] = coop.algorithms.TransportPI(k=k, k_i=k_i, v_des_m_s=0.1)
    reference = coop.run(built_in)
    env = coop.Env(sc, record=True, autoreset=False)
    obs, info = env.reset()
    integral = np.zeros((env.n, 2))
    while env.running(0):
        e = V_GOAL - obs["sensors"][0, :, :2]
        integral = integral + e * env.dt_s
        obs, *_ = env.step(k * e + k_i * integral)
    mine = env.result()
    return float(np.abs(mine.payload.pose - reference.payload.pose).max())


def random_search(iterations: int = 25, directions: int = 8, step: float = 0.05, noise: float = 0.03) -> list[float]:
    """Basic random search over θ (2×3): robot i applies f_i = θ · [(v_i − v*)/‖v*‖; 1]. Each iteration
    evaluates θ ± noise·δ_k for `directions` random δ_k, and θ itself, in one batch of
    2·directions + 1 copies, and moves θ along the reward differences. Returns the return of θ
    at each iteration (the sum over the episode of the team's velocity-tracking reward)."""
    rng = np.random.default_rng(1)
    theta = np.zeros((2, 3))
    sc = transport(duration_s=1.0)
    env = coop.Env(sc, num_envs=2 * directions + 1, reward="velocity_tracking", autoreset=False)
    history = []
    for it in range(iterations):
        deltas = rng.normal(size=(directions, 2, 3))
        thetas = np.concatenate([theta + noise * deltas, theta - noise * deltas, theta[None]])
        obs, info = env.reset(seed=it)
        returns = np.zeros(2 * directions + 1)
        while True:
            v = (obs["sensors"][:, :, :2] - V_GOAL) / 0.1  # velocity error in units of the goal speed
            features = np.concatenate([v, np.ones(v.shape[:2] + (1,))], axis=2)  # (B, n, 3)
            force = np.einsum("bij,bnj->bni", thetas, features)
            obs, reward, terminated, truncated, info = env.step(force)
            returns += reward.mean(axis=1)
            if truncated.all():
                break
        plus, minus = returns[:directions], returns[directions:2 * directions]
        history.append(float(returns[-1]))
        sigma = np.concatenate([plus, minus]).std() + 1e-12
        theta = theta + step / (directions * sigma) * np.einsum("k,kij->ij", plus - minus, deltas)
    return history


if __name__ == "__main__":
    t0 = time.perf_counter()
    print(f"1. random policy, 64 copies × 200 steps: mean return {random_policy():.4f}")
    print(f"2. transport_pi through coop.Env: max |Δ payload.pose| = {transport_pi_as_a_policy():.1e} (0: bit-identical)")
    h = random_search()
    print(f"3. random search: the policy's return {h[0]:.4f} → {h[-1]:.4f} over {len(h)} iterations")
    print(f"   ({time.perf_counter() - t0:.1f} s in all)")
