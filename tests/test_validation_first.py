"""What a run refuses, ``Scenario.validate()`` (and so a sweep's fail-fast) refuses first, with the
same field.

Every refusal a run can raise is a ``ScenarioError`` made while the plan is built: parsing, the
scenario's own checks, each algorithm's ``validate`` (before anything is built) and ``check``
(against the built graph and arms), the arms' placement and wrists, and the memory estimate.
``Plan::build`` runs them all, ``validate`` is ``Plan::build``, and the runtime past it makes
no ``ScenarioError`` at all (the first test reads the source to hold that). The table then
builds one scenario per refusal that needs the built plan and shows ``validate`` raising it."""

import pathlib
import re

import pytest

import coop
from coop.paper import berman, el_observer, force_ants, predictive_adaptive

ROOT = pathlib.Path(__file__).resolve().parent.parent
SRC = ROOT / "crates/coop_core/src"


def test_the_runtime_past_the_plan_makes_no_scenario_error():
    """ScenarioError is constructed only where the plan is built: scenario/, the algorithms'
    checks, the shared number checks, the types' own rules that validation calls (the arm model,
    the channel, the shapes and obstacles, the friction, the recording's size, the verdict's
    tolerances) and the memory check that Plan::build calls."""
    allowed = {"error.rs", "check.rs", "model/arm.rs", "sim/memory.rs", "net/channel.rs", "plant/shape.rs",
               "plant/friction.rs", "record/spec.rs", "verdict/mod.rs"}
    made = re.compile(r"ScenarioError::new|ScenarioError \{|(?<![.\w])err\(|CoreError::Scenario")
    for path in sorted(SRC.rglob("*.rs")):
        rel = path.relative_to(SRC).as_posix()
        if rel.startswith(("scenario/", "algorithms/")) or rel in allowed:
            continue
        code = path.read_text().split("#[cfg(test)]")[0]
        for i, line in enumerate(code.splitlines(), 1):
            assert not made.search(line.split("//")[0]), f"{rel}:{i}: {line.strip()}"
    plan = (SRC / "scenario/plan.rs").read_text()
    assert "algorithm().check(&plan.setup())" in plan and "memory::check(&plan)" in plan
    sim = (SRC / "sim/mod.rs").read_text()
    assert "let plan = Plan::build(spec)?;\n    run_plan(&plan, progress)" in sim


def _el_disconnected():
    d = el_observer.scenario(duration_s=0.01).to_dict()
    d["graph"] = coop.graph.explicit([(0, 1), (2, 3)])
    return d


def _el_fast_observer():
    d = el_observer.scenario(duration_s=0.01).to_dict()
    d["algorithm"]["gains"] = {"k_o": 1e4}
    return d


def _pa_on_a_ring():
    d = predictive_adaptive.scenario(duration_s=0.01).to_dict()
    d["graph"] = coop.graph.ring()
    return d


def _pa_no_rounds():
    d = predictive_adaptive.scenario(duration_s=0.01).to_dict()
    d["rounds_per_step"] = 0
    return d


def _link_failure_off_the_graph():
    d = berman.scenario(1, duration_s=0.1).to_dict()
    d["channel"] = {"link_failures": [{"a": 0, "b": 3, "t0_s": 0.0, "t1_s": 1.0}]}
    return d


def _arm_out_of_reach():
    d = el_observer.scenario(duration_s=0.01).to_dict()
    d["robots"][1]["arm"]["base_m"] = [50.0, 50.0]
    return d


def _too_big_for_memory():
    d = berman.scenario(1, duration_s=0.1).to_dict()
    d["execution"] = {"max_memory_bytes": 1000}
    d["record"] = {"channels": []}  # else the recording is the part named
    return d


def _duplicate_edge():
    d = berman.scenario(1, duration_s=0.1).to_dict()
    d["graph"] = coop.graph.explicit([(0, 1), (1, 0)])
    return d


def _force_ants_overshoot():
    d = force_ants.sync_scenario(64).to_dict()
    d["algorithm"]["sync_gain_per_s"] = 2.0
    return d


CASES = [
    ("graph", _el_disconnected),
    ("algorithm.gains.k_o", _el_fast_observer),
    ("graph", _pa_on_a_ring),
    ("rounds_per_step", _pa_no_rounds),
    ("channel.link_failures[0]", _link_failure_off_the_graph),
    ("robots[1].arm", _arm_out_of_reach),
    ("robots", _too_big_for_memory),
    ("graph.edges[1]", _duplicate_edge),
    ("algorithm.sync_gain_per_s", _force_ants_overshoot),
]


@pytest.mark.parametrize("field,make", CASES, ids=[m.__name__.strip("_") for _, m in CASES])
def test_validate_refuses_first_what_a_run_refuses(field, make):
    d = make()
    with pytest.raises(coop.ScenarioError) as run_error:
        coop.run(d)
    with pytest.raises(coop.ScenarioError) as validate_error:
        coop.Scenario.from_dict(d).validate()
    assert run_error.value.field == validate_error.value.field == field, (run_error.value, validate_error.value)
    # A sweep's fail-fast names the scenario and the same field, before any runs.
    with pytest.raises(coop.ScenarioError) as sweep_error:
        coop.sweep([berman.scenario(1, duration_s=0.1), d])
    assert sweep_error.value.field == f"scenarios[1].{field}"


def test_the_table_covers_every_post_validation_check():
    """Each algorithm that implements `check` (the seam's refusals that need the built plan) has
    rows here: a new one fails this test until it gets them."""
    covered = {"el_observer": (_el_disconnected, _el_fast_observer),
               "predictive_adaptive": (_pa_on_a_ring, _pa_no_rounds)}
    checking = sorted(p.parent.name for p in (SRC / "algorithms").glob("*/*.rs")
                      if re.search(r"fn check\(&self, setup", p.read_text()))
    assert checking == sorted(covered), checking
    rows = {m for _, m in CASES}
    assert all(m in rows for ms in covered.values() for m in ms)
