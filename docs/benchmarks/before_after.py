"""Before/after figures of docs/benchmarks.md, through the public path only (``coop.run``), so
that the same script runs against any version of coop.

    python docs/benchmarks/before_after.py [--max-n 100000] [--threads 1] > after.json
    git worktree add /tmp/before 6afff2f && pip install /tmp/before   # in another venv
    python docs/benchmarks/before_after.py > before.json

Each configuration is the benchmark workload of ``coop_core::workloads`` written out as a
scenario dict with nothing version-specific in it: n robots on the rim of a 1 m disc of
0.5 kg per robot, recording only the ends; consensus on a ring (1 round), transport_pi (no
messages), franchi in its spin phase on a circulant graph of offset ≈ n/3 (neighbours ≈ 120°
apart, so every pair sees the load turn) from a 0.3 rad/s spin, with fast filters. Physics is
off for consensus and transport_pi (their agents alone; older versions froze the load, newer
ones move it at its constant twist, which neither algorithm notices) and on for franchi (older
versions froze the load without physics, and franchi needs it to turn).

Cost per robot-step = (t(W + N1 + D) − t(W + N1)) / (D n): set-up, warm-up W and the
conversions cancel. D grows ×4 from its budget until the difference lasts at least 0.5 s and a
quarter of the shorter run (set-up noise of a large team must not swamp it); best of 3.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import coop


def coprime_offset(n: int, target: int) -> int:
    target = min(max(target, 1), n - 1)
    for o in list(range(target, n)) + list(range(target - 1, 0, -1)):
        if math.gcd(o, n) == 1:
            return o
    return 1


def scenario(kind: str, n: int, steps: int, threads: int) -> dict:
    robots = [{"attach_m": [math.cos(2 * math.pi * i / n), math.sin(2 * math.pi * i / n)], "mass_kg": 0.0}
              for i in range(n)]
    d: dict = {
        "name": f"bench-{kind}-{n}",
        "payload": {"shape": {"kind": "disc", "radius_m": 1.0}, "mass_kg": 0.5 * n, "com_offset_m": [0.05, -0.03]},
        "robots": robots,
        "duration_s": steps * 0.01,
        "dt_s": 0.01,
        "seed": 7,
        "record": {"every": 2**31, "channels": ["estimates"]},
        "execution": {"threads": threads, "parallel_min_robots": 0, "physics": kind == "franchi"},
    }
    if kind == "consensus":
        d.update(algorithm={"kind": "consensus"}, graph={"kind": "ring"}, rounds_per_step=1)
    elif kind == "transport_pi":
        d.update(algorithm={"kind": "transport_pi", "k": 0.08, "k_i": 0.01, "v_des_m_s": [0.1, 0.0]},
                 graph={"kind": "ring"}, rounds_per_step=0)
    else:
        d.update(algorithm={"kind": "franchi", "phases": {"spin_s": 1e9},
                            "estimator": {"pair_k_f": 5.0, "lls_k_f": 10.0, "warmup_s": 0.5}},
                 graph={"kind": "circulant", "offsets": [coprime_offset(n, n // 3)]}, rounds_per_step=1,
                 initial={"twist": [0.0, 0.0, 0.3]})
    return d


WARMUP = {"consensus": 5, "transport_pi": 5, "franchi": 250}
BUDGET = {"consensus": 2e6, "transport_pi": 6e6, "franchi": 2e6}


def timed(d: dict) -> tuple[float, coop.Result]:
    best = math.inf
    res = None
    for _ in range(3):
        t0 = time.perf_counter()
        res = coop.run(d, progress=False)
        best = min(best, time.perf_counter() - t0)
    return best, res


def measure(kind: str, n: int, threads: int) -> dict:
    w = WARMUP[kind]
    n1 = max(int(BUDGET[kind] / n), 4)
    t1, _ = timed(scenario(kind, n, w + n1, threads))
    dn = n1
    while True:
        t2, res = timed(scenario(kind, n, w + n1 + dn, threads))
        if (t2 - t1 >= max(0.5, 0.25 * t1)) or dn >= 20_000:
            break
        dn *= 4
    ns = (t2 - t1) / (dn * n) * 1e9
    valid = res.estimates.get("valid")
    working = bool(valid is None or (valid[-1, :, 0].astype(int) & 1).all())
    return {"algorithm": kind, "n": n, "threads": threads, "ns_per_robot_step": round(ns, 2),
            "state_bytes_per_robot": float(res.state_bytes.mean()), "working": working,
            "warnings": [x for x in res.warnings if "never" in x][:1]}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--max-n", type=int, default=100_000)
    p.add_argument("--threads", type=int, nargs="+", default=[1])
    p.add_argument("--algorithms", nargs="+", default=["consensus", "transport_pi", "franchi"])
    a = p.parse_args()
    runs = []
    for kind in a.algorithms:
        for n in (10, 100, 1_000, 10_000, 100_000, 1_000_000):
            if n > a.max_n:
                continue
            for t in a.threads:
                if kind == "franchi" and n > 10_000 and t != a.threads[0]:
                    continue  # a minute per run on older versions: one thread count only
                r = measure(kind, n, t)
                print(json.dumps(r), file=sys.stderr)
                runs.append(r)
    print(json.dumps({"coop_version": coop.__version__, "runs": runs}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
