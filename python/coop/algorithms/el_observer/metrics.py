"""An el_observer run against the truth: the observer, reference, task and internal-wrench errors."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from ..._stats import settle_time


def el_observer_errors(res: Any) -> dict[str, np.ndarray]:
    """Time series of an ``el_observer`` run against the truth, each (T,) unless noted:

    - ``observer``: ‖x̃*‖ = (Σ_i Σ_j ‖x_j − ⁱx̂_j‖²)^½, x_j the true load point (centre of mass
      and angle; with exact grasp geometry every robot's x_j is that point);
    - ``reference``: max over robots of ‖ⁱζ − ζ_d‖ (ζ_d = σ̇_d + k_c σ_d; in the kinematic case
      σ_d = [σ₁,d; 0]);
    - ``centroid_m``: ‖p_C − σ₁,d‖ (position), ``task_vel``: ‖(v_C, ω) − σ̇₁,d‖;
    - ``task_m``: the position error of the task the case controls, from the robots' own
      (noisy) load-point readings: σ₁ (interaction) or [σ₁; σ₂] (kinematic); ``task_vec``
      (T, d) its components;
    - ``internal`` (T, n, 3): the true internal wrenches; ``internal_err`` (T, n): their
      distance to the desired ones.
    """
    from ... import arms

    sc = res.scenario
    alg = sc["algorithm"]
    n = res.n
    ref = alg["reference"]
    k_c = float(alg["gains"]["k_c"])
    pos_d, vel_d, _ = arms.reference(res)
    truth = arms.load_point(res)
    x_hat = res.estimates["x_hat"].reshape(len(res.t), n, n, 3)
    # Over the live robots: a crashed robot's probes read NaN (nansum and nanmean leave it out).
    observer = np.sqrt(np.nansum((x_hat - truth[:, None, None, :]) ** 2, axis=(1, 2, 3)))
    kinematic = alg["mode"] == "kinematic"
    m = 3 * n if kinematic else 3
    zeta_d = np.zeros((len(res.t), m))
    zeta_d[:, :3] = vel_d + k_c * pos_d
    zeta = res.estimates["zeta"][:, :, :m]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        reference = np.nanmax(np.linalg.norm(zeta - zeta_d[:, None, :], axis=2), axis=1)
    centroid = np.linalg.norm(res.payload.com - pos_d[:, :2], axis=1)
    twist = res.payload.twist
    task_vel = np.linalg.norm(twist - vel_d, axis=1)
    x = res.estimates["x"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        parts = [np.nanmean(x, axis=1)[:, :2] - pos_d[:, :2]]
    if kinematic:
        # The relative task between live robots only (a crashed robot's reading is NaN).
        parts.append(np.nan_to_num(np.diff(x[:, :, :2], axis=1)).reshape(len(res.t), -1))
    task_vec = np.concatenate(parts, axis=1)
    h_int = arms.internal_wrench(res)
    want = np.asarray(alg.get("internal_wrench_desired") or [[0.0, 0.0, 0.0]] * n, float)
    return {"observer": observer, "reference": reference, "centroid_m": centroid, "task_vel": task_vel,
            "task_m": np.linalg.norm(task_vec, axis=1), "task_vec": task_vec, "internal": h_int,
            "internal_err": np.linalg.norm(h_int - want[None], axis=2)}


def el_observer_metrics(res: Any, case: str) -> dict:
    """The reproduction's JSON row of one ``el_observer`` run (the issue's keys, then extras)."""
    from ... import arms

    e = el_observer_errors(res)
    last = arms.last_second(res)
    alg = res.scenario["algorithm"]
    want = alg.get("internal_wrench_desired")
    h_int = e["internal"][last]
    if want:
        d = np.asarray(want, float)
        norm = np.linalg.norm(d, axis=1)
        err = np.linalg.norm(h_int - d[None], axis=2).mean(axis=0)
        # A robot asked for no internal wrench has no relative error (None); its force is in
        # ``internal_force_final_n``.
        rel_list: list[float | None] = [float(e / m) if m > 0 else None for e, m in zip(err, norm)]
    else:
        rel_list = [None] * res.n
    q_std = float(res.scenario.get("noise", {}).get("joint_pos_std", 0.0))
    return {
        "case": case,
        "observer_err_final": float(e["observer"][last].mean()),
        "observer_err_peak": float(e["observer"].max()),
        # The mean error over the last second, then its norm: noise averages out of the mean.
        "task_err_final_m": float(np.linalg.norm(e["task_vec"][last].mean(axis=0))),
        "centroid_err_final_m": float(e["centroid_m"][last].mean()),
        "task_vel_err_final": float(e["task_vel"][last].mean()),
        "internal_force_rel_err_final": rel_list,
        "param_rel_err_final": arms.param_rel_err(res),
        "bytes_per_step": arms.bytes_per_step(res),
        "n": res.n,
        "internal_force_final_n": [float(v) for v in np.linalg.norm(h_int[..., :2], axis=2).mean(axis=0)],
        "reference_err_final": float(e["reference"][last].mean()),
        "reference_settle_s": settle_time(res.t, e["reference"], 1e-2),
        "observer_floor_per_joint_std": float(e["observer"][last].mean() / q_std) if q_std > 0 else None,
        "kappa_peak": float(np.nanmax(res.estimates["kappa"])),
        "warnings": list(res.warnings),
    }


def summary(res: Any) -> dict:
    """The el_observer metrics of a run (:func:`el_observer_metrics`, without its warnings); empty when the channels it
    needs were not recorded."""
    if not ("x_hat" in res.estimates and "wrench" in vars(res.arms)
            and "pos" in vars(res.robots) and "twist" in vars(res.payload)):
        return {}
    out: dict[str, Any] = {}
    em = el_observer_metrics(res, res.scenario["algorithm"]["mode"])
    em.pop("warnings")
    out.update(em)
    return out


def load_point_readings(res: Any) -> np.ndarray | None:
    """Each robot's reading of the load point's position from its own joints and grasp, the
    first two components of the probe ``x``, (T, n, 2), world frame (m); None when ``x`` was
    not recorded (the animation's layer)."""
    if "x" not in res.estimates:
        return None
    return np.asarray(res.estimates["x"])[..., :2]
