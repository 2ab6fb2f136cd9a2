"""The franchi fault sweep of docs/reproductions/franchi.md ("Faults"): the paper's n = 6 team,
noise-free, the defaults (nothing tuned for the channel), 30 s more than the reproduction so
that a repeated identification has time to finish.

    python docs/reproductions/franchi_faults.py [--seeds 5] [--out docs/reproductions]

Runs the two studies docs/studies/franchi-faults-{lossy,crash}.toml (their scenario and score:
``coop.algorithms.franchi.faults``), a process per core, and writes franchi-faults.json (one row
per run) and figures/franchi-faults.png. Each row: the channel, the seed, the worst live robot's
relative m and J error and z_C error at the end of the run (NaN when no live robot holds a valid
estimate), how many live robots end with every estimate valid, whether any robot reported a
valid estimate that is off by more than 5 %, and the load's peak speed.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time

import numpy as np

import coop
from coop.algorithms.franchi import faults

LABEL = {"m_rel_err": "m", "J_rel_err": "J", "z_C_err_m": "z_C"}
PHASE_TIMES = faults.PHASE_TIMES
STUDIES = pathlib.Path(__file__).resolve().parent.parent / "studies"
SCORE = ("alive", "valid", "m_rel_err", "J_rel_err", "z_C_err_m", "wrong_but_valid", "peak_speed_m_s", "warnings")


def _row(record: dict, channel: dict) -> dict:
    return {"channel": channel, "seed": record["seed"], **{k: record[f"fault_{k}"] for k in SCORE}}


def sweep(seeds: int) -> list[dict]:
    rows = []
    lossy = coop.load_study(STUDIES / "franchi-faults-lossy.toml", seeds=seeds).run("processes")
    crash = coop.load_study(STUDIES / "franchi-faults-crash.toml", seeds=seeds).run("processes")
    assert not lossy.failures and not crash.failures, lossy.failures + crash.failures
    for r in (row.record() for row in lossy.rows):
        rows.append(_row(r, faults.channel(r["drop_prob"], r["latency_rounds"])) | {"case": "lossy"})
    for r in (row.record() for row in crash.rows):
        ch = faults.channel(crash.fixed["drop_prob"], crash.fixed["latency_rounds"], r["phase"], r["crashed"])
        rows.append(_row(r, ch) | {"case": "crash", "phase": r["phase"], "crashed": r["crashed"]})
    return rows


def figure(rows: list[dict], path: pathlib.Path) -> None:
    """Worst m and J errors and worst z_C over the seeds: against the drop probability for each
    latency, and against the phase of a crash. A point where no run has a valid robot is drawn as
    an × on the top edge ("all invalid": the team said it could not identify)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    drops = (0.0, 0.1, 0.2, 0.3)

    def worst(sel: list[dict], key: str) -> float:
        v = [r[key] for r in sel if r[key] is not None and np.isfinite(r[key])]
        return max(v) if v else np.nan

    def plot(a, xs, ys, **kw):
        ys = np.asarray(ys, dtype=float)
        a.semilogy(xs, ys, **kw)
        bad = [x for x, y in zip(xs, ys) if not np.isfinite(y)]
        if bad:
            a.plot(bad, [1.0] * len(bad), "x", color=kw.get("color"), ms=9, clip_on=False,
                   transform=a.get_xaxis_transform())

    for lat, mk in zip((1, 2, 5), "os^"):
        sel = {d: [r for r in rows if r["case"] == "lossy" and r["channel"]["drop_prob"] == d
                   and r["channel"]["latency_rounds"] == lat] for d in drops}
        for key, c, a in (("m_rel_err", "C0", ax[0]), ("J_rel_err", "C1", ax[0]), ("z_C_err_m", "C2", ax[1])):
            plot(a, drops, [worst(sel[d], key) for d in drops], marker=mk, color=c,
                 label=f"{LABEL[key]}, latency {lat}")
    ax[0].set_title("lossy links, defaults: m and J")
    ax[0].set_ylabel("worst relative error over seeds")
    ax[1].set_title("lossy links, defaults: z_C")
    ax[1].set_ylabel("worst z_C error over seeds [m]")
    for a in ax[:2]:
        a.set_xlabel("drop probability (× on top: every run invalid)")
        a.legend(fontsize=7)
    names = list(PHASE_TIMES)
    for crashed, mk in ((1, "o"), (2, "s")):
        for key, c in (("m_rel_err", "C0"), ("J_rel_err", "C1")):
            ys = [worst([r for r in rows if r["case"] == "crash" and r["phase"] == p and r["crashed"] == crashed], key)
                  for p in names]
            plot(ax[2], range(len(names)), ys, marker=mk, color=c, label=f"{LABEL[key]}, {crashed} of 6 crashed")
    ax[2].set_xticks(range(len(names)), [f"{p}\n{PHASE_TIMES[p]:g} s" for p in names])
    ax[2].set_title("crashes (10 % drops, latency 2): m and J")
    ax[2].legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def _pct(v: list[float]) -> str:
    v = [x for x in v if np.isfinite(x)]
    return f"{max(v) * 100:.2g} %" if v else "—"


def _mm(v: list[float]) -> str:
    v = [x for x in v if np.isfinite(x)]
    return f"{max(v) * 1e3:.2g} mm" if v else "—"


def tables(rows: list[dict]) -> str:
    """The two markdown tables of docs/reproductions/franchi.md ("Faults")."""
    def cells(sel: list[dict]) -> str:
        full = sum(r["valid"] == r["alive"] and r["alive"] > 0 for r in sel)
        return (f"{_pct([r['m_rel_err'] for r in sel])} | {_pct([r['J_rel_err'] for r in sel])} | "
                f"{_mm([r['z_C_err_m'] for r in sel])} | {full}/{len(sel)} | "
                f"{sum(r['wrong_but_valid'] for r in sel)} | {max(r['peak_speed_m_s'] for r in sel):.2f} m/s |")
    out = ["| drops | latency | m (worst) | J (worst) | z_C (worst) | runs fully valid | valid but wrong | peak speed |",
           "|---|---|---|---|---|---|---|---|"]
    for drop in (0.0, 0.1, 0.2, 0.3):
        for lat in (1, 2, 5):
            sel = [r for r in rows if r["case"] == "lossy" and r["channel"]["drop_prob"] == drop
                   and r["channel"]["latency_rounds"] == lat]
            out.append(f"| {drop:.0%} | {lat} | " + cells(sel))
    out += ["", "| crash during | robots crashed | m (worst) | J (worst) | z_C (worst) | runs fully valid | "
            "valid but wrong | peak speed |", "|---|---|---|---|---|---|---|---|"]
    for phase, t in PHASE_TIMES.items():
        for crashed in (1, 2):
            sel = [r for r in rows if r["case"] == "crash" and r["phase"] == phase and r["crashed"] == crashed]
            out.append(f"| {phase} ({t:g} s) | {crashed} of 6 | " + cells(sel))
    return "\n".join(out)


def _null_nan(x):
    """NaN as JSON null (json.dumps would write NaN, which is not JSON)."""
    if isinstance(x, float) and not np.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _null_nan(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_null_nan(v) for v in x]
    return x


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--out", default=str(pathlib.Path(__file__).parent))
    a = ap.parse_args()
    t0 = time.perf_counter()
    rows = sweep(a.seeds)
    out = pathlib.Path(a.out)
    (out / "franchi-faults.json").write_text(json.dumps(_null_nan(rows), indent=1, allow_nan=False) + "\n")
    figure(rows, out / "figures" / "franchi-faults.png")
    print(f"{len(rows)} runs in {time.perf_counter() - t0:.0f} s; wrong-but-valid: "
          f"{sum(r['wrong_but_valid'] for r in rows)}\n")
    print(tables(rows))


if __name__ == "__main__":
    main()
