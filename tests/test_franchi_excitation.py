"""franchi's excitation adapts to the load (``excitation.max_speed_m_s``, ``agent/amplitude.rs``).

The response to a fixed amplitude is inversely proportional to the load: the slides' rotating
force (1 N, 5 s) moves a 0.3 kg load's centroid on a circle of radius F/(m ω_f) = 2.7 m/s, through
the rest point (a peak of twice that). Scaled each period from the response the robots measure,
the centroid circles at up to half of ``max_speed_m_s`` (0.5 m/s by default), whatever m: the peak
of the load's speed (the circle, plus the spin's ω ‖z_C‖, plus what a phase change adds) stays
under 1 m/s — the bound issue 22 sets for every franchi run — and a heavy load is excited harder
than the slides' amplitude, not less.
"""

from __future__ import annotations

import numpy as np
import pytest

import coop
from coop.algorithms.franchi import paper


def _run(mass_kg: float, inertia_kg_m2: float, max_speed_m_s: float) -> coop.Result:
    sc = paper.scenario(6, 0.0, excitation={"max_speed_m_s": max_speed_m_s})
    sc = sc.replace(payload=coop.Payload.disc(0.6, mass_kg=mass_kg, inertia_kg_m2=inertia_kg_m2,
                                              com_offset_m=[-0.09, -0.07]),
                    duration_s=150.0, record=coop.Record(every=10, channels=["payload", "robots", "forces",
                                                                             "estimates", "truth"]))
    return coop.run(sc)


def _peak_speed(r: coop.Result) -> float:
    return float(np.linalg.norm(r.payload.twist[:, :2], axis=1).max())


@pytest.fixture(scope="module")
def light() -> tuple[coop.Result, coop.Result]:
    """A 0.3 kg disc (J = m r²/2 for r = 0.6 m), adapted and with the slides' fixed amplitudes."""
    return _run(0.3, 0.054, 0.5), _run(0.3, 0.054, 0.0)


def test_a_light_load_is_not_flung(light):
    adapted, fixed = light
    # The fixed amplitudes fling it (the check can fail): 2F/(m ω_f) = 5.3 m/s.
    assert _peak_speed(fixed) > 2.0
    assert _peak_speed(adapted) <= 1.0
    s = adapted.summary()
    assert s["valid_but_wrong"] == 0
    # It still identifies everything and reaches the task.
    valid = adapted.estimates["valid"][-1, :, 0].astype(int)
    assert ((valid & 30) == 30).all(), valid
    assert s["goal_reached"]


def test_a_heavy_load_is_excited_harder_than_the_slides_amplitude():
    """8 kg, J 2 kg·m²: the slides' 1 N moves the centroid at 0.02 m/s; scaled, the team's
    common force during the observe phase is larger, and the load still stays under the bound."""
    r = _run(8.0, 2.0, 0.5)
    phase = r.estimates["phase"][:, 0, 0]
    observe = phase == 2
    assert observe.any()
    # The team's net force (the sum of the robots' applied forces) while observing.
    net = np.linalg.norm(np.nansum(r.robots.force[observe], axis=1), axis=1)
    assert net.max() > 1.5, net.max()
    assert _peak_speed(r) <= 1.0
    assert r.summary()["valid_but_wrong"] == 0
