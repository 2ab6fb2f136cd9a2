"""Scenario construction. A :class:`Scenario` is a thin, typed wrapper over the dict that the
native core validates (the same format as a TOML or JSON scenario file); every field carries
its unit in its name. Validation happens in Rust, before anything runs, and raises
:class:`coop.ScenarioError` naming the field. The builders take Python or numpy numbers and
lists or numpy arrays alike (numpy values become plain Python numbers), and refuse what is not a
number where one is expected with a ScenarioError naming the scenario field."""

from __future__ import annotations

import copy
import json
import pathlib
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from . import _coop
from .errors import ScenarioError, _maybe_number, _number, _numbers, _rows, _whole
from .robots import count


def _list(field: str, xs: Any) -> list:
    """A sequence (list, tuple, numpy array) as a list; anything else is a ScenarioError."""
    if isinstance(xs, (str, bytes, Mapping)) or not isinstance(xs, Iterable):
        raise ScenarioError(field, f"must be a list, got {type(xs).__name__}")
    return list(xs)


class Payload:
    """Payload builders. The body frame's origin is the geometric centre; ``com_offset_m``
    places the load's centre of mass elsewhere. Give ``mass_kg`` (and optionally
    ``inertia_kg_m2`` about the load's own centre of mass) or ``density_kg_m2``."""

    @staticmethod
    def _make(shape: dict, mass_kg, inertia_kg_m2, density_kg_m2, com_offset_m) -> dict:
        return {
            "shape": shape,
            "mass_kg": _maybe_number("payload.mass_kg", mass_kg),
            "inertia_kg_m2": _maybe_number("payload.inertia_kg_m2", inertia_kg_m2),
            "density_kg_m2": _maybe_number("payload.density_kg_m2", density_kg_m2),
            "com_offset_m": _numbers("payload.com_offset_m", com_offset_m, 2),
        }

    @staticmethod
    def disc(radius_m: float, mass_kg: float | None = None, inertia_kg_m2: float | None = None,
             density_kg_m2: float | None = None, com_offset_m: Sequence[float] = (0.0, 0.0)) -> dict:
        return Payload._make({"kind": "disc", "radius_m": _number("payload.shape.radius_m", radius_m)}, mass_kg, inertia_kg_m2, density_kg_m2, com_offset_m)

    @staticmethod
    def ring(radius_m: float | None = None, mass_kg: float | None = None, inertia_kg_m2: float | None = None,
             width_m: float = 0.01, density_kg_m2: float | None = None, com_offset_m: Sequence[float] = (0.0, 0.0)) -> dict:
        """A hoop. Without ``radius_m`` it follows from a thin hoop's I = m r²."""
        if radius_m is None:
            if mass_kg is None or inertia_kg_m2 is None:
                raise ScenarioError("payload.shape.radius_m", "ring needs radius_m, or both mass_kg and inertia_kg_m2")
            m, i = _number("payload.mass_kg", mass_kg), _number("payload.inertia_kg_m2", inertia_kg_m2)
            if not (m > 0 and i > 0):
                raise ScenarioError("payload.mass_kg", f"must be > 0 with inertia_kg_m2 > 0 to give the radius, got {m} and {i}")
            radius_m = (i / m) ** 0.5
        return Payload._make({"kind": "ring", "radius_m": _number("payload.shape.radius_m", radius_m),
                              "width_m": _number("payload.shape.width_m", width_m)},
                             mass_kg, inertia_kg_m2, density_kg_m2, com_offset_m)

    @staticmethod
    def box(half_extents_m: Sequence[float], mass_kg: float | None = None, inertia_kg_m2: float | None = None,
            density_kg_m2: float | None = None, com_offset_m: Sequence[float] = (0.0, 0.0)) -> dict:
        return Payload._make({"kind": "box", "half_extents_m": _numbers("payload.shape.half_extents_m", half_extents_m, 2)},
                             mass_kg, inertia_kg_m2, density_kg_m2, com_offset_m)

    @staticmethod
    def polygon(vertices_m: Sequence[Sequence[float]], mass_kg: float | None = None, inertia_kg_m2: float | None = None,
                density_kg_m2: float | None = None, com_offset_m: Sequence[float] = (0.0, 0.0)) -> dict:
        """A convex polygon: at least 3 distinct vertices, counter-clockwise, going round once (a
        self-intersecting or clockwise outline is refused naming ``payload.shape.vertices_m``)."""
        return Payload._make({"kind": "polygon", "vertices_m": _rows("payload.shape.vertices_m", vertices_m, 2)},
                             mass_kg, inertia_kg_m2, density_kg_m2, com_offset_m)


def Noise(velocity_std_m_s: float = 0.0, force_std_n: float = 0.0, joint_pos_std: float = 0.0,
          joint_vel_std: float = 0.0, wrench_std: float = 0.0) -> dict:
    """Gaussian sensor noise per component, from each robot's own seeded stream. Force robots:
    contact velocity, own force. Manipulators: joint positions (rad, or m for the base), joint
    velocities, wrist wrench (N, N·m)."""
    return {"velocity_std_m_s": _number("noise.velocity_std_m_s", velocity_std_m_s),
            "force_std_n": _number("noise.force_std_n", force_std_n),
            "joint_pos_std": _number("noise.joint_pos_std", joint_pos_std),
            "joint_vel_std": _number("noise.joint_vel_std", joint_vel_std),
            "wrench_std": _number("noise.wrench_std", wrench_std)}


def LinkFailure(a: int, b: int, t0_s: float, t1_s: float, direction: str = "both") -> dict:
    """Edge {a, b} down over [t0_s, t1_s]: in both directions, or one way (``direction="a_to_b"``:
    what a sends b is lost, b still reaches a; ``"b_to_a"`` the other way)."""
    f = "channel.link_failures"
    d: dict[str, Any] = {"a": _whole(f"{f}.a", a), "b": _whole(f"{f}.b", b), "t0_s": _number(f"{f}.t0_s", t0_s),
                         "t1_s": _number(f"{f}.t1_s", t1_s)}
    if direction not in ("both", "a_to_b", "b_to_a"):
        raise ScenarioError(f"{f}.direction", f"must be 'both', 'a_to_b' or 'b_to_a', got {direction!r}")
    if direction != "both":
        d["direction"] = direction
    return d


def Crash(robot: int, t_s: float) -> dict:
    """Robot stops for good at t_s (crash-stop)."""
    return {"robot": _whole("channel.crashes.robot", robot), "t_s": _number("channel.crashes.t_s", t_s)}


def Channel(latency_rounds: int = 1, drop_prob: float = 0.0, byte_budget_per_round: int | None = None,
            link_failures: Sequence[dict] = (), crashes: Sequence[dict] = ()) -> dict:
    """The channel model of every directed edge, plus scheduled faults."""
    return {"latency_rounds": _whole("channel.latency_rounds", latency_rounds),
            "drop_prob": _number("channel.drop_prob", drop_prob),
            "byte_budget_per_round": None if byte_budget_per_round is None
            else _whole("channel.byte_budget_per_round", byte_budget_per_round),
            "link_failures": _list("channel.link_failures", link_failures), "crashes": _list("channel.crashes", crashes)}


def Friction(viscous_n_s_per_m: float = 0.0, viscous_n_m_s_per_rad: float = 0.0, coulomb_n: float = 0.0,
             coulomb_n_m: float = 0.0) -> dict:
    """Ground friction on the payload, at its centre of mass: viscous (explicit) and Coulomb
    (solved implicitly per step, so it sticks and slips without chattering)."""
    return {"viscous_n_s_per_m": _number("friction.viscous_n_s_per_m", viscous_n_s_per_m),
            "viscous_n_m_s_per_rad": _number("friction.viscous_n_m_s_per_rad", viscous_n_m_s_per_rad),
            "coulomb_n": _number("friction.coulomb_n", coulomb_n), "coulomb_n_m": _number("friction.coulomb_n_m", coulomb_n_m)}


def Wall(from_m: Sequence[float], to_m: Sequence[float], thickness_m: float = 0.05) -> dict:
    """A wall from one point to another (world frame); it must not touch the payload where it starts."""
    return {"kind": "wall", "from_m": _numbers("obstacles.from_m", from_m, 2), "to_m": _numbers("obstacles.to_m", to_m, 2),
            "thickness_m": _number("obstacles.thickness_m", thickness_m)}


def Box(center_m: Sequence[float], half_extents_m: Sequence[float], angle_rad: float = 0.0) -> dict:
    """A box obstacle (world frame); it must not touch the payload where it starts."""
    return {"kind": "box", "center_m": _numbers("obstacles.center_m", center_m, 2),
            "half_extents_m": _numbers("obstacles.half_extents_m", half_extents_m, 2),
            "angle_rad": _number("obstacles.angle_rad", angle_rad)}


def scenario_schema() -> dict:
    """The scenario format as a JSON Schema (draft 2020-12), derived from the core's serde types
    (the same attributes the parser obeys: defaults, ``kind`` tags, unknown keys refused); what
    ``python -m coop schema`` prints and ``docs/scenario.schema.json`` holds. It states the
    shape of a scenario; rules across fields (ids below n, positive masses, a connected graph)
    are :meth:`Scenario.validate`'s."""
    import json

    from . import _coop

    return json.loads(_coop.scenario_schema())


def Record(every: int = 1, channels: Sequence[str] | None = None, max_bytes: int | None = None) -> dict:
    """What to keep: one sample every ``every`` steps, of ``channels`` (payload, robots,
    forces, velocities, estimates, truth, network; manipulators also joints, torques, wrenches,
    arms; the columns each records: :func:`coop.record_columns`). t = 0 and the last instant
    are always kept. By default every channel but network."""
    d: dict[str, Any] = {"every": _whole("record.every", every)}
    if channels is not None:
        d["channels"] = _list("record.channels", channels)
    if max_bytes is not None:
        d["max_bytes"] = _whole("record.max_bytes", max_bytes)
    return d


class Scenario:
    """One run. Keyword arguments are the scenario file's top-level keys; ``robots`` is a list
    of robot dicts or, for force robots, columns of arrays (:func:`coop.robots.arrays`)."""

    def __init__(self, payload: dict, robots: list[dict] | dict, algorithm: dict, duration_s: float, dt_s: float,
                 graph: dict | None = None, noise: dict | None = None, channel: dict | None = None,
                 rounds_per_step: int = 1, initial: dict | None = None, friction: dict | None = None,
                 obstacles: Sequence[dict] = (), seed: int = 0, record: dict | None = None,
                 execution: dict | None = None, name: str = "", grasp: dict | None = None) -> None:
        d: dict[str, Any] = {"name": name, "payload": payload,
                             "robots": robots if isinstance(robots, dict) else _list("robots", robots),
                             "algorithm": algorithm,
                             "duration_s": _number("duration_s", duration_s), "dt_s": _number("dt_s", dt_s),
                             "rounds_per_step": _whole("rounds_per_step", rounds_per_step),
                             "seed": _whole("seed", seed), "obstacles": _list("obstacles", obstacles)}
        for key, val in (("graph", graph), ("noise", noise), ("channel", channel), ("initial", initial),
                         ("friction", friction), ("record", record), ("execution", execution),
                         ("grasp", grasp)):
            if val is not None:
                d[key] = val
        self._d = d

    @classmethod
    def from_dict(cls, d: dict) -> "Scenario":
        if not isinstance(d, Mapping):
            raise ScenarioError("scenario", f"must be a dict of the scenario file's keys, got {type(d).__name__}")
        s = cls.__new__(cls)
        s._d = copy.deepcopy(dict(d))
        return s

    @classmethod
    def from_file(cls, path: str | pathlib.Path) -> "Scenario":
        """A TOML (``.toml``) or JSON scenario file. Unknown keys are ScenarioErrors."""
        p = pathlib.Path(path)
        try:
            text = p.read_bytes().decode("utf-8")
        except UnicodeDecodeError as e:
            raise ScenarioError(str(p), f"not a UTF-8 text file (byte 0x{e.object[e.start]:02x} at offset {e.start}): "
                                        "a scenario file is TOML or JSON text") from None
        d = _coop.parse_json(text) if p.suffix.lower() == ".json" else _coop.parse_toml(text)
        return cls.from_dict(d)

    def to_dict(self) -> dict:
        """A deep copy of the scenario dict, yours to change (``coop.run`` reads the scenario
        without copying it: the native core never changes its input)."""
        return copy.deepcopy(self._d)

    def replace(self, **changes: Any) -> "Scenario":
        """A copy with top-level keys replaced (for sweeps)."""
        d = self.to_dict()
        d.update(copy.deepcopy(changes))
        return Scenario.from_dict(d)

    def validate(self) -> dict:
        """Raises ScenarioError if invalid; returns the normalised dict (defaults filled in)."""
        return _coop.normalize(self._d)

    def to_toml(self) -> str:
        """The scenario as a TOML scenario file (validated, defaults filled in)."""
        return _coop.to_toml(self._d)

    def to_json(self) -> str:
        return json.dumps(self.validate(), indent=2)

    @property
    def n(self) -> int:
        return count(self._d["robots"])

    def graph_edges(self) -> tuple[int, list[tuple[int, int]], bool]:
        """(n, edges, connected) of the graph this scenario builds."""
        return _coop.graph_of(self._d)

    def __repr__(self) -> str:
        # Never fails, whatever the dict holds (validation is what names a bad field).
        alg = self._d.get("algorithm")
        a = alg.get("kind", "?") if isinstance(alg, Mapping) else "?"
        try:
            n: Any = self.n
        except (TypeError, KeyError, IndexError, ValueError):
            n = "?"
        return f"Scenario(name={self._d.get('name')!r}, n={n}, algorithm={a!r}, duration_s={self._d.get('duration_s')!r})"


class Grasp:
    """How manipulators hold the load (the scenario's ``grasp``): a wrist spring–damper between
    each tool and its grasp frame, applied at every physics sub-step."""

    @staticmethod
    def rigid() -> dict:
        """A stiff wrist (1e5 N/m, 1e3 N·m/rad): 0.1 mm under 10 N. The reproduction's arms need 4 sub-steps at 1 ms
        (validation computes the count for any team)."""
        return {"kind": "rigid"}

    @staticmethod
    def compliant(stiffness_n_per_m: float, damping_n_s_per_m: float, stiffness_n_m_per_rad: float,
                  damping_n_m_s_per_rad: float) -> dict:
        return {"kind": "compliant", "stiffness_n_per_m": _number("grasp.stiffness_n_per_m", stiffness_n_per_m),
                "damping_n_s_per_m": _number("grasp.damping_n_s_per_m", damping_n_s_per_m),
                "stiffness_n_m_per_rad": _number("grasp.stiffness_n_m_per_rad", stiffness_n_m_per_rad),
                "damping_n_m_s_per_rad": _number("grasp.damping_n_m_s_per_rad", damping_n_m_s_per_rad)}

    @staticmethod
    def released() -> dict:
        """No grasp: the arms move freely (identification runs)."""
        return {"kind": "released"}
