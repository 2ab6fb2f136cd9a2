"""Result.to_rerun: the .rrd it writes, read back with the rerun SDK's own reader, holds every
recorded series on the ``t_s`` timeline, one row per sample, with the recorded values; bad
paths and arguments are refused before anything is written."""

from __future__ import annotations

import pathlib
import sys

import numpy as np
import pytest

import coop
from coop import viewer
from coop.paper import berman, el_observer, franchi
from coop.plot import _to_world, outline_in_body

pytest.importorskip("rerun")
pa = pytest.importorskip("pyarrow")  # a dependency of rerun-sdk


# --- reading a recording back ------------------------------------------------------------------

def _dense(arr) -> np.ndarray:
    """A column of nested lists of equal lengths (one list per row) as an array (rows, …)."""
    import pyarrow.compute as pc

    shape = [len(arr)]
    while pa.types.is_list(arr.type) or pa.types.is_large_list(arr.type) or pa.types.is_fixed_size_list(arr.type):
        if not pa.types.is_fixed_size_list(arr.type) and len(arr):
            lengths = pc.list_value_length(arr)
            assert pc.min(lengths).as_py() == pc.max(lengths).as_py(), "rows of unequal lengths"
        rows = len(arr)
        arr = arr.flatten()
        shape.append(len(arr) // rows if rows else 0)
    return arr.to_numpy(zero_copy_only=False).reshape(shape)


def _entity(columns: dict) -> dict[str, np.ndarray]:
    """One entity's columns sorted by sample: ``sample``, ``t_ns`` and each component by its
    type's name (``Position2D``, ``Scalar``, …)."""
    out = {"sample": columns.pop("sample").to_numpy(), "t_ns": columns.pop("t_s").cast(pa.int64()).to_numpy()}
    order = np.argsort(out["sample"], kind="stable")
    out = {k: v[order] for k, v in out.items()}
    out.update({name: _dense(col)[order] for name, col in columns.items()})
    return out


def read(path: pathlib.Path) -> dict[str, dict[str, np.ndarray]]:
    """Every entity with rows on the timelines (static ones left out), by path without the
    leading '/': with rerun.chunk.RrdReader where there is one (0.47), else rerun.dataframe
    (0.23 has that, not the chunk reader)."""
    try:
        from rerun.chunk import RrdReader
    except ImportError:
        return _read_dataframe(path)
    parts: dict[str, dict[str, list]] = {}
    for chunk in RrdReader(path).stream():
        if chunk.is_static:
            continue
        assert sorted(chunk.timeline_names) == ["sample", "t_s"], (chunk.entity_path, chunk.timeline_names)
        batch = chunk.to_record_batch()
        cols = parts.setdefault(chunk.entity_path.lstrip("/"), {})
        for f, col in zip(batch.schema, batch.columns):
            meta = f.metadata or {}
            if meta.get(b"rerun:kind") == b"index":
                name = f.name
            elif meta.get(b"rerun:kind") == b"data":
                name = meta[b"rerun:component_type"].decode().rpartition(".")[2]
            else:
                continue  # row ids
            cols.setdefault(name, []).append(col)
    return {e: _entity({k: pa.concat_arrays(v) for k, v in cols.items()}) for e, cols in parts.items()}


def _read_dataframe(path: pathlib.Path) -> dict[str, dict[str, np.ndarray]]:
    df = pytest.importorskip("rerun.dataframe")
    rec = df.load_recording(str(path))
    out = {}
    for e in sorted({c.entity_path for c in rec.schema().component_columns() if not c.is_static}):
        table = rec.view(index="t_s", contents=e).select().read_all()
        # Columns are named "<entity>:<component type>" there, beside "sample" and "t_s".
        cols = {name.rpartition(":")[2]: table[name].combine_chunks() for name in table.column_names}
        out[e.lstrip("/")] = _entity(cols)
    return out


# --- runs --------------------------------------------------------------------------------------

CRASHED, CRASH_T = 1, 20.0


@pytest.fixture(scope="module")
def franchi_run():
    """Franchi with 4 robots (7501 samples), every estimate, the truth and the network, and a
    crash: robot 1 at 20 s."""
    d = franchi.scenario(4).to_dict()
    d["record"] = {"channels": ["payload", "robots", "forces", "estimates", "truth", "network"]}
    d["channel"] = {"crashes": [{"robot": CRASHED, "t_s": CRASH_T}]}
    return coop.run(d)


@pytest.fixture(scope="module")
def franchi_rrd(franchi_run, tmp_path_factory):
    path = tmp_path_factory.mktemp("rrd") / "franchi.rrd"
    assert franchi_run.to_rerun(path) == path
    return read(path)


@pytest.fixture(scope="module")
def transport_run():
    """transport_pi (Berman's distribution 2: 6 robots, 201 samples), default channels: no
    network, no truth."""
    return coop.run(berman.scenario(2, duration_s=2.0))


def per_robot(prefix: str, names, ids) -> set[str]:
    return {f"{prefix}/{name}/robot_{i}" for name in names for i in ids}


SCENE = {"world/payload/outline", "world/payload/origin", "world/payload/heading", "world/payload/com",
         "world/robots", "world/robots/force", "payload/pose", "payload/twist", "robots/alive"}


# --- what is written ---------------------------------------------------------------------------

def test_every_recorded_series_is_an_entity_with_one_row_per_sample(franchi_run, franchi_rrd):
    res, n = franchi_run, franchi_run.n
    per_robot_truth = [k for k, a in res.truth.items() if np.ndim(a) == 3]
    expected = (SCENE | per_robot("estimates", res.estimates, range(n))
                | {f"truth/{k}" for k in res.truth if k not in per_robot_truth}
                | per_robot("truth", per_robot_truth, range(n)) | per_robot("network", res.network.fields, range(n)))
    assert set(franchi_rrd) == expected
    t_ns = np.round(res.t * 1e9).astype(np.int64)
    for name, e in franchi_rrd.items():
        assert len(e["sample"]) == len(res.t), name
        np.testing.assert_array_equal(e["sample"], np.arange(len(res.t)), err_msg=name)
        np.testing.assert_array_equal(e["t_ns"], t_ns, err_msg=name)


def test_payload_values_read_back_are_the_recorded_ones(franchi_run, franchi_rrd):
    pose = franchi_run.payload.pose
    # Time series keep float64; scene coordinates are rerun's float32.
    np.testing.assert_array_equal(franchi_rrd["payload/pose"]["Scalar"], pose)
    np.testing.assert_array_equal(franchi_rrd["payload/twist"]["Scalar"], franchi_run.payload.twist)
    origin = franchi_rrd["world/payload/origin"]["Position2D"]  # (T, 1 point, 2)
    np.testing.assert_array_equal(origin[:, 0], pose[:, :2].astype(np.float32))
    np.testing.assert_array_equal(franchi_rrd["world/payload/com"]["Position2D"][:, 0],
                                  franchi_run.payload.com.astype(np.float32))
    body = outline_in_body(franchi_run.scenario["payload"]["shape"])
    strips = franchi_rrd["world/payload/outline"]["LineStrip2D"]  # (T, 1 strip, k + 1 points, 2)
    assert strips.shape == (len(pose), 1, len(body), 2)
    turned = int(np.argmax(np.abs(np.sin(pose[:, 2]))))
    assert abs(np.sin(pose[turned, 2])) > 0.5  # the outline's points are placed with its rotation
    for k in (0, len(pose) // 2, turned, len(pose) - 1):
        np.testing.assert_allclose(strips[k, 0], _to_world(body, pose[k]), rtol=0, atol=1e-6)


def test_robots_are_points_and_a_crashed_one_is_greyed(franchi_run, franchi_rrd):
    res = franchi_run
    robots = franchi_rrd["world/robots"]
    np.testing.assert_array_equal(robots["Position2D"], res.robots.pos.astype(np.float32))
    colors = robots["Color"]
    assert colors.shape == (len(res.t), res.n)
    dead = ~res.robots.alive[:, CRASHED]
    assert dead.any() and not dead[0] and res.t[np.argmax(dead)] >= CRASH_T
    assert (colors[dead, CRASHED] == viewer.CRASHED).all()
    assert (colors[~dead, CRASHED] == viewer.PALETTE[CRASHED]).all()
    assert (colors[:, 0] == viewer.PALETTE[0]).all()
    np.testing.assert_array_equal(franchi_rrd["robots/alive"]["Scalar"][:, 0], res.robots.alive.sum(axis=1))


def test_estimates_truth_and_network_read_back_per_robot(franchi_run, franchi_rrd):
    res = franchi_run
    for name, a in res.estimates.items():
        for i in range(res.n):
            # NaN (nothing estimated yet) stays NaN: assert_array_equal takes NaN as equal.
            np.testing.assert_array_equal(franchi_rrd[f"estimates/{name}/robot_{i}"]["Scalar"], a[:, i, :],
                                          err_msg=f"{name} robot {i}")
    assert np.isnan(res.estimates["m"][0]).all() and np.isfinite(res.estimates["m"][-1, 0]).all()
    m = franchi_rrd["truth/m"]["Scalar"]
    assert m.shape == (len(res.t), 1) and (m == res.truth["m"][0]).all()  # the constant over the run
    np.testing.assert_array_equal(franchi_rrd["truth/z_c"]["Scalar"], res.truth["z_c"])
    np.testing.assert_array_equal(franchi_rrd["truth/z_i/robot_2"]["Scalar"], res.truth["z_i"][:, 2])
    series = res.network.series
    for k, field in enumerate(res.network.fields):
        for i in range(res.n):
            got = franchi_rrd[f"network/{field}/robot_{i}"]["Scalar"][:, 0]
            np.testing.assert_array_equal(got, series[:, i, k].astype(np.float64), err_msg=f"{field} robot {i}")
    assert series[-1, 0, res.network.fields.index("bytes_sent")] > 0


def test_transport_pi_writes_only_what_it_recorded_and_every_and_robots_select(transport_run, tmp_path):
    res = transport_run
    path = res.to_rerun(tmp_path / "pi.rrd", every=7, robots=[0, 3])
    got = read(path)
    assert set(got) == SCENE | per_robot("estimates", res.estimates, [0, 3])  # no truth, no network
    rows = np.r_[np.arange(0, len(res.t), 7), len(res.t) - 1]
    assert rows[-1] != rows[-2]  # the last sample is one more than every 7th
    for name, e in got.items():
        np.testing.assert_array_equal(e["sample"], rows, err_msg=name)
    np.testing.assert_array_equal(got["estimates/v_meas/robot_3"]["Scalar"], res.estimates["v_meas"][rows, 3])
    np.testing.assert_array_equal(got["world/robots"]["Position2D"], res.robots.pos[rows].astype(np.float32))


def test_force_arrows_are_the_forces_at_the_robots_times_the_scale(transport_run, tmp_path):
    res = transport_run
    f, p = res.robots.force, res.robots.pos
    arrows = read(res.to_rerun(tmp_path / "f.rrd", force_scale_m_per_n=0.25))["world/robots/force"]
    np.testing.assert_array_equal(arrows["Position2D"], p.astype(np.float32))
    np.testing.assert_allclose(arrows["Vector2D"], 0.25 * f, rtol=1e-6, atol=1e-7)
    # By default the largest force is drawn as long as the payload's circumradius.
    arrows = read(res.to_rerun(tmp_path / "auto.rrd"))["world/robots/force"]
    radius = np.hypot(*outline_in_body(res.scenario["payload"]["shape"]).T).max()
    assert np.hypot(f[..., 0], f[..., 1]).max() > 0
    assert np.hypot(arrows["Vector2D"][..., 0], arrows["Vector2D"][..., 1]).max() == pytest.approx(radius, rel=1e-6)


def test_manipulators_are_drawn_base_to_tip(tmp_path):
    d = el_observer.scenario().replace(duration_s=0.2).to_dict()
    d["robots"][1]["arm"]["links"][0]["mass_kg"] = 4.0  # robot 1's constant truth π differs
    res = coop.run(d)
    assert not np.array_equal(res.truth["pi"][1], res.truth["pi"][0])
    got = read(res.to_rerun(tmp_path / "arms.rrd"))
    for i in range(res.n):
        strips = got[f"world/arms/robot_{i}"]["LineStrip2D"]  # (T, 1, points, 2)
        pts = res.arms.points[:, i]
        keep = np.isfinite(pts[0, :, 0])
        np.testing.assert_array_equal(strips[:, 0], pts[:, keep].astype(np.float32))
    assert {f"truth/pi/robot_{i}" for i in range(res.n)} <= set(got)  # a constant per robot, (n, w)
    np.testing.assert_array_equal(got["truth/pi/robot_1"]["Scalar"],
                                  np.broadcast_to(res.truth["pi"][1], (len(res.t), res.truth["pi"].shape[1])))


# --- what is refused ---------------------------------------------------------------------------

@pytest.mark.parametrize("name, error", [
    ("run.png", ValueError),
    ("run", ValueError),
    ("missing/run.rrd", FileNotFoundError),
    ("folder.rrd", IsADirectoryError),
])
def test_a_bad_path_is_refused_naming_it(transport_run, tmp_path, name, error):
    (tmp_path / "folder.rrd").mkdir()
    path = tmp_path / name
    with pytest.raises(error, match=str(path).replace("\\", "\\\\")):
        transport_run.to_rerun(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder.rrd"]  # nothing written


@pytest.mark.skipif(sys.platform == "win32" or not hasattr(__import__("os"), "geteuid")
                    or __import__("os").geteuid() == 0, reason="root writes anywhere")
def test_an_unwritable_directory_is_refused(transport_run, tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir(mode=0o500)
    with pytest.raises(PermissionError, match="not writable"):
        transport_run.to_rerun(ro / "run.rrd")


@pytest.mark.parametrize("kw, field", [({"every": 0}, "every"), ({"every": 1.5}, "every"), ({"robots": [6]}, "robots"),
                                       ({"force_scale_m_per_n": -1.0}, "force_scale_m_per_n")])
def test_bad_arguments_are_refused_before_writing(transport_run, tmp_path, kw, field):
    with pytest.raises(ValueError, match=field):
        transport_run.to_rerun(tmp_path / "run.rrd", **kw)
    assert not (tmp_path / "run.rrd").exists()


def test_without_the_sdk_the_error_says_what_to_install(transport_run, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "rerun", None)  # import rerun now raises ImportError
    with pytest.raises(ImportError, match=r"pip install 'coop\[viewer\]'"):
        transport_run.to_rerun(tmp_path / "run.rrd")


def test_rerun_disabled_is_an_error_not_an_empty_file(transport_run, tmp_path, monkeypatch):
    monkeypatch.setenv("RERUN", "off")
    with pytest.raises(RuntimeError, match="RERUN=off"):
        transport_run.to_rerun(tmp_path / "run.rrd")
    assert not (tmp_path / "run.rrd").exists()


def test_the_docs_examples_run(root, tmp_path, monkeypatch):
    """docs/viewer.md's Python blocks, in order, in an empty directory: the example writes
    run.rrd there and the last block reads its payload pose back."""
    pytest.importorskip("rerun.chunk")  # the reading block's reader (rerun 0.47 has it)
    import re

    doc = (root / "docs/viewer.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", doc, flags=re.S)
    assert len(blocks) == 3
    monkeypatch.chdir(tmp_path)
    ns: dict = {}
    for code in blocks:
        exec(compile(code, "docs/viewer.md", "exec"), ns)
    res = ns["res"]
    assert ns["table"].num_rows == len(res.t) // 10 + 1  # run.rrd as the options block rewrote it, every=10
    assert (tmp_path / "run.rrd").stat().st_size > 0
