"""Animations (coop.animate): the GIF has one frame per `every` samples at the documented rate,
what is drawn comes from the recorded arrays (the load moves, forces, arms, estimates, dropped
messages, crashed robots), bad arguments are refused before anything is drawn, MP4 needs ffmpeg,
and `python -m coop run --animate` writes one."""

import json
import math

import numpy as np
import pytest
from PIL import Image

import coop
from coop import animate
from coop.algorithms import TransportPI
from coop.cli import main
from coop.paper import berman, el_observer, franchi
from coop.plot import outline_in_body

SIZE = 320  # px: small frames keep the file quick; the layout scales with the width


def _transport(v_des=None, every=10, **record) -> coop.Result:
    """Six robots carry Berman's ring for 3 s, sampled every 0.1 s (``every`` steps of 0.01 s):
    31 samples."""
    sc = berman.scenario(2, duration_s=3.0)
    if v_des is not None:
        sc = sc.replace(algorithm=TransportPI(k=berman.K, v_des_m_s=v_des))
    return coop.run(sc.replace(record=coop.Record(every=every, **record)))


@pytest.fixture(scope="module")
def moving():
    return _transport()


@pytest.fixture(scope="module")
def still():
    """The same team told to stay: no force, the load never moves."""
    r = _transport(v_des=[0.0, 0.0])
    assert np.ptp(r.payload.pose, axis=0).max() == 0.0
    return r


@pytest.fixture(scope="module")
def fr():
    """franchi with short phases (z_C estimates from t ≈ 13.5 s), lossy links, a scheduled
    link failure (for good: a link that comes back makes the team identify again) and a crash,
    sampled every 0.5 s: 45 samples."""
    sc = franchi.scenario(6, 0.0, phases={"spin_s": 10.0, "inertia_s": 3.0, "observe_s": 5.0, "mass_s": 2.0,
                                            "max_extensions": 0})
    sc = sc.replace(duration_s=22.0, record=coop.Record(every=50, channels=["payload", "robots", "forces", "estimates",
                                                                            "network"]),
                    channel=coop.Channel(drop_prob=0.2, link_failures=[coop.LinkFailure(0, 2, 5.0, 30.0)],
                                         crashes=[coop.Crash(4, 15.0)]))
    return coop.run(sc)


def _gif_frames(path) -> list[np.ndarray]:
    with Image.open(path) as im:
        out = []
        for k in range(im.n_frames):
            im.seek(k)
            out.append(np.asarray(im.convert("RGB")).astype(int))
        return out


def _changed(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pixels that differ by more than GIF quantisation noise, (h, w) bool."""
    return np.abs(a - b).max(axis=2) > 40


def _top(img: np.ndarray, rows: int = 200) -> np.ndarray:
    """The plot area's top rows: the same in two frames whose legends (below it) differ."""
    return img[:rows].astype(int)


# ---- frames and timing -----------------------------------------------------------------------

@pytest.mark.parametrize("every", [4, 7])
def test_one_frame_per_every_samples_at_real_time(moving, tmp_path, every):
    p = moving.animate(tmp_path / "a.gif", every=every, size_px=SIZE)
    assert p == tmp_path / "a.gif"
    with Image.open(p) as im:
        assert im.n_frames == math.ceil(len(moving.t) / every) == {4: 8, 7: 5}[every]
        # Real time: a frame per `every` samples of 0.1 s, 1 / (every · 0.1) fps.
        assert im.info["duration"] == {4: 400, 7: 700}[every]
        assert im.size[0] == SIZE


def test_the_docs_example(root, tmp_path, monkeypatch):
    """docs/animate.md's Python example runs as printed and gives what it says."""
    import re

    code = re.search(r"```python\n(.*?)```", (root / "docs/animate.md").read_text(), re.S).group(1)
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "docs/animate.md", "exec"), {})
    with Image.open(tmp_path / "berman.gif") as im:
        assert im.n_frames == 31 and im.info["duration"] == 100  # 10 fps: real time


def test_default_fps_is_real_time_clipped():
    assert animate.default_fps(np.arange(0, 10, 0.1), 1) == pytest.approx(10.0)
    assert animate.default_fps(np.arange(0, 10, 0.1), 4) == pytest.approx(2.5)
    assert animate.default_fps(np.arange(0, 10, 0.001), 1) == animate.FPS_MAX  # 1000 fps asked: 30
    assert animate.default_fps(np.arange(0, 100, 2.0), 1) == animate.FPS_MIN  # 0.5 fps asked: 1
    assert animate.default_fps(np.zeros(1), 1) == animate.FPS_MIN  # a single sample


def test_gif_frame_delays_are_the_nearest_centiseconds(tmp_path):
    """A GIF holds frame delays in centiseconds and Pillow truncates milliseconds to them. A
    run recorded every 0.2 s has a median interval of 0.19999999999999996 s, so a default rate
    a hair over 5 fps, which 1000 / fps would have written as 190 ms: every frame's delay is
    the nearest 10 ms to every · Δt."""
    r = _transport(every=20)
    dt = float(np.median(np.diff(r.t)))
    fps = animate.default_fps(r.t, 1)
    assert fps != 5.0 and fps == pytest.approx(5.0, abs=1e-9)
    for every in (1, 3):
        p = r.animate(tmp_path / f"d{every}.gif", every=every, size_px=SIZE)
        want = round(1000 * every * dt / 10) * 10
        assert want == {1: 200, 3: 600}[every]
        with Image.open(p) as im:
            delays = []
            for k in range(im.n_frames):
                im.seek(k)
                delays.append(im.info["duration"])
        assert delays == [want] * math.ceil(len(r.t) / every)
    assert animate._gif_delay_ms(animate.FPS_MAX) == 30  # 33.3 ms: the nearest a GIF holds
    assert animate._gif_delay_ms(1e6) == 10 and animate._gif_delay_ms(1e-6) == 655_350  # what 16 bits hold


def test_fps_given_sets_the_frame_duration(moving, tmp_path):
    p = moving.animate(tmp_path / "a.gif", every=10, fps=4, size_px=SIZE)
    with Image.open(p) as im:
        assert im.n_frames == 4 and im.info["duration"] == 250


def test_suggest_every_gives_a_frame_per_tenth_of_a_second_within_the_cap():
    assert animate.suggest_every(0.01, 301) == 10
    assert animate.suggest_every(0.5, 45) == 1
    assert animate.suggest_every(0.001, 2_000_001) == 2001  # 0.1 s would be 20 001 frames: capped at 1000
    assert math.ceil(2_000_001 / animate.suggest_every(0.001, 2_000_001)) <= animate.MAX_GIF_FRAMES


def test_the_load_moves_across_the_frames(moving, still, tmp_path):
    go = _gif_frames(moving.animate(tmp_path / "go.gif", every=3, size_px=SIZE))  # samples 0, 3, …, 30
    stay = _gif_frames(still.animate(tmp_path / "stay.gif", every=3, size_px=SIZE))
    moved, same = _changed(go[0], go[-1]), _changed(stay[0], stay[-1])
    # Standing still, only the time label (top left of the plot) changes.
    rows, cols = np.nonzero(same)
    assert rows.size and rows.max() < 0.15 * same.shape[0] and cols.max() < 0.4 * same.shape[1]
    # Moving, the load, robots and arrows change far beyond it.
    outside = moved.copy()
    outside[: int(0.15 * moved.shape[0]), : int(0.4 * moved.shape[1])] = False
    assert outside.sum() > 500


def test_gif_frames_are_the_drawn_frames(moving, tmp_path):
    gif = _gif_frames(moving.animate(tmp_path / "a.gif", every=3, size_px=SIZE))
    for j, sample in ((0, 0), (len(gif) - 1, 30)):
        rgb = animate.frame(moving, sample, every=3, size_px=SIZE).astype(int)
        assert rgb.shape == gif[j].shape
        assert _changed(rgb, gif[j]).mean() < 1e-3  # the same picture, up to the GIF palette


def test_a_loaded_result_animates_the_same(moving, tmp_path):
    loaded = coop.load(moving.save(tmp_path / "r.npz"))
    a = animate.frame(moving, 30, every=10, size_px=SIZE)
    np.testing.assert_array_equal(animate.frame(loaded, 30, every=10, size_px=SIZE), a)


def test_uppercase_suffix_and_str_path(moving, tmp_path):
    p = moving.animate(str(tmp_path / "A.GIF"), every=10, size_px=SIZE)
    with Image.open(p) as im:
        assert im.format == "GIF" and im.n_frames == 4


# ---- what is drawn ---------------------------------------------------------------------------

def test_forces_are_drawn_when_recorded(moving):
    with_f = animate.frame(moving, 15, size_px=SIZE)
    without = animate.frame(moving, 15, size_px=SIZE, forces=False)
    assert _changed(_top(with_f), _top(without)).sum() > 50


def test_the_largest_live_force_is_as_long_as_the_circumradius(moving):
    """The rule coop.viewer's arrows follow too (one function)."""
    samples = animate.frame_samples(len(moving.t), 3)
    scene = animate._scene(moving, samples, SIZE, None, None, None, None)
    f = np.hypot(moving.robots.force[samples, :, 0], moving.robots.force[samples, :, 1])
    radius = np.hypot(*outline_in_body(moving.scenario["payload"]["shape"]).T).max()
    assert scene.scale * f[moving.robots.alive[samples]].max() == pytest.approx(radius)


def test_arms_and_load_point_readings():
    r = coop.run(el_observer.scenario("interaction", duration_s=0.1).replace(record=coop.Record(every=10)))
    drawn = animate.frame(r, -1, size_px=SIZE)
    assert _changed(_top(drawn), _top(animate.frame(r, -1, size_px=SIZE, arms=False))).sum() > 200
    assert "x" in r.estimates  # el_observer's readings of the load point are drawn beside C
    assert _changed(_top(drawn), _top(animate.frame(r, -1, size_px=SIZE, estimates=False))).sum() > 10


def test_franchi_estimates_of_c_come_from_the_probes(fr, monkeypatch):
    e = fr.estimates
    est = fr.robots.pos - e["z_i"] - e["z_c"]
    late = len(fr.t) - 1
    alive = fr.robots.alive[late]
    assert np.isfinite(est[late][alive]).all() and np.isnan(est[late][~alive]).all() and np.isnan(est[0]).all()
    original, before = animate.frame(fr, late, size_px=SIZE), animate.frame(fr, late - 1, size_px=SIZE)
    from coop.algorithms.franchi import metrics

    read = metrics.estimated_com
    np.testing.assert_array_equal(read(fr), est)  # the registry's reader is p_Ci − ẑ_i − ẑ_C

    def hide_last(res):
        pts = read(res).copy()
        pts[late] = np.nan
        return pts

    monkeypatch.setattr(metrics, "estimated_com", hide_last)
    hidden = animate.frame(fr, late, size_px=SIZE)
    assert original.shape == hidden.shape
    assert _changed(original, hidden).sum() > 10  # the crosses at the estimates were drawn, from them
    assert (animate.frame(fr, late - 1, size_px=SIZE) == before).all()  # and only where they are


def test_dropped_messages_are_counted_between_frames(fr):
    series = fr.network.series
    k = fr.network.fields.index("msgs_dropped")
    for every in (1, 3):
        samples = animate.frame_samples(len(fr.t), every)
        tr = animate.frame_traffic(fr, samples)
        assert tr is not None and tr["msgs_dropped"].shape == (len(samples), fr.n)
        assert (tr["msgs_dropped"] >= 0).all() and (tr["msgs_sent"] >= 0).all()
        # Nothing between two frames is lost: the intervals add up to the cumulative counter.
        np.testing.assert_array_equal(tr["msgs_dropped"].sum(axis=0), series[samples[-1], :, k])
    assert animate.frame_traffic(_transport(), animate.frame_samples(31, 1)) is None  # network not recorded


def test_network_series_not_recorded_says_which_channel_to_add(moving):
    """NotRecorded from the property, not the plain AttributeError('series') that
    NetworkStats.__getattr__ would raise in its place."""
    with pytest.raises(coop.NotRecorded, match="'network' was not recorded: add it to the scenario's "
                                               "record.channels"):
        moving.network.series
    assert not hasattr(moving.network, "series")  # still an AttributeError: hasattr, getattr with a default
    assert moving.network.msgs_sent.shape == (moving.n,)


def test_red_rings_mark_the_robots_whose_messages_were_dropped(fr, monkeypatch):
    j = 10
    real = animate.frame_traffic
    assert (real(fr, animate.frame_samples(len(fr.t), 1))["msgs_dropped"][j] > 0).any()
    at_j, after = animate.frame(fr, j, size_px=SIZE), animate.frame(fr, j + 1, size_px=SIZE)

    def no_drop_at_j(res, samples):
        tr = real(res, samples)
        tr["msgs_dropped"] = tr["msgs_dropped"].copy()
        tr["msgs_dropped"][j] = 0
        return tr

    monkeypatch.setattr(animate, "frame_traffic", no_drop_at_j)
    assert _changed(at_j, animate.frame(fr, j, size_px=SIZE)).sum() > 10
    assert (animate.frame(fr, j + 1, size_px=SIZE) == after).all()


def test_crashed_robots_are_grey(fr):
    late = len(fr.t) - 1
    alive = fr.robots.alive[late]
    assert not alive[4] and alive[[0, 1, 2, 3, 5]].all()
    samples = animate.frame_samples(len(fr.t), 1)
    scene = animate._scene(fr, samples, SIZE, None, None, None, None)
    scene.freeze()
    scene.show(late)
    rgb = scene.rgb()
    xy = scene.ax.transData.transform(fr.robots.pos[late])
    h = rgb.shape[0]
    colour = [rgb[int(h - y), int(x)] for x, y in xy]
    assert np.abs(colour[4].astype(int) - 153).max() < 20, colour[4]  # "0.6"
    c0 = np.array([31, 119, 180])  # tab:blue
    assert all(np.abs(colour[i].astype(int) - c0).max() < 30 for i in (0, 1, 2, 3, 5)), colour


# ---- what is refused -------------------------------------------------------------------------

@pytest.fixture
def no_drawing(monkeypatch):
    """Fails the test if anything is drawn."""
    def boom(*a, **k):
        raise AssertionError("drew before checking the arguments")

    monkeypatch.setattr(animate, "_scene", boom)


@pytest.mark.parametrize("every", [0, -1, 1.5, True, "2", None])
def test_bad_every(moving, tmp_path, no_drawing, every):
    with pytest.raises(ValueError, match="every"):
        moving.animate(tmp_path / "a.gif", every=every)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("fps", [0, -2.0, float("nan"), float("inf"), "10", True])
def test_bad_fps(moving, tmp_path, no_drawing, fps):
    with pytest.raises(ValueError, match="fps"):
        moving.animate(tmp_path / "a.gif", fps=fps)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("size", [10, 100.0, 10_000])
def test_bad_size(moving, tmp_path, no_drawing, size):
    with pytest.raises(ValueError, match="size_px"):
        moving.animate(tmp_path / "a.gif", size_px=size)


@pytest.mark.parametrize("name", ["a.png", "a", "a.gif.txt", "a.avi"])
def test_bad_suffix(moving, tmp_path, no_drawing, name):
    with pytest.raises(ValueError, match="use .gif") as e:
        moving.animate(tmp_path / name)
    assert str(tmp_path / name) in str(e.value)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("max_frames", [0, 2.5, "9"])
def test_bad_max_frames(moving, tmp_path, no_drawing, max_frames):
    with pytest.raises(ValueError, match="max_frames"):
        moving.animate(tmp_path / "a.gif", max_frames=max_frames)


def test_missing_directory(moving, tmp_path, no_drawing):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        moving.animate(tmp_path / "no" / "a.gif")


def test_too_many_gif_frames(moving, tmp_path, no_drawing):
    with pytest.raises(ValueError, match="every ≥ 4"):
        moving.animate(tmp_path / "a.gif", max_frames=10)


def test_mp4_without_ffmpeg(moving, tmp_path, monkeypatch, no_drawing):
    from matplotlib import animation as mpl_animation

    monkeypatch.setattr(mpl_animation.writers, "is_available", lambda name: False)
    with pytest.raises(RuntimeError, match="ffmpeg not found; use .gif or install ffmpeg") as e:
        moving.animate(tmp_path / "a.mp4")
    assert str(tmp_path / "a.mp4") in str(e.value)


def test_nothing_left_behind_when_drawing_fails(moving, tmp_path, monkeypatch):
    show = animate._Scene.show

    def fail_at_5(self, j):
        if j == 5:
            raise RuntimeError("boom")
        show(self, j)

    monkeypatch.setattr(animate._Scene, "show", fail_at_5)
    with pytest.raises(RuntimeError, match="boom"):
        moving.animate(tmp_path / "a.gif", size_px=SIZE)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("channels, missing", [(["payload"], "'robots'"), (["robots"], "'payload'")])
def test_needed_channel_not_recorded(tmp_path, channels, missing):
    r = _transport(channels=channels)
    with pytest.raises(coop.NotRecorded, match=missing):
        r.animate(tmp_path / "a.gif")


@pytest.mark.parametrize("layer, channel", [("forces", "'forces'"), ("network", "'network'"), ("arms", "'arms'")])
def test_asked_for_layer_not_recorded(tmp_path, layer, channel):
    r = _transport(channels=["payload", "robots"])
    with pytest.raises(coop.NotRecorded, match=channel):
        r.animate(tmp_path / "a.gif", **{layer: True})


def test_estimates_asked_of_an_algorithm_without_positions(moving, tmp_path):
    with pytest.raises(ValueError, match="records no position estimate"):
        moving.animate(tmp_path / "a.gif", estimates=True)


# ---- MP4 -------------------------------------------------------------------------------------

def test_mp4_frames_through_the_ffmpeg_writer(moving, tmp_path, monkeypatch):
    """matplotlib's FFMpegWriter, with the ffmpeg process replaced by a file of the raw RGBA
    frames it would receive: even frame sizes (h264), the default fps, and every frame the one
    :func:`coop.animate.frame` draws."""
    from matplotlib import animation as mpl_animation

    class Sink:
        def __init__(self, path):
            self.stdin = open(path, "wb")
            self.returncode = 0

        def communicate(self):
            self.stdin.close()
            return b"", b""

    class RawWriter(mpl_animation.FFMpegWriter):
        def _run(self):
            self._proc = Sink(self.outfile)

    seen = {}

    def make(**kw):
        seen.update(kw)
        return RawWriter(**kw)

    monkeypatch.setattr(mpl_animation.writers, "is_available", lambda name: True)
    monkeypatch.setattr(mpl_animation, "FFMpegWriter", make)
    size = 331  # odd: frames are 330 wide
    p = moving.animate(tmp_path / "a.mp4", every=3, size_px=size)
    assert seen["fps"] == pytest.approx(1 / 0.3)
    first = animate.frame(moving, 0, every=3, size_px=size)
    h, w = first.shape[:2]
    assert w == 330 and h % 2 == 0
    raw = np.frombuffer(p.read_bytes(), dtype=np.uint8)
    assert raw.size == 11 * h * w * 4
    frames = raw.reshape(11, h, w, 4)[..., :3]
    # The same pictures, up to antialiasing: the writer re-sets the figure's size in inches,
    # which moves edges by a fraction of a pixel (a stale backdrop would be off by whole pixels).
    assert np.abs(frames[0].astype(int) - first).max() <= 3
    assert np.abs(frames[-1].astype(int) - animate.frame(moving, 30, every=3, size_px=size)).max() <= 3


@pytest.mark.skipif(not __import__("matplotlib.animation").animation.writers.is_available("ffmpeg"),
                    reason="ffmpeg is not on the PATH")
def test_mp4_with_ffmpeg(moving, tmp_path):
    p = moving.animate(tmp_path / "a.mp4", every=3, size_px=SIZE)
    assert p.stat().st_size > 1000


# ---- CLI -------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory):
    """Berman's team for 3 s at dt = 0.01 s, every step recorded: 301 samples."""
    p = tmp_path_factory.mktemp("cli") / "s.toml"
    p.write_text(berman.scenario(2, duration_s=3.0).to_toml())
    return p


def test_cli_run_animate_writes_a_gif(scenario_file, tmp_path, capsys):
    gif = tmp_path / "x.gif"
    assert main(["run", str(scenario_file), "--animate", str(gif)]) == 0
    assert json.loads(capsys.readouterr().out)["animation"] == str(gif)
    with Image.open(gif) as im:
        # Default --every: a frame per 0.1 s of the 0.01 s samples, 31 frames at 10 fps (real time).
        assert im.n_frames == 31 and im.info["duration"] == 100
    assert main(["run", str(scenario_file), "--animate", str(gif), "--every", "100"]) == 0
    with Image.open(gif) as im:
        assert im.n_frames == 4


class _Ran(Exception):
    pass


@pytest.fixture
def no_run(monkeypatch):
    """Raises _Ran if the CLI gets as far as running the scenario."""
    import coop.runner

    def run(*a, **k):
        raise _Ran

    monkeypatch.setattr(coop.runner, "run", run)


@pytest.mark.parametrize("argv, message", [
    (["--animate", "{d}/x.png"], "--animate {d}/x.png: cannot write an animation with a '.png' suffix"),
    (["--animate", "{d}/x.gif", "--every", "0"], "--every 0"),
    (["--every", "3"], "--animate"),
    (["--animate", "{d}/no/x.gif"], "does not exist"),
])
def test_cli_refuses_before_running(scenario_file, tmp_path, capsys, no_run, argv, message):
    assert main(["run", str(scenario_file), *(a.format(d=tmp_path) for a in argv)]) == 2
    assert message.format(d=tmp_path) in capsys.readouterr().err


def test_cli_checks_the_gif_frame_count_before_running(tmp_path, capsys, no_run):
    p = tmp_path / "s.toml"
    p.write_text(berman.scenario(2, duration_s=20.0).to_toml())  # 2001 samples
    gif = str(tmp_path / "x.gif")
    assert main(["run", str(p), "--animate", gif, "--every", "2"]) == 2  # 1001 frames: over the cap
    err = capsys.readouterr().err
    assert "--every 2: 1001 GIF frames" in err and "use --every ≥ 3" in err
    with pytest.raises(_Ran):  # 667 frames
        main(["run", str(p), "--animate", gif, "--every", "3"])
    with pytest.raises(_Ran):  # the default: a frame per 0.1 s, 201 frames
        main(["run", str(p), "--animate", gif])


def test_cli_refuses_a_scenario_that_does_not_record_the_robots(tmp_path, capsys):
    p = tmp_path / "s.toml"
    p.write_text(berman.scenario(2, duration_s=0.5).replace(record=coop.Record(channels=["payload"])).to_toml())
    assert main(["run", str(p), "--animate", str(tmp_path / "x.gif")]) == 2
    assert "'robots'" in capsys.readouterr().err
    assert not (tmp_path / "x.gif").exists()
