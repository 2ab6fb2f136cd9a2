"""`python -m coop bench --json` on a tiny configuration: one JSON object with every key, every
workload working."""

import json
import subprocess
import sys

import pytest

RUN_KEYS = {"algorithm", "workload", "n", "threads", "physics", "ns_per_robot_step", "setup_ns_per_robot",
            "state_bytes_per_robot", "bytes_sent_per_robot_step", "working"}


def test_bench_json_tiny(tmp_path):
    out = tmp_path / "bench.json"
    r = subprocess.run([sys.executable, "-m", "coop", "bench", "--json", "--max-n", "10", "--steps", "5",
                        "--batch-scenarios", "4", "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    # Strict JSON: NaN or an infinity would be written as a bare constant, which JSON has not.
    rep = json.loads(r.stdout, parse_constant=lambda c: pytest.fail(f"{c} in the bench's JSON"))
    assert json.loads(out.read_text()) == rep
    assert {"cpu", "cores", "python", "coop"} <= set(rep["machine"])
    names = {row["workload"] for row in rep["runs"]}
    assert names == {"consensus", "transport_pi", "franchi", "franchi_observe", "franchi_track"}
    for row in rep["runs"]:
        assert RUN_KEYS <= set(row), row
        assert row["working"] is True, row
        assert row["n"] == 10 and row["threads"] in (1, 2)
    assert {(row["physics"], row["threads"]) for row in rep["runs"] if row["workload"] == "franchi"} == {
        (False, 1), (False, 2), (True, 1), (True, 2)}
    b = rep["batch"]
    assert b["scenarios"] == 4 and b["robots"] == 4 and b["steps"] == 5
    assert {(x["mode"], x["threads"], x["physics"]) for x in b["runs"]} >= {("sweep", 1, False), ("sweep", 2, True)}
    assert all(x["robot_steps_per_s"] > 0 for x in b["runs"])
    assert {x["robots"] for x in rep["setup"]} == {"arrays", "dicts"}


def test_bench_env_section():
    """The step API's section: the batch and the single env really step (loads move, robots alive,
    no reset inside the timing), and the Python agents are timed beside their Rust originals."""
    from coop import bench_env

    rep = bench_env.report(steps=5, single_steps=5, agent_steps=5, log=lambda _m: None)
    assert {(r["threads"], r["copy"]) for r in rep["batch"]} == {(1, False), (1, True), (2, False), (2, True)}
    for r in rep["batch"] + rep["single"]:
        assert r["working"] is True and r["robot_steps_per_s"] > 0, r
    assert {r["algorithm"] for r in rep["agents"]} == {"transport_pi", "consensus"}
    assert all(r["python_over_rust"] > 0 for r in rep["agents"])
    assert "available" in rep["vmas"]
