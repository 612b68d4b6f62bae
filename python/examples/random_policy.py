"""A random policy in braidworm.gym.CrawlEnv: every actuator of every robot
commanded a uniformly random activation each control period, one episode.

    python python/examples/random_policy.py [--envs 4] [--steps 50] [--frames-per-step 5]

Needs gymnasium (``pip install gymnasium``). Prints the mean reward (m of
progress along +x per step) and the distance each robot crawled.
"""

import argparse
import time

import numpy as np

import braidworm
from braidworm.gym import CrawlEnv


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="prototype")
    p.add_argument("--envs", type=int, default=4)
    p.add_argument("--steps", type=int, default=50)
    p.add_argument("--frames-per-step", type=int, default=5)
    p.add_argument("--wave-speed", type=float, default=None,
                   help="actuation.wave_speed override, m/s (the observation's frame rate is unchanged)")
    p.add_argument("--min-stroke-time", type=float, default=0.1,
                   help="control.min_stroke_time, s: the servo's fastest full stroke (an ideal actuator "
                        "stepped from rest to full contraction overstretches the mesh at once)")
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args()
    scenario = braidworm.Scenario.load(a.scenario).with_overrides({"control.min_stroke_time": a.min_stroke_time})
    if a.wave_speed is not None:
        scenario = scenario.with_overrides({"actuation.wave_speed": a.wave_speed})
    env = CrawlEnv(scenario, num_envs=a.envs, frames_per_step=a.frames_per_step, max_episode_steps=a.steps)
    obs, info = env.reset(seed=a.seed)
    env.action_space.seed(a.seed)
    print(f"{env.num_envs} robots, {env.actuators} actuators each, {obs.shape[1]} sensors, "
          f"control period {env.step_dt:.3f} s")
    total = np.zeros(env.num_envs)
    rewards_seen = []
    started = time.perf_counter()
    for _ in range(a.steps):
        obs, rewards, terminated, truncated, info = env.step(env.action_space.sample())
        total += rewards
        rewards_seen.append(rewards)
        if terminated.any() or truncated.any():
            break
    wall = time.perf_counter() - started
    sim = info["time_s"][0]
    print(f"mean reward {np.mean(rewards_seen):+.3e} m per step over {len(rewards_seen)} steps "
          f"({sim:.2f} s simulated in {wall:.1f} s wall)")
    for r, d in enumerate(total):
        print(f"  robot {r}: crawled {d * 1000:+.2f} mm"
              f"{' (failed its health check)' if terminated[r] else ''}")


if __name__ == "__main__":
    main()
