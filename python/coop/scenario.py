"""Scenario construction. A :class:`Scenario` is a thin, typed wrapper over the dict that the
native core validates (the same format as a TOML or JSON scenario file); every field carries
its unit in its name. Validation happens in Rust, before anything runs, and raises
:class:`coop.ScenarioError` naming the field."""

from __future__ import annotations

import copy
import json
import pathlib
from collections.abc import Sequence
from typing import Any

from . import _coop
from .robots import count


class Payload:
    """Payload builders. The body frame's origin is the geometric centre; ``com_offset_m``
    places the load's centre of mass elsewhere. Give ``mass_kg`` (and optionally
    ``inertia_kg_m2`` about the load's own centre of mass) or ``density_kg_m2``."""

    @staticmethod
    def _make(shape: dict, mass_kg, inertia_kg_m2, density_kg_m2, com_offset_m) -> dict:
        return {
            "shape": shape,
            "mass_kg": None if mass_kg is None else float(mass_kg),
            "inertia_kg_m2": None if inertia_kg_m2 is None else float(inertia_kg_m2),
            "density_kg_m2": None if density_kg_m2 is None else float(density_kg_m2),
            "com_offset_m": [float(c) for c in com_offset_m],
        }

    @staticmethod
    def disc(radius_m: float, mass_kg: float | None = None, inertia_kg_m2: float | None = None,
             density_kg_m2: float | None = None, com_offset_m: Sequence[float] = (0.0, 0.0)) -> dict:
        return Payload._make({"kind": "disc", "radius_m": float(radius_m)}, mass_kg, inertia_kg_m2, density_kg_m2, com_offset_m)

    @staticmethod
    def ring(radius_m: float | None = None, mass_kg: float | None = None, inertia_kg_m2: float | None = None,
             width_m: float = 0.01, density_kg_m2: float | None = None, com_offset_m: Sequence[float] = (0.0, 0.0)) -> dict:
        """A hoop. Without ``radius_m`` it follows from a thin hoop's I = m r²."""
        if radius_m is None:
            if mass_kg is None or inertia_kg_m2 is None:
                raise TypeError("ring needs radius_m, or both mass_kg and inertia_kg_m2")
            radius_m = (float(inertia_kg_m2) / float(mass_kg)) ** 0.5
        return Payload._make({"kind": "ring", "radius_m": float(radius_m), "width_m": float(width_m)},
                             mass_kg, inertia_kg_m2, density_kg_m2, com_offset_m)

    @staticmethod
    def box(half_extents_m: Sequence[float], mass_kg: float | None = None, inertia_kg_m2: float | None = None,
            density_kg_m2: float | None = None, com_offset_m: Sequence[float] = (0.0, 0.0)) -> dict:
        return Payload._make({"kind": "box", "half_extents_m": [float(h) for h in half_extents_m]},
                             mass_kg, inertia_kg_m2, density_kg_m2, com_offset_m)

    @staticmethod
    def polygon(vertices_m: Sequence[Sequence[float]], mass_kg: float | None = None, inertia_kg_m2: float | None = None,
                density_kg_m2: float | None = None, com_offset_m: Sequence[float] = (0.0, 0.0)) -> dict:
        """A convex polygon, vertices counter-clockwise."""
        return Payload._make({"kind": "polygon", "vertices_m": [[float(x), float(y)] for x, y in vertices_m]},
                             mass_kg, inertia_kg_m2, density_kg_m2, com_offset_m)


def Noise(velocity_std_m_s: float = 0.0, force_std_n: float = 0.0, joint_pos_std: float = 0.0,
          joint_vel_std: float = 0.0, wrench_std: float = 0.0) -> dict:
    """Gaussian sensor noise per component, from each robot's own seeded stream. Force robots:
    contact velocity, own force. Manipulators: joint positions (rad, or m for the base), joint
    velocities, wrist wrench (N, N·m)."""
    return {"velocity_std_m_s": float(velocity_std_m_s), "force_std_n": float(force_std_n),
            "joint_pos_std": float(joint_pos_std), "joint_vel_std": float(joint_vel_std),
            "wrench_std": float(wrench_std)}


def LinkFailure(a: int, b: int, t0_s: float, t1_s: float) -> dict:
    """Edge {a, b} down in both directions over [t0_s, t1_s]."""
    return {"a": int(a), "b": int(b), "t0_s": float(t0_s), "t1_s": float(t1_s)}


def Crash(robot: int, t_s: float) -> dict:
    """Robot stops for good at t_s (crash-stop)."""
    return {"robot": int(robot), "t_s": float(t_s)}


def Channel(latency_rounds: int = 1, drop_prob: float = 0.0, byte_budget_per_round: int | None = None,
            link_failures: Sequence[dict] = (), crashes: Sequence[dict] = ()) -> dict:
    """The channel model of every directed edge, plus scheduled faults."""
    return {"latency_rounds": int(latency_rounds), "drop_prob": float(drop_prob),
            "byte_budget_per_round": None if byte_budget_per_round is None else int(byte_budget_per_round),
            "link_failures": list(link_failures), "crashes": list(crashes)}


def Friction(viscous_n_s_per_m: float = 0.0, viscous_n_m_s_per_rad: float = 0.0, coulomb_n: float = 0.0,
             coulomb_n_m: float = 0.0) -> dict:
    """Ground friction on the payload, at its centre of mass: viscous (explicit) and Coulomb
    (solved implicitly per step, so it sticks and slips without chattering)."""
    return {"viscous_n_s_per_m": float(viscous_n_s_per_m), "viscous_n_m_s_per_rad": float(viscous_n_m_s_per_rad),
            "coulomb_n": float(coulomb_n), "coulomb_n_m": float(coulomb_n_m)}


def Wall(from_m: Sequence[float], to_m: Sequence[float], thickness_m: float = 0.05) -> dict:
    return {"kind": "wall", "from_m": [float(v) for v in from_m], "to_m": [float(v) for v in to_m], "thickness_m": float(thickness_m)}


def Box(center_m: Sequence[float], half_extents_m: Sequence[float], angle_rad: float = 0.0) -> dict:
    return {"kind": "box", "center_m": [float(v) for v in center_m], "half_extents_m": [float(v) for v in half_extents_m],
            "angle_rad": float(angle_rad)}


def Record(every: int = 1, channels: Sequence[str] | None = None, max_bytes: int | None = None) -> dict:
    """What to keep: one sample every ``every`` steps, of ``channels`` (payload, robots,
    forces, velocities, estimates, network; manipulators also joints, torques, wrenches, arms).
    t = 0 and the last instant are always kept."""
    d: dict[str, Any] = {"every": int(every)}
    if channels is not None:
        d["channels"] = list(channels)
    if max_bytes is not None:
        d["max_bytes"] = int(max_bytes)
    return d


class Scenario:
    """One run. Keyword arguments are the scenario file's top-level keys; ``robots`` is a list
    of robot dicts or, for force robots, columns of arrays (:func:`coop.robots.arrays`)."""

    def __init__(self, payload: dict, robots: list[dict] | dict, algorithm: dict, duration_s: float, dt_s: float,
                 graph: dict | None = None, noise: dict | None = None, channel: dict | None = None,
                 rounds_per_step: int = 1, initial: dict | None = None, friction: dict | None = None,
                 obstacles: Sequence[dict] = (), seed: int = 0, record: dict | None = None,
                 execution: dict | None = None, name: str = "", grasp: dict | None = None) -> None:
        d: dict[str, Any] = {"name": name, "payload": payload, "robots": robots if isinstance(robots, dict) else list(robots),
                             "algorithm": algorithm,
                             "duration_s": float(duration_s), "dt_s": float(dt_s), "rounds_per_step": int(rounds_per_step),
                             "seed": int(seed), "obstacles": list(obstacles)}
        for key, val in (("graph", graph), ("noise", noise), ("channel", channel), ("initial", initial),
                         ("friction", friction), ("record", record), ("execution", execution),
                         ("grasp", grasp)):
            if val is not None:
                d[key] = val
        self._d = d

    @classmethod
    def from_dict(cls, d: dict) -> "Scenario":
        s = cls.__new__(cls)
        s._d = copy.deepcopy(dict(d))
        return s

    @classmethod
    def from_file(cls, path: str | pathlib.Path) -> "Scenario":
        """A TOML (``.toml``) or JSON scenario file. Unknown keys are ScenarioErrors."""
        p = pathlib.Path(path)
        text = p.read_text()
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
        a = self._d.get("algorithm", {}).get("kind", "?")
        return f"Scenario(name={self._d.get('name')!r}, n={self.n}, algorithm={a!r}, duration_s={self._d.get('duration_s')})"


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
        return {"kind": "compliant", "stiffness_n_per_m": float(stiffness_n_per_m),
                "damping_n_s_per_m": float(damping_n_s_per_m), "stiffness_n_m_per_rad": float(stiffness_n_m_per_rad),
                "damping_n_m_s_per_rad": float(damping_n_m_s_per_rad)}

    @staticmethod
    def released() -> dict:
        """No grasp: the arms move freely (identification runs)."""
        return {"kind": "released"}
