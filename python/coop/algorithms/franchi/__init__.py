"""``franchi``: Franchi, Petitti & Rizzo — decentralized estimation of an unknown load from contact
velocities, then tracking — the builder, the noisy-velocity preset and the registry entry
(metrics and the truth beside the estimates in :mod:`.metrics`, figure in :mod:`.figure`, the
reproduction in :mod:`.paper`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ...errors import ScenarioError, _number, _numbers
from .._common import _given, _text
from .._registry import Entry, Paper, register


def Franchi(mode: str | None = None, v_des_m_s: Sequence[float] | None = None, omega_des_rad_s: float | None = None,
            k_v: float | None = None, k_w: float | None = None, phases: dict | None = None,
            excitation: dict | None = None, estimator: dict | None = None) -> dict:
    """Franchi, Petitti & Rizzo (slides in ``shared/papers``): each robot learns the unknown load
    (m, J, centre of mass, its own position relative to the contacts' centroid, ω, v_C) from its
    contact velocity, its own force and one-hop messages, through the identification
    ``phases`` (spin, inertia, observe, mass), then applies the partially decentralized law to
    track ``v_des_m_s`` and ``omega_des_rad_s``.

    ``mode="ideal"`` runs the same phases and law with the true values (the slides' baseline);
    ``"estimated"`` (the default) is fully decentralized. ``phases``, ``excitation`` and
    ``estimator`` override the defaults key by key (see ``docs/algorithms/franchi.md``);
    :data:`FRANCHI_NOISY` is the estimator tuning used for noisy velocities in the reproduction.
    Only the keys given are written: the core holds the defaults (k_v = k_w = 1,
    v_des = (0.2, 0) m/s, ω_des = 0)."""
    c = "algorithm.control"
    out: dict = {"kind": "franchi"}
    _given(out, "algorithm.mode", mode, _text)
    control: dict = {}
    _given(control, f"{c}.k_v", k_v, _number)
    _given(control, f"{c}.k_w", k_w, _number)
    _given(control, f"{c}.v_des_m_s", v_des_m_s, _numbers, 2)
    _given(control, f"{c}.omega_des_rad_s", omega_des_rad_s, _number)
    if control:
        out["control"] = control
    for key, section in (("phases", phases), ("excitation", excitation), ("estimator", estimator)):
        if section:
            if not isinstance(section, Mapping):
                raise ScenarioError(f"algorithm.{key}", f"must be a dict, got {type(section).__name__}")
            # Numbers as plain Python numbers (numpy's too); the rest (integer counts included)
            # as given, for the core to check.
            out[key] = {k: v.item() if isinstance(v, (np.generic, np.ndarray)) and np.ndim(v) == 0 else v
                        for k, v in section.items()}
    return out


#: Estimator and excitation settings for velocity noise of the order of 0.01 m/s: axis and ω
#: trackers that average over 0.2 s instead of trusting each sample (time constants, so the
#: same at any dt; ω̂ drives the forces, so a slower one would cost the tracking), a faster z_C
#: observer, a gate above the relative-velocity noise, and
#: twice the excitation. The defaults are tuned for exact measurements; these trade their
#: exactness (a small lag bias) for noise rejection.
FRANCHI_NOISY: dict[str, dict[str, float]] = {
    "estimator": {"axis_time_s": 0.2, "omega_time_s": 0.2},
    "excitation": {"inertia_torque_n_m": 0.1, "force_n": 2.0},
}


register(Entry(
    kind="franchi",
    metrics=f"{__name__}.metrics:summary",
    figure=f"{__name__}.figure:plot_franchi",
    points=f"{__name__}.metrics:estimated_com",
    points_label="estimates of C",
    papers=(Paper(
        name="franchi",
        title="Franchi, Petitti & Rizzo: estimation and tracking of an unknown load",
        reproduce=f"{__name__}.paper:reproduce",
        columns=("case", "m_rel_err", "J_rel_err", "S_rel_err", "z_i_err_m", "z_C_err_m", "omega_rms_rel_err",
                 "v_C_rms_rel_err", "track_v_rms_ideal", "track_v_rms_estimated", "track_w_rms_ideal",
                 "track_w_rms_estimated", "bytes_per_robot_step"),
    ),),
))
