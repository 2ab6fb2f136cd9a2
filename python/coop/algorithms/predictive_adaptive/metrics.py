"""A predictive_adaptive run against the truth, with the keys of the el_observer metrics."""

from __future__ import annotations

from typing import Any

import numpy as np


def predictive_adaptive_metrics(res: Any, case: str) -> dict:
    """The reproduction's JSON row of one ``predictive_adaptive`` run, with the same keys as
    :func:`el_observer_metrics`. The controller has no team-state observer: its "observer" is
    the coordinator's estimate z of the load pose (from every robot's tool reading) against the
    truth. The task is the load's body-frame origin against the reference."""
    from ... import arms

    alg = res.scenario["algorithm"]
    c = int(alg["coordinator"])
    last = arms.last_second(res)
    pos_d, vel_d, _ = arms.reference(res)
    pose = res.payload.pose
    z = res.estimates["z"][:, c, :]
    observer = np.linalg.norm(z - pose, axis=1)
    task_vec = pose[:, :2] - pos_d[:, :2]
    centroid = np.linalg.norm(res.payload.com - pos_d[:, :2], axis=1)
    task_vel = np.linalg.norm(res.payload.twist - vel_d, axis=1)
    # The targets are in the load's frame, moments about its origin O: compare there.
    h_int = arms.internal_wrench(res, about="origin")[last]
    want = alg.get("internal_wrench_desired")
    if want:
        th = pose[last, 2]
        d = np.asarray(want, float)[None].repeat(len(last), axis=0)
        cs, sn = np.cos(th)[:, None], np.sin(th)[:, None]
        d_world = np.stack([cs * d[..., 0] - sn * d[..., 1], sn * d[..., 0] + cs * d[..., 1], d[..., 2]], axis=2)
        norm = np.linalg.norm(d_world, axis=2).mean(axis=0)
        err = np.linalg.norm(h_int - d_world, axis=2).mean(axis=0)
        rel_list: list[float | None] = [float(e / m) if m > 0 else None for e, m in zip(err, norm)]
    else:
        rel_list = [None] * res.n
    shape = res.scenario["payload"]
    m_true = float(res.meta["total_mass_kg"])
    com = np.asarray(shape.get("com_offset_m", [0.0, 0.0]), float)
    i_o = float(res.meta["total_inertia_kg_m2"]) + m_true * float(com @ com)
    p2_true = np.array([m_true, m_true * com[0], m_true * com[1], i_o])
    p2 = res.estimates["p2_hat"][-1, c, :]
    return {
        "case": case,
        "observer_err_final": float(observer[last].mean()),
        "observer_err_peak": float(observer.max()),
        "task_err_final_m": float(np.linalg.norm(task_vec[last].mean(axis=0))),
        "centroid_err_final_m": float(centroid[last].mean()),
        "task_vel_err_final": float(task_vel[last].mean()),
        "internal_force_rel_err_final": rel_list,
        "param_rel_err_final": arms.param_rel_err(res),
        "bytes_per_step": arms.bytes_per_step(res),
        "n": res.n,
        "internal_force_final_n": [float(v) for v in np.linalg.norm(h_int[..., :2], axis=2).mean(axis=0)],
        "load_param_rel_err_final": float(np.linalg.norm(p2 - p2_true) / np.linalg.norm(p2_true)),
        "task_err_peak_m": float(np.linalg.norm(task_vec, axis=1).max()),
        "delay_steps": float(np.nanmax(res.estimates["delay_steps"])),
        "warnings": list(res.warnings),
    }


def summary(res: Any) -> dict:
    """The predictive_adaptive metrics of a run (:func:`predictive_adaptive_metrics`, without its warnings); empty when the channels it
    needs were not recorded."""
    if not ("z" in res.estimates and "wrench" in vars(res.arms)
            and "pos" in vars(res.robots) and "twist" in vars(res.payload)):
        return {}
    out: dict[str, Any] = {}
    pm = predictive_adaptive_metrics(res, "run")
    pm.pop("warnings")
    out.update(pm)
    return out
