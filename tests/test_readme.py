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
