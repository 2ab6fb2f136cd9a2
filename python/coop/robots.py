"""Where robots hold the payload. Each builder returns a list of robot dicts
(``attach_m`` in the payload's body frame, origin at its geometric centre, and ``mass_kg``)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence


def at_points(points_m: Iterable[Sequence[float]], mass_kg: float | Sequence[float] = 0.0) -> list[dict]:
    """Robots at explicit body-frame points (m). ``mass_kg`` is one value or one per robot."""
    pts = [(float(p[0]), float(p[1])) for p in points_m]
    masses = [float(mass_kg)] * len(pts) if isinstance(mass_kg, (int, float)) else [float(m) for m in mass_kg]
    if len(masses) != len(pts):
        from .errors import ScenarioError

        raise ScenarioError("robots", f"{len(pts)} points but {len(masses)} masses")
    return [{"attach_m": [x, y], "mass_kg": m} for (x, y), m in zip(pts, masses)]


def on_circle(
    n: int | None = None,
    radius_m: float = 0.5,
    angles_deg: Sequence[float] | None = None,
    mass_kg: float | Sequence[float] = 0.0,
    center_m: Sequence[float] = (0.0, 0.0),
) -> list[dict]:
    """Robots on a circle of ``radius_m`` about ``center_m``: at ``angles_deg`` (load frame,
    counter-clockwise from +x) or, without them, ``n`` robots equally spaced from angle 0."""
    if angles_deg is None:
        if n is None:
            raise TypeError("on_circle needs n or angles_deg")
        angles_deg = [360.0 * i / n for i in range(n)]
    elif n is not None and n != len(angles_deg):
        raise TypeError(f"n = {n} but {len(angles_deg)} angles given")
    cx, cy = center_m
    pts = [(cx + radius_m * math.cos(math.radians(a)), cy + radius_m * math.sin(math.radians(a))) for a in angles_deg]
    return at_points(pts, mass_kg)


def on_arc(n: int, radius_m: float, start_deg: float, end_deg: float, mass_kg: float | Sequence[float] = 0.0) -> list[dict]:
    """``n`` robots equally spaced on an arc, both ends included (a clustered team)."""
    if n < 2:
        return on_circle(angles_deg=[start_deg] * n, radius_m=radius_m, mass_kg=mass_kg)
    step = (end_deg - start_deg) / (n - 1)
    return on_circle(angles_deg=[start_deg + i * step for i in range(n)], radius_m=radius_m, mass_kg=mass_kg)


def Link(length_m: float, mass_kg: float, com_m: float | None = None, inertia_kg_m2: float | None = None,
         friction_n_m_s: float = 0.0) -> dict:
    """One arm link: joint to joint (or to the tool tip), its mass, its centre of mass on the
    link axis (default: the middle) and its inertia about that centre (default: a uniform rod,
    m l²/12), and the viscous friction of the joint that drives it."""
    com = length_m / 2.0 if com_m is None else com_m
    inertia = mass_kg * length_m ** 2 / 12.0 if inertia_kg_m2 is None else inertia_kg_m2
    return {"length_m": float(length_m), "mass_kg": float(mass_kg), "com_m": float(com),
            "inertia_kg_m2": float(inertia), "friction_n_m_s": float(friction_n_m_s)}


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
