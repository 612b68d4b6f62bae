"""Type stubs of braidworm.gym (needs gymnasium)."""

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt
from gymnasium.vector import VectorEnv

from . import Batch, Scenario

class CrawlEnv(VectorEnv):
    """Robots crawling under per-actuator commands (num_envs = batch size).

    Observation: the sensors (``sensor_names``, units in the names), float64.
    Action: per actuator, activation in [0, 1] (``action="activation"``) or the
    weight in [0, 2] of the scenario's wave (``action="wave_gain"``).
    Reward: progress of the step, m (centre of mass along +x, or along a
    pipe route's arclength). Terminated: health failure; episodes of the
    batch end together (the others truncated), reset on the next step."""

    scenarios: List[Scenario]
    batch: Batch
    actuators: int
    sensor_names: List[str]
    step_dt: float
    frames_per_step: int
    max_episode_steps: int
    action_mode: str
    def __init__(
        self,
        scenarios: Union[Scenario, str, Sequence[Union[Scenario, str]]] = "prototype",
        num_envs: Optional[int] = None,
        frames_per_step: int = 1,
        max_episode_steps: Optional[int] = None,
        action: str = "activation",
        threads: int = 0,
    ) -> None: ...
    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[npt.NDArray[np.float64], Dict[str, Any]]: ...
    def step(
        self, actions: npt.ArrayLike
    ) -> Tuple[
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        Dict[str, Any],
    ]: ...
