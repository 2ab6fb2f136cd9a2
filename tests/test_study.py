"""coop.Study: runs derived from axes and seeds, bit-identical to coop.run on every executor,
failures kept with their parameters, a resumable directory, the table, the CLI, Dask."""

from __future__ import annotations

import json
import pickle
from concurrent.futures import Future

import numpy as np
import pytest

import coop
from coop.paper import franchi
from coop.study import execute, run_key

pd = pytest.importorskip("pandas")

NOISE, DROP = "noise.velocity_std_m_s", "channel.drop_prob"


def base() -> coop.Scenario:
    """franchi, 6 robots, noisy preset, short (its identification phases only: ≈ 0.05 s a run)."""
    sc = franchi.scenario(6, 0.01, "estimated", 1)
    return sc.replace(duration_s=franchi.identification_s(sc))


def small(**kw) -> coop.Study:
    return coop.Study(base(), {NOISE: [0.0, 0.02], DROP: [0.0, 0.3]}, seeds=2, name="s", **kw)


def test_runs_are_derived_in_a_documented_order_with_stable_keys():
    st = small()
    assert len(st) == 8
    assert [r.params for r in st.runs[:3]] == [
        {NOISE: 0.0, DROP: 0.0, "seed": 1}, {NOISE: 0.0, DROP: 0.0, "seed": 2}, {NOISE: 0.0, DROP: 0.3, "seed": 1}]
    assert st.runs[7].params == {NOISE: 0.02, DROP: 0.3, "seed": 2}
    assert [r.name for r in st.runs[:2]] == ["s-0000", "s-0001"]
    # The key is the hash of the parameters and the scenario: the same in another study,
    # whatever the order of the axes.
    other = coop.Study(base(), {DROP: [0.3], NOISE: [0.02]}, seeds=[2])
    assert other.runs[0].key == st.runs[7].key == run_key({"seed": 2, DROP: 0.3, NOISE: 0.02}, st.runs[7].scenario)
    # Each run's scenario carries its parameters.
    s7 = st.runs[7].scenario
    assert (s7["noise"]["velocity_std_m_s"], s7["channel"]["drop_prob"], s7["seed"]) == (0.02, 0.3, 2)
    # seeds=k starts at the base's own seed.
    assert [r.params["seed"] for r in coop.Study(base().replace(seed=7), {}, seeds=3).runs] == [7, 8, 9]


def test_zipped_axes_and_builders():
    z = coop.Study(base(), {NOISE: [0.0, 0.01, 0.02], DROP: [0.0, 0.1, 0.2]}, zip=True)
    assert [(r.params[NOISE], r.params[DROP]) for r in z.runs] == [(0.0, 0.0), (0.01, 0.1), (0.02, 0.2)]
    b = coop.Study(franchi.scenario, {"n": [6, 8], "sigma": [0.0]}, seeds=[3], fixed={"mode": "ideal"})
    assert [(len(r.scenario["robots"]), r.scenario["seed"], r.scenario["algorithm"]["mode"]) for r in b.runs] == [
        (6, 3, "ideal"), (8, 3, "ideal")]


@pytest.mark.parametrize("kw, field", [
    ({"axes": {"noise.velocity_std": [0.1]}}, "axes.noise.velocity_std"),
    ({"axes": {NOISE: []}}, f"axes.{NOISE}"),
    ({"axes": {NOISE: 0.1}}, f"axes.{NOISE}"),
    ({"axes": {NOISE: [-1.0]}}, "runs[0]"),
    ({"axes": {NOISE: [0.1, 0.2], DROP: [0.1]}, "zip": True}, "axes"),
    ({"axes": {NOISE: [0.1, 0.1]}}, "axes"),
    ({"axes": {"seed": [1]}, "seeds": 2}, "seeds"),
    ({"axes": {}, "seeds": 0}, "seeds"),
    ({"axes": {}, "seeds": [1, 1]}, "seeds"),
    ({"axes": {}, "seeds": 1.5}, "seeds"),
    ({"axes": {}, "seeds": "3"}, "seeds"),
    ({"axes": {}, "seeds": [1, 2.5]}, "seeds[1]"),
    ({"axes": {}, "seeds": [-1]}, "seeds[0]"),
])
def test_bad_studies_are_refused_before_anything_runs(kw, field):
    with pytest.raises(coop.ScenarioError) as e:
        coop.Study(base(), kw.pop("axes"), **kw)
    assert e.value.field.startswith(field), e.value


def test_every_run_is_the_run_of_its_scenario_on_every_executor():
    serial = small().run(keep_results=True)
    assert not serial.failures
    for row in serial.rows:
        alone = coop.run(row.run.scenario)
        assert np.array_equal(row.result.payload.pose, alone.payload.pose)
        for k, v in alone.estimates.items():
            assert np.array_equal(row.result.estimates[k], v, equal_nan=True), k
    t = serial.table()
    assert list(t["index"]) == list(range(8)) and (t["status"] == "ok").all()
    assert {NOISE, DROP, "seed", "wall_s", "z_C_err_m", "m_rel_err", "msgs_dropped"} <= set(t.columns)
    # Drops happen where asked and nowhere else.
    assert (t[t[DROP] == 0.0]["msgs_dropped"] == 0).all() and (t[t[DROP] > 0]["msgs_dropped"] > 0).all()
    metrics = ["z_C_err_m", "m_rel_err", "J_rel_err", "msgs_dropped"]
    for ex, workers in (("threads", 2), ("processes", 2)):
        other = small().run(ex, workers=workers).table()
        for k in metrics:
            assert np.array_equal(other[k].to_numpy(), t[k].to_numpy(), equal_nan=True), (ex, k)


class _OwnExecutor:
    """Anything with submit() whose futures have result() (here: run at once)."""

    def __init__(self) -> None:
        self.calls = 0

    def submit(self, fn, *args):
        self.calls += 1
        f: Future = Future()
        f.set_result(fn(*args))
        return f


def test_any_submit_executor_and_a_failing_run_kept_with_its_parameters(monkeypatch):
    import coop.runner

    real = coop.runner._run_quiet

    def flaky(d):
        if d["seed"] == 2 and d["channel"]["drop_prob"] == 0.3:
            raise RuntimeError("boom")
        return real(d)

    monkeypatch.setattr(coop.runner, "_run_quiet", flaky)
    ex = _OwnExecutor()
    st = small().run(ex)
    assert ex.calls == 8
    assert [(f.run.params[NOISE], f.run.params[DROP], f.run.params["seed"]) for f in st.failures] == [
        (0.0, 0.3, 2), (0.02, 0.3, 2)]
    assert all(f.error == "RuntimeError: boom" for f in st.failures)
    t = st.table()
    assert list(t["status"]).count("ok") == 6 and t.loc[t["status"] == "error", "z_C_err_m"].isna().all()


def test_a_lost_future_is_a_failure_not_a_crash():
    class Lost:
        def submit(self, fn, *args):
            f: Future = Future()
            f.set_exception(OSError("worker died")) if args[0]["seed"] == 1 else f.set_result(fn(*args))
            return f

    st = small().run(Lost())
    assert len(st.failures) == 4 and all("worker died" in f.error for f in st.failures)


def test_a_directory_resumes_and_holds_the_table_and_results(tmp_path, monkeypatch):
    pytest.importorskip("pyarrow")
    out = tmp_path / "study"
    first = small().run(out=out, save_results=True)
    t = pd.read_parquet(out / "table.parquet")
    # NaN where no robot of a run holds a z_C estimate: equal as NaN.
    np.testing.assert_array_equal(t["z_C_err_m"].to_numpy(), first.table()["z_C_err_m"].to_numpy())
    assert len(list((out / "runs").glob("*.json"))) == 8 and len(list((out / "runs").glob("*.npz"))) == 8
    assert json.loads((out / "study.json").read_text())["runs"][3]["run"] == first.runs[3].key
    # The results are read back lazily and are the runs' own.
    assert np.array_equal(first.result(5).payload.pose, coop.run(first.runs[5].scenario).payload.pose)
    # Resumed: nothing runs again; a row removed (or failed) runs again.
    calls = []
    real = execute.run_one
    monkeypatch.setattr(execute, "run_one", lambda d, *a: (calls.append(d["seed"]), real(d, *a))[1])
    again = small().run(out=out, save_results=True)
    assert calls == [] and all(r.status == "cached" for r in again.rows)
    np.testing.assert_array_equal(again.table()["z_C_err_m"].to_numpy(), t["z_C_err_m"].to_numpy())
    (out / "runs" / f"{first.runs[6].key}.json").unlink()
    small().run(out=out, save_results=True)
    assert calls == [first.runs[6].params["seed"]]


def peak_speed(res) -> dict:
    return {"peak_speed_m_s": float(np.abs(res.payload.twist[:, :2]).max()), "n": -1}


def test_metrics_of_ones_own_become_columns_on_every_executor():
    t = small(metrics=peak_speed).run("processes", workers=2).table()
    for i in (0, 7):
        res = coop.run(small().runs[i].scenario)
        assert t["peak_speed_m_s"][i] == peak_speed(res)["peak_speed_m_s"]
    assert (t["n"] == -1).all()  # a metric wins over the summary's key of the same name
    by_name = coop.Study(base(), {}, metrics="test_study:peak_speed").run().table()
    assert "peak_speed_m_s" in by_name.columns
    with pytest.raises(coop.ScenarioError, match="study.metrics"):
        coop.Study(base(), {}, metrics="nope:f")
    bad = coop.Study(base(), {}, metrics=lambda res: [1]).run()
    assert "metrics must return a dict" in bad.failures[0].error


def test_what_travels_is_small():
    st = small()
    assert len(pickle.dumps(st.runs[0].scenario)) < 8 << 10
    reply = execute.run_one(st.runs[0].scenario, False)
    assert reply["ok"] and len(pickle.dumps(reply)) < 4 << 10


def test_the_cli_runs_a_study_file_and_resumes(tmp_path, capsys):
    pytest.importorskip("pyarrow")
    from coop.cli import main

    (tmp_path / "base.toml").write_text(base().to_toml())
    f = tmp_path / "noise.toml"
    f.write_text('name = "noise"\nbase = "base.toml"\nseeds = 2\n[axes]\n"noise.velocity_std_m_s" = [0.0, 0.02]\n'
                 '[[figures]]\nfile = "m.png"\nx = "noise.velocity_std_m_s"\ny = ["m_rel_err", "z_C_err_m"]\n')
    out = tmp_path / "out"
    assert main(["study", str(f), "--out", str(out), "--workers", "2", "--executor", "threads", "--quiet"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert (rep["runs"], rep["failed"], rep["cached"]) == (4, 0, 0) and rep["table"]
    assert rep["figures"] == [str(out / "m.png")] and (out / "m.png").stat().st_size > 10_000
    assert main(["study", str(f), "--out", str(out), "--quiet"]) == 0
    assert json.loads(capsys.readouterr().out)["cached"] == 4
    f.write_text('base = "base.toml"\n[axes]\n"noise.nope" = [0.0]\n')
    assert main(["study", str(f), "--out", str(out)]) == 2
    assert "axes.noise.nope" in capsys.readouterr().err
    for text, field in (('[[figures]]\nfile = "a.png"\nx = "noise.nope"\ny = "m_rel_err"\n', "study.figures[0].x"),
                        ('[[figures]]\nfile = "a.gif"\nx = "seed"\ny = "m_rel_err"\n', "study.figures[0].file"),
                        ('nope = 1\n', "study.nope")):
        f.write_text('base = "base.toml"\nseeds = 2\n' + text)
        assert main(["study", str(f), "--out", str(out)]) == 2
        assert field in capsys.readouterr().err, field


def test_the_figure_draws_the_median_and_quartiles_and_counts_what_it_left_out():
    from coop.study.figures import metric_vs_axis, spread

    assert spread([1.0, 2.0, 3.0, 4.0, float("nan")]) == (2.5, 1.75, 3.25, 1)
    t = pd.DataFrame({"x": [0, 0, 0, 1, 1, 1], "seed": [1, 2, 3] * 2, "status": ["ok"] * 5 + ["error"],
                      "m": [1.0, 2.0, 3.0, 10.0, float("nan"), 99.0]})
    fig = metric_vs_axis(t, "x", "m")
    ax = fig.axes[0]
    assert list(ax.lines[0].get_ydata()) == [2.0, 10.0]
    assert "1 runs without a value" in ax.get_legend().get_texts()[0].get_text()
    assert "1 failed" in fig._suptitle.get_text()
    with pytest.raises(ValueError, match="'nope': not a column"):
        metric_vs_axis(t, "x", "nope")


def test_a_two_worker_dask_cluster_gives_the_serial_study_and_sweep():
    pytest.importorskip("distributed")
    serial = small().run().table()
    dask = small().run("dask", workers=2).table()  # a local cluster started and closed by the study
    for k in ("z_C_err_m", "m_rel_err", "J_rel_err", "msgs_dropped", "bytes_per_robot_step"):
        assert np.array_equal(dask[k].to_numpy(), serial[k].to_numpy(), equal_nan=True), k
    # A Client the caller owns: coop.sweep takes it as it is (no get_executor()).
    client = execute.dask_local_client(2)
    try:
        runs = small().runs[::3]
        for run, got in zip(runs, coop.sweep([r.scenario for r in runs], executor=client)):
            assert np.array_equal(got.payload.pose, coop.run(run.scenario).payload.pose)
    finally:
        cluster = client.cluster
        client.close()
        cluster.close()


def test_the_reproductions_study_files_derive_their_runs(root):
    """docs/studies' files behind the franchi noise and fault sweeps (their scripts run them)."""
    from coop.algorithms.franchi import faults

    noise = coop.load_study(root / "docs/studies/franchi-noise-sweep.toml")
    assert len(noise) == 140 and noise.runs[0].scenario == franchi.scenario(6, 0.0, "estimated", 1).validate()
    lossy = coop.load_study(root / "docs/studies/franchi-faults-lossy.toml")
    crash = coop.load_study(root / "docs/studies/franchi-faults-crash.toml", seeds=2)
    assert (len(lossy), len(crash)) == (60, 20) and lossy.metrics is faults.row
    last = crash.runs[-1]
    assert last.params == {"phase": "track", "crashed": 2, "seed": 2}
    assert [c["robot"] for c in last.scenario["channel"]["crashes"]] == [0, 3]
    assert last.scenario["channel"]["crashes"][1]["t_s"] == 62.0 + 1.3
    assert last.scenario["duration_s"] == franchi.scenario(6).validate()["duration_s"] + faults.EXTRA_S


def test_seeds_take_numpy_counts_and_arrays():
    assert [r.params["seed"] for r in coop.Study(base(), {}, seeds=np.int64(3)).runs] == [1, 2, 3]
    assert [r.params["seed"] for r in coop.Study(base(), {}, seeds=np.arange(4, 6)).runs] == [4, 5]
    assert all(type(r.params["seed"]) is int for r in coop.Study(base(), {}, seeds=np.arange(4, 6)).runs)


def test_a_changed_base_or_metrics_runs_again_when_resumed(tmp_path):
    """The key is what a run computes: a resumed directory does not return the rows of a base
    scenario (or a metrics function) the study no longer has."""
    out = tmp_path / "study"
    first = coop.Study(base(), {}, seeds=2).run(out=out)
    assert [r.status for r in first.rows] == ["ok", "ok"]
    assert [r.status for r in coop.Study(base(), {}, seeds=2).run(out=out).rows] == ["cached", "cached"]
    longer = base().replace(duration_s=base().validate()["duration_s"] + 1.0)
    again = coop.Study(longer, {}, seeds=2).run(out=out)
    assert [r.status for r in again.rows] == ["ok", "ok"]
    assert again.table()["duration_s"][0] > first.table()["duration_s"][0]
    with_metrics = coop.Study(base(), {}, seeds=2, metrics=peak_speed).run(out=out)
    assert [r.status for r in with_metrics.rows] == ["ok", "ok"] and "peak_speed_m_s" in with_metrics.table()
    # The same function by reference or by name is the same run.
    by_name = coop.Study(base(), {}, seeds=2, metrics="test_study:peak_speed")
    assert [r.key for r in by_name.runs] == [r.key for r in with_metrics.runs]


def numpy_metrics(res) -> dict:
    return {"alive_np": res.robots.alive[-1].sum(), "flag": np.bool_(True), "vec": np.zeros(2),
            "nan": np.float64("nan")}


def test_numpy_metrics_are_plain_numbers_and_a_value_json_cannot_hold_fails_its_run(tmp_path):
    st = coop.Study(base(), {}, seeds=1, metrics=numpy_metrics).run(out=tmp_path / "np")
    assert not st.failures
    s = st.rows[0].summary
    assert (s["alive_np"], s["flag"], s["vec"]) == (6, True, [0.0, 0.0]) and type(s["alive_np"]) is int
    row = json.loads(next((tmp_path / "np" / "runs").glob("*.json")).read_text())
    assert row["alive_np"] == 6 and row["nan"] is None
    bad = coop.Study(base(), {}, seeds=2, metrics=lambda res: {"ok": 1.0, "obj": object()}).run(out=tmp_path / "bad")
    assert len(bad.failures) == 2 and "metrics['obj']" in bad.failures[0].error


def test_numpy_axes_are_written_to_the_definition(tmp_path):
    st = coop.Study(base(), {"seed": np.arange(1, 3), NOISE: np.array([0.0, 0.01])}).run(out=tmp_path / "s")
    d = json.loads((tmp_path / "s" / "study.json").read_text())
    assert d["axes"] == {"seed": [1, 2], NOISE: [0.0, 0.01]} and len(d["runs"]) == len(st.runs) == 4


def test_keep_results_on_a_directory_without_them_runs_again(tmp_path):
    out = tmp_path / "study"
    coop.Study(base(), {}, seeds=2).run(out=out)
    kept = coop.Study(base(), {}, seeds=2).run(out=out, keep_results=True)
    assert [r.status for r in kept.rows] == ["ok", "ok"]
    assert np.array_equal(kept.result(0).payload.pose, coop.run(kept.runs[0].scenario).payload.pose)
    # With the results saved, the cached rows bring theirs.
    coop.Study(base(), {}, seeds=2).run(out=out, save_results=True)
    cached = coop.Study(base(), {}, seeds=2).run(out=out, keep_results=True)
    assert [r.status for r in cached.rows] == ["cached", "cached"] and cached.rows[1].result is not None
    assert np.array_equal(cached.result(1).payload.pose, coop.run(cached.runs[1].scenario).payload.pose)


def two_args(n: int = 6, sigma: float = 0.0):
    return franchi.scenario(n, sigma)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # franchi with n = 0, before its IndexError
def test_builder_errors_name_the_run_or_the_argument():
    with pytest.raises(coop.ScenarioError, match=r"runs\[0\] \{'n': 0\}: the builder failed: IndexError"):
        coop.Study(franchi.scenario, {"n": [0]})
    with pytest.raises(coop.ScenarioError) as e:
        coop.Study(two_args, {"sgima": [0.0]})
    assert e.value.field == "axes.sgima" and "n, sigma" in e.value.reason
    with pytest.raises(coop.ScenarioError) as e:
        coop.Study(two_args, {"sigma": [0.0]}, fixed={"mode": "ideal"})
    assert e.value.field == "fixed.mode"
    with pytest.raises(coop.ScenarioError) as e:
        coop.Study(two_args, {"sigma": [0.0]}, seeds=2)
    assert e.value.field == "seeds" and "'seed'" in e.value.reason
    # A builder with **kwargs takes any name: its failure says where the unknown one went.
    with pytest.raises(coop.ScenarioError, match=r"'sgima' not among its named arguments .*\*\*overrides"):
        coop.Study(franchi.scenario, {"sgima": [0.01]})


def test_metrics_that_cannot_travel_are_refused_before_anything_runs():
    execute.check_sendable(peak_speed, "processes", None)
    execute.check_sendable(lambda res: {}, "threads", None)
    with pytest.raises(coop.ScenarioError, match="metrics: cannot be sent"):
        execute.check_sendable(lambda res: {}, "processes", None)
    with pytest.raises(coop.ScenarioError, match="metrics: cannot be sent"):
        coop.Study(base(), {}, metrics=lambda res: {"x": 1}).run("processes", workers=1)
    assert coop.Study(base(), {}, metrics=lambda res: {"x": 1}).run("threads", workers=1).rows[0].summary["x"] == 1


def test_figure_tables_are_checked_before_the_runs(tmp_path):
    (tmp_path / "base.toml").write_text(base().to_toml())
    f = tmp_path / "s.toml"
    head = 'base = "base.toml"\nseeds = 2\n[[figures]]\nfile = "a.png"\nx = "seed"\ny = "m_rel_err"\n'
    for text, field in (("targets = 3\n", "study.figures[0].targets"),
                        ('targets = { m_rel_err = "high" }\n', "study.figures[0].targets.m_rel_err"),
                        ("targets = { z_C_err_m = 0.1 }\n", "study.figures[0].targets.z_C_err_m"),
                        ('logy = "no"\n', "study.figures[0].logy"),
                        ("title = 3\n", "study.figures[0].title")):
        f.write_text(head + text)
        with pytest.raises(coop.ScenarioError) as e:
            coop.load_study(f)
        assert e.value.field == field, text
    f.write_text(head + "logy = false\ntargets = { m_rel_err = 0.02 }\n")
    assert coop.load_study(f).figures[0]["targets"] == {"m_rel_err": 0.02}


def test_a_typo_in_a_figure_is_named_and_the_runs_are_kept(tmp_path, capsys):
    """A figure's metric is checked against the table (the union of every run's columns: runs
    along an algorithm or a mode axis report different metrics), so after the runs: they are
    kept in the directory, and the report comes first."""
    from coop.cli import main

    (tmp_path / "base.toml").write_text(base().to_toml())
    f = tmp_path / "s.toml"
    f.write_text('base = "base.toml"\nseeds = 3\n[[figures]]\nfile = "a.png"\nx = "seed"\ny = "m_rel_er"\n')
    out = tmp_path / "out"
    assert main(["study", str(f), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "study.figures[0].y" in err and "'m_rel_er'" in err
    assert len(list((out / "runs").glob("*.json"))) == 3  # every run kept: fix the figure and resume


def test_a_figure_that_fails_comes_after_the_report(tmp_path, capsys, monkeypatch):
    pytest.importorskip("pyarrow")
    from coop.cli import main
    from coop.study import figures

    def broken(*a, **kw):
        raise ValueError("cannot draw")

    monkeypatch.setattr(figures, "metric_vs_axis", broken)
    (tmp_path / "base.toml").write_text(base().to_toml())
    f = tmp_path / "s.toml"
    f.write_text('base = "base.toml"\nseeds = 2\n[[figures]]\nfile = "a.png"\nx = "seed"\ny = "m_rel_err"\n')
    assert main(["study", str(f), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    got = capsys.readouterr()
    rep = json.loads(got.out)
    assert (rep["runs"], rep["failed"]) == (2, 0) and "cannot draw" in rep["figure_error"]
    assert "cannot draw" in got.err


def test_the_cli_refuses_bad_seeds_and_builder_arguments_with_status_2(tmp_path, capsys):
    from coop.cli import main

    (tmp_path / "base.toml").write_text(base().to_toml())
    f = tmp_path / "s.toml"
    for text, field in (('base = "base.toml"\nseeds = 1.5\n', "seeds"),
                        ('base = "base.toml"\nseeds = [1, "2"]\n', "seeds[1]"),
                        ('builder = "test_study:two_args"\n[axes]\nsgima = [0.0]\n', "axes.sgima")):
        f.write_text(text)
        assert main(["study", str(f), "--out", str(tmp_path / "out")]) == 2
        assert field in capsys.readouterr().err, text


def test_a_panel_no_run_has_a_value_for_is_drawn_empty_and_says_so():
    from coop.study.figures import metric_vs_axis

    t = pd.DataFrame({"x": [0, 0, 1, 1], "status": ["ok"] * 4, "m": [float("nan")] * 4, "v": [1.0, 2.0, 3.0, 4.0]})
    fig = metric_vs_axis(t, "x", ["m", "v"], targets={"m": 0.1})
    assert fig.axes[0].get_yscale() == "linear" and fig.axes[1].get_yscale() == "log"
    assert "no run has a value" in [x.get_text() for x in fig.axes[0].texts]
    fig.savefig(__import__("io").BytesIO())
