"""A Force-ANTS run measured: how fast the followers' forces agree (against the rate the law
predicts), how well they align with the leader's, how much they amplify it, and where the load
goes."""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

from ..._stats import fit_decay_rate, settle_time


def _alg(res: Any) -> dict:
    return res.scenario["algorithm"]


def forces(res: Any) -> tuple[np.ndarray, np.ndarray]:
    """(leader's force (T, 2), followers' forces (T, n − 1, 2)), as the robots applied them."""
    f = res.estimates["force"]
    leader = int(_alg(res)["leader"])
    mask = np.arange(res.n) != leader
    return f[:, leader, :], f[:, mask, :]


def disagreement(res: Any) -> np.ndarray:
    """(T,) max over live followers of ‖f_i − f̄‖ (N), f̄ the live followers' mean force (the
    consensus leader runs the same law but sits u/(γ N) off the others by design while it
    steers; a crashed robot's force reads NaN and is left out). NaN once no follower lives."""
    _, f = forces(res)
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(f, axis=1, keepdims=True)
        return np.nanmax(np.linalg.norm(f - mean, axis=2), axis=1)


def alignment_deg(res: Any) -> np.ndarray:
    """(T,) the largest angle between a follower's force and the leader's (degrees; NaN while
    either is zero)."""
    fl, f = forces(res)
    dot = (f * fl[:, None, :]).sum(axis=2)
    cross = f[..., 0] * fl[:, None, 1] - f[..., 1] * fl[:, None, 0]
    with np.errstate(invalid="ignore"):
        ang = np.degrees(np.abs(np.arctan2(cross, dot)))
        zero = (np.linalg.norm(f, axis=2) == 0) | (np.linalg.norm(fl, axis=1) == 0)[:, None]
        ang[zero] = np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        # The live followers (a crashed one's force is NaN).
        return np.nanmax(ang, axis=1)


def predicted_sync_rate(res: Any) -> float:
    """The rate (1/s) at which the law makes the followers' forces agree, sampled at dt: the
    consensus shrinks their disagreement by 1 − γ N dt per step, the kinematic law by e^(−dt/τ)."""
    a = _alg(res)
    dt = float(res.scenario["dt_s"])
    if a["law"] == "consensus":
        return -math.log1p(-float(a["sync_gain_per_s"]) * res.n * dt) / dt
    tau = float(a["follower_time_s"])
    return 1.0 / tau if tau > 0 else float("inf")


def predicted_speed(res: Any) -> float:
    """The load's steady speed, translation only: consensus — the leader's steering integrates
    its velocity error into the team's force, so v → ‖v_des‖ (without steering, the speed the
    starting forces give, NaN); kinematic — the followers add (N − 1) F̄ along the motion,
    (N − 1) F̄ + k_L (‖v_des‖ − v) = c v (NaN without viscous friction)."""
    a = _alg(res)
    c = float(res.scenario["friction"]["viscous_n_s_per_m"])
    v_des = float(np.linalg.norm(a["v_des_m_s"]))
    if a["law"] == "consensus":
        return v_des if float(a["steer_gain_n_per_m"]) > 0 else float("nan")
    k = float(a["leader_gain_n_s_m"])
    if c + k <= 0:
        return float("nan")
    return ((res.n - 1) * float(a["follower_force_n"]) + k * v_des) / (c + k)


def sync_fit(t: np.ndarray, d: np.ndarray) -> tuple[float, tuple[float, float]]:
    """The rate of agreement: the fit of ln d over its first two decades (samples with d/d₀ in
    [10⁻², 0.5], d₀ its start; past two decades a turning load's lever-arm bias, noise, or a
    crash's transient sets the floor it settles on, reported as ``disagreement_final_rel``).
    When that fit is not a decay — the followers start together (d₀ = 0) and the load's turning
    pulls them apart first, or the disagreement rises into the band again later (the survivors
    of a crash turning the load) — it fits the first fall only: from the start (or the peak,
    when d₀ = 0) to the first sample two decades down (or the lowest level reached, which must
    be below 0.1 of the start), at least 10 samples. NaN when the forces never synchronised."""
    nan = (float("nan"), (float("nan"), float("nan")))
    if d[0] > 0:
        rate, window = fit_decay_rate(t, d, lo=1e-2, hi=0.5)
        if rate > 0:
            return rate, window
    if not np.isfinite(d).any() or np.nanmax(d) <= 0:
        return nan
    p = 0 if d[0] > 0 else int(np.nanargmax(d))
    below = np.nonzero(d[p:] <= 1e-2 * d[p])[0]
    end = p + (int(below[0]) if len(below) else int(np.nanargmin(d[p:])))
    tt, dd = t[p : end + 1], d[p : end + 1]
    if not dd[-1] < 0.1 * dd[0]:
        return nan
    rate, window = fit_decay_rate(tt, dd, lo=max(dd[-1] / dd[0], 1e-16), hi=0.5)
    return (rate, window) if rate > 0 else nan


def _alive(res: Any) -> np.ndarray:
    """(T, n) whether each robot is alive (every robot when the channel was not recorded)."""
    alive = getattr(res.robots, "alive", None)
    return np.asarray(alive, bool) if alive is not None else np.ones((len(res.t), res.n), bool)


def summary(res: Any) -> dict:
    """The headline numbers of a run; empty when the forces or the payload were not recorded."""
    if "force" not in res.estimates or "twist" not in vars(res.payload):
        return {}
    t = res.t
    d = disagreement(res)
    rate, window = sync_fit(t, d)
    fl, f = forces(res)
    align = alignment_deg(res)
    # The live robots' total (a crashed robot pushes nothing; its probe reads NaN).
    total = np.linalg.norm(np.nan_to_num(fl[-1]) + np.nansum(f[-1], axis=0))
    peak = float(np.nanmax(d)) if np.isfinite(d).any() else float("nan")
    alive = _alive(res)
    theta = res.payload.pose[:, 2] - res.payload.pose[0, 2]
    v = res.payload.twist[-1, :2]
    a = _alg(res)
    v_des = np.asarray(a["v_des_m_s"], float)
    heading = math.degrees(math.atan2(v[1], v[0]) - math.atan2(v_des[1], v_des[0]))
    return {
        "law": a["law"],
        "sync_rate_per_s": rate,
        "sync_rate_predicted_per_s": predicted_sync_rate(res),
        "sync_fit_window_s": list(window),
        "disagreement_final_rel": float(d[-1] / peak) if peak > 0 else float("nan"),
        "align_time_s": settle_time(t, np.nan_to_num(align, nan=180.0), 1.0),
        "alignment_final_deg": float(align[-1]),
        "amplification": float(total / np.linalg.norm(fl[-1])) if np.linalg.norm(fl[-1]) > 0 else float("nan"),
        "speed_m_s": float(np.linalg.norm(v)),
        "speed_predicted_m_s": predicted_speed(res),
        "heading_err_deg": float((heading + 180.0) % 360.0 - 180.0),
        "rotation_deg": float(np.degrees(np.max(np.abs(theta)))),
        "bytes_per_robot_step": float(np.mean(res.network.bytes_per_robot_step())),
        "robots_alive": int(alive[-1].sum()),
        "robots_stopped": int(np.nansum(res.estimates["stopped"][-1])) if "stopped" in res.estimates else 0,
        "count_final": _count(res, alive[-1]),
    }


def _count(res: Any, alive: np.ndarray) -> float:
    """The team size the live robots count at the end (the smallest; NaN without the probe)."""
    if "count" not in res.estimates or not alive.any():
        return float("nan")
    return float(np.nanmin(res.estimates["count"][-1, alive, 0]))
