"""coop — decentralized cooperative manipulation, with a Rust core.

A team of robots carries one rigid payload in the plane; each robot sees only its own sensors
and talks only to its one-hop neighbours. Build a :class:`Scenario`, :func:`run` it, and read
numpy arrays off the :class:`Result`::

    import coop
    sc = coop.Scenario(
        payload=coop.Payload.ring(mass_kg=1.0, inertia_kg_m2=0.33),
        robots=coop.robots.on_circle(n=6, radius_m=0.574, mass_kg=0.05),
        algorithm=coop.algorithms.TransportPI(k=0.08, v_des_m_s=0.1),
        duration_s=200.0, dt_s=0.01, seed=1)
    res = coop.run(sc)
    res.payload.pose, res.robots.force, res.network.bytes_sent
"""

from . import algorithms, analysis, graph, robots
from .agents import Agent, Context, Inbox, Local, Outbox
from .env import Env
from ._coop import __version__
from .errors import CoopError, InternalError, NotRecorded, ResultFormatError, RouteError, ScenarioError, WireError
from .result import NetworkStats, Result, RunWarning, load, record_columns
from .runner import ProgressBar, run, sweep
from .study import Study, load_study
from .scenario import Box, Channel, Crash, Friction, Grasp, LinkFailure, Noise, Payload, Record, Scenario, Wall, scenario_schema

__all__ = [
    "Agent", "Box", "Context", "Env", "Inbox", "Local", "Outbox", "Channel", "CoopError", "Crash", "Friction", "Grasp", "InternalError", "LinkFailure",
    "NetworkStats", "Noise", "NotRecorded", "Payload", "ProgressBar", "Record", "Result", "ResultFormatError",
    "RouteError", "RunWarning", "Scenario",
    "ScenarioError", "Study", "Wall", "WireError", "__version__", "algorithms", "analysis", "graph", "load",
    "load_study", "record_columns", "robots", "run", "scenario_schema", "sweep",
]
