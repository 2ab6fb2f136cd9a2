"""The figure of the random Force-ANTS study (``docs/studies/figures/force-ants-random.png``):
each run's velocity error over the goal's window against the share of followers that crashed,
by how they crashed (none, mirror pairs, anywhere) and whether there was noise, coloured by
what said the goal was missed (nothing: reached).

    python -m coop study docs/studies/force-ants-random.toml --workers 2 --out force-ants-random
    python -m coop.algorithms.force_ants.random_figure force-ants-random/table.parquet out.png
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np

COLOURS = {"": "C2", "speed_short": "C0", "spin_runaway": "C3", "goal_missed": "C1"}
LABELS = {"": "reached", "speed_short": "missed: speed_short (leader)", "spin_runaway": "missed: spin_runaway",
          "goal_missed": "missed: only the verdict's goal_missed"}


def figure(table: Any, path: str) -> None:
    """Draws the study's table (pandas, :func:`coop.algorithms.force_ants.random.row`'s columns)
    into ``path``."""
    from ...plot import _mpl

    plt = _mpl()
    fig, axs = plt.subplots(1, 2, figsize=(11, 5.6), sharey=True)
    share = table["fa_crashed"] / (table["fa_n"] - 1)
    err = np.maximum(table["task_err_velocity"].astype(float), 1e-6)
    for ax, noisy in zip(axs, (False, True)):
        rows = (table["fa_sigma_m_s"] > 0) == noisy
        for why, colour in COLOURS.items():
            for marker, sym in (("o", True), ("^", False)):
                k = rows & (table["fa_why"] == why) & (table["fa_symmetric"] == sym)
                if k.any():
                    ax.scatter(share[k], err[k], c=colour, marker=marker, s=22, alpha=0.8,
                               label=f"{LABELS[why]}, {'pairs' if sym else 'anywhere / none'}")
        ax.axhline(0.02, color="k", ls="--", lw=0.8)
        ax.set_yscale("log")
        ax.set_xlabel("followers crashed (share)")
        ax.set_title(f"{'with velocity noise 1e-5–1e-3 m/s' if noisy else 'noise-free'} ({int(rows.sum())} runs)")
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.16), ncol=1, frameon=False)
    axs[0].set_ylabel("‖v_C − v_des‖ / ‖v_des‖, worst over the last 5 s (floor 1e-6)")
    fig.suptitle(f"Force-ANTS, {len(table)} random runs: the goal within 2 % (dashed), or who said why not")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    import pandas as pd  # type: ignore[import-untyped]

    figure(pd.read_parquet(sys.argv[1]), sys.argv[2])
