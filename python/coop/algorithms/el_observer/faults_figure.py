"""The figure of the manipulator fault study (``docs/studies/figures/el-observer-faults-paths.png``):
how far along the move each algorithm's load point is over time, on a perfect channel, without a
crash and with arm 0's or arm 2's crash at :data:`~coop.algorithms.el_observer.faults.CRASH_T_S`
— both stop the team and brake the load to rest within centimetres of where it was at the
crash.

    python -m coop.algorithms.el_observer.faults_figure out.png     # ≈ 30 s here
"""

from __future__ import annotations

import sys

import numpy as np

from .faults import CRASH_T_S, NO_CRASH, TOLERANCE_M, load_point, scenario


def figure(path: str) -> None:
    """Runs the six cases and draws them into ``path``."""
    from ...plot import _mpl
    from ...runner import run

    plt = _mpl()
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, algorithm in zip(axs, ("el_observer", "predictive_adaptive")):
        for crash, style in ((NO_CRASH, "k-"), (0, "C3-"), (2, "C0-")):
            res = run(scenario(algorithm, crash=crash))
            ref = res.scenario["algorithm"]["reference"]
            to = np.asarray(ref["to"][:2], float)
            along = load_point(res) @ (to / np.linalg.norm(to))
            label = "no crash" if crash == NO_CRASH else f"arm {crash} crashes at {CRASH_T_S:g} s"
            ax.plot(res.t, along, style, lw=1.2, label=label)
        ax.axhline(np.linalg.norm(to) + TOLERANCE_M, color="k", ls="--", lw=0.8, label="goal + 5 cm")
        ax.axvline(CRASH_T_S, color="0.6", ls=":", lw=0.8)
        ax.set_xlabel("t (s)")
        ax.set_title(f"{algorithm}: its load point along the move")
        ax.legend(fontsize=8, loc="upper left")
    axs[0].set_ylabel("m")
    fig.suptitle("an arm's crash mid-move (4 arms, 3 kg, 3 m in 15 s, the papers' noise)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    figure(sys.argv[1])
