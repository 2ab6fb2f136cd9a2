"""Property tests (hypothesis): generated scenarios, generated mistakes, repeated runs.

* valid scenarios of every force-robot kind round-trip through TOML and JSON files to the very
  same normalised dict (types, float bits and the sign of zero included);
* a scenario with one field broken (wrong type, NaN, ±inf, negative, huge, empty list, unknown
  key, wrong nesting) is either still valid or raises ``coop.ScenarioError`` naming that
  field — never InternalError, TypeError, KeyError, AttributeError or a panic;
* the same seed gives bit-identical arrays; ``Result.save`` then ``coop.load`` gives them back
  exactly, with the metadata and the warnings.

Budgets are small (the file runs in well under a minute on two cores); the examples are
derandomized (the same every run, no database written) so CI stays reproducible. Set
``COOP_PROPERTY_EXAMPLES=10`` (a multiplier) and ``COOP_PROPERTY_RANDOM=1`` to search longer
and elsewhere.
"""

from __future__ import annotations

import copy
import json
import math
import os
import pathlib
import struct
import tempfile

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, note, settings
from hypothesis import strategies as st

import coop

SCALE = int(os.environ.get("COOP_PROPERTY_EXAMPLES", "1"))
RANDOM = os.environ.get("COOP_PROPERTY_RANDOM") == "1"


def budget(n: int):
    return settings(max_examples=n * SCALE, deadline=None, database=None, derandomize=not RANDOM,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# --------------------------------------------------------------------------------------------
# Generators of valid scenarios (force robots: transport_pi, consensus, franchi).

def fl(lo: float, hi: float):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


# Any finite float, with the awkward ones (subnormals, extremes, −0.0) well represented.
any_finite = st.one_of(st.floats(allow_nan=False, allow_infinity=False),
                       st.sampled_from([0.0, -0.0, 5e-324, -5e-324, 2.2250738585072014e-308, 1.7976931348623157e308,
                                        0.1, 1 / 3, 0.40620192023179796, 1e-7, 123456789.125]))
# Text as a scenario name: quotes, backslashes, newlines, control characters, non-ASCII (not
# lone surrogates, which are not text).
names = st.text(st.characters(exclude_categories=("Cs",)), max_size=12)


@st.composite
def shapes(draw):
    kind = draw(st.sampled_from(["disc", "ring", "box", "polygon"]))
    if kind == "disc":
        return coop.Payload.disc, dict(radius_m=draw(fl(0.05, 3.0)))
    if kind == "ring":
        r = draw(fl(0.05, 3.0))
        return coop.Payload.ring, dict(radius_m=r, width_m=draw(fl(0.001, 1.0)) * r)
    if kind == "box":
        return coop.Payload.box, dict(half_extents_m=[draw(fl(0.05, 2.0)), draw(fl(0.05, 2.0))])
    # Convex and counter-clockwise: points on a circle at increasing angles, well apart.
    k = draw(st.integers(3, 8))
    gaps = [draw(fl(0.3, 1.0)) for _ in range(k)]
    total = sum(gaps)
    r = draw(fl(0.1, 2.0))
    start = draw(fl(0.0, 6.28))
    a, verts = start, []
    for g in gaps:
        verts.append([r * math.cos(a), r * math.sin(a)])
        a += 2 * math.pi * g / total
    return coop.Payload.polygon, dict(vertices_m=verts)


@st.composite
def payloads(draw):
    make, kw = draw(shapes())
    if draw(st.booleans()):
        kw["mass_kg"] = draw(fl(0.1, 50.0))
        if draw(st.booleans()):
            kw["inertia_kg_m2"] = draw(fl(0.01, 20.0))
    else:
        kw["density_kg_m2"] = draw(fl(0.5, 100.0))
    if draw(st.booleans()):
        kw["com_offset_m"] = [draw(fl(-0.05, 0.05)), draw(fl(-0.05, 0.05))]
    return make(**kw)


@st.composite
def teams(draw, max_n: int = 6):
    n = draw(st.integers(2, max_n))
    mass = draw(st.one_of(st.just(0.0), fl(0.0, 0.5)))
    if draw(st.booleans()):
        start = draw(fl(0.0, 360.0))
        span = draw(fl(40.0, 300.0))
        return coop.robots.on_arc(n, radius_m=draw(fl(0.1, 2.0)), start_deg=start, end_deg=start + span, mass_kg=mass)
    cells = draw(st.lists(st.tuples(st.integers(-8, 8), st.integers(-8, 8)), min_size=n, max_size=n, unique=True))
    step = draw(fl(0.02, 0.3))
    masses = [draw(fl(0.0, 0.5)) for _ in range(n)]
    return coop.robots.at_points([(i * step, j * step) for i, j in cells], mass_kg=masses)


@st.composite
def graphs(draw, n: int):
    kind = draw(st.sampled_from(["ring", "line", "complete", "star", "circulant", "k_nearest", "disk",
                                 "random_geometric", "explicit", None]))
    if kind is None:
        return None
    if kind == "star":
        return coop.graph.star(draw(st.integers(0, n - 1)))
    if kind == "circulant":
        return coop.graph.circulant(draw(st.lists(st.integers(1, n - 1), min_size=1, max_size=3, unique=True)))
    if kind == "k_nearest":
        return coop.graph.k_nearest(draw(st.integers(1, n - 1)))
    if kind == "disk":
        return coop.graph.disk(draw(fl(0.05, 5.0)))
    if kind == "random_geometric":
        return coop.graph.random_geometric(draw(fl(0.05, 1.5)), seed=draw(st.integers(0, 2**64 - 1)))
    if kind == "explicit":
        pairs = [(a, b) for a in range(n) for b in range(a + 1, n)]
        chosen = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=len(pairs)))
        return coop.graph.explicit([(b, a) if draw(st.booleans()) else (a, b) for a, b in chosen])
    return getattr(coop.graph, kind)()


def franchi_min_delay(latency: int, rounds: int) -> int:
    """The least ``estimator.delay_steps`` the channel allows (docs/algorithms/franchi.md)."""
    return max(1, -(-max(latency + 1 - rounds, 0) // rounds))


@st.composite
def algorithms(draw, n: int, latency: int, rounds: int):
    kind = draw(st.sampled_from(["transport_pi", "consensus", "franchi_ideal", "franchi_estimated"]))
    if kind == "transport_pi":
        return coop.algorithms.TransportPI(k=draw(fl(0.001, 5.0)), k_i=draw(st.one_of(st.just(0.0), fl(0.0, 1.0))),
                                           v_des_m_s=[draw(fl(-1.0, 1.0)), draw(fl(-1.0, 1.0))])
    if kind == "consensus":
        values = draw(st.one_of(st.none(), st.lists(any_finite, min_size=n, max_size=n)))
        return coop.algorithms.Consensus(values)
    phases = {k: draw(fl(0.0, 0.3)) for k in ("spin_s", "inertia_s", "observe_s", "mass_s")}
    estimator = {"delay_steps": franchi_min_delay(latency, rounds) + draw(st.integers(0, 2))}
    if draw(st.booleans()):
        estimator.update(coop.algorithms.FRANCHI_NOISY["estimator"])
    return coop.algorithms.Franchi(mode=kind.split("_")[1], v_des_m_s=[draw(fl(-0.5, 0.5)), draw(fl(-0.5, 0.5))],
                                   omega_des_rad_s=draw(fl(-0.5, 0.5)), k_v=draw(fl(0.0, 3.0)), k_w=draw(fl(0.0, 3.0)),
                                   phases=phases, estimator=estimator)


CHANNELS = ["payload", "robots", "forces", "velocities", "estimates", "truth", "network", "joints", "torques", "wrenches", "arms"]


@st.composite
def scenarios(draw, max_n: int = 6, max_steps: int = 40, extreme: bool = True):
    """A valid force-robot scenario as a dict (the builders' output, not normalised)."""
    robots = draw(teams(max_n))
    n = len(robots)
    latency = draw(st.integers(1, 3))
    rounds = draw(st.integers(1, 3))
    dt = draw(st.sampled_from([0.01, 0.02, 0.05, 0.1]))
    steps = draw(st.integers(1, max_steps))
    payload = draw(payloads())
    d = coop.Scenario(
        payload=payload, robots=robots, algorithm=draw(algorithms(n, latency, rounds)),
        duration_s=dt * steps, dt_s=dt, graph=draw(graphs(n)), rounds_per_step=rounds,
        seed=draw(st.integers(0, 2**64 - 1) if extreme else st.integers(0, 2**32)),
        name=draw(names),
    ).to_dict()
    if draw(st.booleans()):
        d["noise"] = coop.Noise(velocity_std_m_s=draw(fl(0.0, 0.05)), force_std_n=draw(fl(0.0, 0.05)))
    if draw(st.booleans()):
        d["initial"] = {"pose": [draw(any_finite if extreme else fl(-5, 5)) for _ in range(3)],
                        "twist": [draw(fl(-0.5, 0.5)) for _ in range(3)]}
    if draw(st.booleans()) and payload.get("mass_kg") is not None:
        d["friction"] = coop.Friction(viscous_n_s_per_m=draw(fl(0.0, 0.9)) * payload["mass_kg"] / dt,
                                      viscous_n_m_s_per_rad=draw(fl(0.0, 1.0)), coulomb_n=draw(fl(0.0, 1.0)),
                                      coulomb_n_m=draw(fl(0.0, 1.0)))
    if draw(st.booleans()) and max(abs(v) for v in d.get("initial", {}).get("pose", [0.0])) < 1e6:
        # Far from the load: obstacles that overlap it are a different question (and an
        # extreme pose with an obstacle is held by test_far_pose_does_not_overlap_an_obstacle).
        d["obstacles"] = [draw(st.sampled_from([
            coop.Wall((50.0, -1.0), (50.0, 1.0), thickness_m=0.1),
            coop.Box((-40.0, 40.0), (1.0, 2.0), angle_rad=0.3)])) for _ in range(draw(st.integers(1, 2)))]
    # Link failures need edges of the graph, which the core builds.
    _, edges, _ = coop.Scenario.from_dict(d).graph_edges()
    failures = []
    if edges and draw(st.booleans()):
        for _ in range(draw(st.integers(1, 2))):
            a, b = draw(st.sampled_from(edges))
            t0 = draw(fl(0.0, d["duration_s"]))
            failures.append(coop.LinkFailure(a, b, t0, t0 + draw(fl(0.0, 1.0))))
    crashes = [coop.Crash(draw(st.integers(0, n - 1)), draw(fl(0.0, d["duration_s"])))
               for _ in range(draw(st.integers(0, 1)))]
    d["channel"] = coop.Channel(latency_rounds=latency, drop_prob=draw(st.one_of(st.sampled_from([0.0, 1.0]), fl(0.0, 1.0))),
                                byte_budget_per_round=draw(st.one_of(st.none(), st.integers(1, 10_000))),
                                link_failures=failures, crashes=crashes)
    if draw(st.booleans()):
        d["record"] = coop.Record(every=draw(st.integers(1, 5)),
                                  channels=draw(st.lists(st.sampled_from(CHANNELS), unique=True)),
                                  max_bytes=draw(st.one_of(st.none(), st.integers(1 << 20, 2**64 - 1 if extreme else 1 << 40))))
    if draw(st.booleans()):
        d["execution"] = {"threads": draw(st.integers(0, 2)), "parallel_min_robots": draw(st.integers(0, 5000)),
                          "physics": draw(st.booleans()), "physics_substeps": draw(st.integers(1, 3)),
                          "wire_roundtrip": draw(st.booleans()),
                          "locality": draw(st.sampled_from(["auto", "off", "graph"])),
                          "max_memory_bytes": draw(st.one_of(st.none(), st.integers(1 << 30, 2**64 - 1 if extreme else 1 << 40)))}
    return d


# --------------------------------------------------------------------------------------------
# Exact comparison: 1 == 1.0 == True and 0.0 == -0.0 in Python; not here.

def ulps_apart(x: float, y: float) -> int:
    if math.copysign(1.0, x) != math.copysign(1.0, y):
        return 2**64
    a, b = (struct.unpack("<q", struct.pack("<d", abs(v)))[0] for v in (x, y))
    return abs(a - b)


def first_difference(a, b, at: str = "", ulps: int = 0) -> str | None:
    """Where ``a`` and ``b`` differ: in type (1 is not 1.0, a tuple is a sequence like a list),
    in value, in the bits of a float (−0.0 is not 0.0) beyond ``ulps``; None if nowhere."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b), key=str):
            if k not in a or k not in b:
                return f"{at}.{k} (missing on one side)"
            d = first_difference(a[k], b[k], f"{at}.{k}", ulps)
            if d:
                return d
        return None
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        if len(a) != len(b):
            return f"{at}: lengths {len(a)} vs {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, f"{at}[{i}]", ulps)
            if d:
                return d
        return None
    if type(a) is not type(b):
        return f"{at}: {a!r} ({type(a).__name__}) vs {b!r} ({type(b).__name__})"
    if isinstance(a, float):
        same = struct.pack("<d", a) == struct.pack("<d", b) or (ulps and ulps_apart(a, b) <= ulps)
        return None if same else f"{at}: {a!r} vs {b!r}"
    return None if a == b else f"{at}: {a!r} vs {b!r}"


def assert_exact(a, b, what: str, ulps: int = 0):
    d = first_difference(a, b, ulps=ulps)
    if d:
        raise AssertionError(f"{what}: first difference at {d}")


# --------------------------------------------------------------------------------------------
# (a) TOML and JSON round trips.

#: How far (in ulps) a float may move through ``Scenario.from_file("….json")``: none, now that
#: the workspace enables serde_json's correctly rounded ``float_roundtrip`` parser.
JSON_FILE_ULPS = 0


def round_trips(d: dict, tmp: pathlib.Path, formats=("toml", "json")):
    sc = coop.Scenario.from_dict(d)
    norm = sc.validate()
    assert_exact(coop.Scenario.from_dict(norm).validate(), norm, "normalising twice")
    for fmt in formats:
        text = sc.to_toml() if fmt == "toml" else sc.to_json()
        p = tmp / f"s.{fmt}"
        p.write_text(text, encoding="utf-8")
        back = coop.Scenario.from_file(p)
        note(f"{fmt}:\n{text}")
        # Exact for both (test_json_file_floats_exact below holds the case that once was not).
        ulps = JSON_FILE_ULPS if fmt == "json" else 0
        assert_exact(back.to_dict(), norm, f"{fmt} file read back", ulps)
        assert_exact(back.validate(), norm, f"{fmt} file read back and validated", ulps)
        if fmt == "json":
            assert_exact(coop.Scenario.from_dict(json.loads(text)).validate(), norm, "json.loads of to_json")


@budget(60)
@given(d=scenarios())
def test_toml_round_trip_is_exact(d):
    with tempfile.TemporaryDirectory() as tmp:
        round_trips(d, pathlib.Path(tmp), formats=("toml",))


@budget(60)
@given(d=scenarios())
def test_json_round_trip_is_exact(d):
    with tempfile.TemporaryDirectory() as tmp:
        round_trips(d, pathlib.Path(tmp), formats=("json",))


def test_json_file_floats_exact(tmp_path):
    # serde_json parses floats correctly rounded only with its float_roundtrip feature (on).
    x = 0.40620192023179796
    sc = coop.Scenario(payload=coop.Payload.disc(x, mass_kg=1.0), robots=coop.robots.at_points([(x, 0.0), (0.0, x)]),
                       algorithm=coop.algorithms.Consensus(), duration_s=0.1, dt_s=0.1)
    p = tmp_path / "s.json"
    p.write_text(sc.to_json(), encoding="utf-8")
    assert_exact(coop.Scenario.from_file(p).to_dict(), sc.validate(), "json file read back")


# --------------------------------------------------------------------------------------------
# (b) One field broken: ScenarioError naming it, or still valid; nothing else.

def plain(x):
    """The normalised dict with lists for tuples (so it can be mutated in place)."""
    if isinstance(x, dict):
        return {k: plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    return x


def nodes(x, path: str = ""):
    """(path, parent, key) of every value under ``x``, paths as coop writes them
    (``robots[3].attach_m[0]``)."""
    items = x.items() if isinstance(x, dict) else enumerate(x)
    for k, v in items:
        p = (f"{path}.{k}" if path else k) if isinstance(x, dict) else f"{path}[{k}]"
        yield p, x, k
        if isinstance(v, (dict, list)):
            yield from nodes(v, p)


MUST_FAIL = ("nan", "inf", "-inf", "wrong_type", "float_for_int", "huge_int", "unknown_key", "wrong_nesting")
MAY_FAIL = ("negative", "huge_float", "tiny_float", "empty_list", "int_for_float", "zero")


def applicable(kind: str, v) -> bool:
    num = isinstance(v, (int, float)) and not isinstance(v, bool)
    return {
        "nan": not isinstance(v, (dict, list)), "inf": not isinstance(v, (dict, list)),
        "-inf": not isinstance(v, (dict, list)), "wrong_type": not isinstance(v, (dict, list)),
        "float_for_int": isinstance(v, int) and not isinstance(v, bool),
        "huge_int": isinstance(v, int) and not isinstance(v, bool),
        "unknown_key": isinstance(v, dict), "wrong_nesting": True,
        "negative": num, "huge_float": isinstance(v, float), "tiny_float": isinstance(v, float),
        "zero": num, "empty_list": isinstance(v, (list, dict)),
        "int_for_float": isinstance(v, float) and v.is_integer() and abs(v) < 2**53,
    }[kind]


def mutated(kind: str, v):
    if kind in ("nan", "inf", "-inf"):
        return float(kind)
    if kind == "wrong_type":
        return 12345 if isinstance(v, str) else "not a number"
    if kind == "float_for_int":
        return v + 0.5
    if kind == "huge_int":
        return 2**64 + v
    if kind == "unknown_key":
        return {**v, "zz_unknown_key": 1}
    if kind == "wrong_nesting":
        return [v] if not isinstance(v, list) else {"items": v}
    if kind == "negative":
        return -abs(v) - 1
    if kind == "huge_float":
        return math.copysign(1e308, v) if v else 1e308
    if kind == "tiny_float":
        return 5e-324
    if kind == "zero":
        return 0 if isinstance(v, int) else 0.0
    if kind == "empty_list":
        return []
    if kind == "int_for_float":
        return int(v)
    raise AssertionError(kind)


def names_the_field(e: coop.ScenarioError, path: str, key) -> bool:
    f = e.field
    if f == path or f.startswith(path + ".") or f.startswith(path + "["):
        return True
    if isinstance(key, int) and f == path[: path.rindex("[")]:
        return True  # the array holding the element: "initial.twist: a grasped load starts at rest"
    if path in str(e) or (isinstance(key, str) and f"`{key}`" in e.reason):
        return True  # e.g. "payload.density_kg_m2: give either mass_kg or …" for payload.mass_kg
    if isinstance(key, str) and key == "zz_unknown_key":
        return False
    parent = path.rsplit(".", 1)[0] if "." in path else ""
    if isinstance(key, str) and key in e.reason and f.rsplit(".", 1)[0] == parent:
        return True
    return False


def outcome(d: dict):
    """None if valid, else the ScenarioError; any other exception fails the test."""
    try:
        coop.Scenario.from_dict(d).validate()
    except coop.ScenarioError as e:
        assert e.field and e.reason, repr(e)
        return e
    except BaseException as e:  # a pyo3 PanicException is a BaseException
        if isinstance(e, KeyboardInterrupt):
            raise
        raise AssertionError(f"{type(e).__module__}.{type(e).__name__} instead of ScenarioError: {e}") from e
    return None


@st.composite
def mutations(draw, kinds=MUST_FAIL + MAY_FAIL):
    d = plain(coop.Scenario.from_dict(draw(scenarios(max_n=4, extreme=False))).validate())
    kind = draw(st.sampled_from(kinds))
    where = [(p, parent, k) for p, parent, k in nodes(d) if applicable(kind, parent[k])]
    if kind in ("unknown_key", "wrong_nesting") and draw(st.integers(0, 9)) == 0:
        where.append(("", None, None))  # the whole scenario
    assume(where)
    path, parent, key = draw(st.sampled_from(where))
    original = d if parent is None else parent[key]
    if parent is None:
        d = mutated(kind, d)
    else:
        parent[key] = mutated(kind, parent[key])
    return kind, path, key, original, d


@budget(250)
@given(m=mutations())
def test_one_broken_field_is_a_scenario_error_naming_it(m):
    check_mutation(*m)


def check_mutation(kind, path, key, original, d, in_hypothesis=True):
    if in_hypothesis:
        note(f"{kind} at {path!r}")
    e = outcome(d)
    if kind in MUST_FAIL:
        assert e is not None, f"{kind} at {path} was accepted"
        where = path if kind != "unknown_key" else (f"{path}.zz_unknown_key" if path else "zz_unknown_key")
        if path == "" and kind == "wrong_nesting":
            assert e.field == "scenario", str(e)
        else:
            assert names_the_field(e, where, "zz_unknown_key" if kind == "unknown_key" else key), \
                f"{kind} at {path}: the error names {e.field!r}: {e}"


@budget(60)
@given(m=mutations(kinds=("int_for_float",)))
def test_an_integer_where_a_float_goes_is_the_same_scenario(m):
    kind, path, key, _, d = m
    assert outcome(d) is None, path
    assert_exact(plain(coop.Scenario.from_dict(d).validate()), plain(coop.Scenario.from_dict(plain(d)).validate()), path)


@pytest.mark.parametrize("path", ["algorithm.k", "payload.shape.radius_m", "obstacles[0].thickness_m"])
def test_type_error_inside_a_tagged_table_names_the_field(path):
    d = plain(coop.Scenario(payload=coop.Payload.disc(0.5, mass_kg=1.0), robots=coop.robots.on_circle(4, 0.5),
                            algorithm=coop.algorithms.TransportPI(k=0.1), obstacles=[coop.Wall((5, 0), (5, 1))],
                            duration_s=0.1, dt_s=0.1).validate())
    node = {p: (parent, k) for p, parent, k in nodes(d)}[path]
    node[0][node[1]] = "x"
    e = outcome(d)
    assert e is not None and e.field == path, str(e)


# Every field of a few fixed scenarios (one per algorithm kind, graph kind and optional table)
# under every mutation: cheap (a few thousand validations) and exhaustive where hypothesis
# samples.
def base_scenarios() -> dict[str, coop.Scenario]:
    disc = coop.Payload.disc(0.5, mass_kg=1.0)
    four = coop.robots.on_circle(4, 0.5)
    tp = coop.algorithms.TransportPI(k=0.1)
    out = {
        "transport_pi": coop.Scenario(
            payload=disc, robots=four, algorithm=tp, duration_s=0.2, dt_s=0.1,
            obstacles=[coop.Wall((5, 0), (5, 1)), coop.Box((-9, 9), (1, 1))], noise=coop.Noise(0.01, 0.01),
            channel=coop.Channel(link_failures=[coop.LinkFailure(0, 1, 0.0, 0.1)], crashes=[coop.Crash(1, 0.1)],
                                 byte_budget_per_round=100),
            friction=coop.Friction(0.1, 0.1, 0.1, 0.1), initial={"pose": [0.1, 0.2, 0.3], "twist": [0.1, 0.0, 0.1]},
            record=coop.Record(every=2, max_bytes=1 << 30), execution={"max_memory_bytes": 1 << 32}),
        "consensus": coop.Scenario(
            payload=coop.Payload.polygon([(1, 0), (0, 1), (-1, 0), (0, -1)], density_kg_m2=1.0, inertia_kg_m2=1.0),
            robots=coop.robots.on_circle(3, 0.5), algorithm=coop.algorithms.Consensus([1, 2, 3]),
            graph=coop.graph.explicit([(0, 1), (1, 2)]), duration_s=0.2, dt_s=0.1),
        "franchi": coop.Scenario(
            payload=coop.Payload.box((0.5, 0.5), mass_kg=1.0, com_offset_m=(0.01, 0.0)), robots=four,
            algorithm=coop.algorithms.Franchi(estimator={"delay_steps": 1}, phases={"spin_s": 1.0},
                                              excitation={"force_n": 1.0}),
            graph=coop.graph.circulant([1, 2]), duration_s=0.2, dt_s=0.1),
    }
    for name, g in [("star", coop.graph.star(1)), ("k_nearest", coop.graph.k_nearest(2)),
                    ("random_geometric", coop.graph.random_geometric(0.5, 3)), ("disk", coop.graph.disk(0.9))]:
        out[name] = coop.Scenario(payload=coop.Payload.ring(0.5, mass_kg=1.0), robots=four, algorithm=tp, graph=g,
                                  duration_s=0.2, dt_s=0.1)
    return out


def every_field_every_mutation(base: dict, kinds: tuple[str, ...]) -> list[str]:
    """Each applicable mutation of each field of ``base`` (a deep copy each), checked like the
    hypothesis property; the failures, one line each."""
    failures = []
    for path, _, _ in list(nodes(base)):
        for kind in kinds:
            d = copy.deepcopy(base)
            parent, key = {p: (pa, k) for p, pa, k in nodes(d)}[path]
            if not applicable(kind, parent[key]):
                continue
            original = parent[key]
            parent[key] = mutated(kind, original)
            try:
                check_mutation(kind, path, key, original, d, in_hypothesis=False)
            except AssertionError as x:
                failures.append(f"{kind} at {path}: {x}")
    return failures


@pytest.mark.parametrize("name", list(base_scenarios()))
def test_every_field_every_mutation(name):
    failures = every_field_every_mutation(plain(base_scenarios()[name].validate()), MUST_FAIL + MAY_FAIL)
    assert not failures, "\n".join(failures)


@pytest.mark.parametrize("name", ["el-observer-interaction", "predictive-adaptive-interaction"])
def test_every_field_every_mutation_manipulators(name, root):
    # Fewer kinds: each validation places the arms (inverse kinematics), the costly part.
    base = plain(coop.Scenario.from_file(root / "examples" / f"{name}.toml").validate())
    kinds = ("nan", "inf", "wrong_type", "float_for_int", "huge_int", "unknown_key", "wrong_nesting", "negative")
    failures = every_field_every_mutation(base, kinds)
    assert not failures, "\n".join(failures)


def test_a_non_finite_arm_base_names_base_m(root):
    d = plain(coop.Scenario.from_file(root / "examples" / "el-observer-interaction.toml").validate())
    d["robots"][1]["arm"]["base_m"][0] = math.nan
    e = outcome(d)
    assert e is not None and e.field.startswith("robots[1].arm.base_m"), e


# Classes the properties found (all fixed), one test each.

def _small(**kw) -> dict:
    args = dict(payload=coop.Payload.disc(0.5, mass_kg=1.0), robots=coop.robots.on_circle(4, 0.5),
                algorithm=coop.algorithms.TransportPI(k=0.1), duration_s=0.2, dt_s=0.1)
    args.update(kw)
    return plain(coop.Scenario(**args).validate())


def _franchi(**estimator) -> dict:
    return _small(algorithm=coop.algorithms.Franchi(estimator={"delay_steps": 1, **estimator}, phases={"spin_s": 0.1}))


@pytest.mark.parametrize("field", ["physics", "wire_roundtrip"])
def test_a_bool_field_refuses_a_string(field):
    # Booleans from a Python dict were read by truthiness ("no" was True); now only True/False
    # (or a numpy boolean) are.
    d = _small()
    d["execution"][field] = "no"
    e = outcome(d)
    assert e is not None and e.field == f"execution.{field}", e


@pytest.mark.parametrize("table,value", [("graph", {"kind": "ring", "degree": 4}), ("grasp", {"kind": "rigid", "stiffness": 1.0})])
def test_a_unit_variant_refuses_unknown_keys(table, value):
    d = _small()
    d[table] = value
    e = outcome(d)
    assert e is not None and e.field.startswith(table), e


@pytest.mark.parametrize("where", ["pair_k_f", "spin_hold_n_m_s", "object_mass_kg", "object_inertia_kg_m2",
                                   "grasp_angle_rad"])
def test_non_finite_is_refused_everywhere(where, root):
    if where in ("pair_k_f", "spin_hold_n_m_s"):
        d = _franchi()
        d["algorithm"]["estimator" if where == "pair_k_f" else "excitation"][where] = math.nan
    else:
        d = plain(coop.Scenario.from_file(root / "examples" / "el-observer-interaction.toml").validate())
        if where == "grasp_angle_rad":
            d["robots"][0]["arm"][where] = math.nan
        else:
            d["algorithm"][where] = math.nan
    e = outcome(d)
    assert e is not None and e.field.rsplit(".", 1)[-1] == where, e


def test_an_infinite_dt_is_named_dt():
    d = _franchi()
    d["dt_s"] = math.inf
    e = outcome(d)
    assert e is not None and e.field == "dt_s", e


def test_far_pose_does_not_overlap_an_obstacle():
    d = _small(payload=coop.Payload.box((0.5, 0.3), mass_kg=1.0), obstacles=[coop.Wall((50.0, -1.0), (50.0, 1.0), 0.1)])
    d["initial"]["pose"] = [0.0, 1.3407807929942597e154, 0.0]
    assert outcome(d) is None


@pytest.mark.parametrize("estimator", [{"pair_k_f": 0.0}, {"pair_k_f": -1.0}, {"pair_k_f": 1e308}, {"lls_k_f": 5e-324}])
def test_a_degenerate_franchi_filter_gain_is_refused(estimator):
    # These validated once and then panicked in the core ("validated k_f dt"): k_f·dt must be
    # in (0, 1] for the sampled filter, and is now checked for both fits.
    (key,) = estimator
    with pytest.raises(coop.ScenarioError) as e:
        outcome(_franchi(**estimator))
    assert e.value.field == f"algorithm.estimator.{key}", e.value


# --------------------------------------------------------------------------------------------
# (b′) What validates, runs: mutated scenarios that are still valid (small ones) never end in
# InternalError or any exception.

RUN_TIME_BUGS: set[str] = set()


@budget(40)
@given(m=mutations(kinds=MAY_FAIL))
def test_what_validates_runs(m):
    kind, path, key, original, d = m
    assume(outcome(d) is None)
    n = coop.Scenario.from_dict(d).validate()
    ex = n["execution"]
    assume(n["duration_s"] / n["dt_s"] <= 100 and n["rounds_per_step"] <= 10 and ex["physics_substeps"] <= 10
           and ex["threads"] <= 2)
    if path in RUN_TIME_BUGS:
        return  # a known run-time bug, held by its own test
    note(f"{kind} at {path!r}")
    try:
        coop.run(d)
    except BaseException as e:
        if isinstance(e, KeyboardInterrupt):
            raise
        raise AssertionError(f"a valid scenario failed to run: {type(e).__name__}: {e}") from e


# --------------------------------------------------------------------------------------------
# (c) Same seed, same bits. (d) save → load, exactly.

def arrays_of(r: coop.Result) -> dict[str, np.ndarray]:
    out = {k: v for k, v in r._data.items() if isinstance(v, np.ndarray)}
    out.update({f"estimate__{k}": v for k, v in r.estimates.items()})
    return out


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.dtype == b.dtype and a.shape == b.shape and np.ascontiguousarray(a).tobytes() == np.ascontiguousarray(b).tobytes()


def runnable(d: dict) -> dict:
    d = copy.deepcopy(d)
    d.setdefault("execution", {})["threads"] = 1
    return d


@budget(25)
@given(d=scenarios(max_n=5, max_steps=30, extreme=False))
def test_same_seed_same_arrays(d):
    d = runnable(d)
    a, b = coop.run(d), coop.run(d)
    xa, xb = arrays_of(a), arrays_of(b)
    assert set(xa) == set(xb)
    for k in xa:
        assert same_bits(xa[k], xb[k]), k
    assert a.warnings == b.warnings and a.meta == b.meta


@budget(20)
@given(d=scenarios(max_n=5, max_steps=30, extreme=False))
def test_save_then_load_is_exact(d):
    r = coop.run(runnable(d))
    with tempfile.TemporaryDirectory() as tmp:
        q = coop.load(r.save(pathlib.Path(tmp) / "run.npz"))
    xr, xq = arrays_of(r), arrays_of(q)
    assert set(xr) == set(xq)
    for k in xr:
        assert same_bits(xr[k], xq[k]), k
    assert_exact(plain(q.meta), plain(r.meta), "meta")
    assert q.warnings == r.warnings and q.cancelled == r.cancelled and q.n == r.n
    assert q.network.fields == r.network.fields


@pytest.mark.parametrize("x", [None, [], 1, 2.5, True, b"bytes", ["not", "a", "dict"]], ids=repr)
def test_the_whole_scenario_of_a_wrong_type(x):
    """The root of the scenario, broken (hypothesis rarely picks it among a hundred fields)."""
    for call in (lambda: coop.Scenario.from_dict(x).validate(), lambda: coop.run(x), lambda: coop.run([_small()])):
        with pytest.raises(coop.ScenarioError) as e:
            call()
        assert e.value.field == "scenario", str(e.value)
