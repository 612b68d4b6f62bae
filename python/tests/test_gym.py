"""braidworm.gym.CrawlEnv, the Gymnasium VectorEnv (issue 17): its spaces,
a full episode with its rewards, truncation and autoreset, termination on
a health failure, the wave-gain actions against the cam, bad arguments,
and the random-policy example."""

import subprocess
import sys

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import braidworm  # noqa: E402
from braidworm.gym import CrawlEnv  # noqa: E402
from conftest import ROOT  # noqa: E402

# a fast wave (0.2 s cycles) and a servo: a full stroke takes at least
# 0.05 s (an ideal actuator commanded from rest to full contraction
# overstretches the mesh within a frame)
FAST = {"actuation.wave_speed": 1.5, "control.min_stroke_time": 0.05}


def fast(**more):
    return braidworm.Scenario.load("prototype").with_overrides({**FAST, **more})


def test_spaces_and_a_full_episode_with_autoreset():
    env = CrawlEnv(fast(), num_envs=3, frames_per_step=4, max_episode_steps=6)
    assert isinstance(env, gymnasium.vector.VectorEnv) and env.num_envs == 3
    n = len(env.sensor_names)
    assert env.actuators == 10 and n == len(env.batch.sensor_names)
    assert env.single_action_space.shape == (10,) and env.action_space.shape == (3, 10)
    assert env.single_action_space.low.min() == 0.0 and env.single_action_space.high.max() == 1.0
    assert env.single_observation_space.shape == (n,) and env.observation_space.shape == (3, n)
    assert env.step_dt == pytest.approx(0.04)
    obs, info = env.reset(seed=3)
    assert obs.shape == (3, n) and obs.dtype == np.float64 and obs in env.observation_space
    assert np.all(info["time_s"] == 0.0)
    env.action_space.seed(3)
    start = info["progress_m"]
    total = np.zeros(3)
    for i in range(6):
        actions = env.action_space.sample()
        obs, rewards, terminated, truncated, info = env.step(actions)
        assert obs in env.observation_space
        assert rewards.shape == (3,) and rewards.dtype == np.float64
        assert not terminated.any()
        assert truncated.all() == (i == 5) and truncated.any() == (i == 5)
        total += rewards
        # the observation holds the commands just applied (as float32 actions)
        k = env.sensor_names.index("actuator4_command_activation")
        assert np.allclose(obs[:, k], actions[:, 4], atol=1e-7)
    assert info["time_s"][0] == pytest.approx(24 * 0.01)
    assert np.allclose(total, info["progress_m"] - start, rtol=0, atol=1e-12), "rewards sum to the progress, m"
    assert np.any(total != 0)
    # the next step resets every robot (NEXT_STEP autoreset) and ignores its actions
    obs, rewards, terminated, truncated, info = env.step(env.action_space.sample())
    assert np.all(rewards == 0) and not terminated.any() and not truncated.any()
    assert np.all(info["time_s"] == 0.0) and np.array_equal(info["progress_m"], start)
    first, _ = env.reset()
    assert np.array_equal(obs, first), "the reset observation, at rest"
    env.close()


def test_wave_gain_actions_of_one_are_the_cam():
    env = CrawlEnv(fast(), num_envs=2, frames_per_step=5, max_episode_steps=4, action="wave_gain")
    assert env.single_action_space.high.max() == 2.0
    env.reset()
    plain = braidworm.Batch([fast()], backend="cpu")
    ones = np.ones((2, 10), dtype=np.float32)
    rewards = []
    for _ in range(4):
        _, r, *_ = env.step(ones)
        rewards.append(r)
    plain.step(20)
    assert np.array_equal(env.batch.positions()[0], plain.positions()[0])
    rest = braidworm.Batch([fast()], backend="cpu").progress()[0]
    assert sum(r[0] for r in rewards) == pytest.approx(plain.progress()[0] - rest, rel=0, abs=1e-12)
    assert sum(r[0] for r in rewards) > 0
    assert np.all(np.array(rewards)[:, 0] == np.array(rewards)[:, 1])


def test_a_health_failure_terminates_and_truncates_the_others():
    # an ideal actuator (no servo) commanded from rest to full contraction
    # overstretches the mesh at once (the health check's bound, 5 %)
    ideal = fast(**{"control.min_stroke_time": 0.0})
    env = CrawlEnv([fast(), ideal], frames_per_step=2, max_episode_steps=10)
    env.reset()
    for step in range(10):
        _, rewards, terminated, truncated, _ = env.step(np.ones((2, 10)))
        if terminated.any() or truncated.any():
            break
    assert list(terminated) == [False, True], (step, terminated, truncated)
    assert list(truncated) == [True, False], "the batch's episodes end together"
    assert step < 9
    assert env.batch.failed == [False, True]
    _, rewards, terminated, truncated, info = env.step(np.ones((2, 10)))
    assert not terminated.any() and np.all(info["time_s"] == 0) and env.batch.failed == [False, False]


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="expected one of activation, wave_gain"):
        CrawlEnv(fast(), action="torque")
    with pytest.raises(ValueError, match="num_envs = 3 but 2 scenarios"):
        CrawlEnv([fast(), fast()], num_envs=3)
    with pytest.raises(ValueError, match="frames_per_step = 0"):
        CrawlEnv(fast(), frames_per_step=0)
    with pytest.raises(ValueError, match=r"actuators per scenario are \[10, 6\]"):
        CrawlEnv([fast(), fast(**{"actuation.actuators": 6})])
    env = CrawlEnv(fast(), num_envs=2, max_episode_steps=2)
    env.reset()
    with pytest.raises(ValueError, match=r"actions have shape \(10,\), expected \(2, 10\)"):
        env.step(np.zeros(10))
    with pytest.raises(ValueError, match="reset_mask must be all True"):
        env.reset(options={"reset_mask": np.array([True, False])})


def test_the_random_policy_example_runs():
    out = subprocess.run(
        [sys.executable, str(ROOT / "python" / "examples" / "random_policy.py"),
         "--envs", "2", "--steps", "3", "--frames-per-step", "2", "--wave-speed", "1.5"],
        check=True, capture_output=True, text=True).stdout
    assert "mean reward" in out and "2 robots" in out, out
