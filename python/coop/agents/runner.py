"""The loop that runs :class:`coop.Agent` objects: one :class:`coop.Env` copy, recorded, whose
robots' sensing, exchange and action are their agents' (see :mod:`coop.agents`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import _coop
from ..errors import ScenarioError
from ..result import Result
from . import ArmSense, Context, Inbox, Local, Outbox, build_team, is_outside


def _contexts(d: dict) -> list[Context]:
    """Every robot's context, from the graph the scenario builds."""
    n, edges, _ = _coop.graph_of(d)
    nbs: list[list[int]] = [[] for _ in range(n)]
    for a, b in edges:
        nbs[a].append(b)
        nbs[b].append(a)
    return [Context(i, tuple(sorted(nbs[i])), float(d["dt_s"])) for i in range(n)]


def run_agents(scenario: dict, agents: Any = None) -> Result:
    """Runs ``scenario`` with Python agents (``agents``, or the class its ``algorithm.agent``
    names) and returns its :class:`coop.Result`, recorded as :func:`coop.run` records. A
    scenario whose algorithm is not ``python`` gets one whose messages are as wide as the
    agents' ``message_width``."""
    from ..env import Env

    d = dict(scenario)
    declared = is_outside(d)
    if not declared:
        d["algorithm"] = {"kind": "python"}
    alg = _coop.normalize(d)["algorithm"]
    spec = agents if agents is not None else alg.get("agent")
    if spec is None:
        raise ScenarioError("algorithm.agent", "a \"python\" algorithm needs its agents: pass agents= to coop.run, "
                                               "or name their class here as \"module:Class\"")
    contexts = _contexts(d)
    team = build_team(spec, contexts, dict(alg.get("params") or {}))
    width = max((int(getattr(a, "message_width", 0)) for a in team), default=0)
    if declared and width > alg["message_width"]:
        raise ScenarioError("algorithm.message_width", f"the agents send {width} numbers a message, the scenario "
                                                       f"declares {alg['message_width']}")
    if not declared:
        d["algorithm"] = {"kind": "python", "message_width": width}
    env = Env(d, 1, record=True, autoreset=False, threads=1)
    n, k_n, w, c_w = env.n, env.slots, env.message_width, env.command_width
    nb = env.neighbors
    assert all(tuple(int(j) for j in nb[i] if j >= 0) == contexts[i].neighbors for i in range(n))
    rounds = int(env.scenario["rounds_per_step"])
    record = env.scenario["record"]
    every = int(record["every"])
    keep_probes = "estimates" in record["channels"]
    probe_specs = dict(getattr(team[0], "probes", {}) or {}) if keep_probes else {}
    width = sum(probe_specs.values())
    probe_rows: list[np.ndarray] = []
    last = env.last_step

    command = np.zeros((1, n, c_w))
    message = np.zeros((1, n, k_n, max(w, 1)))[..., :w]
    send = np.zeros((1, n, k_n), dtype=bool)
    obs, info = env.reset()
    while env.running(0):
        k = int(info["step"][0])
        t_s = k * env.dt_s
        sensors, alive = obs["sensors"][0], obs["alive"][0]
        inbox, mask = obs["inbox"][0], obs["inbox_mask"][0]
        send[:] = False
        any_list = False
        for i in range(n):
            if not alive[i]:
                command[0, i] = 0.0
                continue
            a = team[i]
            a.sense(_local(k, t_s, sensors[i], env.dof))
            if rounds > 0:
                items = [(int(nb[i, s]), inbox[i, s].copy()) for s in range(k_n) if mask[i, s]]
                # Its own buffers: an agent sees nothing of what the others send.
                mine, mine_send = np.zeros((k_n, w)), np.zeros(k_n, dtype=bool)
                out = Outbox(i, contexts[i].neighbors, mine, mine_send, w)
                a.exchange(Inbox(items), out)
                message[0, i], send[0, i] = mine, mine_send
                any_list = any_list or out.sent
            u = np.asarray(a.act(), dtype=np.float64).reshape(-1)
            if u.shape[0] > c_w or (env.dof == 0 and u.shape[0] != 2):
                want = "a force (2 values)" if env.dof == 0 else f"at most {c_w} generalized forces"
                raise ValueError(f"robot {i}: act() returned {u.shape[0]} values, the robot takes {want}")
            command[0, i, : u.shape[0]] = u
            command[0, i, u.shape[0]:] = 0.0
        if width and (k % every == 0 or k == last):
            row = np.full((n, width), np.nan)
            for i in range(n):
                if alive[i]:
                    p = np.asarray(team[i].probe(), dtype=np.float64).reshape(-1)
                    if p.shape[0] != width:
                        raise ValueError(f"robot {i}: probe() returned {p.shape[0]} values, its probes "
                                         f"{probe_specs} declare {width}")
                    row[i] = p
            probe_rows.append(row)
        act: Any
        if w and send.any():
            if any_list:
                act = {"command": command, "message": message, "send": send}
            else:  # every robot broadcast: one record per robot, as a Rust broadcast
                act = {"command": command, "message": message[:, :, 0], "send": send.any(axis=2)}
            obs, _, _, _, info = env.step(act)
        else:
            obs, _, _, _, info = env.step(command)
    res = env.result(0)
    if width:
        stacked = np.stack(probe_rows)
        off = 0
        for name, wd in probe_specs.items():
            res.estimates[name] = stacked[:, :, off:off + wd]
            off += wd
    return res


def _local(k: int, t_s: float, row: np.ndarray, dof: int) -> Local:
    if dof == 0:
        return Local(k, t_s, row[0:2].copy(), row[2:4].copy())
    arm = ArmSense(dof, row[:dof].copy(), row[dof:2 * dof].copy(), row[2 * dof:2 * dof + 3].copy(),
                   row[2 * dof + 3:3 * dof + 3].copy())
    z = np.zeros(2)
    return Local(k, t_s, z, z.copy(), arm)
