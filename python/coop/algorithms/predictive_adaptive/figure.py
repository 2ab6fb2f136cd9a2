"""The predictive_adaptive figure."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...plot import _mpl, draw_arms, draw_torques


def plot_predictive_adaptive(res: Any, fig=None):
    """Tracking error of the load, the coordinator's pose estimate error, internal wrenches
    per robot against their targets, the parameter estimates (load and arms, relative to the
    truth), the least-squares covariance traces, the torques, and snapshots of the arms."""
    from ... import arms

    plt = _mpl()
    fig = fig or plt.figure(figsize=(15, 8))
    t = res.t
    alg = res.scenario["algorithm"]
    c = int(alg["coordinator"])
    pos_d, _, _ = arms.reference(res)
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
        pi = arms.true_params(res, r)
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
