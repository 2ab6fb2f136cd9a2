"""The README's Python example runs as printed (so the README stays true)."""

import os
import pathlib
import re


def test_readme_example_runs(tmp_path, monkeypatch):
    readme = (pathlib.Path(__file__).resolve().parent.parent / "README.md").read_text()
    code = re.search(r"## Ten lines of Python\n\n```python\n(.*?)```", readme, re.S).group(1)
    assert len(code.strip().splitlines()) <= 10
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})
    assert os.path.exists("transport.png") and os.path.exists("run.npz")


def test_readme_learning_block_runs(root):
    """The README's step-API lines, with a scenario, forces and an agent class supplied."""
    import numpy as np

    import coop

    readme = (root / "README.md").read_text()
    code = re.search(r"## Learning and prototyping.*?\n\n```python\n(.*?)```", readme, re.S).group(1)
    scenario = coop.Scenario(payload=coop.Payload.box(half_extents_m=(0.25, 0.25), mass_kg=1.0),
                             robots=coop.robots.on_circle(n=4, radius_m=0.25, mass_kg=0.05),
                             algorithm=coop.algorithms.Python(), duration_s=0.1, dt_s=0.01, rounds_per_step=0)

    class MyAgent(coop.Agent):
        def act(self):
            return (0.1, 0.0)

    ns = {"coop": coop, "scenario": scenario, "forces": np.full((1024, 4, 2), 0.05), "MyAgent": MyAgent}
    exec(compile(code, "README.md", "exec"), ns)
    assert ns["obs"]["sensors"].shape == (1024, 4, 4) and ns["rewards"].shape == (1024, 4)
    assert ns["res"].payload.pose[-1, 0] > ns["res"].payload.pose[0, 0]


def test_env_doc_agent_example(root):
    """docs/env.md's Python agent averages as the built-in consensus does."""
    import numpy as np

    import coop

    doc = (root / "docs/env.md").read_text()
    code = re.search(r"## Python agents\n\n```python\n(.*?)```", doc, re.S).group(1)
    values = [float(i) for i in range(8)]
    scenario = coop.Scenario(payload=coop.Payload.disc(radius_m=1.0, mass_kg=1.0),
                             robots=coop.robots.on_circle(n=8, radius_m=1.0), graph=coop.graph.ring(),
                             algorithm=coop.algorithms.Consensus(values=values), duration_s=3.0, dt_s=0.01)
    ns = {"scenario": scenario, "values": values}
    exec(compile(code, "docs/env.md", "exec"), ns)
    rust = coop.run(scenario).estimates["x"]
    assert np.allclose(ns["res"].estimates["x"], rust, atol=1e-12)
    assert np.allclose(rust[-1], 3.5, atol=1e-6)


def test_readme_studies_block_and_the_study_files(root):
    """The README's study lines and docs/studies.md's example run; the study file they name
    derives its 200 runs and figures."""
    import pytest

    pytest.importorskip("pandas")
    import coop

    readme = (root / "README.md").read_text()
    code = re.search(r"## Studies.*?\n\n```python\n(.*?)```", readme, re.S).group(1)
    ns = {"coop": coop}
    exec(compile(code, "README.md", "exec"), ns)
    t = ns["study"].table()
    assert len(t) == 30 and (t["status"] == "ok").all() and {"sigma", "channel.drop_prob", "seed"} <= set(t.columns)
    doc = (root / "docs/studies.md").read_text()
    code = re.search(r"```python\n(.*?)```", doc, re.S).group(1)
    exec(compile(code, "docs/studies.md", "exec"), {})
    st = coop.load_study(root / "docs/studies/franchi-noise-drops.toml")
    assert len(st) == 200 and len(st.figures) == 3
    assert {r.scenario["channel"]["drop_prob"] for r in st.runs} == {0.0, 0.1, 0.2, 0.3}


def test_readme_watching_block(root, tmp_path, monkeypatch):
    """The README's animation and viewer lines run as printed: a 31-frame GIF at real time,
    and a rerun recording (where the viewer extra is installed)."""
    import pytest
    from PIL import Image

    import coop
    from coop.paper import berman

    readme = (root / "README.md").read_text()
    code = re.search(r"## Watching a run.*?\n\n```python\n(.*?)```", readme, re.S).group(1)
    try:
        import rerun  # noqa: F401
    except ImportError:
        code = "\n".join(line for line in code.splitlines() if "to_rerun" not in line)
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {"coop": coop, "berman": berman})
    with Image.open(tmp_path / "berman.gif") as im:
        assert im.n_frames == 31 and im.info["duration"] == 100
    if "to_rerun" in code:
        assert (tmp_path / "berman.rrd").stat().st_size > 0
    else:
        pytest.skip("the viewer extra is not installed: the GIF was checked, not the .rrd")
