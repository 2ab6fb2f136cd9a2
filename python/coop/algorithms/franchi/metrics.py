"""A franchi run against the truth: the plant's true value of every quantity a robot estimates,
the phase times, the errors and the reproduction's figures."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...errors import NotRecorded

from ..._stats import ratio as _ratio
from ..._stats import rms as _rms
from ..._stats import worst as _worst


#: The phase codes of the ``phase`` probe.
FRANCHI_PHASES = ("spin", "inertia", "observe", "mass", "track")


#: The ``phase`` probe's value while a team re-converges after a membership change.
FRANCHI_SETTLE = 5


#: Every ``valid`` bit (kinematics, Σ‖z_i‖², J, z_C, m, tracking).
FRANCHI_VALID_ALL = 63


@dataclass(frozen=True)
class FranchiTruth:
    """The plant's true values of every quantity a franchi robot estimates, per sample (and
    per robot where it is per robot), in the estimates' units and frames."""

    t: np.ndarray
    m_kg: float
    J_kg_m2: float
    S_m2: np.ndarray  #: (T,) Σ‖z_i‖² over the robots alive
    z_i: np.ndarray  #: (T, n, 2) p_Ci − p_G
    z_c: np.ndarray  #: (T, 2) p_G − p_C
    omega: np.ndarray  #: (T,)
    v_c: np.ndarray  #: (T, 2)
    n_alive: np.ndarray  #: (T,)


def franchi_truth(res: Any) -> FranchiTruth:
    """The truth beside a franchi result's estimates, as the core computed it from the world it
    integrates (channel ``truth``, recorded by default)."""
    tr = getattr(res, "truth", {})
    if "z_i" not in tr:
        raise NotRecorded("the franchi truth was not recorded: add 'truth' to the scenario's record.channels")
    return FranchiTruth(t=res.t, m_kg=float(tr["m"][0]), J_kg_m2=float(tr["J"][0]), S_m2=tr["S"][:, 0],
                        z_i=tr["z_i"], z_c=tr["z_c"], omega=tr["omega"][:, 0], v_c=tr["v_c"],
                        n_alive=tr["n"][:, 0].astype(int))


def franchi_phase_times(res: Any) -> dict[str, float]:
    """Start time of each phase (s): read off the robots' ``phase`` probes (the last time the live
    robots entered the phase: phases extend as the team needs, and repeat after a membership
    change), from the scenario's plan where the probes were not recorded or differ from it only
    in phases never reached."""
    ph = res.scenario["algorithm"]["phases"]
    out, t = {}, 0.0
    for name in FRANCHI_PHASES[:-1]:
        out[name] = t
        t += float(ph[f"{name}_s"])
    out["track"] = t
    phase = res.estimates.get("phase") if hasattr(res, "estimates") else None
    if phase is not None and phase.size:
        alive = res.robots.alive
        p = np.where(alive, phase[..., 0], np.nan)
        for i, name in enumerate(FRANCHI_PHASES):
            # Samples at which every live robot is in phase i, the one before not.
            inside = np.all((p == i) | np.isnan(p), axis=1) & np.any(p == i, axis=1)
            starts = np.flatnonzero(inside & ~np.r_[False, inside[:-1]])
            if starts.size:
                out[name] = float(res.t[starts[-1]])
            elif name == "track":
                out[name] = float("inf")
    return out


def franchi_errors(res: Any) -> dict[str, np.ndarray]:
    """Every estimate's error against the truth, per sample and robot, (T, n): relative for m,
    J and S; metres for z_i and z_C; rad/s for ω; m/s for v_C. NaN where a robot has no
    estimate yet."""
    tr = franchi_truth(res)
    e = res.estimates
    return {
        "m_rel": np.abs(e["m"][..., 0] / tr.m_kg - 1.0),
        "J_rel": np.abs(e["J"][..., 0] / tr.J_kg_m2 - 1.0),
        "S_rel": np.abs(e["S"][..., 0] / tr.S_m2[:, None] - 1.0),
        "z_i_m": np.linalg.norm(e["z_i"] - tr.z_i, axis=2),
        "z_c_m": np.linalg.norm(e["z_c"] - tr.z_c[:, None, :], axis=2),
        "omega": np.abs(e["omega"][..., 0] - tr.omega[:, None]),
        "v_c": np.linalg.norm(e["v_c"] - tr.v_c[:, None, :], axis=2),
    }


def franchi_tracking_rms(res: Any, after_s: float = 5.0) -> tuple[float, float]:
    """RMS of ‖v_C − v_C^d‖ (m/s) and |ω − ω^d| (rad/s) over the tracking phase after its
    first ``after_s`` seconds."""
    c = res.scenario["algorithm"]["control"]
    k = res.t >= franchi_phase_times(res)["track"] + after_s - 1e-9
    tw = res.payload.twist[k]
    dv = tw[:, :2] - np.asarray(c["v_des_m_s"], dtype=float)
    dw = tw[:, 2] - float(c["omega_des_rad_s"])
    return _rms(np.linalg.norm(dv, axis=1)), _rms(dw)


def franchi_metrics(est: Any, ideal: Any | None = None) -> dict:
    """The issue's figures for one estimated run (and its ideal twin): constant estimates at the
    end of identification (they are frozen then), time-varying ones as RMS over its last
    second, tracking after the first 5 s of the tracking phase."""
    t_track = franchi_phase_times(est)["track"]
    err = franchi_errors(est)
    tr = franchi_truth(est)
    # The last sample of identification (or of the run, if it ended earlier).
    k_end = max(int(np.searchsorted(est.t, t_track - 1e-9)) - 1, 0)
    alive = est.robots.alive[k_end]
    last = (est.t >= min(t_track, est.t[-1]) - 1.0 - 1e-9) & (est.t < t_track - 1e-9)
    w_rms = _rms(tr.omega[last])
    v_rms = _rms(np.linalg.norm(tr.v_c[last], axis=1))
    with np.errstate(invalid="ignore", divide="ignore"):
        out: dict[str, Any] = {
            "m_rel_err": _worst(err["m_rel"][k_end], alive),
            "J_rel_err": _worst(err["J_rel"][k_end], alive),
            "S_rel_err": _worst(err["S_rel"][k_end], alive),
            "z_i_err_m": _worst(err["z_i_m"][k_end], alive),
            "z_C_err_m": _worst(err["z_c_m"][k_end], alive),
            "omega_rms_rel_err": _ratio(_rms(err["omega"][last][:, alive]), w_rms),
            "v_C_rms_rel_err": _ratio(_rms(err["v_c"][last][:, alive]), v_rms),
        }
    v_e, w_e = franchi_tracking_rms(est)
    if ideal is not None:
        v_i, w_i = franchi_tracking_rms(ideal)
        out.update(track_v_rms_ideal=v_i, track_v_rms_estimated=v_e, track_w_rms_ideal=w_i, track_w_rms_estimated=w_e)
    else:
        out.update(track_v_rms_estimated=v_e, track_w_rms_estimated=w_e)
    valid_end = est.estimates["valid"][-1, :, 0]
    alive_end = est.robots.alive[-1]
    out["robots_alive"] = int(alive_end.sum())
    # Live robots at the end of the run without every estimate valid.
    out["robots_invalid"] = int(np.sum(alive_end & (np.nan_to_num(valid_end) != FRANCHI_VALID_ALL)))
    out["bytes_per_robot_step"] = float(np.mean(est.network.bytes_per_robot_step()))
    out["warnings"] = list(est.warnings)
    return out


def summary(res: Any) -> dict:
    """The franchi metrics of a run (:func:`franchi_metrics`, without its warnings); empty when the channels it
    needs were not recorded."""
    if not ("m" in res.estimates and "pos" in vars(res.robots) and "twist" in vars(res.payload)):
        return {}
    out: dict[str, Any] = {}
    fm = franchi_metrics(res)
    fm.pop("warnings")
    out.update(fm)
    return out


def estimated_com(res: Any) -> np.ndarray | None:
    """Where each robot's estimates put the centre of mass C, (T, n, 2), world frame (m):
    p_C = p_G − z_C = p_Ci − ẑ_i − ẑ_C (NaN until both are formed, and for crashed robots).
    None when the probes ``z_i`` and ``z_c`` were not recorded (the animation's layer)."""
    e = res.estimates
    if "z_i" not in e or "z_c" not in e:
        return None
    return np.asarray(res.robots.pos) - e["z_i"] - e["z_c"]
