"""Result arrays: shapes as documented, handed over without a copy, saved and loaded losslessly."""

import numpy as np

import coop


def test_shapes(small):
    d = small.to_dict()
    d["record"] = coop.Record(every=10, channels=["payload", "robots", "forces", "velocities", "estimates", "network"])
    r = coop.run(d)
    T, n = len(r.t), r.n
    assert T == 1 + 200 // 10 and n == 6
    assert r.t.shape == (T,)
    assert r.payload.pose.shape == (T, 3) and r.payload.com.shape == (T, 2) and r.payload.twist.shape == (T, 3)
    for a in (r.robots.pos, r.robots.force, r.robots.vel):
        assert a.shape == (T, n, 2) and a.dtype == np.float64
    assert r.robots.alive.shape == (T, n) and r.robots.alive.all()
    assert r.estimates["v_meas"].shape == (T, n, 2)
    assert r.network.series.shape == (T, n, 8) and r.network.totals.shape == (n, 8)
    np.testing.assert_allclose(r.t, np.arange(T) * 0.1, atol=1e-12)


def test_arrays_are_moved_not_copied(small):
    r = coop.run(small)
    # rust-numpy hands a Vec over by wrapping it: the array's (base's) memory is owned by a
    # Rust container object, not by numpy.
    for a in (r.t, r.payload.pose, r.robots.force):
        owner = a if a.base is None else a.base
        owner = owner if not isinstance(owner, np.ndarray) or owner.base is None else owner.base
        assert "SliceContainer" in type(owner).__name__, type(owner)


def test_unrecorded_channel_says_so(small):
    d = small.to_dict()
    d["record"] = coop.Record(channels=["payload"])
    r = coop.run(d)
    try:
        r.robots.force
    except coop.NotRecorded as e:
        assert isinstance(e, coop.CoopError) and "record.channels" in str(e)
    else:
        raise AssertionError("expected CoopError")


def test_save_load_is_lossless(small, tmp_path):
    d = small.to_dict()
    d["noise"] = coop.Noise(velocity_std_m_s=0.01)
    d["record"] = coop.Record(channels=["payload", "robots", "forces", "velocities", "estimates", "truth", "network"])
    r = coop.run(d)
    p = r.save(tmp_path / "run.npz")
    q = coop.load(p)
    assert q.meta == r.meta and q.warnings == r.warnings and q.scenario == r.scenario
    for a, b in [(r.t, q.t), (r.payload.pose, q.payload.pose), (r.robots.vel, q.robots.vel),
                 (r.network.series, q.network.series), (r.network.totals, q.network.totals),
                 (r.robots.alive, q.robots.alive), (r.state_bytes, q.state_bytes)]:
        assert a.dtype == b.dtype and a.shape == b.shape
        assert np.array_equal(a.view(np.uint8), b.view(np.uint8))
    assert set(q.estimates) == set(r.estimates)
    for k in r.estimates:
        assert np.array_equal(r.estimates[k], q.estimates[k], equal_nan=True)


def test_progress_callback_and_cancel(small):
    calls = []
    coop.run(small, progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1] == (200, 200)
    r = coop.run(small.replace(duration_s=20.0), progress=lambda done, total: done < 500)
    assert r.cancelled and any("cancelled" in w for w in r.warnings)
    assert r.t[-1] < 20.0


def test_exception_in_progress_callback_propagates(small):
    def boom(done, total):
        raise RuntimeError("stop here")

    try:
        coop.run(small, progress=boom)
    except RuntimeError as e:
        assert "stop here" in str(e)
    else:
        raise AssertionError("expected the callback's exception")


def test_plot_writes_a_figure(small, tmp_path):
    r = coop.run(small)
    r.plot(tmp_path / "f.png")
    assert (tmp_path / "f.png").stat().st_size > 10_000


def test_results_pickle_for_process_pools(small):
    import pickle

    r = coop.run(small)
    q = pickle.loads(pickle.dumps(r))
    assert np.array_equal(q.payload.pose, r.payload.pose) and q.meta == r.meta
