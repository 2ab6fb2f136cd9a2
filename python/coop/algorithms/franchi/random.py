"""Random franchi scenarios drawn from the whole class the method claims (issue 22's study): any
load (disc, box or convex polygon; 0.2–10 kg; J 0.05–5 kg·m²; the centre of mass anywhere in
the shape shrunk to 80 % about its centre), any team (3–50 robots at random places on the load's
outline), any of the usual graphs (ring, circulant, k-nearest), velocity noise 0–0.02 m/s, drops
0–10 %, and in half of the runs a fault: a crash of one robot or a 1–5 s split of the graph
into two halves. Every draw comes from ``case`` alone (numpy's PCG64 seeded with it), so a case
names one scenario; ``seed`` is the run's own (noise, drops).

``scenario(case)`` is a study builder (``docs/studies/franchi-random.toml``); :func:`draw` gives the
drawn parameters beside it, which the study's rows record.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ...scenario import Channel, Crash, LinkFailure, Noise, Payload, Scenario
from . import FRANCHI_NOISY, Franchi

#: The class (issue 22, part 6).
MASS_KG = (0.2, 10.0)
INERTIA_KG_M2 = (0.05, 5.0)
COM_SHARE = 0.8
TEAM = (3, 50)
SIGMA_M_S = (0.0, 0.02)
DROPS = (0.0, 0.1)
SPLIT_S = (1.0, 5.0)
#: Tracking after identification in every run (s), and the margin a fault's re-identification
#: gets on top of it.
TRACK_S = 30.0
FAULT_EXTRA_S = 60.0
EXTENSION_ROOM_S = 60.0
DT_S = 0.01


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def _outline(rng: np.random.Generator) -> tuple[dict, np.ndarray, np.ndarray]:
    """A shape, points densely on its outline (body frame, counter-clockwise) and the load's
    centre of mass: uniform over the shape shrunk by :data:`COM_SHARE` about its centre."""
    kind = rng.choice(["disc", "box", "polygon"])
    if kind == "disc":
        radius = rng.uniform(0.3, 0.8)
        a = np.linspace(0.0, 2 * math.pi, 720, endpoint=False)
        rho, phi = COM_SHARE * radius * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi)
        return ({"kind": "disc", "radius_m": radius}, np.c_[radius * np.cos(a), radius * np.sin(a)],
                rho * np.array([math.cos(phi), math.sin(phi)]))
    if kind == "box":
        hx, hy = rng.uniform(0.2, 1.2), rng.uniform(0.1, 0.6)
        corners = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
        com = COM_SHARE * np.array([hx, hy]) * rng.uniform(-1.0, 1.0, 2)
        return {"kind": "box", "half_extents_m": [hx, hy]}, _densify(corners), com
    k = int(rng.integers(5, 9))
    # Angles spread around the centre (every gap below π), so the centre is inside.
    a = 2 * math.pi * (np.arange(k) + rng.uniform(-0.3, 0.3, k)) / k
    radii = rng.uniform(0.35, 0.8, k)
    v = _hull(np.c_[radii * np.cos(a), radii * np.sin(a)])
    while True:
        p = rng.uniform(-0.8, 0.8, 2)
        if _inside(v, p):
            return {"kind": "polygon", "vertices_m": v.tolist()}, _densify(v), COM_SHARE * p


def _inside(v: np.ndarray, p: np.ndarray) -> bool:
    """Whether p is inside the counter-clockwise convex polygon v."""
    e, q = np.roll(v, -1, axis=0) - v, p - v
    return bool(np.all(e[:, 0] * q[:, 1] - e[:, 1] * q[:, 0] > 0))


def _hull(p: np.ndarray) -> np.ndarray:
    """Convex hull, counter-clockwise (monotone chain)."""
    pts = sorted(map(tuple, p))

    def turn(o: tuple, a: tuple, b: tuple) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def half(seq: list) -> list:
        out: list = []
        for q in seq:
            while len(out) >= 2 and turn(out[-2], out[-1], q) <= 0:
                out.pop()
            out.append(q)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def _densify(v: np.ndarray, per_edge: int = 200) -> np.ndarray:
    s = np.linspace(0.0, 1.0, per_edge, endpoint=False)[:, None]
    return np.concatenate([v[i] + s * (v[(i + 1) % len(v)] - v[i]) for i in range(len(v))])


def _graph(rng: np.random.Generator, n: int, attach: np.ndarray) -> dict:
    """A connected graph of the kind drawn: k-nearest raises k until it connects the team."""
    kind = rng.choice(["ring", "circulant", "k_nearest"])
    if kind == "ring" or n < 5:
        return {"kind": "ring"} if n > 3 else {"kind": "complete"}
    if kind == "circulant":
        offsets = sorted({1, int(rng.integers(2, max(3, n // 2)))})
        return {"kind": "circulant", "offsets": offsets}
    k = int(rng.integers(2, min(6, n - 1) + 1))
    d = np.linalg.norm(attach[:, None] - attach[None], axis=2)
    while k < n - 1 and not _connected(d, k):
        k += 1
    return {"kind": "k_nearest", "k": k}


def _connected(d: np.ndarray, k: int) -> bool:
    """Whether each robot linked to its k nearest (symmetrised) connects the team."""
    n = len(d)
    near = np.argsort(d, axis=1)[:, 1:k + 1]
    adj = np.zeros((n, n), bool)
    adj[np.repeat(np.arange(n), k), near.ravel()] = True
    adj |= adj.T
    seen, todo = {0}, [0]
    while todo:
        for j in np.flatnonzero(adj[todo.pop()]):
            if int(j) not in seen:
                seen.add(int(j))
                todo.append(int(j))
    return len(seen) == n


def draw(case: int) -> dict[str, Any]:
    """The parameters of case ``case``: everything :func:`scenario` builds from, as plain values."""
    rng = np.random.default_rng([22, int(case)])
    shape, outline, com = _outline(rng)
    m = _log_uniform(rng, *MASS_KG)
    j = _log_uniform(rng, *INERTIA_KG_M2)
    n = int(rng.integers(TEAM[0], TEAM[1] + 1))
    # Robots at random places on the outline, in order around it (so a ring is a ring).
    idx = np.sort(rng.choice(len(outline), size=n, replace=False))
    attach = outline[idx]
    graph = _graph(rng, n, attach)
    sigma = float(rng.choice([0.0, rng.uniform(*SIGMA_M_S)]))
    drops = float(rng.choice([0.0, rng.uniform(*DROPS)]))
    fault = str(rng.choice(["none", "none", "crash", "split"]))
    out: dict[str, Any] = {
        "case": int(case), "shape": shape["kind"], "mass_kg": m, "inertia_kg_m2": j,
        "com_offset_m": com.tolist(), "com_offset_norm_m": float(np.linalg.norm(com)), "n": n,
        "graph": graph["kind"], "sigma_m_s": sigma, "drop_prob": drops, "fault": fault,
        "_shape": shape, "_attach": attach.tolist(), "_graph": graph,
    }
    if fault == "crash":
        out["fault_robot"] = int(rng.integers(0, n))
        out["fault_t_s"] = float(rng.uniform(5.0, 60.0))
    elif fault == "split":
        out["fault_t_s"] = float(rng.uniform(5.0, 60.0))
        out["split_s"] = float(rng.uniform(*SPLIT_S))
        # Two halves: the robots on one arc of the outline, the rest.
        start = int(rng.integers(0, n))
        size = int(rng.integers(1, n))
        out["_half"] = sorted(int((start + i) % n) for i in range(size))
    return out


def scenario(case: int = 0, seed: int = 1, **algorithm: Any) -> Scenario:
    """Case ``case`` of the class as a scenario (``algorithm`` overrides franchi's sections)."""
    d = draw(case)
    payload = Payload._make(d["_shape"], d["mass_kg"], d["inertia_kg_m2"], None, d["com_offset_m"])
    sections: dict[str, dict] = {k: dict(v) for k, v in FRANCHI_NOISY.items()} if d["sigma_m_s"] > 0 else {}
    for k, v in algorithm.items():
        sections.setdefault(k, {}).update(v)
    algo = Franchi(phases=sections.get("phases"), excitation=sections.get("excitation"),
                   estimator=sections.get("estimator"))
    sc = Scenario(
        name=f"franchi-random-{case}", payload=payload, robots=[{"attach_m": p} for p in d["_attach"]],
        graph=d["_graph"], algorithm=algo, noise=Noise(velocity_std_m_s=d["sigma_m_s"]),
        initial={"twist": [0.0, 0.0, 0.05]}, duration_s=1.0, dt_s=DT_S, seed=seed)
    phases = sc.validate()["algorithm"]["phases"]
    ident = float(sum(v for k, v in phases.items() if k.endswith("_s")))
    # Room for the phases' extensions (`phases.max_extensions`) before the tracking measured.
    ident += EXTENSION_ROOM_S if phases.get("max_extensions", 0) > 0 else 0.0
    crashes, failures = [], []
    if d["fault"] == "crash":
        crashes = [Crash(d["fault_robot"], d["fault_t_s"])]
    elif d["fault"] == "split":
        _, edges, _ = sc.graph_edges()
        half = set(d["_half"])
        t0 = d["fault_t_s"]
        failures = [LinkFailure(a, b, t0, t0 + d["split_s"]) for a, b in edges if (a in half) != (b in half)]
    extra = FAULT_EXTRA_S if d["fault"] != "none" else 0.0
    return sc.replace(channel=Channel(drop_prob=d["drop_prob"], link_failures=failures, crashes=crashes),
                      duration_s=ident + TRACK_S + extra)


def params(case: int) -> dict[str, Any]:
    """The drawn parameters a study row records (plain values, no private keys)."""
    return {k: v for k, v in draw(case).items() if not k.startswith("_")}


#: Warning codes by which the robots say why an estimate was never vouched for (the first one
#: found is the row's ``fr_why``).
WHY_CODES = ("identification_abandoned", "kinematics_untrusted", "load_never_turned", "kinematics_not_converged",
             "identification_unfinished", "never_valid_j", "never_valid_m", "z_c_unconverged", "z_c_noisy",
             "z_c_unobservable", "geometry_unsettled", "z_i_unsettled", "j_unsettled", "m_unsettled")


def case_of(res: Any) -> int:
    """The case a result was built from (its scenario's name, ``franchi-random-<case>``)."""
    return int(str(res.scenario["name"]).rsplit("-", 1)[1])


def row(res: Any) -> dict[str, Any]:
    """A run's score: the drawn parameters (``fr_`` + their names); ``fr_identified``: every live
    robot vouches for n and S, J, z_C and m at the end (valid bits 2, 4, 8, 16); the verdict's
    valid-but-wrong samples per estimate (``fr_wrong_<name>``, after each robot's first valid one,
    against the default tolerances) and in all; the peak speed of the load's centre of mass;
    the robots' own warning codes, and for a run that did not identify, ``fr_why``: the first of
    :data:`WHY_CODES` a robot gave (empty: silent)."""
    d = params(case_of(res))
    codes = sorted({w.code for w in res.warnings})
    alive = np.asarray(res.robots.alive[-1], bool)
    valid = np.nan_to_num(res.estimates["valid"][-1, :, 0]).astype(int)
    identified = bool(alive.any() and ((valid[alive] & 30) == 30).all())
    v = res.verdict()
    wrong = {c["name"]: int(sum(r["wrong_samples"] for r in c["robots"])) for c in v["checks"]}
    out = {f"fr_{k}": val for k, val in d.items() if k not in ("case", "com_offset_m")}
    out.update({f"fr_wrong_{k}": n for k, n in wrong.items()})
    out.update({
        "fr_identified": identified,
        "fr_wrong": int(sum(wrong.values())),
        "fr_peak_speed_m_s": float(np.linalg.norm(res.payload.twist[:, :2], axis=1).max()),
        "fr_codes": ",".join(c for c in codes if c not in ("goal_missed", "valid_but_wrong")),
        "fr_why": "" if identified else next((c for c in WHY_CODES if c in codes), ""),
    })
    return out
