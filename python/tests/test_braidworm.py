"""The Python package against the library and the CLI it wraps (issue 17):
scenarios, overrides and their errors, a batch's arrays, the same figures
as `braidworm run` (bitwise, CPU backend), the GPU backend on lavapipe,
interrupting a long step, the analytic model, sweeps."""

import json
import os
import signal
import subprocess
import threading

import numpy as np
import pytest

import braidworm
from conftest import ROOT, gpu_required

# A fast wave (0.2 s cycles, as tests/outputs.rs' fast runs): a second
# holds warm-up and steady cycles.
FAST = {"actuation.wave_speed": 1.5}


def fast(name="prototype", duration=1.0, **more):
    return braidworm.Scenario.load(name).with_overrides({**FAST, "solver.duration": duration, **more})


def test_embedded_scenarios_load_and_round_trip_through_toml():
    names = braidworm.scenarios()
    assert names[0] == "prototype" and "segmented_2d" in names
    for name in names:
        s = braidworm.Scenario.load(name)
        again = braidworm.Scenario.from_toml(s.to_toml(), f"{name}-again.toml")
        assert again == s, name
        assert again.to_toml() == s.to_toml()
    # a file loads as a name does
    path = ROOT / "assets" / "scenarios" / "prototype.toml"
    assert braidworm.Scenario.load(path) == braidworm.Scenario.load("prototype")
    assert braidworm.Scenario.load(str(path)) == braidworm.Scenario.load("prototype")


def test_overrides_change_the_scenario_and_the_mesh():
    base = braidworm.Scenario.load("prototype")
    s = base.with_overrides({"geometry.alpha_deg": 45, "actuation.waveform": "sine", "waves": 3})
    d = s.to_dict()
    assert d["geometry"]["alpha_deg"] == 45.0
    assert d["actuation"]["waveform"] == "sine"
    assert d["actuation"]["waves"] == 3.0
    assert base.to_dict()["geometry"]["alpha_deg"] != 45.0, "the original is unchanged"
    assert s != base
    few = base.with_overrides({"geometry.strands_per_family": 8})
    b = braidworm.Batch([base, few], backend="cpu")
    p = b.positions()
    assert p.dtype == np.float64 and p.ndim == 3 and p.shape[0] == 2 and p.shape[2] == 3
    many = int(np.isfinite(p[0, :, 0]).sum())
    fewer = int(np.isfinite(p[1, :, 0]).sum())
    assert many == p.shape[1] and fewer < many, "fewer strands, fewer nodes; the rest NaN"
    assert np.isnan(p[1, fewer:]).all()


def test_scenario_errors_name_key_value_and_range():
    base = braidworm.Scenario.load("prototype")
    with pytest.raises(braidworm.ScenarioError) as e:
        base.with_overrides({"geometry.alpha_deg": 200})
    assert (e.value.key, e.value.value, e.value.range) == ("geometry.alpha_deg", "200", "[10, 179]")
    assert "allowed range [10, 179]" in str(e.value)
    with pytest.raises(braidworm.ScenarioError) as e:
        base.with_overrides({"actuation.waves": "abc"})
    assert e.value.key == "actuation.waves" and e.value.value == '"abc"'
    assert "expected a number" in e.value.reason and e.value.range == "(0, 100]"
    with pytest.raises(braidworm.ScenarioError) as e:
        base.with_overrides({"actuation.actuators": 2.5})
    assert e.value.key == "actuation.actuators" and "every_ring" in e.value.range
    with pytest.raises(braidworm.ScenarioError) as e:
        base.with_overrides({"actuation.waveform": "square"})
    assert e.value.range == "cam, sine, table"
    with pytest.raises(braidworm.ScenarioError) as e:
        base.with_overrides({"geometry.no_such_key": 1})
    assert "no_such_key" in str(e.value)
    with pytest.raises(TypeError):
        base.with_overrides({"geometry.alpha_deg": object()})
    # TOML that does not parse: no key, a location
    with pytest.raises(braidworm.ScenarioError) as e:
        braidworm.Scenario.from_toml("[geometry\n", "bad.toml")
    assert e.value.key is None and e.value.location.startswith("bad.toml:1:")
    with pytest.raises(FileNotFoundError) as e:
        braidworm.Scenario.load("no_such_scenario")
    assert "prototype" in str(e.value), "the names it could have been"
    with pytest.raises(FileNotFoundError):
        braidworm.Scenario.load(ROOT / "no" / "such.toml")
    assert issubclass(braidworm.ScenarioError, ValueError)


def test_batch_errors():
    s = braidworm.Scenario.load("segmented_2d")
    with pytest.raises(ValueError, match="at least one"):
        braidworm.Batch([], backend="cpu")
    with pytest.raises(ValueError, match="auto, gpu or cpu"):
        braidworm.Batch([s], backend="tpu")
    # an explicit substep other than the batch's (auto: the finest needed)
    other = s.with_overrides({"solver.substep": 2e-4})
    with pytest.raises(ValueError, match="one substep"):
        braidworm.Batch([s, other], backend="cpu")
    b = braidworm.Batch([s], backend="cpu")
    with pytest.raises(ValueError):
        b.render("x.png", camera="fisheye")
    with pytest.raises(ValueError):
        b.render("x.jpg")
    with pytest.raises(OverflowError):
        b.step(frames=-1)


def test_positions_shape_dtype_and_motion():
    s = braidworm.Scenario.load("segmented_2d")
    b = braidworm.Batch([s, s, s], backend="cpu")
    assert len(b) == 3 and b.backend == "cpu" and b.time == 0.0
    p0 = b.positions()
    assert p0.shape[0] == 3 and p0.shape[2] == 3 and p0.dtype == np.float64
    assert p0.flags["C_CONTIGUOUS"] and np.isfinite(p0).all()
    frame_dt = s.to_dict()["solver"]["frame_dt"]
    b.step(frames=5)
    assert b.time == pytest.approx(5 * frame_dt, rel=1e-12)
    p1 = b.positions()
    assert not np.array_equal(p0, p1), "the mesh moved"
    assert np.array_equal(p1[0], p1[1]) and np.array_equal(p1[1], p1[2]), "same robot, same bits"
    p1[0, 0, 0] = 1e9
    assert b.positions()[0, 0, 0] != 1e9, "positions() is a copy"
    series = b.timeseries()
    assert len(series) == 3 and len(series[0]["time_s"]) == 5
    assert series[0]["time_s"].dtype == np.float64
    assert series[0]["time_s"][-1] == pytest.approx(b.time)


def test_same_figures_as_braidworm_run_bitwise_on_the_cpu(braidworm_bin, tmp_path):
    duration = 1.0
    out = tmp_path / "run"
    cmd = [str(braidworm_bin), "run", "prototype", "--backend", "cpu", "--duration", str(duration),
           "--set", "actuation.wave_speed=1.5", "--out", str(out)]
    subprocess.run(cmd, check=True, capture_output=True)
    cli = json.loads((out / "summary.json").read_text())["summary"]
    s = fast(duration=duration)
    b = braidworm.Batch([s], backend="cpu")
    b.run_for(s.duration)
    py = b.summaries()[0]
    assert py["speed_m_per_s"] == cli["speed_m_per_s"] and py["speed_m_per_s"] > 0
    assert py == cli, "every figure, bit for bit"
    # the time series too (timeseries.csv rounds to its decimals)
    header, *rows = [line.split(",") for line in (out / "timeseries.csv").read_text().splitlines()]
    series = b.timeseries()[0]
    assert list(series) == header
    for j, name in enumerate(header):
        csv = np.array([float(r[j]) for r in rows])
        assert np.allclose(series[name], csv, rtol=0, atol=1e-6), name


def test_gpu_backend_matches_the_cpu_on_lavapipe(tmp_path):
    s = braidworm.Scenario.load("segmented_2d")
    try:
        gpu = braidworm.Batch([s, s.with_overrides({"geometry.alpha_deg": 50})], backend="gpu")
    except braidworm.BackendError as e:
        if gpu_required():
            raise
        pytest.skip(f"no GPU adapter: {e}")
    cpu = braidworm.Batch([s, s.with_overrides({"geometry.alpha_deg": 50})], backend="cpu")
    assert gpu.backend == "gpu"
    for b in (gpu, cpu):
        b.step(frames=4)
    assert gpu.time == cpu.time
    pg, pc = gpu.positions(), cpu.positions()
    assert pg.shape == pc.shape and pg.dtype == np.float64
    assert np.array_equal(pg, pc), np.abs(pg - pc).max()  # lavapipe computes the CPU's bits
    tg, tc = gpu.timeseries(), cpu.timeseries()
    for name in tg[0]:
        assert np.array_equal(tg[0][name], tc[0][name]), name
    png = tmp_path / "now.png"
    gpu.render(png, camera="side", width=320, height=200)
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert int.from_bytes(data[16:20], "big") == 320 and int.from_bytes(data[20:24], "big") == 200


def test_ctrl_c_interrupts_a_long_step_at_a_whole_frame():
    s = braidworm.Scenario.load("prototype")
    b = braidworm.Batch([s], backend="cpu")
    frame_dt = s.to_dict()["solver"]["frame_dt"]
    frames = 5000  # 100 s of simulated time: minutes of wall time
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            b.step(frames=frames)
    finally:
        timer.cancel()
    t = b.time
    assert 0 < t < frames * frame_dt
    done = round(t / frame_dt)
    assert t == pytest.approx(done * frame_dt, rel=1e-12), "stopped at a whole frame"
    assert len(b.timeseries()[0]["time_s"]) == done
    b.step(frames=1)
    assert b.time == pytest.approx((done + 1) * frame_dt, rel=1e-12), "and steps on"


def test_analytic_model():
    assert braidworm.analytic.strain(60, 1, 0.1) == pytest.approx(0.2530, abs=1e-4)
    k = braidworm.analytic.kinematics(60, 1, 0.1, waves=2, wave_speed=0.05, body_length=1.0, q=0.05, cycles=2)
    assert k["cycle_time_s"] == pytest.approx(10.0)
    assert k["ideal_mean_speed_m_per_s"] - k["mean_speed_m_per_s"] == pytest.approx(0.05 * 0.05, abs=2e-6)
    assert k["t"].shape == k["position"].shape == k["velocity"].shape == (200,)
    fit = braidworm.analytic.fit_q(k["t"], k["position"], 60, 1, 0.1, 2, 0.05, 1.0)
    assert fit["q"] == pytest.approx(0.05, abs=1e-6)
    with pytest.raises(ValueError):
        braidworm.analytic.strain(60, 1, 5.0)
    with pytest.raises(ValueError):
        braidworm.analytic.fit_q([0.0], [0.0], 60, 1, 0.1, 2, 0.05, 1.0)


def test_sweep_writes_results_and_resumes(tmp_path):
    sweep = tmp_path / "tiny.toml"
    sweep.write_text(
        'name = "tiny"\nbase = "segmented_2d"\n[set]\nsolver.duration = 0.5\n'
        "solver.warmup_cycles = 0\nactuation.wave_speed = 3.0\n[sweep]\nwaves = [1, 2]\n"
    )
    out = tmp_path / "out"
    first = braidworm.sweep(sweep, out=out, backend="cpu")
    assert (first["variants"], first["ran"], first["failed"]) == (2, 2, 0)
    text = (out / "results.csv").read_text()
    assert text.splitlines()[0].startswith("id,repeat,waves,")
    assert len(text.splitlines()) == 3
    again = braidworm.sweep(sweep, out=out, backend="cpu")
    assert again["ran"] == 0, "a finished folder is resumed, nothing rerun"
    assert (out / "results.csv").read_text() == text
    with pytest.raises(braidworm.ScenarioError):
        braidworm.sweep(sweep, out=out, backend="cpu", overrides={"waves": "abc"})
    with pytest.raises(braidworm.ScenarioError):
        braidworm.sweep(tmp_path / "missing.toml", out=tmp_path / "o2")


def test_reproduce_refuses_a_file_as_its_folder(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(Exception) as e:
        braidworm.reproduce(out=f / "inner", quick=True, backend="cpu")
    assert "file" in str(e.value)


def test_stepping_releases_the_gil():
    # Another thread runs Python code while the step is in progress: it
    # finds the batch borrowed by the step (pyo3 refuses a second borrow),
    # which it could not see were the GIL held throughout the step.
    s = braidworm.Scenario.load("prototype")
    b = braidworm.Batch([s], backend="cpu")
    seen = []
    running = threading.Event()
    stop = threading.Event()

    def probe():
        running.set()
        while not stop.is_set():
            try:
                b.time
            except RuntimeError as e:
                seen.append(str(e))
                return

    t = threading.Thread(target=probe)
    t.start()
    running.wait()
    b.step(frames=50)
    stop.set()
    t.join()
    assert seen and "borrow" in seen[0], seen
