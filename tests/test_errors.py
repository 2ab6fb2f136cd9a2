"""Bad input: coop.ScenarioError (a ValueError) naming the field, raised before anything runs,
from Python and, as a non-zero exit with the message, from the CLI."""

import math
import subprocess
import sys

import pytest

import coop


def bad(small, mutate):
    d = small.to_dict()
    mutate(d)
    return d


CASES = [
    ("robots", lambda d: d.update(robots=d["robots"][:1])),
    ("dt_s", lambda d: d.update(dt_s=0.0)),
    ("dt_s", lambda d: d.update(dt_s=-0.01)),
    ("duration_s", lambda d: d.update(duration_s=0.001)),
    ("payload.mass_kg", lambda d: d["payload"].update(mass_kg=math.nan)),
    ("algorithm.k", lambda d: d["algorithm"].update(k=math.inf)),
    ("robots[2].attach_m[0]", lambda d: d["robots"][2].update(attach_m=[math.nan, 0.0])),
    ("payload.mass_kg", lambda d: d["payload"].update(mass_kg=0.0)),
    ("payload.inertia_kg_m2", lambda d: d["payload"].update(inertia_kg_m2=-1.0)),
    ("robots[4].attach_m", lambda d: d["robots"][4].update(attach_m=list(d["robots"][1]["attach_m"]))),
    ("channel.drop_prob", lambda d: d.update(channel=coop.Channel(drop_prob=1.2))),
    ("channel.drop_prob", lambda d: d.update(channel=coop.Channel(drop_prob=-0.1))),
    ("channel.latency_rounds", lambda d: d.update(channel=coop.Channel(latency_rounds=0))),
    ("graph.edges[1]", lambda d: d.update(graph=coop.graph.explicit([(0, 1), (2, 17)]))),
    ("payload.colour", lambda d: d["payload"].update(colour="red")),
    ("speed", lambda d: d.update(speed=3)),
]


@pytest.mark.parametrize("field,mutate", CASES)
def test_scenario_error_names_the_field(small, field, mutate):
    with pytest.raises(coop.ScenarioError) as e:
        coop.run(bad(small, mutate))
    assert isinstance(e.value, ValueError)
    assert e.value.field == field, str(e.value)
    assert str(e.value).startswith(field)
    assert e.value.reason


@pytest.mark.parametrize("field,mutate", CASES)
def test_cli_exits_non_zero_with_the_message(small, field, mutate, tmp_path):
    d = bad(small, mutate)
    # Write TOML by hand only for what TOML can express; JSON cannot hold NaN, TOML can.
    p = tmp_path / "bad.toml"
    p.write_text(_to_toml(d))
    r = subprocess.run([sys.executable, "-m", "coop", "run", str(p)], capture_output=True, text=True)
    assert r.returncode != 0
    assert field in r.stderr, r.stderr
    assert "Traceback" not in r.stderr


def _to_toml(d) -> str:
    """A minimal TOML writer for test scenarios (nested dicts, lists, numbers incl. nan/inf)."""

    def val(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float):
            return "nan" if math.isnan(v) else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
        if isinstance(v, int):
            return str(v)
        if isinstance(v, str):
            return '"' + v + '"'
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {val(x)}" for k, x in v.items() if x is not None) + " }"
        return "[" + ", ".join(val(x) for x in v) + "]"

    return "\n".join(f"{k} = {val(v)}" for k, v in d.items() if v is not None) + "\n"


def test_missing_file_is_an_error_not_a_traceback(tmp_path):
    r = subprocess.run([sys.executable, "-m", "coop", "run", str(tmp_path / "nope.toml")], capture_output=True, text=True)
    assert r.returncode != 0 and "nope.toml" in r.stderr and "Traceback" not in r.stderr


def test_wire_decode_of_garbage_is_a_wire_error():
    from coop import _coop

    good = _coop.wire_encode_f64(1, 2, 3, 4, 2.5)
    assert _coop.wire_decode_f64(good) == (1, 2, 3, 4, 2.5)
    for junk in (b"", b"\x07", bytes(good[:-1]), good + b"\x00", b"\x01" + b"\xff" * 20):
        with pytest.raises(coop.WireError):
            _coop.wire_decode_f64(junk)
