"""Hill-climbing gait search in braidworm.gym.CrawlEnv: an open-loop
travelling wave commanded actuator by actuator, its frequency, phase lag,
amplitude and offset improved by a (1 + lambda) evolution strategy until
the robot crawls faster than under its own cam.

Actuator k (numbered tail to head) is commanded, every control period,

    activation_k(t) = clip(offset + amplitude * (1 - cos(2 pi (f t + k lag))) / 2, 0, 1)

Each generation is one batch: ``--population`` mutants of the best gait so
far crawl side by side (num_envs = population) for ``--seconds`` s; a gait's
speed is its progress along +x (the env's rewards, m) after the first
``--warmup`` s over the rest, m/s. The cam's speed is measured the same way
(``action="wave_gain"``, every gain 1: the scenario's own wave), both
through the same servo (``--min-stroke-time``). The first
gait is the cam's wave sampled at the control period as a raised cosine
(the scenario's frequency and phase lag).

    python python/examples/gait_search.py [--generations 6] [--population 8] [--seconds 4]

Needs gymnasium. Prints each generation's best and the final comparison.

Measured (``--generations 3 --population 6 --seconds 3 --warmup 1``, the
prototype, a 2-core machine shared with other work, load average 15-21):
the cam 17.68 mm/s; the best gait 19.87, 21.95, 31.49 mm/s after each
generation (f = 0.668 Hz against the cam's 0.5, lag +0.149 cycles,
amplitude 1.05, offset -0.02): +78 %, in 162 s of CPU time (1039 s wall on
that load). Its speed is over 2 s (1.3 of its cycles): a longer
``--seconds`` judges it over more.
"""

import argparse
import time

import numpy as np

import braidworm
from braidworm.gym import CrawlEnv

# (frequency Hz, lag cycles per actuator, amplitude, offset): bounds and mutation steps
LOW = np.array([0.1, -0.5, 0.2, -0.5])
HIGH = np.array([4.0, 0.5, 1.5, 0.5])
SIGMA = np.array([0.15, 0.03, 0.1, 0.05])


def commands(params, t, actuators):
    """(robots, actuators) activations of each robot's gait at time t (s)."""
    f, lag, amp, off = (params[:, i : i + 1] for i in range(4))
    k = np.arange(actuators)[None, :]
    wave = 0.5 * (1.0 - np.cos(2.0 * np.pi * (f * t + k * lag)))
    return np.clip(off + amp * wave, 0.0, 1.0)


def speeds(env, policy, warmup):
    """Steady speed per robot over one episode, m/s (progress after `warmup` s)."""
    obs, info = env.reset()
    after = np.zeros(env.num_envs)
    t = 0.0
    for _ in range(env.max_episode_steps):
        obs, rewards, terminated, truncated, info = env.step(policy(t))
        t = info["time_s"][0]
        if t > warmup + 1e-9:
            after += np.where(env.batch.failed, -np.inf, rewards)
        if terminated.any() or truncated.any():
            break
    return after / (t - warmup)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="prototype")
    p.add_argument("--generations", type=int, default=6)
    p.add_argument("--population", type=int, default=8)
    p.add_argument("--seconds", type=float, default=4.0, help="simulated time per evaluation, s")
    p.add_argument("--warmup", type=float, default=1.0, help="s left out of the speed")
    p.add_argument("--frames-per-step", type=int, default=5)
    p.add_argument("--min-stroke-time", type=float, default=0.1,
                   help="control.min_stroke_time, s, of the cam and the gaits alike: the servo's "
                        "fastest full stroke")
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    rng = np.random.default_rng(a.seed)
    scenario = braidworm.Scenario.load(a.scenario).with_overrides({"control.min_stroke_time": a.min_stroke_time})
    sc = scenario.to_dict()
    frame_dt = sc["solver"]["frame_dt"]
    steps = round(a.seconds / (a.frames_per_step * frame_dt))
    started = time.perf_counter()

    cam_env = CrawlEnv(scenario, num_envs=1, frames_per_step=a.frames_per_step,
                       max_episode_steps=steps, action="wave_gain")
    actuators = cam_env.actuators
    cam = speeds(cam_env, lambda t: np.ones((1, actuators)), a.warmup)[0]
    print(f"cam: {cam * 1000:.2f} mm/s ({a.scenario}, {a.seconds} s, speed after {a.warmup} s)", flush=True)

    # the cam's wave as the first gait: its frequency, and the phase lag of
    # actuators one spacing apart (a wave head to tail advances the phase
    # toward the tail)
    act = sc["actuation"]
    length = sc["geometry"].get("length") or sc["geometry"]["cells"] * sc["geometry"]["d"]
    wavelength = length / act["waves"]
    frequency = act["wave_speed"] / wavelength
    sign = 1.0 if act["direction"] == "head_to_tail" else -1.0
    lag = sign * (length / actuators) / wavelength
    best = np.array([frequency, lag, 1.0, 0.0])
    best_speed = -np.inf

    env = CrawlEnv(scenario, num_envs=a.population, frames_per_step=a.frames_per_step,
                   max_episode_steps=steps, action="activation")
    for g in range(a.generations):
        pop = best + SIGMA * rng.standard_normal((a.population, 4))
        pop[0] = best  # the parent again: the simulation is deterministic, it keeps its speed
        pop = np.clip(pop, LOW, HIGH)
        v = speeds(env, lambda t: commands(pop, t, actuators), a.warmup)
        i = int(np.argmax(v))
        if v[i] > best_speed:
            best, best_speed = pop[i], v[i]
        print(f"generation {g + 1}: best {best_speed * 1000:.2f} mm/s at f = {best[0]:.3f} Hz, "
              f"lag = {best[1]:+.3f} cycles, amplitude = {best[2]:.2f}, offset = {best[3]:+.2f} "
              f"({time.perf_counter() - started:.0f} s wall, {time.process_time():.0f} s CPU)", flush=True)
    print(f"best gait {best_speed * 1000:.2f} mm/s against the cam's {cam * 1000:.2f} mm/s: "
          f"{100 * (best_speed / cam - 1):+.1f} % "
          f"({time.perf_counter() - started:.0f} s wall, {time.process_time():.0f} s CPU)")


if __name__ == "__main__":
    main()
