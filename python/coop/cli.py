"""``python -m coop``: demo, run a scenario file, reproduce a paper.

Bad input (a scenario that cannot run, a file that cannot be read, an output path that cannot
be written — checked before the run) exits with status 2 and one line on stderr, no traceback.
JSON output is strict JSON: NaN and infinities are written as ``null``."""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import sys
from typing import Any

from .errors import CoopError


def _table(rows: list[dict[str, Any]], cols: list[str]) -> str:
    def fmt(v: Any) -> str:
        if isinstance(v, float):
            return f"{v:.4g}" if math.isfinite(v) else str(v)
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(fmt(x) for x in v) + "]"
        return str(v)

    cells = [[fmt(r.get(c, "")) for c in cols] for r in rows]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(cols)]
    line = "  ".join(c.ljust(w) for c, w in zip(cols, widths))
    out = [line, "  ".join("-" * w for w in widths)]
    out += ["  ".join(v.ljust(w) for v, w in zip(row, widths)) for row in cells]
    return "\n".join(out)


def _finite(x: Any) -> Any:
    """``x`` with every non-finite float (NaN, ±inf) replaced by None, recursively (numpy
    numbers and arrays become Python ones): JSON has no NaN."""
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    if hasattr(x, "tolist") and type(x).__module__ == "numpy":
        return _finite(x.tolist())
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _dumps(x: Any) -> str:
    """Strict JSON (``null`` for NaN and infinities)."""
    return json.dumps(_finite(x), indent=2, allow_nan=False)


class _BadPath(Exception):
    """An output path the CLI cannot write: reported before anything runs."""


def _writable(flag: str, path: str) -> pathlib.Path:
    """Checks, before a run, that ``path`` can be written: not a directory, its directory exists
    and is writable, and an existing file there is writable."""
    p = pathlib.Path(path)
    if p.is_dir():
        raise _BadPath(f"{flag} {path}: is a directory, give a file name")
    parent = p.parent if str(p.parent) else pathlib.Path(".")
    if not parent.is_dir():
        raise _BadPath(f"{flag} {path}: directory {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise _BadPath(f"{flag} {path}: directory {parent} is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise _BadPath(f"{flag} {path}: the file exists and is not writable")
    return p


def _plot_format(flag: str, p: pathlib.Path) -> None:
    """The figure's format (its suffix) must be one matplotlib writes."""
    suffix = p.suffix.lower().lstrip(".")
    if not suffix:
        return  # matplotlib's default, PNG
    from .plot import _mpl

    plt = _mpl()
    formats = plt.figure().canvas.get_supported_filetypes()
    plt.close("all")
    if suffix not in formats:
        raise _BadPath(f"{flag} {p}: matplotlib cannot write .{suffix} figures (use one of {', '.join(sorted(formats))})")


def _one_line(e: BaseException) -> str:
    """An exception's message on one line (a TOML parse error spans several)."""
    lines = [ln.strip() for ln in str(e).splitlines() if ln.strip() and set(ln.strip()) - set("|^ ")]
    return " ".join(lines) if lines else type(e).__name__


def cmd_demo(args: argparse.Namespace) -> int:
    """Berman's clustered distribution (3) with P and then PI control: one PNG, one table."""
    from .algorithms.transport_pi import paper as berman
    from .algorithms.transport_pi.figure import plot_transport
    from .plot import _mpl
    from .runner import run

    _plot_format("--out", _writable("--out", args.out))
    rows = []
    results = []
    for label, (k, k_i) in (("P", (berman.K, 0.0)), ("PI", (berman.PI_K, berman.PI_K_I))):
        res = run(berman.scenario(3, k=k, k_i=k_i), progress=args.progress)
        m = berman.measure(res)
        results.append(res)
        rows.append({"control": label, "k": k, "k_i": k_i, "rotation_deg": m["rotation_deg"],
                     "max_drift_m": m["max_drift_m"], "final_drift_m": m["final_drift_m"],
                     "decay_rate_V": m["decay_rate_V_measured"],
                     "bytes/robot/step": float(res.network.bytes_per_robot_step().mean())})
    plt = _mpl()
    fig = plt.figure(figsize=(14, 13), constrained_layout=True)
    top, bottom = fig.subfigures(2, 1)
    plot_transport(results[0], fig=top)
    plot_transport(results[1], fig=bottom)
    out = pathlib.Path(args.out)
    fig.savefig(out, dpi=110)
    print("coop demo: Farivarnejad & Berman, distribution 3 (six robots clustered on a quarter of a ring load)")
    print(_table(rows, list(rows[0])))
    print(f"figure written to {out.resolve()}")
    return 0


def _animation_every(args: argparse.Namespace, sc: Any) -> int:
    """Checks ``--animate`` against the scenario before the run (the channels it draws from,
    a GIF's frame count) and returns ``every``: ``--every``, or a frame per ~0.1 s of simulated
    time within the GIF frame cap (:func:`coop.animate.suggest_every`)."""
    from . import animate

    d = sc.validate()
    missing = [c for c in animate.REQUIRED_CHANNELS if c not in d["record"]["channels"]]
    if missing:
        raise _BadPath(f"--animate {args.animate}: the scenario does not record {', '.join(missing)}: add "
                       f"{' and '.join(repr(c) for c in missing)} to record.channels")
    # The recorder's samples: t = 0, one every record.every steps, and the last instant.
    steps = math.floor(d["duration_s"] / d["dt_s"] + 0.5)
    kept = int(d["record"]["every"])
    samples = 1 + steps // kept + (1 if steps % kept else 0)
    gif = pathlib.Path(args.animate).suffix.lower() == ".gif"
    if args.every is None:
        return animate.suggest_every(d["dt_s"] * kept, samples, max_frames=animate.MAX_GIF_FRAMES if gif else samples)
    frames = math.ceil(samples / args.every)
    if gif and frames > animate.MAX_GIF_FRAMES:
        raise _BadPath(f"--every {args.every}: {frames} GIF frames, more than {animate.MAX_GIF_FRAMES} (a GIF is "
                       f"held in memory until written): use --every ≥ {math.ceil(samples / animate.MAX_GIF_FRAMES)} "
                       "or an .mp4")
    return int(args.every)


def cmd_run(args: argparse.Namespace) -> int:
    from .runner import run
    from .scenario import Scenario

    if args.out:
        _writable("--out", args.out)
    if args.plot:
        _plot_format("--plot", _writable("--plot", args.plot))
    if args.every is not None and not args.animate:
        raise _BadPath("--every is the animation's: give --animate PATH too")
    if args.every is not None and args.every < 1:
        raise _BadPath(f"--every {args.every}: must be a whole number ≥ 1")
    if args.animate:
        from .animate import writer_name

        _writable("--animate", args.animate)
        try:
            writer_name(args.animate)
        except (ValueError, RuntimeError) as e:
            raise _BadPath(f"--animate {e}") from None
    sc = Scenario.from_file(args.file)
    every = _animation_every(args, sc) if args.animate else 1
    res = run(sc, progress=args.progress)  # validates first: bad input stops before anything runs
    if args.out:
        res.save(args.out)
    if args.plot:
        res.plot(args.plot)
    if args.animate:
        res.animate(args.animate, every=every, max_frames=None)  # the frame count was checked above
    s = res.summary()
    if args.out:
        s["saved_to"] = str(args.out)
    if args.plot:
        s["plot"] = str(args.plot)
    if args.animate:
        s["animation"] = str(args.animate)
    print(_dumps(s))
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    """Any registered paper: its rows as JSON, or as a table of its columns and each row's
    warnings; with ``--figures``, each row's figures."""
    from .algorithms import papers

    known = papers()
    if args.paper not in known:
        raise CoopError(f"unknown paper {args.paper!r} (available: {', '.join(known)})")
    if args.figures and pathlib.Path(args.figures).exists() and not pathlib.Path(args.figures).is_dir():
        raise _BadPath(f"--figures {args.figures}: is a file, give a directory")
    paper = known[args.paper]
    rep = paper.run(progress=args.progress, keep_results=bool(args.figures))
    if args.figures:
        d = pathlib.Path(args.figures)
        d.mkdir(parents=True, exist_ok=True)
        for row in rep["rows"]:
            for name, (res, kw) in row.get("_figures", {}).items():
                res.plot(d / name, **kw)
    for row in rep["rows"]:
        row.pop("_figures", None)
    if args.json:
        print(_dumps(rep))
        return 0
    if paper.title:
        print(paper.title)
    print(_table(rep["rows"], [c for c in paper.columns if any(c in r for r in rep["rows"])]))
    for row in rep["rows"]:
        for w in row.get("warnings", []):
            print(f"{row['case']}: {w}")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from . import bench

    return bench.main(args)


def cmd_schema(args: argparse.Namespace) -> int:
    """The JSON Schema of a scenario file (draft 2020-12), as the core's serde types define it."""
    from ._coop import scenario_schema

    text = scenario_schema()
    if args.out:
        pathlib.Path(args.out).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


def _paper_names() -> list[str]:
    from .algorithms import papers

    return list(papers())


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m coop", description="coop: decentralized cooperative manipulation")
    p.add_argument("--progress", action="store_true", help="draw a progress bar on stderr")
    sub = p.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("demo", help="the embedded default: Berman's clustered team, P then PI; writes a PNG")
    d.add_argument("--out", default="coop-demo.png", help="figure path (default: ./coop-demo.png)")
    r = sub.add_parser("run", help="run a TOML/JSON scenario file; prints a JSON summary")
    r.add_argument("file")
    r.add_argument("--out", help="save the whole result (.npz)")
    r.add_argument("--plot", help="save the standard figure (PNG, PDF, SVG)")
    r.add_argument("--animate", metavar="PATH",
                   help="save an animation of the run (.gif; .mp4 with ffmpeg on the PATH)")
    r.add_argument("--every", type=int, metavar="K",
                   help="with --animate: a frame every K recorded samples (default: one per ~0.1 s of simulated "
                        "time, at most 1000 GIF frames)")
    rp = sub.add_parser("reproduce", help="reproduce a paper's results")
    rp.add_argument("paper", help="a paper's name: " + ", ".join(_paper_names()))
    rp.add_argument("--json", action="store_true", help="print the figures as JSON")
    rp.add_argument("--figures", help="also write each run's figure into this directory")
    sc = sub.add_parser("schema", help="print the scenario format's JSON Schema (derived from the core's types)")
    sc.add_argument("--out", help="write it to this file instead")
    from .study import cli as study_cli

    study_cli.add_parser(sub)
    b = sub.add_parser("bench", help="time the benchmark workloads through coop.run and coop.sweep")
    b.add_argument("--json", action="store_true", help="print one JSON object (progress lines go to stderr with -v)")
    b.add_argument("--quick", action="store_true", help="n ≤ 10⁴ and fewer steps: under 3 minutes on 2 cores")
    b.add_argument("--out", help="also write the JSON report to this file")
    b.add_argument("-v", "--verbose", action="store_true", help="with --json, progress lines on stderr")
    # For tests and quick looks: cap the team size, fix the timed steps, shrink the batch.
    b.add_argument("--max-n", type=int, help=argparse.SUPPRESS)
    b.add_argument("--steps", type=int, help=argparse.SUPPRESS)
    b.add_argument("--batch-scenarios", type=int, help=argparse.SUPPRESS)
    b.add_argument("--workloads", help=argparse.SUPPRESS)
    b.add_argument("--sizes", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    try:
        return {"demo": cmd_demo, "run": cmd_run, "reproduce": cmd_reproduce, "schema": cmd_schema,
                "bench": cmd_bench, "study": study_cli.cmd_study}[args.cmd](args)
    except (CoopError, OSError, _BadPath) as e:
        print(f"error: {_one_line(e)}", file=sys.stderr)
        return 2
    except MemoryError as e:
        print(f"error: out of memory: {_one_line(e)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
