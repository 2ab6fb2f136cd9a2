"""The CLI: demo writes its PNG into the current directory; run FILE gives a JSON summary;
every example scenario runs and matches the builder it was generated from."""

import json
import pathlib
import subprocess
import sys

import pytest

import coop
from coop.paper import berman


def test_demo_writes_png_and_table(tmp_path):
    r = subprocess.run([sys.executable, "-m", "coop", "demo"], cwd=tmp_path, capture_output=True, text=True, check=True)
    assert (tmp_path / "coop-demo.png").stat().st_size > 50_000
    assert "PI" in r.stdout and "max_drift_m" in r.stdout


EXAMPLES = sorted((pathlib.Path(__file__).resolve().parent.parent / "examples").glob("*.toml"))


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_runs(path, tmp_path):
    r = subprocess.run([sys.executable, "-m", "coop", "run", str(path), "--out", str(tmp_path / "r.npz"),
                        "--plot", str(tmp_path / "r.png")], capture_output=True, text=True, check=True)
    s = json.loads(r.stdout)
    assert s["n"] >= 4 and (tmp_path / "r.npz").exists() and (tmp_path / "r.png").exists()


def test_berman_examples_match_the_builder():
    for d, k, ki, c in [(1, berman.K, 0.0, "P"), (2, berman.K, 0.0, "P"), (3, berman.K, 0.0, "P"),
                        (3, berman.PI_K, berman.PI_K_I, "PI")]:
        path = pathlib.Path(__file__).resolve().parent.parent / "examples" / f"berman-distribution-{d}-{c}.toml"
        assert coop.Scenario.from_file(path).validate() == berman.scenario(d, k=k, k_i=ki).validate()


def test_el_observer_example_matches_the_builder():
    from coop.paper import el_observer

    path = pathlib.Path(__file__).resolve().parent.parent / "examples" / "el-observer-interaction.toml"
    assert coop.Scenario.from_file(path).validate() == el_observer.scenario("interaction").validate()


def test_predictive_adaptive_example_matches_the_builder():
    from coop.paper import predictive_adaptive

    path = pathlib.Path(__file__).resolve().parent.parent / "examples" / "predictive-adaptive-interaction.toml"
    assert coop.Scenario.from_file(path).validate() == predictive_adaptive.scenario("interaction").validate()


def test_franchi_examples_match_the_builder():
    from coop.paper import franchi

    root = pathlib.Path(__file__).resolve().parent.parent / "examples"
    assert coop.Scenario.from_file(root / "franchi-n6.toml").validate() == franchi.scenario(6, 0.0).validate()
    assert coop.Scenario.from_file(root / "franchi-n20-noisy.toml").validate() == franchi.scenario(20, 0.01).validate()
