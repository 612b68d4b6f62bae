"""A Gymnasium vector environment of crawling robots: ``braidworm.gym.CrawlEnv``.

One :class:`braidworm.Batch` steps every sub-environment at once (``num_envs``
= the batch's robots, one per scenario). Needs ``gymnasium`` (an optional
dependency: ``pip install gymnasium``); ``import braidworm`` does not.

- observation: the body's sensors (``Batch.sensor_array()``; their names,
  with units, in ``env.sensor_names``, as ``timeseries.csv`` names them;
  docs/control.md "Sensors"), float64;
- action: one command per actuator (``Batch.set_commands``), held over the
  step's ``frames_per_step`` frames: with ``action="activation"`` the
  actuator's activation in [0, 1] (the wave plays no part), with
  ``action="wave_gain"`` the weight in [0, 2] of the scenario's own
  travelling wave (all ones is the cam); actions outside the space are
  clipped to it;
- reward: the progress of the step, m: of the centre of mass along +x, or
  along the arclength of the pipe route for a scenario with
  ``[[pipe.route]]`` (``Batch.progress()``);
- terminated: the robot failed its health check this step (a non-finite or
  overstretched mesh; it is no longer stepped). An ideal actuator follows a
  command at once, and one stepped from rest to full contraction
  overstretches the mesh within a frame: for a policy that jumps, give the
  scenario a servo (``control.min_stroke_time``, s per full stroke;
  docs/control.md), as ``python/examples/`` do;
- truncated: the episode reached ``max_episode_steps``.

The robots of a batch share one clock, so their episodes end together: when
one robot terminates, the others are truncated at the same step, and the
next ``step()`` resets the whole batch (Gymnasium's ``NEXT_STEP`` autoreset:
it returns the first observation, rewards 0, and ignores its actions).
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Sequence, Union

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
    from gymnasium.vector import VectorEnv
    from gymnasium.vector.utils import batch_space
except ImportError as e:  # pragma: no cover - exercised without gymnasium
    raise ImportError(
        "braidworm.gym needs gymnasium, an optional dependency: pip install gymnasium"
    ) from e

from . import Batch, Scenario

try:
    from gymnasium.vector import AutoresetMode

    _NEXT_STEP: Any = AutoresetMode.NEXT_STEP
except ImportError:  # gymnasium 1.0 has no AutoresetMode; next-step is its rule
    _NEXT_STEP = "next_step"

__all__ = ["CrawlEnv"]

_ACTIONS = {"activation": (0.0, 1.0), "wave_gain": (0.0, 2.0)}


class CrawlEnv(VectorEnv):
    """Robots crawling under per-actuator commands, as a Gymnasium ``VectorEnv``.

    ``scenarios``: a Scenario, an embedded scenario's name, or a sequence of
    them (one sub-environment each); a single one is repeated ``num_envs``
    times. ``frames_per_step``: simulation frames (``solver.frame_dt`` s each)
    per ``step()``: the control period is ``frames_per_step * frame_dt`` s.
    ``max_episode_steps``: steps before truncation (None: the scenario's
    ``solver.duration``). ``action``: "activation" or "wave_gain" (above).
    Every scenario must have the same actuators and sensors. The CPU
    backend only (the sensors run there for now).
    """

    metadata = {"autoreset_mode": _NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        scenarios: Union[Scenario, str, Sequence[Union[Scenario, str]]] = "prototype",
        num_envs: Optional[int] = None,
        frames_per_step: int = 1,
        max_episode_steps: Optional[int] = None,
        action: str = "activation",
        threads: int = 0,
    ):
        if isinstance(scenarios, (Scenario, str)):
            scenarios = [scenarios] * (1 if num_envs is None else num_envs)
        self.scenarios = [s if isinstance(s, Scenario) else Scenario.load(s) for s in scenarios]
        if num_envs is not None and num_envs != len(self.scenarios):
            raise ValueError(
                f"num_envs = {num_envs} but {len(self.scenarios)} scenarios were given "
                "(give one scenario to repeat it, or leave num_envs None)"
            )
        if not self.scenarios:
            raise ValueError("CrawlEnv needs at least one scenario")
        if action not in _ACTIONS:
            raise ValueError(f"action = {action!r}: expected one of {', '.join(_ACTIONS)}")
        if not (isinstance(frames_per_step, int) and frames_per_step >= 1):
            raise ValueError(f"frames_per_step = {frames_per_step!r}: must be a whole number >= 1")
        self.action_mode = action
        self.frames_per_step = frames_per_step
        self.threads = threads
        self.num_envs = len(self.scenarios)
        self.batch = self._new_batch()
        frame_dt = self.scenarios[0].to_dict()["solver"]["frame_dt"]
        #: Simulated time of one step, s.
        self.step_dt = frames_per_step * frame_dt
        if max_episode_steps is None:
            max_episode_steps = max(1, round(self.scenarios[0].duration / self.step_dt))
        if not (isinstance(max_episode_steps, int) and max_episode_steps >= 1):
            raise ValueError(
                f"max_episode_steps = {max_episode_steps!r}: must be a whole number >= 1"
            )
        self.max_episode_steps = max_episode_steps
        actuators = self.batch.actuators
        if len(set(actuators)) != 1 or np.isnan(self.batch.sensor_array()).any():
            raise ValueError(
                "CrawlEnv: every scenario needs the same actuators and sensors; the "
                f"actuators per scenario are {actuators} and the batch has "
                f"{len(self.batch.sensor_names)} distinct sensor names"
            )
        #: Actuators per robot: the action's length.
        self.actuators = actuators[0]
        #: The observation's entries, with units (as ``timeseries.csv``).
        self.sensor_names = list(self.batch.sensor_names)
        low, high = _ACTIONS[action]
        self.single_observation_space = spaces.Box(
            -np.inf, np.inf, shape=(len(self.sensor_names),), dtype=np.float64
        )
        self.single_action_space = spaces.Box(low, high, shape=(self.actuators,), dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._steps = 0
        self._needs_reset = False
        self._progress = self.batch.progress()

    def _new_batch(self) -> Batch:
        return Batch(self.scenarios, backend="cpu", threads=self.threads)

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ):
        """Every robot back at rest at t = 0: ``(observations, infos)``.

        ``seed`` seeds ``self.np_random`` (the simulation itself is
        deterministic). A partial ``options["reset_mask"]`` is refused: the
        robots share one clock."""
        super().reset(seed=seed)
        mask = (options or {}).get("reset_mask")
        if mask is not None and not np.all(mask):
            raise ValueError(
                "CrawlEnv resets every robot together (one batch, one clock): reset_mask "
                f"must be all True, got {np.asarray(mask).tolist()}"
            )
        self.batch = self._new_batch()
        self._steps = 0
        self._needs_reset = False
        self._progress = self.batch.progress()
        return self.batch.sensor_array(), self._infos()

    def _infos(self) -> Dict[str, Any]:
        ones = np.ones(self.num_envs, dtype=bool)
        return {
            "progress_m": self._progress.copy(),
            "_progress_m": ones,
            "time_s": np.full(self.num_envs, self.batch.time),
            "_time_s": ones,
        }

    def step(self, actions):
        """Commands every actuator, steps ``frames_per_step`` frames:
        ``(observations, rewards (m), terminations, truncations, infos)``."""
        n = self.num_envs
        if self._needs_reset:
            obs, infos = self.reset()
            return obs, np.zeros(n), np.zeros(n, dtype=bool), np.zeros(n, dtype=bool), infos
        actions = np.asarray(actions, dtype=np.float64)
        expected = (n, self.actuators)
        if actions.shape != expected:
            raise ValueError(
                f"CrawlEnv.step: actions have shape {actions.shape}, expected {expected} "
                "(num_envs, actuators)"
            )
        low, high = _ACTIONS[self.action_mode]
        actions = np.clip(actions, low, high)
        if self.action_mode == "activation":
            self.batch.set_commands(actions)
        else:
            self.batch.set_commands(np.zeros(expected), wave_gain=actions)
        failed_before = np.array(self.batch.failed)
        self.batch.step(self.frames_per_step)
        self._steps += 1
        progress = self.batch.progress()
        rewards = progress - self._progress
        self._progress = progress
        terminated = np.array(self.batch.failed) & ~failed_before
        ended = terminated.any() or self._steps >= self.max_episode_steps
        truncated = ~terminated if ended else np.zeros(n, dtype=bool)
        self._needs_reset = bool(ended)
        return self.batch.sensor_array(), rewards, terminated, truncated, self._infos()

    def close_extras(self, **kwargs):
        self.batch = None
