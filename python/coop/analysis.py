"""Analysis of results: the paper's closed-loop quantities and the measured counterparts.

:func:`berman` wraps the Rust implementation of Farivarnejad & Berman's analysis (eqs. 1, 7,
12–13, 18, 26, 28–29); :func:`transport_metrics` measures θ_o, ω_o, the drift d of the
system's centre of mass from the desired path, s_x, s_y and V (eq. 9) from a result."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _coop
from .robots import as_list


def berman_geometry(scenario: dict, theta_o_rad: float = 0.0) -> dict:
    """The geometry dict of a transport_pi scenario, for :func:`berman`."""
    p = scenario["payload"]
    robots = as_list(scenario["robots"])
    if p.get("mass_kg") is None or p.get("inertia_kg_m2") is None:
        norm = _coop.normalize(scenario)
        p = norm["payload"]
    return {
        "load_mass_kg": p["mass_kg"],
        "load_inertia_kg_m2": p["inertia_kg_m2"],
        "load_com_in_body": list(p.get("com_offset_m", [0.0, 0.0])),
        "robot_attach_in_body": [list(r["attach_m"]) for r in robots],
        "robot_mass_kg": [float(r.get("mass_kg", 0.0)) for r in robots],
        "k": scenario["algorithm"]["k"],
        "theta_o_rad": theta_o_rad,
        "dt_s": scenario["dt_s"],
    }


def berman(scenario: dict | Any, theta_o_rad: float = 0.0) -> dict:
    """c_t, c_r, ξ, f_s, f_c, r_g, r_c, eig Q, λ_min(Q), ε (26), ε (29) and the decay rates of
    V we derive, for a transport_pi scenario (dict or Scenario)."""
    d = scenario.to_dict() if hasattr(scenario, "to_dict") else scenario
    return _coop.berman_analysis(berman_geometry(d, theta_o_rad))


def linear_V(scenario: dict | Any, steps: int, dt_s: float | None = None) -> np.ndarray:
    """V (eq. 9) of the closed loop (6) linearised about the start (θ_o frozen at its initial
    value, so f_s and f_c are constant), sampled like the simulation: the force is held over
    each step, so z_{k+1} = (I − dt P⁻¹A) z_k with z = (s_x, s_y, ω), P = diag(m, m, I) and

        A = [[c_t, 0, −k f_s], [0, c_t, k f_c], [−k f_s, k f_c, c_r]]

    (m ż = −A z is eq. (6) written for z; A has the eigenvalues of Q, eq. 13). Starts from rest
    relative to the target: z_0 = (−v_des, 0, 0) in the target frame. Returns V_0 … V_steps."""
    d = scenario.to_dict() if hasattr(scenario, "to_dict") else scenario
    dt = float(d["dt_s"] if dt_s is None else dt_s)
    a = berman(d, theta_o_rad=float(d.get("initial", {}).get("pose", [0, 0, 0])[2]))
    alg = d["algorithm"]
    k = float(alg["k"])
    v_des = np.asarray(alg["v_des_m_s"], dtype=float)
    speed = float(np.linalg.norm(v_des))
    # f_s, f_c are world-frame sums; express them in the target frame (x along v_des).
    ang = math.atan2(v_des[1], v_des[0]) if speed > 0 else 0.0
    c, s_ = math.cos(ang), math.sin(ang)
    f_c, f_s = c * a["f_c"] + s_ * a["f_s"], -s_ * a["f_c"] + c * a["f_s"]
    A = np.array([[a["c_t"], 0.0, -k * f_s], [0.0, a["c_t"], k * f_c], [-k * f_s, k * f_c, a["c_r"]]])
    p_sqrt = np.sqrt(np.array([a["m_kg"], a["m_kg"], a["i_kg_m2"]]))
    S = np.eye(3) - dt * (A / p_sqrt[:, None] / p_sqrt[None, :])  # P^½ M P^-½, symmetric
    lam, U = np.linalg.eigh(S)
    tw = d.get("initial", {}).get("twist", [0.0, 0.0, 0.0])
    z0 = np.array([c * tw[0] + s_ * tw[1] - speed, -s_ * tw[0] + c * tw[1], tw[2]])
    coef = U.T @ (p_sqrt * z0)
    kk = np.arange(steps + 1)[:, None]
    modes = coef[None, :] * np.power(lam[None, :], kk)
    return 0.5 * np.sum(modes**2, axis=1)


def fit_decay_rate(t: np.ndarray, v: np.ndarray, lo: float = 1e-16, hi: float = 1e-4) -> tuple[float, tuple[float, float]]:
    """−slope of a least-squares line through ln V over the samples with V/V(0) in [lo, hi]:
    past the nonlinear transient, above the rounding floor. Returns (rate, (t_start, t_end))."""
    v0 = v[0]
    m = (v <= hi * v0) & (v >= lo * v0) & (v > 0)
    if m.sum() < 10:
        return float("nan"), (float("nan"), float("nan"))
    slope = np.polyfit(t[m], np.log(v[m]), 1)[0]
    return float(-slope), (float(t[m][0]), float(t[m][-1]))


@dataclass(frozen=True)
class TransportSeries:
    """A transport run in the paper's variables, one value per sample."""

    t: np.ndarray
    theta: np.ndarray  #: θ_o − θ_o(0), rad
    omega: np.ndarray  #: ω_o, rad/s
    drift: np.ndarray  #: d, signed distance of the system's centre of mass from the desired path, m
    s_x: np.ndarray  #: velocity error along the target direction, m/s
    s_y: np.ndarray  #: velocity across it, m/s
    V: np.ndarray  #: eq. (9), J
    m_kg: float
    i_kg_m2: float


def transport_metrics(res: Any) -> TransportSeries:
    """Time series of a transport run in the paper's variables. The target direction is that
    of v_des; the desired path is the line through the system's initial centre of mass along it."""
    v_des = np.asarray(res.scenario["algorithm"]["v_des_m_s"], dtype=float)
    speed = float(np.linalg.norm(v_des))
    e_x = v_des / speed if speed > 0 else np.array([1.0, 0.0])
    e_y = np.array([-e_x[1], e_x[0]])
    com = res.payload.com
    tw = res.payload.twist
    theta = res.payload.pose[:, 2] - res.payload.pose[0, 2]
    s_x = tw[:, :2] @ e_x - speed
    s_y = tw[:, :2] @ e_y
    omega = tw[:, 2]
    drift = (com - com[0]) @ e_y
    m = float(res.meta["total_mass_kg"])
    inertia = float(res.meta["total_inertia_kg_m2"])
    V = 0.5 * m * (s_x**2 + s_y**2) + 0.5 * inertia * omega**2
    return TransportSeries(t=res.t, theta=theta, omega=omega, drift=drift, s_x=s_x, s_y=s_y, V=V, m_kg=m, i_kg_m2=inertia)


def summary(res: Any) -> dict:
    """Headline numbers of a run, JSON-ready."""
    out: dict[str, Any] = {
        "name": res.scenario.get("name", ""),
        "algorithm": res.algorithm,
        "n": res.n,
        "duration_s": float(res.t[-1]),
        "samples": int(len(res.t)),
        "bytes_sent_per_robot_step_mean": float(np.mean(res.network.bytes_per_robot_step())),
        "msgs_dropped": int(res.network.msgs_dropped.sum()),
        "agent_state_bytes_max": int(res.state_bytes.max()) if len(res.state_bytes) else 0,
        "warnings": res.warnings,
    }
    if res.algorithm == "transport_pi" and hasattr(res.payload, "twist") and "twist" in vars(res.payload):
        m = transport_metrics(res)
        rate, window = fit_decay_rate(m.t, m.V)
        out.update({
            "rotation_deg": float(np.degrees(np.max(np.abs(m.theta)))),
            "max_drift_m": float(np.max(np.abs(m.drift))),
            "final_drift_m": float(abs(m.drift[-1])),
            "final_speed_error_m_s": float(math.hypot(m.s_x[-1], m.s_y[-1])),
            "decay_rate_V_measured": rate,
            "decay_fit_window_s": list(window),
        })
    if res.algorithm == "franchi" and "m" in res.estimates and "pos" in vars(res.robots) and "twist" in vars(res.payload):
        fm = franchi_metrics(res)
        fm.pop("warnings")
        out.update(fm)
    if (res.algorithm == "el_observer" and "x_hat" in res.estimates and "wrench" in vars(res.arms)
            and "pos" in vars(res.robots) and "twist" in vars(res.payload)):
        em = el_observer_metrics(res, res.scenario["algorithm"]["mode"])
        em.pop("warnings")
        out.update(em)
    if (res.algorithm == "predictive_adaptive" and "z" in res.estimates and "wrench" in vars(res.arms)
            and "pos" in vars(res.robots) and "twist" in vars(res.payload)):
        pm = predictive_adaptive_metrics(res, "run")
        pm.pop("warnings")
        out.update(pm)
    if res.algorithm == "consensus" and "x" in res.estimates:
        x = res.estimates["x"][-1, :, 0]
        x = x[~np.isnan(x)]
        out.update({"final_spread": float(x.max() - x.min()) if len(x) else float("nan"),
                    "final_mean": float(x.mean()) if len(x) else float("nan")})
    return out


# --- franchi -------------------------------------------------------------------------------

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
    """The truth beside a franchi result's estimates (needs the payload and robots channels)."""
    pos = res.robots.pos
    alive = res.robots.alive
    w = alive[..., None].astype(float)
    n_alive = alive.sum(axis=1)
    g = (pos * w).sum(axis=1) / np.maximum(n_alive, 1)[:, None]
    z_i = pos - g[:, None, :]
    S = ((z_i**2).sum(axis=2) * alive).sum(axis=1)
    return FranchiTruth(t=res.t, m_kg=float(res.meta["total_mass_kg"]), J_kg_m2=float(res.meta["total_inertia_kg_m2"]),
                        S_m2=S, z_i=z_i, z_c=g - res.payload.com, omega=res.payload.twist[:, 2],
                        v_c=res.payload.twist[:, :2], n_alive=n_alive)


def franchi_phase_times(res: Any) -> dict[str, float]:
    """Start time of each phase (s): from the scenario, except where the robots re-scheduled
    identification after a membership change (a crash), where it is read off their ``phase``
    probes (the last time the live robots entered the phase)."""
    ph = res.scenario["algorithm"]["phases"]
    out, t = {}, 0.0
    for name in FRANCHI_PHASES[:-1]:
        out[name] = t
        t += float(ph[f"{name}_s"])
    out["track"] = t
    phase = res.estimates.get("phase") if hasattr(res, "estimates") else None
    if phase is not None and phase.size and np.nanmax(phase) == FRANCHI_SETTLE:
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


def _rms(a: np.ndarray) -> float:
    """Root mean square; NaN for no samples (a run that ended before the window)."""
    return float(np.sqrt(np.mean(a**2))) if a.size else float("nan")


def _ratio(a: float, b: float) -> float:
    return a / b if b > 0 else float("nan")


def _worst(a: np.ndarray, alive: np.ndarray | None = None) -> float:
    """The worst live robot; NaN if any live robot has no estimate (a missing estimate is never
    hidden, and a crashed robot's NaN never hides a live robot's finite error)."""
    if alive is not None:
        a = a[alive]
    if not a.size:
        return float("nan")
    return float(np.max(a)) if not np.isnan(a).any() else float("nan")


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
    from . import arms

    sc = res.scenario
    alg = sc["algorithm"]
    n = res.n
    ref = alg["reference"]
    k_c = float(alg["gains"]["k_c"])
    pos_d, vel_d, _ = arms.move_at(ref, res.t)
    truth = arms.load_point(res)
    x_hat = res.estimates["x_hat"].reshape(len(res.t), n, n, 3)
    observer = np.sqrt(((x_hat - truth[:, None, None, :]) ** 2).sum(axis=(1, 2, 3)))
    kinematic = alg["mode"] == "kinematic"
    m = 3 * n if kinematic else 3
    zeta_d = np.zeros((len(res.t), m))
    zeta_d[:, :3] = vel_d + k_c * pos_d
    zeta = res.estimates["zeta"][:, :, :m]
    reference = np.linalg.norm(zeta - zeta_d[:, None, :], axis=2).max(axis=1)
    centroid = np.linalg.norm(res.payload.com - pos_d[:, :2], axis=1)
    twist = res.payload.twist
    task_vel = np.linalg.norm(twist - vel_d, axis=1)
    x = res.estimates["x"]
    parts = [x.mean(axis=1)[:, :2] - pos_d[:, :2]]
    if kinematic:
        parts.append(np.diff(x[:, :, :2], axis=1).reshape(len(res.t), -1))
    task_vec = np.concatenate(parts, axis=1)
    h_int = arms.internal_wrench(res)
    want = np.asarray(alg.get("internal_wrench_desired") or [[0.0, 0.0, 0.0]] * n, float)
    return {"observer": observer, "reference": reference, "centroid_m": centroid, "task_vel": task_vel,
            "task_m": np.linalg.norm(task_vec, axis=1), "task_vec": task_vec, "internal": h_int,
            "internal_err": np.linalg.norm(h_int - want[None], axis=2)}


def settle_time(t: np.ndarray, err: np.ndarray, below: float) -> float:
    """The first time after which ``err`` stays below ``below`` (NaN if it never does)."""
    above = np.nonzero(err >= below)[0]
    if len(above) == 0:
        return float(t[0])
    k = above[-1] + 1
    return float(t[k]) if k < len(t) else float("nan")


def el_observer_metrics(res: Any, case: str) -> dict:
    """The reproduction's JSON row of one ``el_observer`` run (the issue's keys, then extras)."""
    from . import arms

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


def predictive_adaptive_metrics(res: Any, case: str) -> dict:
    """The reproduction's JSON row of one ``predictive_adaptive`` run, with the same keys as
    :func:`el_observer_metrics`. The controller has no team-state observer: its "observer" is
    the coordinator's estimate z of the load pose (from every robot's tool reading) against the
    truth. The task is the load's body-frame origin against the reference."""
    from . import arms

    alg = res.scenario["algorithm"]
    c = int(alg["coordinator"])
    last = arms.last_second(res)
    pos_d, vel_d, _ = arms.move_at(alg["reference"], res.t)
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
