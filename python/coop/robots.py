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
