"""Where robots hold the payload. Each builder returns a list of robot dicts
(``attach_m`` in the payload's body frame, origin at its geometric centre, and ``mass_kg``), or,
with ``as_arrays=True``, the same team as columns (see :func:`arrays`).

A scenario's ``robots`` is either form. Columns are what large teams want: the native core reads
them straight from the numpy buffers (≈ 100× cheaper than 10⁵ dicts), and a run's result gives
the team back as a list of dicts (``Result.scenario["robots"]``) either way. Manipulators (robots
with an ``arm``) exist as dicts only."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any, Literal, Union, overload

import numpy as np

#: A scenario's ``robots``: a list of robot dicts, or columns ``{"attach_m": (n, 2), "mass_kg": (n,)}``.
Robots = Union[list, dict]


def arrays(attach_m: Any, mass_kg: Any = 0.0) -> dict[str, np.ndarray]:
    """Force robots as columns: ``attach_m`` an (n, 2) array of body-frame points (m), ``mass_kg``
    one mass for all or an (n,) array (kg). Returns ``{"attach_m": (n, 2) float64, "mass_kg": (n,)
    float64}`` (copies: changing the inputs later does not change the scenario). Shape and type
    are checked here; what each robot must satisfy (finite points, masses ≥ 0, no two at the same
    point) is checked with the rest of the scenario, naming ``robots[i]``."""
    from .errors import ScenarioError

    a = _real("robots.attach_m", attach_m)
    if a.ndim != 2 or a.shape[1] != 2:
        raise ScenarioError("robots.attach_m", f"must be an (n, 2) array of body-frame points, got shape {a.shape}")
    m = _real("robots.mass_kg", mass_kg)
    if m.ndim == 0:
        m = np.full(len(a), float(m))
    elif m.shape != (len(a),):
        raise ScenarioError("robots.mass_kg", f"must be a number or an ({len(a)},) array (one per robot), got shape {m.shape}")
    return {"attach_m": np.array(a, dtype=np.float64, order="C"), "mass_kg": np.array(m, dtype=np.float64)}


def _real(field: str, x: Any) -> np.ndarray:
    from .errors import ScenarioError

    a = np.asarray(x)
    if a.dtype.kind not in "fiu":
        raise ScenarioError(field, f"must hold real numbers, got dtype {a.dtype}")
    return a


def count(robots: Robots) -> int:
    """How many robots ``robots`` (either form) holds."""
    if isinstance(robots, dict):
        return int(np.shape(robots["attach_m"])[0]) if "attach_m" in robots else 0
    return len(robots)


def as_list(robots: Robots) -> list[dict]:
    """``robots`` (either form) as a list of robot dicts."""
    if not isinstance(robots, dict):
        return list(robots)
    a = np.asarray(robots["attach_m"], dtype=np.float64)
    m = np.broadcast_to(np.asarray(robots.get("mass_kg", 0.0), dtype=np.float64), (len(a),))
    return [{"attach_m": [float(x), float(y)], "mass_kg": float(mi)} for (x, y), mi in zip(a, m)]


@overload
def at_points(points_m: Iterable[Sequence[float]], mass_kg: float | Sequence[float] = ...,
              as_arrays: Literal[False] = ...) -> list[dict]: ...
@overload
def at_points(points_m: Iterable[Sequence[float]], mass_kg: Any = ..., *,
              as_arrays: Literal[True]) -> dict[str, np.ndarray]: ...
def at_points(points_m: Iterable[Sequence[float]], mass_kg: Any = 0.0,
              as_arrays: bool = False) -> Any:
    """Robots at explicit body-frame points (m). ``mass_kg`` is one value or one per robot.
    ``as_arrays=True`` returns columns (see :func:`arrays`) instead of a list of dicts."""
    if as_arrays:
        a = np.asarray(points_m if isinstance(points_m, np.ndarray) else list(points_m), dtype=np.float64)
        return arrays(a.reshape(0, 2) if a.size == 0 else a, mass_kg)
    from .errors import ScenarioError, _number, _numbers, _rows

    pts = _rows("robots.attach_m", points_m, 2)
    if np.ndim(mass_kg) == 0:
        masses = [_number("robots.mass_kg", mass_kg)] * len(pts)
    else:
        masses = _numbers("robots.mass_kg", mass_kg)
    if len(masses) != len(pts):
        raise ScenarioError("robots", f"{len(pts)} points but {len(masses)} masses")
    return [{"attach_m": [x, y], "mass_kg": m} for (x, y), m in zip(pts, masses)]


@overload
def on_circle(n: int | None = ..., radius_m: float = ..., angles_deg: Sequence[float] | None = ...,
              mass_kg: float | Sequence[float] = ..., center_m: Sequence[float] = ...,
              as_arrays: Literal[False] = ...) -> list[dict]: ...
@overload
def on_circle(n: int | None = ..., radius_m: float = ..., angles_deg: Sequence[float] | None = ...,
              mass_kg: Any = ..., center_m: Sequence[float] = ..., *,
              as_arrays: Literal[True]) -> dict[str, np.ndarray]: ...
def on_circle(
    n: int | None = None,
    radius_m: float = 0.5,
    angles_deg: Sequence[float] | None = None,
    mass_kg: Any = 0.0,
    center_m: Sequence[float] = (0.0, 0.0),
    as_arrays: bool = False,
) -> Any:
    """Robots on a circle of ``radius_m`` about ``center_m``: at ``angles_deg`` (load frame,
    counter-clockwise from +x) or, without them, ``n`` robots equally spaced from angle 0.
    ``as_arrays=True`` returns columns (the same points to the last bit) instead of dicts."""
    from .errors import ScenarioError, _number, _numbers, _whole

    radius_m = _number("robots.radius_m", radius_m)
    if angles_deg is None:
        if n is None:
            raise ScenarioError("robots", "on_circle needs n or angles_deg")
        n = _whole("robots.n", n)
        angles_deg = [360.0 * i / n for i in range(n)]
    else:
        angles_deg = _numbers("robots.angles_deg", angles_deg)
        if n is not None and _whole("robots.n", n) != len(angles_deg):
            raise ScenarioError("robots.n", f"n = {n} but {len(angles_deg)} angles given")
    cx, cy = _numbers("robots.center_m", center_m, 2)
    # math, not numpy's vectorised cos/sin: both forms must give the very same points.
    pts = [(cx + radius_m * math.cos(math.radians(a)), cy + radius_m * math.sin(math.radians(a))) for a in angles_deg]
    return at_points(pts, mass_kg, as_arrays=True) if as_arrays else at_points(pts, mass_kg)


@overload
def on_arc(n: int, radius_m: float, start_deg: float, end_deg: float, mass_kg: float | Sequence[float] = ...,
           as_arrays: Literal[False] = ...) -> list[dict]: ...
@overload
def on_arc(n: int, radius_m: float, start_deg: float, end_deg: float, mass_kg: Any = ..., *,
           as_arrays: Literal[True]) -> dict[str, np.ndarray]: ...
def on_arc(n: int, radius_m: float, start_deg: float, end_deg: float, mass_kg: Any = 0.0,
           as_arrays: bool = False) -> Any:
    """``n`` robots equally spaced on an arc, both ends included (a clustered team)."""
    from .errors import _number, _whole

    n = _whole("robots.n", n)
    start_deg, end_deg = _number("robots.start_deg", start_deg), _number("robots.end_deg", end_deg)
    step = (end_deg - start_deg) / (n - 1) if n >= 2 else 0.0
    angles = [start_deg + i * step for i in range(n)]
    if as_arrays:
        return on_circle(angles_deg=angles, radius_m=radius_m, mass_kg=mass_kg, as_arrays=True)
    return on_circle(angles_deg=angles, radius_m=radius_m, mass_kg=mass_kg)


def Link(length_m: float, mass_kg: float, com_m: float | None = None, inertia_kg_m2: float | None = None,
         friction_n_m_s: float = 0.0) -> dict:
    """One arm link: joint to joint (or to the tool tip), its mass, its centre of mass on the
    link axis (default: the middle) and its inertia about that centre (default: a uniform rod,
    m l²/12), and the viscous friction of the joint that drives it."""
    from .errors import _number

    f = "robots.arm.links"
    length_m, mass_kg = _number(f"{f}.length_m", length_m), _number(f"{f}.mass_kg", mass_kg)
    com = length_m / 2.0 if com_m is None else _number(f"{f}.com_m", com_m)
    inertia = mass_kg * length_m ** 2 / 12.0 if inertia_kg_m2 is None else _number(f"{f}.inertia_kg_m2", inertia_kg_m2)
    return {"length_m": length_m, "mass_kg": mass_kg, "com_m": com,
            "inertia_kg_m2": inertia, "friction_n_m_s": _number(f"{f}.friction_n_m_s", friction_n_m_s)}


#: The reproduction's arm: three links of 0.5, 0.4, 0.2 m and 3, 2, 1 kg, joint friction 0.5 N·m·s.
DEFAULT_LINKS: tuple[dict, ...] = (Link(0.5, 3.0, friction_n_m_s=0.5), Link(0.4, 2.0, friction_n_m_s=0.5),
                                   Link(0.2, 1.0, friction_n_m_s=0.5))


def manipulators(n: int, grasp_radius_m: float = 0.2, base_radius_m: float = 1.0,
                 links: Sequence[dict] = DEFAULT_LINKS, base: str = "free", base_mass_kg: float = 20.0,
                 base_friction_n_s_m: float = 5.0, start_deg: float = 0.0) -> list[dict]:
    """``n`` planar mobile manipulators around the load: robot i grasps it at ``grasp_radius_m``
    from its centre, at angle start + 360° i/n (load frame), with its tool pointing at the centre;
    its base stands ``base_radius_m`` out along the same ray, facing the load. ``base`` is
    ``"free"`` (a holonomic base that translates) or ``"fixed"``. Bases are written in the world
    frame for a load starting at the origin with angle 0 (the scenario's default ``initial``);
    move them with the load if it starts elsewhere. The scenario places each arm on its grasp
    point by inverse kinematics and refuses one that cannot reach it."""
    from .errors import _number, _whole

    n = _whole("robots.n", n)
    grasp_radius_m, base_radius_m = _number("robots.grasp_radius_m", grasp_radius_m), _number("robots.base_radius_m", base_radius_m)
    base_mass_kg, base_friction_n_s_m = _number("robots.arm.base_mass_kg", base_mass_kg), _number("robots.arm.base_friction_n_s_m", base_friction_n_s_m)
    start_deg = _number("robots.start_deg", start_deg)
    out = []
    for i in range(n):
        a = math.radians(start_deg) + 2 * math.pi * i / n
        face = a + math.pi
        out.append({
            "attach_m": [grasp_radius_m * math.cos(a), grasp_radius_m * math.sin(a)],
            "arm": {"base": base, "base_m": [base_radius_m * math.cos(a), base_radius_m * math.sin(a)],
                    "base_angle_rad": face, "base_mass_kg": float(base_mass_kg),
                    "base_friction_n_s_m": float(base_friction_n_s_m), "links": [dict(l) for l in links],
                    "grasp_angle_rad": face},
        })
    return out
