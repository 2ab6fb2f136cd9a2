"""The algorithm registry is the package's one list of algorithms, and it is the core's list:
every kind the core reads is registered (builder, metrics, figure), every paper is found by the
CLI and by ``coop.paper``, and nothing outside the algorithms' folders names one."""

import pathlib
import re

import pytest

import coop
from coop.algorithms import entries, entry, papers

ROOT = pathlib.Path(__file__).resolve().parent.parent


def core_kinds() -> list[str]:
    """The kinds the core reads, in its table's order (from its error for an unknown one)."""
    from coop.paper import berman

    d = berman.scenario(1).to_dict()
    d["algorithm"] = {"kind": "no_such_algorithm"}
    with pytest.raises(coop.ScenarioError) as e:
        coop._coop.normalize(d)
    assert e.value.field == "algorithm.kind"
    return re.findall(r"`([a-z_]+)`", str(e.value).split("expected one of", 1)[1])


def test_every_core_kind_is_registered_once():
    kinds = [e.kind for e in entries()]
    assert sorted(kinds) == sorted(core_kinds())
    assert len(set(kinds)) == len(kinds)


def test_every_entry_has_a_figure_and_metrics():
    for e in entries():
        assert e.figure is not None and e.metrics is not None, e.kind


def test_papers_are_reachable_by_name():
    for name, p in papers().items():
        module = getattr(coop.paper, name.replace("-", "_"))
        assert module.__name__ == p.reproduce.partition(":")[0]
        assert callable(getattr(module, "reproduce"))


def test_an_unknown_kind_is_named():
    with pytest.raises(ValueError, match="no_such"):
        entry("no_such")


def test_nothing_outside_the_algorithm_folders_names_an_algorithm():
    """The runtime, the scenario, the analysis, the figures and the CLI reach algorithms only
    through the seam and the registry. (The binding exports one algorithm's function by name,
    Berman's closed-loop analysis, which transport_pi's metrics call: an analysis, not a
    dispatch.)"""
    kinds = core_kinds()
    generic = [ROOT / "crates/coop_core/src/sim", ROOT / "crates/coop_core/src/scenario",
               ROOT / "python/coop/analysis.py", ROOT / "python/coop/plot.py", ROOT / "python/coop/cli.py",
               ROOT / "python/coop/runner.py", ROOT / "python/coop/result.py", ROOT / "python/coop/animate.py",
               ROOT / "python/coop/viewer.py", ROOT / "python/coop/study"]
    files = [p for g in generic for p in ([g] if g.is_file() else sorted([*g.rglob("*.rs"), *g.rglob("*.py")]))]
    pattern = re.compile(r"(algorithms::(" + "|".join(kinds) + r")\b|AlgorithmSpec::[A-Z]|\"kind\": \"("
                         + "|".join(kinds) + r")\"|\bentry\(\"|[\"'](" + "|".join(kinds) + r")[\"']\s*[:,\]])")
    for path in files:
        text = path.read_text()
        if path.suffix == ".rs":
            text = text.split("#[cfg(test)]")[0]  # a unit test's fixture may name one
        for i, line in enumerate(text.splitlines(), 1):
            code = line.split("//")[0] if path.suffix == ".rs" else line.split("#")[0]
            assert not pattern.search(code), f"{path.relative_to(ROOT)}:{i}: {line.strip()}"
