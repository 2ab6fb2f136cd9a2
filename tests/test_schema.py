"""The scenario format's JSON Schema (``python -m coop schema``, ``docs/scenario.schema.json``),
derived from the core's serde types: it is current, every scenario the project ships or builds
is valid under it, what it refuses the parser refuses, and the defaults it states are the
ones ``normalize`` fills in."""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys

import jsonschema
import pytest

import coop
from coop import _coop
from coop.paper import berman, el_observer, force_ants, franchi, predictive_adaptive

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCHEMA = coop.scenario_schema()
VALID = jsonschema.Draft202012Validator(SCHEMA)


def _plain(d: dict) -> dict:
    """As a JSON file holds it (tuples as lists)."""
    return json.loads(json.dumps(d))


def test_the_checked_in_schema_is_current():
    out = subprocess.run([sys.executable, "-m", "coop", "schema"], capture_output=True, text=True, check=True).stdout
    assert out == (ROOT / "docs/scenario.schema.json").read_text(), "run: python -m coop schema --out docs/scenario.schema.json"
    jsonschema.Draft202012Validator.check_schema(SCHEMA)


SHIPPED = sorted((ROOT / "examples").glob("*.toml"))
BUILT = {
    "berman": lambda: berman.scenario(2),
    "franchi": lambda: franchi.scenario(6),
    "el_observer": lambda: el_observer.scenario("interaction"),
    "el_observer_kinematic": lambda: el_observer.scenario("kinematic"),
    "predictive_adaptive": lambda: predictive_adaptive.scenario("interaction"),
    "force_ants": lambda: force_ants.plank_scenario(),
    "force_ants_kinematic": lambda: force_ants.plank_scenario("kinematic"),
}


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_every_example_file_is_valid(path):
    VALID.validate(_plain(_coop.parse_toml(path.read_text())))


@pytest.mark.parametrize("name", sorted(BUILT))
def test_every_paper_scenario_is_valid_as_written_and_normalised(name):
    d = BUILT[name]().to_dict()
    VALID.validate(_plain(d))
    VALID.validate(_plain(_coop.normalize(d)))


def _base() -> dict:
    return _plain(berman.scenario(2, duration_s=1.0).to_dict())


def _mutations() -> dict[str, dict]:
    out = {}
    d = _base()
    d["colour"] = "red"
    out["unknown top-level key"] = d
    d = _base()
    d["algorithm"] = {"kind": "telepathy"}
    out["unknown algorithm"] = d
    d = _base()
    d["algorithm"]["k_p"] = 1.0
    out["unknown key in the algorithm's section"] = d
    d = _base()
    d["dt_s"] = "fast"
    out["a string for a number"] = d
    d = _base()
    d["graph"] = {"kind": "ring", "degree": 4}
    out["a key a unit graph does not have"] = d
    d = _base()
    d["record"] = {"channels": ["payload", "smells"]}
    out["an unknown channel"] = d
    d = _base()
    del d["payload"]
    out["no payload"] = d
    return out


@pytest.mark.parametrize("case", sorted(_mutations()))
def test_what_the_schema_refuses_the_parser_refuses(case):
    d = _mutations()[case]
    assert not VALID.is_valid(d), case
    with pytest.raises(coop.ScenarioError):
        _coop.normalize(d)


def _resolve(s: dict) -> dict:
    ref = s.get("$ref")
    return SCHEMA["$defs"][ref.rsplit("/", 1)[1]] if ref else s


def test_the_defaults_it_states_are_what_normalize_fills_in():
    """Every top-level default, and those of the sections with a default, as normalize writes
    them for a scenario that leaves them out."""
    minimal = _base()
    for key in ("noise", "channel", "record", "execution", "initial", "friction", "rounds_per_step", "seed", "name",
                "obstacles"):
        minimal.pop(key, None)
    norm = _plain(_coop.normalize(minimal))
    checked = 0
    for key, prop in SCHEMA["properties"].items():
        if key in minimal:
            continue
        if "default" in prop:
            assert norm[key] == prop["default"], key
            checked += 1
        sub = _resolve(prop)
        for k, p in sub.get("properties", {}).items():
            if "default" in p and isinstance(norm.get(key), dict):
                assert norm[key][k] == p["default"], f"{key}.{k}"
                checked += 1
    assert checked >= 15, checked
