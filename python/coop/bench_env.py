"""The step API's section of ``python -m coop bench``: what a policy stepping :class:`coop.Env`
gets through the public path (the same workload as ``cargo bench --bench env``), and what a
Python agent costs beside the Rust one it ports.

* ``batch``: B copies (1 024) of a 4-robot transport task — a 0.5 m square load of 1 kg with a
  0.05 kg robot at each corner (VMAS ``transport``'s shape) — each robot pushing 0.05 N along +x,
  stepped with array actions on 1 and 2 threads, with new arrays per step (``copy=True``) and
  reused ones (``copy=False``). Checked: every load moved along +x, every robot alive, no
  copy reset inside the timing.
* ``single``: one 20-robot copy, the same checks.
* ``agents``: ``coop.run`` of the Rust ``transport_pi`` and ``consensus`` agents against their
  Python ports (:mod:`coop.agents`), same scenario, ns per robot-step (the results are
  bit-identical: tests/test_agents.py).
* ``vmas``: VMAS's batched ``transport`` (its own physics, torch) on the same machine in the
  same run, when ``vmas`` is importable; otherwise ``{"available": false}``.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from . import algorithms, graph
from .agents.consensus import Consensus
from .agents.transport_pi import TransportPI
from .env import Env
from .runner import run
from .scenario import Payload, Record, Scenario


def transport(n: int, duration_s: float = 1.0e6) -> Scenario:
    """n robots evenly along the edge of a 0.5 m square load, from a corner (4: the corners),
    driven from outside; nothing recorded (``benches/env.rs::transport``)."""
    corners = np.array([[0.25, 0.25], [-0.25, 0.25], [-0.25, -0.25], [0.25, -0.25]])
    robots = []
    for i in range(n):
        s = 4.0 * i / n
        side, t = int(s), s - int(s)
        a, b = corners[side], corners[(side + 1) % 4]
        robots.append({"attach_m": [float(x) for x in a + (b - a) * t], "mass_kg": 0.05})
    return Scenario(payload=Payload.box(half_extents_m=(0.25, 0.25), mass_kg=1.0), robots=robots,
                    algorithm=algorithms.Python(message_width=0), duration_s=duration_s, dt_s=0.01, seed=1,
                    rounds_per_step=0, record=Record(every=2**31, channels=[]))


def _time_env(num_envs: int, n: int, threads: int, copy: bool, steps: int, repeats: int = 3) -> dict[str, Any]:
    env = Env(transport(n), num_envs=num_envs, threads=threads, copy=copy)
    env.reset()
    action = np.zeros((num_envs, n, 2))
    action[..., 0] = 0.05
    for _ in range(5):
        env.step(action)
    x0 = env.state()["pose"][:, 0].copy()
    best = math.inf
    alive = True
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps):
            obs, _, _, _, infos = env.step(action)
        best = min(best, time.perf_counter() - t0)
        alive = alive and bool(obs["alive"].all())
    moved = bool((env.state()["pose"][:, 0] > x0).all())
    # No copy reset inside the timing: every copy has played every step since env.reset().
    unreset = bool((infos["step"] == 5 + repeats * steps).all())
    return {"num_envs": num_envs, "n": n, "threads": threads, "copy": copy, "steps": steps,
            "env_steps_per_s": num_envs * steps / best, "robot_steps_per_s": num_envs * n * steps / best,
            "us_per_step": best / steps * 1e6, "working": moved and alive and unreset}


def _agents(steps: int) -> list[dict[str, Any]]:
    """ns per robot-step of coop.run with the Rust agents and with their Python ports."""
    n = 20
    out = []
    sc = transport(n, duration_s=steps * 0.01).to_dict()
    sc["algorithm"] = algorithms.TransportPI(k=1.5, k_i=0.4, v_des_m_s=0.1)
    cons = dict(sc, algorithm=algorithms.Consensus(values=[float(i) for i in range(n)]), graph=graph.ring(),
                rounds_per_step=1)
    cases = [("transport_pi", sc, lambda c: TransportPI(c, k=1.5, k_i=0.4, v_des_m_s=(0.1, 0.0))),
             ("consensus", cons, lambda c: Consensus(c, value=float(c.id)))]
    for name, d, make in cases:
        row: dict[str, Any] = {"algorithm": name, "n": n, "steps": steps}
        for who, agents in (("rust", None), ("python", make)):
            best = math.inf
            for _ in range(3):
                t0 = time.perf_counter()
                run(d, progress=False, agents=agents)
                best = min(best, time.perf_counter() - t0)
            row[f"{who}_ns_per_robot_step"] = best / ((steps + 1) * n) * 1e9
        row["python_over_rust"] = row["python_ns_per_robot_step"] / row["rust_ns_per_robot_step"]
        out.append(row)
    return out


def _vmas(num_envs: int, steps: int) -> dict[str, Any]:
    try:
        import torch
        import vmas
    except ImportError:
        return {"available": False}
    env = vmas.make_env("transport", num_envs=num_envs, device="cpu", continuous_actions=True, n_agents=4, seed=0)
    env.reset()
    actions = [torch.zeros((num_envs, 2)) for _ in env.agents]
    for _ in range(5):
        env.step(actions)
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(actions)
    dt = time.perf_counter() - t0
    return {"available": True, "version": getattr(vmas, "__version__", "?"), "num_envs": num_envs, "n": 4,
            "torch_threads": torch.get_num_threads(), "robot_steps_per_s": num_envs * 4 * steps / dt}


def report(steps: int, single_steps: int, agent_steps: int, log: Any) -> dict[str, Any]:
    out: dict[str, Any] = {"batch": [], "single": []}
    for threads in (1, 2):
        for copy in (False, True):
            row = _time_env(1024, 4, threads, copy, steps)
            out["batch"].append(row)
            log(f"env batch 1024×4 threads={threads} copy={copy}: {row['robot_steps_per_s'] / 1e6:.2f} M robot-steps/s")
    for copy in (False, True):
        row = _time_env(1, 20, 1, copy, single_steps)
        out["single"].append(row)
        log(f"env single 20 copy={copy}: {row['env_steps_per_s'] / 1e3:.1f} k steps/s")
    out["agents"] = _agents(agent_steps)
    for r in out["agents"]:
        log(f"agents {r['algorithm']}: Python {r['python_ns_per_robot_step']:.0f} ns, Rust "
            f"{r['rust_ns_per_robot_step']:.0f} ns per robot-step ({r['python_over_rust']:.0f}×)")
    out["vmas"] = _vmas(1024, steps)
    return out
