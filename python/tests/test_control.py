"""Closed-loop control from Python (issue 17 on issue 15's sensors and
commands): `Batch.sensors()` against the CLI's timeseries.csv,
`Batch.set_commands` (the cam's command keeps the cam's bits, other
commands change the motion, bad arrays name the expected shape),
`Batch.progress()` along a pipe route, summaries as columns, video."""

import os
import shutil
import subprocess

import numpy as np
import pytest

import braidworm
from conftest import gpu_required

FAST = {"actuation.wave_speed": 1.5}


def fast(name="prototype", **more):
    return braidworm.Scenario.load(name).with_overrides({**FAST, **more})


def test_sensors_are_named_and_valued_as_in_timeseries_csv(braidworm_bin, tmp_path):
    frames = 45  # the CLI runs at least a warm-up and a steady cycle (0.2 s each)
    out = tmp_path / "run"
    cmd = [str(braidworm_bin), "run", "prototype", "--backend", "cpu", "--duration", str(frames * 0.01),
           "--set", "actuation.wave_speed=1.5", "--set", "control.record_sensors=true",
           "--out", str(out)]
    subprocess.run(cmd, check=True, capture_output=True)
    header, *rows = [line.split(",") for line in (out / "timeseries.csv").read_text().splitlines()]
    assert len(rows) == frames
    b = braidworm.Batch([fast(), fast(**{"actuation.actuators": 5})], backend="cpu")
    names = b.sensor_names
    assert b.actuators == [10, 5]
    assert names[:5] == ["actuator0_tension_n", "actuator0_stroke_m", "actuator0_activation",
                         "actuator0_command_gain", "actuator0_command_activation"]
    assert "ring0_contact_force_n" in names and "heading_rad" in names and names[-1] == "tail_z_m"
    assert set(names) <= set(header), set(names) - set(header)
    at_rest = b.sensors()
    assert list(at_rest) == names
    assert np.all(at_rest["actuator0_command_gain"] == 1.0), "the cam's command before any frame"
    b.step(frames)
    s = b.sensors()
    arr = b.sensor_array()
    assert arr.shape == (2, len(names)) and arr.dtype == np.float64
    last = rows[-1]
    for j, name in enumerate(names):
        assert s[name].shape == (2,), name
        assert arr[0, j] == s[name][0], name
        csv = float(last[header.index(name)])
        assert s[name][0] == pytest.approx(csv, rel=1e-5, abs=1e-6), name
    # the second robot has five actuators: NaN for the others'
    assert np.isnan(s["actuator7_tension_n"][1]) and np.isfinite(s["actuator4_tension_n"][1])
    # the rings carry the robot's weight once it touches the ground
    ring_force = sum(s[n][0] for n in names if n.endswith("_contact_force_n") and n.startswith("ring"))
    assert ring_force > 0


def test_the_cams_command_keeps_the_cams_bits_and_other_commands_change_the_motion():
    s = fast()
    plain = braidworm.Batch([s], backend="cpu")
    commanded = braidworm.Batch([s, s, s], backend="cpu")
    a = commanded.actuators[0]
    activation = np.zeros((3, a))
    gain = np.ones((3, a))
    gain[1] = 0.0          # robot 1: no wave, no activation: it lies still
    activation[2, ::2] = 1.0  # robot 2: every other actuator fully contracted
    gain[2] = 0.0
    commanded.set_commands(activation, wave_gain=gain)
    p0 = commanded.progress()
    plain.step(20)
    commanded.step(20)
    pos = commanded.positions()
    assert np.array_equal(pos[0], plain.positions()[0]), "set_commands(0, 1) is the cam, bit for bit"
    assert not np.array_equal(pos[0], pos[1]) and not np.array_equal(pos[1], pos[2])
    sens = commanded.sensors()
    assert list(sens["actuator0_command_gain"]) == [1.0, 0.0, 0.0]
    assert list(sens["actuator0_command_activation"]) == [0.0, 0.0, 1.0]
    assert list(sens["actuator1_command_activation"]) == [0.0, 0.0, 0.0]
    # the held command drives the actuator: robot 2's even actuators are on,
    # robot 1's are off
    assert sens["actuator0_activation"][2] == 1.0 and sens["actuator1_activation"][2] == 0.0
    assert sens["actuator0_activation"][1] == 0.0
    moved = commanded.progress() - p0
    assert moved[0] > 10 * abs(moved[1]), moved
    # the commands hold: a scalar gain commands every actuator alike
    commanded.set_commands(np.zeros((3, a)), wave_gain=1.0)
    assert list(commanded.sensors()["actuator9_command_gain"]) == [1.0, 1.0, 1.0]


def test_set_commands_errors_name_the_shape_value_and_range():
    b = braidworm.Batch([fast(), fast()], backend="cpu")
    with pytest.raises(ValueError) as e:
        b.set_commands(np.zeros((2, 9)))
    msg = str(e.value)
    assert "activation has shape [2, 9]" in msg and "expected (2, 10)" in msg, msg
    with pytest.raises(ValueError, match=r"activation has shape \[10\], expected \(2, 10\)"):
        b.set_commands(np.zeros(10))
    with pytest.raises(ValueError, match=r"wave_gain has shape \[2, 10, 1\], expected \(2, 10\)"):
        b.set_commands(np.zeros((2, 10)), wave_gain=np.zeros((2, 10, 1)))
    bad = np.zeros((2, 10))
    bad[1, 3] = 1.5
    with pytest.raises(ValueError, match=r"activation\[1, 3\] = 1.5: must be in \[0, 1\]"):
        b.set_commands(bad)
    bad[1, 3] = np.nan
    with pytest.raises(ValueError, match=r"activation\[1, 3\] = NaN: must be in \[0, 1\]"):
        b.set_commands(bad)
    with pytest.raises(ValueError, match=r"wave_gain\[0, 0\] = 3: must be in \[-2, 2\]"):
        b.set_commands(np.zeros((2, 10)), wave_gain=3.0)
    with pytest.raises(ValueError, match=r"expected \(2, 10\)"):
        b.set_commands("not numbers")
    # nothing was taken over by the refused calls: the cam still runs
    assert list(b.sensors()["actuator0_command_gain"]) == [1.0, 1.0]


def test_sensors_and_commands_refuse_the_gpu_backend():
    s = braidworm.Scenario.load("segmented_2d")
    try:
        gpu = braidworm.Batch([s], backend="gpu")
    except braidworm.BackendError as e:
        if gpu_required():
            raise
        pytest.skip(f"no GPU adapter: {e}")
    assert gpu.backend == "gpu"
    for call in (gpu.sensors, gpu.sensor_array, lambda: gpu.set_commands(np.zeros((1, 10)))):
        with pytest.raises(braidworm.BackendError, match='need the CPU backend for now.*backend="cpu"'):
            call()


def test_progress_is_the_arclength_along_a_pipe_route():
    s = braidworm.Scenario.load("elbow_90").with_overrides(FAST)
    b = braidworm.Batch([s], backend="cpu")
    rest = b.progress()
    b.step(1)
    first = b.progress()
    assert abs(first[0] - rest[0]) < 0.01, "at rest and after a frame: the same place, m"
    b.step(20)
    p = b.progress()
    summary = b.summaries()[0]
    assert summary["route_progress_m"] == p[0] - first[0], "the summary's progress, bit for bit"
    com_x = b.timeseries()[0]["com_x_m"][-1]
    assert p[0] != com_x, "an arclength, not the x of the centre of mass"
    plain = braidworm.Batch([fast()], backend="cpu")
    plain.step(3)
    assert plain.progress()[0] == plain.timeseries()[0]["com_x_m"][-1]


def test_summaries_as_columns_for_pandas():
    b = braidworm.Batch([fast(), fast(**{"geometry.alpha_deg": 50})], backend="cpu")
    b.step(20)
    rows = b.summaries()
    cols = b.summaries(columns=True)
    assert list(cols) == list(rows[0])
    for key, column in cols.items():
        assert len(column) == 2, key
        for r in range(2):
            v = rows[r][key]
            if isinstance(column, np.ndarray):
                assert column.ndim == 1
                assert (np.isnan(column[r]) and v is None) or column[r] == v, key
            else:
                assert column[r] == v, key
    assert cols["speed_m_per_s"].dtype == np.float64
    assert cols["nodes"].dtype == np.int64 and cols["nodes"][0] == rows[0]["nodes"]
    assert "route_speed_m_per_s" not in cols, "a pipe route's figures only for robots in one"
    assert cols["mass_kg"][0] > 0
    assert cols["failure"] == [None, None]
    pd = pytest.importorskip("pandas")
    frame = pd.DataFrame(cols)
    assert frame.shape == (2, len(rows[0]))


def _ffmpeg_on_path(monkeypatch, tmp_path):
    """ffmpeg on PATH: the system's, or PyPI's imageio-ffmpeg binary linked in."""
    if shutil.which("ffmpeg"):
        return True
    try:
        import imageio_ffmpeg
    except ImportError:
        return False
    bindir = tmp_path / "bin"
    bindir.mkdir()
    os.symlink(imageio_ffmpeg.get_ffmpeg_exe(), bindir / "ffmpeg")
    monkeypatch.setenv("PATH", f"{bindir}{os.pathsep}{os.environ['PATH']}")
    return True


def _batch_that_renders(tmp_path):
    """A fast segmented_2d batch, or a skip where no adapter renders."""
    b = braidworm.Batch([braidworm.Scenario.load("segmented_2d").with_overrides(FAST)], backend="cpu")
    try:
        b.render(tmp_path / "probe.png", width=16, height=16)
    except RuntimeError as e:
        if "adapter" in str(e).lower() and not gpu_required():
            pytest.skip(f"no adapter to render with: {e}")
        raise
    return b


def test_render_a_video_steps_the_batch(tmp_path, monkeypatch):
    b = _batch_that_renders(tmp_path)
    frame_dt = 0.01
    gif = tmp_path / "crawl.gif"
    b.render(gif, camera="side", width=160, height=96, duration=0.1, fps=50)
    data = gif.read_bytes()
    assert data[:6] == b"GIF89a"
    assert int.from_bytes(data[6:8], "little") == 160 and int.from_bytes(data[8:10], "little") == 96
    assert b.time == pytest.approx(10 * frame_dt, rel=1e-12), "the video's duration was stepped"
    with pytest.raises(ValueError, match="needs duration"):
        b.render(tmp_path / "x.mp4")
    with pytest.raises(ValueError, match="snapshot of now"):
        b.render(tmp_path / "x.png", duration=1.0)
    with pytest.raises(ValueError, match=r"\.png .*\.mp4 .*\.gif"):
        b.render(tmp_path / "x.avi", duration=1.0)
    with pytest.raises(ValueError, match=r"fps = 0: must be in \(0, 240\]"):
        b.render(tmp_path / "x.gif", duration=1.0, fps=0)
    mp4 = tmp_path / "crawl.mp4"
    if not _ffmpeg_on_path(monkeypatch, tmp_path):
        with pytest.raises(RuntimeError, match="ffmpeg"):
            b.render(mp4, duration=0.1)
        pytest.skip("no ffmpeg (nor imageio-ffmpeg) to check an MP4 with")
    b.render(mp4, camera="follow", width=160, height=96, duration=0.2, fps=25)
    assert b.time == pytest.approx(30 * frame_dt, rel=1e-12)
    data = mp4.read_bytes()
    assert data[4:8] == b"ftyp", data[:16]
    if shutil.which("ffprobe"):
        probe = subprocess.run(
            ["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
             "stream=width,height,nb_read_frames", "-of", "csv=p=0", str(mp4)],
            check=True, capture_output=True, text=True).stdout.strip()
        assert probe == "160,96,5", probe
    else:
        import imageio_ffmpeg
        frames, _secs = imageio_ffmpeg.count_frames_and_secs(str(mp4))
        assert frames == 5
