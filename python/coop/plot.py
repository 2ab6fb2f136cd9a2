"""Standard figures. :func:`plot_result` picks the figure for the result's algorithm:

- transport_pi: the payload's path with snapshots of the load and robots (as the paper's
  Figs. 3–5), θ_o, ω_o and drift d over time (Fig. 6), and s_x, s_y (Fig. 7);
- consensus: every robot's value, the spread on a log scale, and the bytes each robot sent;
- franchi: every estimate of every robot beside the truth (m, J, Σ‖z_i‖², ω, z_C, v_C), the
  worst z_i error, the tracking errors, and the load's path; phase boundaries marked.
"""

from __future__ import annotations

import pathlib
from typing import Any

import numpy as np


def _mpl():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        try:
            import matplotlib.pyplot as plt  # noqa: F401
        except Exception:  # no display
            matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def outline_in_body(shape: dict, k: int = 96) -> np.ndarray:
    """Closed outline of the payload in its body frame, (k+1, 2)."""
    kind = shape["kind"]
    if kind in ("disc", "ring"):
        a = np.linspace(0, 2 * np.pi, k + 1)
        r = shape["radius_m"]
        return np.c_[r * np.cos(a), r * np.sin(a)]
    if kind == "box":
        hx, hy = shape["half_extents_m"]
        return np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy], [-hx, -hy]])
    v = np.asarray(shape["vertices_m"], dtype=float)
    return np.vstack([v, v[:1]])


def _to_world(p_body: np.ndarray, pose: np.ndarray) -> np.ndarray:
    c, s = np.cos(pose[2]), np.sin(pose[2])
    return p_body @ np.array([[c, s], [-s, c]]) + pose[:2]


def draw_snapshots(ax, res: Any, count: int = 6) -> None:
    """Load outlines and robots at ``count`` instants; the first and last emphasised."""
    shape = res.scenario["payload"]["shape"]
    body = outline_in_body(shape)
    attach = np.array([r["attach_m"] for r in res.scenario["robots"]])
    T = len(res.t)
    idx = np.unique(np.linspace(0, T - 1, count).astype(int))
    colors = _mpl().cm.tab10(np.arange(min(len(attach), 10)) % 10)
    for j, i in enumerate(idx):
        pose = res.payload.pose[i]
        edge = j in (0, len(idx) - 1)
        w = _to_world(body, pose)
        ax.plot(w[:, 0], w[:, 1], color="0.2" if edge else "0.6", lw=1.2 if edge else 0.6)
        heading = _to_world(np.array([[0.0, 0.0], [body[:, 0].max(), 0.0]]), pose)
        ax.plot(heading[:, 0], heading[:, 1], color="red", lw=1.0)
        if edge and len(attach) <= 60:
            pw = _to_world(attach, pose)
            ax.scatter(pw[:, 0], pw[:, 1], s=18, c=[colors[q % len(colors)] for q in range(len(attach))], zorder=3)
        elif edge:
            pw = _to_world(attach, pose)
            ax.scatter(pw[:, 0], pw[:, 1], s=2, c="C0", zorder=3)


def plot_transport(res: Any, fig=None):
    from .analysis import transport_metrics

    plt = _mpl()
    m = transport_metrics(res)
    fig = fig or plt.figure(figsize=(14, 7), constrained_layout=True)
    gs = fig.add_gridspec(2, 3, height_ratios=[1.1, 1])
    ax = fig.add_subplot(gs[0, :])
    draw_snapshots(ax, res)
    com = res.payload.com
    v = np.asarray(res.scenario["algorithm"]["v_des_m_s"], dtype=float)
    e = v / (np.linalg.norm(v) or 1.0)
    L = float(np.dot(com[-1] - com[0], e)) * 1.05 + 0.5
    ax.plot([com[0, 0], com[0, 0] + L * e[0]], [com[0, 1], com[0, 1] + L * e[1]], "r:", label="desired path")
    ax.plot(com[:, 0], com[:, 1], "b-", lw=1.4, label="centre of mass")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="best")
    ax.set_title(f"{res.scenario.get('name') or 'transport'} (Figs. 3–5): n = {res.n}, k = {res.scenario['algorithm']['k']}, "
                 f"k_I = {res.scenario['algorithm'].get('k_i', 0.0)}")
    t = m.t
    a1 = fig.add_subplot(gs[1, 0])
    a1.plot(t, np.degrees(m.theta), label="θ_o (deg)")
    a1.legend(loc="best", fontsize=8)
    a1.set_title("rotation (Fig. 6)")
    a2 = fig.add_subplot(gs[1, 1], sharex=a1)
    a2.plot(t, m.omega, label="ω_o (rad/s)")
    a2.plot(t, m.drift, label="drift d (m)")
    a2.legend(loc="best", fontsize=8)
    a2.set_title("spin and drift from the path (Fig. 6)")
    a3 = fig.add_subplot(gs[1, 2], sharex=a1)
    a3.plot(t, m.s_x, label="s_x (m/s)")
    a3.plot(t, m.s_y, label="s_y (m/s)")
    a3.legend(loc="best", fontsize=8)
    a3.set_title("velocity errors (Fig. 7)")
    for a in (a1, a2, a3):
        a.set_xlabel("t (s)")
    return fig


def plot_consensus(res: Any, fig=None):
    plt = _mpl()
    fig = fig or plt.figure(figsize=(12, 4), constrained_layout=True)
    x = res.estimates["x"][:, :, 0]
    ax = fig.add_subplot(1, 3, 1)
    ax.plot(res.t, x, lw=0.6)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("x_i")
    ax.set_title(f"Metropolis consensus, n = {res.n}")
    ax = fig.add_subplot(1, 3, 2)
    spread = np.nanmax(x, axis=1) - np.nanmin(x, axis=1)
    ax.semilogy(res.t, np.maximum(spread, 1e-300))
    ax.set_xlabel("t (s)")
    ax.set_ylabel("max x_i − min x_i")
    ax = fig.add_subplot(1, 3, 3)
    ax.bar(np.arange(res.n), res.network.bytes_per_robot_step())
    ax.set_xlabel("robot")
    ax.set_ylabel("wire bytes sent per step")
    return fig


def plot_franchi(res: Any, fig=None, ideal: Any = None):
    """Estimates (thin lines, one per robot) against the truth (black), on the common clock.
    ``ideal``: the same scenario in ideal mode, for the tracking panel."""
    from .analysis import franchi_errors, franchi_phase_times, franchi_tracking_rms, franchi_truth

    plt = _mpl()
    fig = fig or plt.figure(figsize=(15, 11), constrained_layout=True)
    gs = fig.add_gridspec(3, 3)
    tr = franchi_truth(res)
    e = res.estimates
    t = res.t
    phases = franchi_phase_times(res)

    def marks(ax):
        for name, t0 in phases.items():
            if t0 > 0:
                ax.axvline(t0, color="0.8", lw=0.8, zorder=0)
        ax.set_xlabel("t (s)")

    def panel(pos, est, truth, title, ylabel):
        ax = fig.add_subplot(gs[pos])
        ax.plot(t, est, lw=0.7, alpha=0.8)
        ax.plot(t, truth, "k--", lw=1.2, label="truth")
        ax.set_title(title)
        ax.set_ylabel(ylabel)
        ax.legend(loc="best", fontsize=8)
        marks(ax)
        return ax

    def band(ax, truth, rel):
        lo, hi = np.nanmin(truth), np.nanmax(truth)
        pad = max(rel * max(abs(lo), abs(hi)), 1e-12)
        ax.set_ylim(lo - pad, hi + pad)

    a = panel((0, 0), e["m"][..., 0], np.full_like(t, tr.m_kg), "mass m", "kg")
    band(a, np.array([tr.m_kg]), 0.2)
    a = panel((0, 1), e["J"][..., 0], np.full_like(t, tr.J_kg_m2), "inertia J", "kg·m²")
    band(a, np.array([tr.J_kg_m2]), 0.2)
    a = panel((0, 2), e["S"][..., 0], tr.S_m2, "Σ‖z_i‖²", "m²")
    band(a, tr.S_m2, 0.2)
    panel((1, 0), e["omega"][..., 0], tr.omega, "ω", "rad/s")
    a = fig.add_subplot(gs[1, 1])
    a.plot(t, e["z_c"][..., 0], lw=0.7, color="C0", alpha=0.7)
    a.plot(t, e["z_c"][..., 1], lw=0.7, color="C1", alpha=0.7)
    a.plot(t, tr.z_c[:, 0], "k--", lw=1.2, label="truth x")
    a.plot(t, tr.z_c[:, 1], "k:", lw=1.2, label="truth y")
    a.set_title("z_C = p_G − p_C (x: blue, y: orange)")
    a.set_ylabel("m")
    a.legend(loc="best", fontsize=8)
    marks(a)
    a = fig.add_subplot(gs[1, 2])
    err = franchi_errors(res)
    with np.errstate(invalid="ignore"):
        a.semilogy(t, np.maximum(err["z_i_m"], 1e-12), lw=0.7)
    with np.errstate(invalid="ignore"):
        lines = a.semilogy(t, np.maximum(err["z_c_m"], 1e-12), "k", lw=1.0)
    lines[0].set_label("‖ẑ_C − z_C‖ (black, every robot)")
    a.set_title("‖ẑ_i − z_i‖ per robot")
    a.set_ylabel("m")
    a.legend(loc="best", fontsize=8)
    marks(a)
    a = fig.add_subplot(gs[2, 0])
    a.plot(t, e["v_c"][..., 0], lw=0.7, color="C0", alpha=0.7)
    a.plot(t, tr.v_c[:, 0], "k--", lw=1.2, label="truth v_x")
    a.set_title("v_C, x component")
    a.set_ylabel("m/s")
    a.legend(loc="best", fontsize=8)
    marks(a)
    a = fig.add_subplot(gs[2, 1])
    c = res.scenario["algorithm"]["control"]
    for r, style, label in ((res, "-", res.scenario["algorithm"]["mode"]), (ideal, "--", "ideal")):
        if r is None:
            continue
        tw = r.payload.twist
        dv = np.linalg.norm(tw[:, :2] - np.asarray(c["v_des_m_s"]), axis=1)
        dw = np.abs(tw[:, 2] - c["omega_des_rad_s"])
        k = r.t >= phases["track"]
        a.semilogy(r.t[k], np.maximum(dv[k], 1e-12), "C0" + style, label=f"‖v_C − v_C^d‖ ({label})")
        a.semilogy(r.t[k], np.maximum(dw[k], 1e-12), "C3" + style, label=f"|ω − ω^d| ({label})")
    v_rms, w_rms = franchi_tracking_rms(res)
    a.set_title(f"tracking (rms after 5 s: {v_rms:.2g} m/s, {w_rms:.2g} rad/s)")
    a.legend(loc="best", fontsize=7)
    a.set_xlabel("t (s)")
    a = fig.add_subplot(gs[2, 2])
    draw_snapshots(a, res)
    a.plot(res.payload.com[:, 0], res.payload.com[:, 1], "b-", lw=1.0, label="centre of mass")
    a.set_aspect("equal", adjustable="datalim")
    a.set_title("the load's path")
    a.legend(loc="best", fontsize=8)
    sigma = res.scenario.get("noise", {}).get("velocity_std_m_s", 0.0)
    fig.suptitle(f"franchi ({res.scenario['algorithm']['mode']}), n = {res.n}, σ = {sigma:g} m/s — "
                 "phases start at: " + ", ".join(f"{k} {v:g} s" for k, v in phases.items()))
    return fig


def draw_arms(ax, res: Any, count: int = 5) -> None:
    """The load and every arm (base, links, tool) at ``count`` instants, the last emphasised."""
    shape = res.scenario["payload"]["shape"]
    body = outline_in_body(shape)
    pts = res.arms.points
    T = len(res.t)
    idx = np.unique(np.linspace(0, T - 1, count).astype(int))
    for j, i in enumerate(idx):
        last = j == len(idx) - 1
        alpha = 1.0 if last else 0.35
        w = _to_world(body, res.payload.pose[i])
        ax.plot(w[:, 0], w[:, 1], color="0.2", lw=1.2 if last else 0.6, alpha=alpha)
        for r in range(res.n):
            p = pts[i, r]
            p = p[~np.isnan(p[:, 0])]
            ax.plot(p[:, 0], p[:, 1], "-o", color=f"C{r % 10}", ms=2.5, lw=1.2, alpha=alpha)
            ax.plot(p[:1, 0], p[:1, 1], "s", color=f"C{r % 10}", ms=6, alpha=alpha)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_torques(ax, res: Any) -> None:
    """Every robot's commanded generalized forces (base forces, joint torques) over time."""
    tau = res.arms.tau
    for r in range(res.n):
        for j in range(tau.shape[2]):
            if not np.isnan(tau[0, r, j]):
                ax.plot(res.t, tau[:, r, j], color=f"C{r % 10}", lw=0.5)
    ax.set_title("generalized forces τ_i (N, N·m)")


def plot_el_observer(res: Any, fig=None):
    """The paper's figure types: observer error ‖x̃*‖, task error, task velocity error, internal
    wrenches per robot (against their targets), the adaptive gains κ_i, the joint torques, and
    snapshots of the arms and the load."""
    from .analysis import el_observer_errors

    plt = _mpl()
    fig = fig or plt.figure(figsize=(15, 8))
    e = el_observer_errors(res)
    t = res.t
    axs = fig.subplots(2, 4)
    ax = axs[0, 0]
    ax.semilogy(t, np.maximum(e["observer"], 1e-12))
    ax.set_title("observer error ‖x̃*‖")
    ax = axs[0, 1]
    ax.semilogy(t, np.maximum(e["task_m"], 1e-12), label="task (robots' readings)")
    ax.semilogy(t, np.maximum(e["centroid_m"], 1e-12), label="centroid (truth)")
    ax.semilogy(t, np.maximum(e["reference"], 1e-12), label="reference estimate max‖ζ_i − ζ_d‖", lw=0.8)
    ax.set_title("task error (m)")
    ax.legend(fontsize=7)
    ax = axs[0, 2]
    ax.semilogy(t, np.maximum(e["task_vel"], 1e-12))
    ax.set_title("task velocity error ‖σ̇_d − σ̇‖")
    ax = axs[0, 3]
    want = res.scenario["algorithm"].get("internal_wrench_desired")
    for r in range(res.n):
        ax.plot(t, e["internal"][:, r, 0], color=f"C{r % 10}", lw=0.8, label=f"robot {r}")
        if want:
            ax.axhline(want[r][0], color=f"C{r % 10}", ls=":", lw=0.8)
    ax.set_title("internal force f_x per robot (N); dotted: targets")
    ax.legend(fontsize=7)
    ax = axs[1, 0]
    k = res.estimates["kappa"][:, :, 0]
    for r in range(res.n):
        ax.plot(t, k[:, r], color=f"C{r % 10}", lw=0.8)
    ax.set_title("adaptive gains κ_i")
    ax = axs[1, 1]
    draw_torques(ax, res)
    for a in axs.flat[:6]:
        a.set_xlabel("t (s)")
    gs = axs[1, 2].get_gridspec()
    axs[1, 2].remove()
    axs[1, 3].remove()
    draw_arms(fig.add_subplot(gs[1, 2:]), res)
    alg = res.scenario["algorithm"]
    fig.suptitle(f"el_observer ({alg['mode']}), n = {res.n}, leaders {alg['leaders']}")
    fig.tight_layout()
    return fig


def plot_predictive_adaptive(res: Any, fig=None):
    """Tracking error of the load, the coordinator's pose estimate error, internal wrenches
    per robot against their targets, the parameter estimates (load and arms, relative to the
    truth), the least-squares covariance traces, the torques, and snapshots of the arms."""
    from . import arms

    plt = _mpl()
    fig = fig or plt.figure(figsize=(15, 8))
    t = res.t
    alg = res.scenario["algorithm"]
    c = int(alg["coordinator"])
    pos_d, _, _ = arms.move_at(alg["reference"], t)
    axs = fig.subplots(2, 4)
    ax = axs[0, 0]
    ax.semilogy(t, np.maximum(np.linalg.norm(res.payload.pose[:, :2] - pos_d[:, :2], axis=1), 1e-12),
                label="load (truth)")
    ax.semilogy(t, np.maximum(np.linalg.norm(res.estimates["z"][:, c, :] - res.payload.pose, axis=1), 1e-12),
                label="coordinator's estimate of it", lw=0.8)
    ax.set_title("task error ‖z − z_d‖, estimate error (m)")
    ax.legend(fontsize=7)
    ax = axs[0, 1]
    h = arms.internal_wrench(res, about="origin")
    want = alg.get("internal_wrench_desired")
    th = res.payload.pose[:, 2]
    for r in range(res.n):
        ax.plot(t, h[:, r, 0], color=f"C{r % 10}", lw=0.8, label=f"robot {r}")
        if want:
            # The targets are in the load's frame: their world x component follows its angle.
            fx, fy = want[r][0], want[r][1]
            ax.plot(t, np.cos(th) * fx - np.sin(th) * fy, color=f"C{r % 10}", ls=":", lw=0.8)
    ax.set_title("internal force f_x per robot (N); dotted: targets")
    ax.legend(fontsize=7)
    ax = axs[0, 2]
    for r in range(res.n):
        pi = arms.true_params(res.scenario["robots"][r]["arm"])
        est = res.estimates["pi_hat"][:, r, : len(pi)]
        ax.plot(t, np.linalg.norm(est - pi, axis=1) / np.linalg.norm(pi), color=f"C{r % 10}", lw=0.8)
    p2 = res.estimates["p2_hat"][:, c, :]
    ax.plot(t, np.abs(p2[:, 0] / res.meta["total_mass_kg"] - 1), "k--", lw=1.0, label="load mass")
    ax.set_title("parameter errors ‖π̂ − π‖/‖π‖ (arms), |m̂/m − 1|")
    ax.legend(fontsize=7)
    ax = axs[0, 3]
    for r in range(res.n):
        ax.semilogy(t, res.estimates["gamma_trace"][:, r, 0], color=f"C{r % 10}", lw=0.8)
    ax.semilogy(t, res.estimates["gamma2_trace"][:, c, 0], "k--", lw=1.0)
    ax.set_title("least-squares covariance traces tr Γ")
    ax = axs[1, 0]
    draw_torques(ax, res)
    ax = axs[1, 1]
    mu = res.estimates["mu"]
    for r in range(res.n):
        ax.plot(t, mu[:, r, 0], color=f"C{r % 10}", lw=0.8)
    ax.set_title("wrench f_x each robot is told to apply (N)")
    for a in list(axs.flat[:6]):
        a.set_xlabel("t (s)")
    gs = axs[1, 2].get_gridspec()
    axs[1, 2].remove()
    axs[1, 3].remove()
    draw_arms(fig.add_subplot(gs[1, 2:]), res)
    fig.suptitle(f"predictive_adaptive, n = {res.n}, coordinator {c}, adapt = {alg['adapt']}")
    fig.tight_layout()
    return fig


def plot_result(res: Any, path: str | pathlib.Path | None = None, **kw: Any):
    """The standard figure for ``res``; written to ``path`` (PNG, PDF, SVG …) if given."""
    kind = res.algorithm
    if kind == "transport_pi":
        fig = plot_transport(res, **kw)
    elif kind == "consensus":
        fig = plot_consensus(res, **kw)
    elif kind == "franchi":
        fig = plot_franchi(res, **kw)
    elif kind == "el_observer":
        fig = plot_el_observer(res, **kw)
    elif kind == "predictive_adaptive":
        fig = plot_predictive_adaptive(res, **kw)
    else:  # pragma: no cover - every shipped algorithm has a figure
        raise ValueError(f"no standard figure for algorithm {kind!r}")
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig
