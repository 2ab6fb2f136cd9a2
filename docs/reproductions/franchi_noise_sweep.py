"""Franchi et al. reproduction: how the estimation and tracking errors grow with velocity noise σ.

For n = 6 and n = 20 robots, σ in SIGMAS (m/s, on each measured velocity component) and seeds
1..10, runs the study docs/studies/franchi-noise-sweep.toml (``franchi.scenario(n, sigma,
"estimated", seed)``, a process per core; σ = 0 uses the exact-measurement defaults, σ > 0 the
noisy estimator preset ``coop.algorithms.FRANCHI_NOISY``) and scores each run with its summary
(``analysis.franchi_metrics``). A run is "failed" if any metric is NaN (some robot's estimate never
became valid); failed runs are counted and left out of the mean and (population) std of every
metric. Writes docs/reproductions/franchi-noise-sweep.json and
docs/reproductions/figures/franchi-noise-sweep.png. Run from the repo root:

    python docs/reproductions/franchi_noise_sweep.py
"""

import json
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import coop  # noqa: E402

SIZES = (6, 20)
SIGMAS = (0.0, 0.005, 0.01, 0.02, 0.03, 0.04, 0.05)
SEEDS = range(1, 11)
FLOOR = 1e-9  # log-scale stand-in for an exact zero
OUT = Path("docs/reproductions")
STUDY = Path(__file__).resolve().parent.parent / "studies" / "franchi-noise-sweep.toml"
# metric key -> (panel title, the target or None)
PANELS = {
    "m_rel_err": ("m relative error", 0.02),
    "J_rel_err": ("J relative error", 0.02),
    "S_rel_err": ("Σ‖z_i‖² relative error", None),
    "z_i_err_m": ("z_i error [m]", None),
    "z_C_err_m": ("z_C error [m]", 0.005),
    "omega_rms_rel_err": ("ω rms relative error", None),
    "v_C_rms_rel_err": ("v_C rms relative error", None),
    "track_v_rms_estimated": ("tracking v rms [m/s]", None),
}
METRICS = list(PANELS) + ["track_w_rms_estimated", "bytes_per_robot_step"]


def sweep(executor: str = "processes") -> list[dict]:
    """The study's runs (docs/studies/franchi-noise-sweep.toml), aggregated per (n, σ)."""
    study = coop.load_study(STUDY)
    assert study.axes == {"n": list(SIZES), "sigma": list(SIGMAS)}, "the study file and SIZES/SIGMAS disagree"
    study.run(executor)
    runs = [r.record() for r in study.rows]
    assert not study.failures, study.failures
    rows, nan = [], float("nan")
    print("  n σ      failed warned " + " ".join(f"{k[:9]:>9}" for k in PANELS) + "   (means over non-failed seeds)")
    for n in SIZES:
        for sigma in SIGMAS:
            ms = [r for r in runs if r["n"] == n and r["sigma"] == sigma]
            assert [r["seed"] for r in ms] == list(SEEDS)
            ok = [m for m in ms if not any(math.isnan(m[k]) for k in METRICS)]
            row = {"n": n, "sigma": sigma, "seeds": len(ms), "failed": len(ms) - len(ok),
                   "warned": sum(bool(m["warnings"]) for m in ms)}
            for k in METRICS:
                v = np.array([m[k] for m in ok])
                row[f"{k}_mean"] = float(v.mean()) if len(v) else None
                row[f"{k}_std"] = float(v.std()) if len(v) else None
            rows.append(row)
            print(f"{n:>3d} {sigma:<6g}{row['failed']:>7d}{row['warned']:>7d} "
                  + " ".join(f"{nan if row[k + '_mean'] is None else row[k + '_mean']:>9.2e}" for k in PANELS),
                  flush=True)
    return rows


def plot(rows: list[dict], path: Path) -> None:
    fig, axes = plt.subplots(2, 4, figsize=(14, 8))
    for ax, (k, (title, target)) in zip(axes.flat, PANELS.items()):
        bottom = math.inf
        for n, marker in zip(SIZES, "os"):
            r = [row for row in rows if row["n"] == n and row[f"{k}_mean"] is not None]
            fails = ", ".join(f"σ={row['sigma']:g}: {row['failed']}" for row in rows if row["n"] == n and row["failed"])
            x = np.array([row["sigma"] for row in r])
            y = np.maximum([row[f"{k}_mean"] for row in r], FLOOR)
            e = np.array([row[f"{k}_std"] for row in r])
            lo = np.minimum(e, y - FLOOR)  # a bar with std > mean runs off the bottom of the panel
            ax.errorbar(x, y, yerr=[lo, e], fmt=marker + "-", capsize=3, ms=4,
                        label=f"n = {n}" + (f" (failed runs {fails})" if fails else ""))
            bottom = min(bottom, y.min())
        if target is not None:
            ax.axhline(target, color="red", ls="--", lw=1.2, label=f"target {target:g}")
            if k in ("m_rel_err", "J_rel_err"):
                ax.plot([0.01], [target], "r*", ms=10, label="target at σ = 0.01")
        ax.set_yscale("log")
        ax.set_ylim(bottom=bottom / 3)
        ax.set_title(title)
        ax.set_xlabel("σ [m/s]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("franchi: errors vs velocity noise σ, mean ± std over 10 seeds\n"
                 "(sigma = 0 uses the exact-measurement defaults, sigma > 0 the noisy preset)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    t0 = time.time()
    rows = sweep()
    with open(OUT / "franchi-noise-sweep.json", "w") as f:
        json.dump(rows, f, indent=2)
    plot(rows, OUT / "figures" / "franchi-noise-sweep.png")
    print(f"wall time {time.time() - t0:.1f} s")
