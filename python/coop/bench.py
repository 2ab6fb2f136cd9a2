"""``python -m coop bench --json``: the benchmark workloads of the core (``coop_core::workloads``,
the ones ``cargo bench`` steps) timed through the public path, :func:`coop.run` and
:func:`coop.sweep`, as one JSON object.

How a configuration (workload, n, threads, physics) is timed: the workload's scenario (robots as
arrays) is run three ways, each the best of a few repeats (``time.perf_counter``, the garbage
collector on): 1 step; W + N1 steps; W + N2 steps, where W is the workload's warm-up (its
estimators are running after it). Then

- ``ns_per_robot_step`` = (t(W + N2) − t(W + N1)) / (N2 − N1) / n: set-up, warm-up and the
  conversions in and out cancel (N2 − N1 ≥ W, grown until the difference is long enough to
  outweigh the runs' noise, see :class:`Plan`);
- ``setup_ns_per_robot`` = (t(1) − one step) / n: what ``coop.run`` costs besides stepping;
- ``bytes_sent_per_robot_step`` from the network totals of the same two runs, likewise;
- ``state_bytes_per_robot``: the mean of ``Result.state_bytes`` (the agents' own state);
- ``working``: what ``coop_core::workloads::check`` checks, read off the W + N2 run's last
  sample (every robot's franchi ``valid`` bits; consensus values finite; every transport_pi robot
  integrating), and no warning saying an estimator "never" ran.

The timed runs record the estimates at t = 0 and at the end only (to judge ``working``); every
other channel is off.
"""

from __future__ import annotations

import math
import os
import platform
import sys
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _coop
from .result import Result
from .robots import as_list
from .runner import run, sweep

#: The team sizes of the issue's table; 10⁶ plays fewer steps.
SIZES = (10, 100, 1_000, 10_000, 100_000, 1_000_000)
#: The algorithms benchmarked at every size, physics on and off.
SCALING = ("consensus", "transport_pi", "franchi")
#: Franchi's later phases: physics on only, small teams (see ``Workload::max_n``).
PHASES = ("franchi_observe", "franchi_track")
NEVER = "never"


@dataclass
class Plan:
    """What to run."""

    sizes: tuple[int, ...] = SIZES
    threads: tuple[int, ...] = (1, 2)
    #: Robot-steps in the timed difference (N2 − N1) · n.
    robot_steps: int = 2_000_000
    #: Fixed N2 − N1 instead (tests).
    steps: int | None = None
    workloads: tuple[str, ...] = SCALING + PHASES
    batch_scenarios: int = 1024
    batch_robots: int = 4
    batch_steps: int = 100
    setup_sizes: tuple[int, ...] = (1_000, 10_000, 100_000)
    #: The step API's section (``bench_env``): batch steps, single-env steps, agent-run steps.
    env_steps: int = 200
    env_single_steps: int = 20_000
    env_agent_steps: int = 200
    #: The timed difference t(W + N2) − t(W + N1) is at least this long (N2 − N1 grows ×4 until
    #: it is, or until it is a quarter of t(W + N1), up to MAX_STEPS).
    min_diff_s: float = 0.2
    #: ... but not beyond a run of this many seconds.
    run_budget_s: float = 30.0
    #: Best of 3 repeats for configurations of fewer robot-steps than this, else 1.
    repeats_below: int = 3_000_000
    quick: bool = False


def quick_plan() -> Plan:
    """Under 3 minutes on a 2-core machine: n ≤ 10⁴ (franchi's phases n ≤ 100), fewer steps."""
    return Plan(sizes=(10, 100, 1_000, 10_000), robot_steps=200_000, min_diff_s=0.03, run_budget_s=5.0, quick=True,
                env_steps=50, env_single_steps=5_000, env_agent_steps=100)


def machine() -> dict[str, Any]:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "implementation": platform.python_implementation(), "platform": platform.platform(),
            "numpy": np.__version__, "coop": _coop.__version__,
            "load_average_1min_at_start": None if load is None else round(load[0], 2)}


def _timed(d: dict, steps: int, repeats: int) -> tuple[float, Result]:
    """Best wall time of ``repeats`` runs of ``steps`` control steps, and the last result."""
    sc = dict(d, duration_s=steps * d["dt_s"])
    best, res = math.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = run(sc, progress=False)
        best = min(best, time.perf_counter() - t0)
    assert res is not None
    return best, res


def _last(res: Result, name: str) -> np.ndarray:
    return res.estimates[name][-1, :, 0]


def working(workload: str, res: Result) -> tuple[bool, str]:
    """Mirrors ``coop_core::workloads::check`` on the last sample of a result."""
    never = [w for w in res.warnings if NEVER in w]
    if never:
        return False, never[0]
    if workload == "consensus":
        x = _last(res, "x")
        ok = bool(np.isfinite(x).all())
        return ok, f"values in [{x.min():.4g}, {x.max():.4g}]" if ok else "consensus values not finite"
    if workload == "transport_pi":
        ok = bool((_last(res, "integral") != 0.0).any())
        return ok, "every robot controlling" if ok else "no robot integrated any velocity error"
    if workload == "franchi":
        # The spin never ends here, so nothing is vouched for yet: the estimators run when every
        # robot has ω̂ and ẑ_i.
        ok = bool(np.isfinite(_last(res, "omega")).all() and np.isfinite(res.estimates["z_i"][-1]).all())
        return ok, "every robot estimates ω and z_i" if ok else "some robot has no ω̂ or ẑ_i"
    need = {"franchi_observe": 1 | 2 | 4}.get(workload, 63)
    bits = _last(res, "valid").astype(np.int64)
    bad = int(((bits & need) != need).sum())
    if bad:
        return False, f"{bad} of {len(bits)} robots lack valid bits {need:#b}"
    if workload == "franchi_observe" and not bool((_last(res, "zc_excitation") > 0.0).all()):
        return False, "the z_C observer has not run at every robot"
    return True, f"every robot has valid bits {need:#b}"


def _bytes_sent(res: Result) -> float:
    return float(res.network.totals[:, res.network.fields.index("bytes_sent")].sum())


def timed_steps(n: int, warm: int, robot_steps: int) -> int:
    """The first N2 − N1: ``robot_steps`` robot-steps, and no fewer steps than the warm-up (both
    timed runs play it, so the difference must outweigh its noise) unless that is more than
    2·10⁷ robot-steps (10⁶ robots: 20 steps); 5 … 20 000."""
    return int(min(MAX_STEPS, max(5, robot_steps // n, min(warm, 20_000_000 // n))))


MAX_STEPS = 20_000


def time_config(workload: str, n: int, threads: int, physics: bool, plan: Plan) -> dict[str, Any]:
    info = _coop.workload_info(workload)
    d = _coop.workload_scenario(workload, n, physics, threads)
    d["record"] = dict(d["record"], channels=["estimates"])
    warm = int(info["warmup_steps"])
    diff = plan.steps if plan.steps is not None else timed_steps(n, warm, plan.robot_steps)
    while True:
        n1 = max(1, diff // 4)
        n2 = n1 + diff
        repeats = 3 if (warm + n2) * n < plan.repeats_below else 1
        t_a, res_a = _timed(d, warm + n1, repeats)
        t_b, res_b = _timed(d, warm + n2, repeats)
        # A difference too small beside the runs themselves is noise: time 4× the steps, if the
        # longer run then stays within the budget.
        step_est = (t_b - t_a) / diff if t_b > t_a else t_b / (warm + n2)
        if (plan.steps is not None or diff >= MAX_STEPS
                or t_b - t_a >= max(plan.min_diff_s, 0.25 * t_a)
                or t_b + 3 * diff * step_est > plan.run_budget_s):
            break
        diff = min(MAX_STEPS, diff * 4)
    t_1, _ = _timed(d, 1, repeats)
    step_s = max(t_b - t_a, 0.0) / diff
    ok, why = working(workload, res_b)
    return {
        "algorithm": info["algorithm"], "workload": workload, "n": n, "threads": threads, "physics": physics,
        "ns_per_robot_step": step_s / n * 1e9,
        "setup_ns_per_robot": max(t_1 - step_s, 0.0) / n * 1e9,
        "state_bytes_per_robot": float(np.mean(res_b.state_bytes)),
        "runtime_bytes_per_robot": (res_b.runtime_bytes or 0) / n,
        "bytes_sent_per_robot_step": (_bytes_sent(res_b) - _bytes_sent(res_a)) / diff / n,
        "working": ok, "check": why,
        "steps": {"warmup": warm, "n1": n1, "n2": n2}, "repeats": repeats,
    }


def configurations(plan: Plan) -> list[tuple[str, int, int, bool]]:
    out = []
    for w in plan.workloads:
        info = _coop.workload_info(w)
        max_n = info["max_n"] or math.inf
        if plan.quick and info["needs_physics"]:
            max_n = min(max_n, 100)
        for n in plan.sizes:
            if n > max_n:
                continue
            for physics in ((True,) if info["needs_physics"] else (False, True)):
                for threads in plan.threads:
                    out.append((w, n, threads, physics))
    return out


def batch(plan: Plan, log: Any) -> dict[str, Any]:
    """``batch_scenarios`` transport_pi scenarios of ``batch_robots`` robots and ``batch_steps``
    steps through :func:`coop.sweep` (one native call) on 1 and 2 threads, and, for reference,
    through a Python loop of :func:`coop.run`."""
    s, r, k = plan.batch_scenarios, plan.batch_robots, plan.batch_steps
    runs = []
    for physics in (False, True):
        base = _coop.workload_scenario("transport_pi", r, physics, 1)
        base["duration_s"] = k * base["dt_s"]
        scs = [dict(base, seed=i) for i in range(s)]
        for mode, threads in (("sweep", 1), ("sweep", 2), ("run_loop", 1)):
            best = math.inf
            for _ in range(5):
                t0 = time.perf_counter()
                if mode == "sweep":
                    sweep(scs, threads=threads)
                else:
                    for sc in scs:
                        run(sc, progress=False)
                best = min(best, time.perf_counter() - t0)
            runs.append({"mode": mode, "threads": threads, "physics": physics, "wall_s": best,
                         "robot_steps_per_s": s * r * k / best, "us_per_scenario": best / s * 1e6})
            log(f"batch {mode} threads={threads} physics={physics}: {s * r * k / best / 1e6:.2f} M robot-steps/s")
    return {"workload": "transport_pi", "scenarios": s, "robots": r, "steps": k, "runs": runs}


def setup(plan: Plan, log: Any) -> list[dict[str, Any]]:
    """Set-up per robot of ``coop.run`` with robots as arrays and as dicts (transport_pi,
    physics off, 1 thread): t(1 step) minus one step, the step from t(1 + k) − t(1)."""
    out = []
    for n in plan.setup_sizes:
        cols = _coop.workload_scenario("transport_pi", n, False, 1)
        dicts = dict(cols, robots=as_list(cols["robots"]))
        k = max(1, 100_000 // n)
        for form, d in (("arrays", cols), ("dicts", dicts)):
            reps = 5 if n <= 10_000 else 3
            t1, _ = _timed(d, 1, reps)
            tk, _ = _timed(d, 1 + k, reps)
            step = max(tk - t1, 0.0) / k
            ns = max(t1 - step, 0.0) / n * 1e9
            out.append({"workload": "transport_pi", "n": n, "robots": form, "setup_ns_per_robot": ns})
            log(f"setup n={n} {form}: {ns / 1e3:.2f} µs per robot")
    return out


def report(plan: Plan, log: Any = None) -> dict[str, Any]:
    """Runs the whole benchmark and returns the JSON-ready report."""
    say = log or (lambda _msg: None)
    t0 = time.perf_counter()
    out: dict[str, Any] = {"machine": machine(), "quick": plan.quick}
    # The small-scenario sections first, in a process that has not yet held 10⁶-robot runs.
    out["batch"] = batch(plan, say)
    out["setup"] = setup(plan, say)
    from . import bench_env

    out["env"] = bench_env.report(plan.env_steps, plan.env_single_steps, plan.env_agent_steps, say)
    out["runs"] = []
    for w, n, threads, physics in configurations(plan):
        row = time_config(w, n, threads, physics, plan)
        out["runs"].append(row)
        say(f"{w:<16} n={n:<8} threads={threads} physics={'on ' if physics else 'off'} "
            f"{row['ns_per_robot_step']:9.1f} ns/robot-step  set-up {row['setup_ns_per_robot']:8.0f} ns/robot  "
            f"{'working' if row['working'] else 'NOT WORKING: ' + row['check']}")
    out["wall_s"] = time.perf_counter() - t0
    return out


def main(args: Any) -> int:
    plan = quick_plan() if args.quick else Plan()
    if args.sizes:
        plan.sizes = tuple(int(v) for v in args.sizes.split(","))
    if args.max_n is not None:
        plan.sizes = tuple(n for n in plan.sizes if n <= args.max_n) or (args.max_n,)
        plan.setup_sizes = tuple(n for n in plan.setup_sizes if n <= args.max_n) or (args.max_n,)
    if args.steps is not None:
        plan.steps = args.steps
        plan.batch_steps = args.steps
        plan.env_steps = plan.env_single_steps = plan.env_agent_steps = args.steps
    if args.batch_scenarios is not None:
        plan.batch_scenarios = args.batch_scenarios
    if args.workloads:
        names = tuple(args.workloads.split(","))
        unknown = set(names) - set(_coop.workload_names())
        if unknown:
            from .errors import CoopError

            raise CoopError(f"unknown workloads {sorted(unknown)} (known: {', '.join(_coop.workload_names())})")
        plan.workloads = names

    def log(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    rep = report(plan, log if not args.json or args.verbose else None)
    from .cli import _dumps

    text = _dumps(rep)  # strict JSON: null for NaN, as the CLI's other JSON
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")
    if args.json:
        print(text)
    else:
        from .cli import _table

        print(_table(rep["runs"], ["workload", "n", "threads", "physics", "ns_per_robot_step", "setup_ns_per_robot",
                                   "state_bytes_per_robot", "bytes_sent_per_robot_step", "working"]))
        print(_table(rep["batch"]["runs"], ["mode", "threads", "physics", "robot_steps_per_s", "us_per_scenario"]))
        print(_table(rep["setup"], ["n", "robots", "setup_ns_per_robot"]))
        print(_table(rep["env"]["batch"] + rep["env"]["single"], ["num_envs", "n", "threads", "copy",
                                                                  "robot_steps_per_s", "env_steps_per_s", "working"]))
        print(_table(rep["env"]["agents"], ["algorithm", "n", "rust_ns_per_robot_step", "python_ns_per_robot_step",
                                            "python_over_rust"]))
    env_ok = all(r["working"] for r in rep["env"]["batch"] + rep["env"]["single"])
    return 0 if all(r["working"] for r in rep["runs"]) and env_ok else 1
