"""Random Force-ANTS runs with crashes (issue 22, part 6): the study of
``docs/studies/force-ants-random.toml``, scored against the issue's target — the load's velocity
within 2 % of v_des after up to a third of the followers crash, or the run says why not.

The class drawn is the one the page (``docs/reproductions/force-ants.md``) claims for the
consensus law with steering: a uniform box (0.6–3 m × 0.2–1.2 m) or disc (radius 0.3–1 m) of
2–100 kg (log-uniform), viscous ground friction of 1 N·s/m per kg (c_w = c ρ²), 6–40 robots
standing in mirror pairs ±p about the centre of mass, inside the load's shape shrunk to 80 % and,
on mean square, well inside its radius of gyration (⟨r²⟩ ≤ 0.8 ρ², redrawn otherwise: outside it
the law amplifies rotation, warned before the run); any robot leads, v_des of 0.1–0.3 m/s in any
direction, γ N dt = 0.2, k_s = M/2. Then the faults: 0 to ⌊(n − 1)/3⌋ followers crash-stop at
2–20 s, either in mirror pairs (both of a pair at one instant, never the leader's partner: the
survivors stay balanced) or anywhere, one by one; in a third of the runs velocity noise of
10⁻⁵–10⁻³ m/s (log-uniform). 40 s per run: the goal is judged over its last 5 s.

Every draw comes from ``case`` alone (numpy's PCG64 seeded with it), so a case names one
scenario; ``seed`` is the run's own (noise, the followers' starting forces).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ...scenario import Channel, Crash, Friction, Noise, Payload, Scenario
from . import ForceAnts

DT_S = 0.01
DURATION_S = 40.0
MASS_KG = (2.0, 100.0)
PAIRS = (3, 20)
SPEED_M_S = (0.1, 0.3)
CRASH_S = (2.0, 20.0)
SIGMA_M_S = (1e-5, 1e-3)
#: γ N dt: the plank's (the disagreement shrinks by 0.8 per step).
SYNC_PER_STEP = 0.2
FRICTION_PER_KG = 1.0
INSIDE = 0.8
#: ⟨r²⟩ / ρ² at most (the page's limit is 1: no margin left there).
GYRATION_SHARE = 0.8
#: The robots' own codes that say why a run missed its goal, in the order the row names them.
WHY_CODES = ("spin_runaway", "speed_short")


def _shape(rng: np.random.Generator) -> tuple[dict, float, Any]:
    """A shape, its radius of gyration squared (uniform density), and a sampler of points
    inside it shrunk to :data:`INSIDE`."""
    if rng.uniform() < 0.5:
        hx, hy = rng.uniform(0.3, 1.5), rng.uniform(0.1, 0.6)
        rho2 = ((2 * hx) ** 2 + (2 * hy) ** 2) / 12.0

        def box(k: int) -> np.ndarray:
            return INSIDE * rng.uniform(-1.0, 1.0, (k, 2)) * np.array([hx, hy])

        return {"kind": "box", "half_extents_m": [hx, hy]}, rho2, box
    r = rng.uniform(0.3, 1.0)

    def disc(k: int) -> np.ndarray:
        a, s = rng.uniform(0.0, 2 * math.pi, k), INSIDE * r * np.sqrt(rng.uniform(0.0, 1.0, k))
        return np.c_[s * np.cos(a), s * np.sin(a)]

    return {"kind": "disc", "radius_m": r}, r * r / 2.0, disc


def draw(case: int) -> dict[str, Any]:
    """The parameters of case ``case``: everything :func:`scenario` builds from, as plain values
    (keys starting with ``_`` are the builder's, not the row's)."""
    rng = np.random.default_rng([22, 6, int(case)])
    shape, rho2, sample = _shape(rng)
    mass = float(math.exp(rng.uniform(math.log(MASS_KG[0]), math.log(MASS_KG[1]))))
    pairs = int(rng.integers(PAIRS[0], PAIRS[1] + 1))
    while True:
        p = sample(pairs)
        if float((p**2).sum(axis=1).mean()) <= GYRATION_SHARE * rho2:
            break
    # Robot 2k and 2k + 1 are mirror images through the centre.
    attach = np.empty((2 * pairs, 2))
    attach[0::2], attach[1::2] = p, -p
    n = 2 * pairs
    leader = int(rng.integers(0, n))
    speed, heading = rng.uniform(*SPEED_M_S), rng.uniform(0.0, 2 * math.pi)
    most = (n - 1) // 3
    count = int(rng.integers(0, most + 1))
    symmetric = bool(rng.uniform() < 0.5) and count >= 2
    if symmetric:
        # Whole pairs, none the leader's.
        free = [k for k in range(pairs) if k != leader // 2]
        chosen = rng.choice(free, size=count // 2, replace=False)
        times = rng.uniform(*CRASH_S, len(chosen))
        crashes = sorted(((float(t), 2 * int(k) + j) for k, t in zip(chosen, times) for j in (0, 1)))
    else:
        followers = [i for i in range(n) if i != leader]
        chosen = rng.choice(followers, size=count, replace=False)
        crashes = sorted((float(t), int(i)) for i, t in zip(chosen, rng.uniform(*CRASH_S, count)))
    noisy = rng.uniform() < 1.0 / 3.0
    sigma = float(math.exp(rng.uniform(math.log(SIGMA_M_S[0]), math.log(SIGMA_M_S[1])))) if noisy else 0.0
    return {
        "case": int(case), "shape": shape["kind"], "mass_kg": mass, "n": n, "leader": leader,
        "v_des_m_s": [speed * math.cos(heading), speed * math.sin(heading)],
        "gyration_share": float((p**2).sum(axis=1).mean() / rho2),
        "crashed": len(crashes), "crashes_max": most, "symmetric": symmetric,
        "first_crash_s": crashes[0][0] if crashes else math.nan, "sigma_m_s": sigma,
        "_shape": shape, "_rho2": rho2, "_attach": attach.tolist(), "_crashes": crashes,
    }


def scenario(case: int = 0, seed: int = 1) -> Scenario:
    """Case ``case`` of the class as a scenario."""
    d = draw(case)
    c = FRICTION_PER_KG * d["mass_kg"]
    return Scenario(
        name=f"force-ants-random-{case}",
        payload=Payload._make(d["_shape"], d["mass_kg"], None, None, [0.0, 0.0]),
        robots=[{"attach_m": a} for a in d["_attach"]],
        graph={"kind": "ring"},
        algorithm=ForceAnts(leader=d["leader"], v_des_m_s=d["v_des_m_s"], steer_gain_n_per_m=0.5 * d["mass_kg"],
                            sync_gain_per_s=SYNC_PER_STEP / (d["n"] * DT_S)),
        friction=Friction(viscous_n_s_per_m=c, viscous_n_m_s_per_rad=c * d["_rho2"]),
        noise=Noise(velocity_std_m_s=d["sigma_m_s"]),
        channel=Channel(crashes=[Crash(r, t) for t, r in d["_crashes"]]),
        rounds_per_step=0,
        duration_s=DURATION_S,
        dt_s=DT_S,
        seed=seed,
    )


def case_of(res: Any) -> int:
    """The case a run of this study was built from (its scenario's name)."""
    return int(str(res.scenario["name"]).rsplit("-", 1)[-1])


def row(res: Any) -> dict[str, Any]:
    """A run's score: the drawn parameters (``fa_`` + their names), the speed error at the end
    relative to ‖v_des‖, whether the live robots count themselves right, the robots' own warning
    codes, and — for a run that missed its goal (the summary's ``goal_reached``) — ``fa_why``:
    the first of :data:`WHY_CODES` a robot gave, else ``goal_missed`` when only the verdict
    (which sees the truth) said so, else empty (silent). ``fa_meets_target``: reached, or a
    robot said why."""
    d = draw(case_of(res))
    codes = sorted({w.code for w in res.warnings})
    goals = [g for g in res.verdict()["goals"] if g["reached"] is not None]
    reached = bool(goals) and all(g["reached"] for g in goals)
    said = next((c for c in WHY_CODES if c in codes), "")
    why = "" if reached else said or ("goal_missed" if "goal_missed" in codes else "")
    v_des = np.asarray(d["v_des_m_s"], float)
    alive = np.asarray(res.robots.alive[-1], bool)
    count = res.estimates["count"][-1, alive, 0]
    out = {f"fa_{k}": v for k, v in d.items() if not k.startswith("_") and k != "case"}
    out.update({
        "fa_speed_err_rel": float(np.linalg.norm(res.payload.twist[-1, :2] - v_des) / np.linalg.norm(v_des)),
        "fa_alive": int(alive.sum()),
        "fa_count_right": bool(np.all(count == alive.sum())),
        "fa_codes": ",".join(c for c in codes if c != "goal_missed"),
        "fa_why": why,
        "fa_robots_said_why": bool(not reached and said),
        "fa_meets_target": bool(reached or said),
    })
    return out
