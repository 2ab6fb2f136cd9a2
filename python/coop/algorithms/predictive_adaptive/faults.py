"""predictive_adaptive under channel faults and an arm's crash: the scenario of one run of the
manipulator fault study (``docs/studies/el-observer-faults.toml``, which measures both
manipulator algorithms; its row, shared with el_observer, is
:func:`coop.algorithms.el_observer.faults.row`).

Its reproduction's ``interaction`` case (star around robot 0, three rounds per step) with the
channel's drops and latency and optionally one arm's crash-stop mid-move. With a latency of 2
rounds the answers come a step late (warned ``delayed_answers``: same-step answers would need
five rounds per step); nothing is retuned for the channel.
"""

from __future__ import annotations

from ...scenario import Scenario
from ..el_observer.faults import NO_CRASH, channel, row  # noqa: F401  (the study's row)


def scenario(drop_prob: float = 0.0, latency_rounds: int = 1, crash: int = NO_CRASH, seed: int = 1) -> Scenario:
    """The interaction case (``coop.paper.predictive_adaptive``) on this channel; ``crash`` an
    arm's id (0 is the coordinator) or :data:`NO_CRASH`."""
    from .paper import scenario as paper_scenario

    d = paper_scenario("interaction", seed=seed).to_dict()
    d["channel"] = channel(drop_prob, latency_rounds, crash)
    d["name"] = f"{d['name']}-faults"
    return Scenario.from_dict(d)
