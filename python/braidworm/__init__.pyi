"""Type stubs of braidworm (units in the docstrings; SI throughout)."""

from os import PathLike
from typing import Any, Dict, List, Literal, Mapping, Optional, Sequence, Union, overload

import numpy as np
import numpy.typing as npt

from . import analytic as analytic

_Path = Union[str, "PathLike[str]"]
_Value = Union[bool, int, float, str, Sequence[Any]]

class ScenarioError(ValueError):
    """A scenario that cannot be used.

    ``key``: the dotted key (``"geometry.alpha_deg"``), None for a TOML syntax error;
    ``value``: the value as written; ``range``: the allowed values
    (``"[10, 179]"``, ``"1..=64 or \\"every_ring\\""``, ``"cam, sine, table"``), or None;
    ``reason``: the message without location; ``location``: ``file:line:column``.
    """

    key: Optional[str]
    value: Optional[str]
    range: Optional[str]
    reason: str
    location: str

class BackendError(RuntimeError):
    """The GPU backend could not be opened, or failed while stepping."""

class Scenario:
    """A validated scenario (TOML; every key in docs/scenario-keys.md)."""

    @staticmethod
    def load(path_or_name: _Path) -> "Scenario":
        """A scenario file, or an embedded scenario by name (``scenarios()``).

        Raises FileNotFoundError (neither a file nor a name) or ScenarioError."""
    @staticmethod
    def from_toml(text: str, origin: str = "scenario.toml") -> "Scenario":
        """Parses TOML text; ``origin`` names it in errors."""
    def to_toml(self) -> str:
        """The TOML it came from with the overrides applied (keys left out take
        their defaults); ``Scenario.from_toml(s.to_toml()) == s``."""
    def with_overrides(self, overrides: Mapping[str, _Value]) -> "Scenario":
        """A validated copy with dotted keys set (``{"geometry.alpha_deg": 45}``;
        values in the key's unit, as ``braidworm run --set`` takes them)."""
    def to_dict(self) -> Dict[str, Any]:
        """The scenario as nested dicts of sections."""
    @property
    def name(self) -> str: ...
    @property
    def duration(self) -> float:
        """``solver.duration``, s."""
    def __eq__(self, other: object) -> bool: ...

class Batch:
    """Many variants (one robot per scenario) stepped together on one backend."""

    def __init__(
        self, scenarios: Sequence[Scenario], backend: str = "auto", threads: int = 0
    ) -> None:
        """``backend``: "auto" (a hardware GPU, else the CPU), "cpu" or "gpu"
        (any adapter, lavapipe too). The scenarios share ``solver.substep`` (s)
        and ``solver.frame_dt`` (s). ``threads``: CPU workers, 0 = all cores."""
    def step(self, frames: int = 1) -> None:
        """Steps ``frames`` frames of ``solver.frame_dt`` s without the GIL; Ctrl-C
        raises KeyboardInterrupt between frames, the batch left at a whole frame."""
    def run_for(self, duration: float) -> None:
        """Steps until ``duration`` s have passed since the start (as ``braidworm run``)."""
    @property
    def time(self) -> float:
        """Simulated time, s."""
    @property
    def backend(self) -> str:
        """"cpu" or "gpu"."""
    @property
    def fallback_warning(self) -> Optional[str]:
        """Why "auto" fell back to the CPU."""
    @property
    def failed(self) -> List[bool]:
        """Per robot: failed its health check (no longer stepped)."""
    def __len__(self) -> int: ...
    def positions(self) -> npt.NDArray[np.float64]:
        """World node positions, m: shape (robots, nodes, 3), float64, a copy (on the
        GPU read back from the device); robots with fewer nodes padded with NaN."""
    @overload
    def summaries(self, columns: Literal[False] = False) -> List[Dict[str, Any]]:
        """Per robot: steady speed (m/s), slip, fitted Q, cost of transport,
        peak cable tension (N), health, ... (units in the key names)."""
    @overload
    def summaries(self, columns: Literal[True]) -> Dict[str, Any]:
        """The same figures as one dict of key to a (robots,) array, ready for
        ``pandas.DataFrame``: float64 (NaN where a robot has no such figure),
        int64 for whole numbers, lists for the nested ``failure`` and ``route``."""
    def timeseries(self) -> List[Dict[str, npt.NDArray[np.float64]]]:
        """Per robot, per frame: the columns of ``timeseries.csv`` (time_s, com_x_m,
        ..., hoop{k}_tension_n), as float64 arrays."""
    @property
    def actuators(self) -> List[int]:
        """Actuators per robot (hoops, or hoop sectors with ``control.sectors``)."""
    @property
    def sensor_names(self) -> List[str]:
        """The sensors' names with units, as ``timeseries.csv`` names them
        (docs/control.md): ``actuator{k}_tension_n``, ``actuator{k}_stroke_m``,
        ``actuator{k}_activation``, ``actuator{k}_command_gain``,
        ``actuator{k}_command_activation``, ``ring{i}_contact_force_n``,
        ``ring{i}_diameter_m``, ``ring{i}_segment_m``, ``head_contact_f{x,y,z}_n``,
        ``heading_rad``, ``head_heading_rad``, ``head_{x,y,z}_m``, ``tail_{x,y,z}_m``."""
    def sensors(self) -> Dict[str, npt.NDArray[np.float64]]:
        """The sensors at the end of the last frame (at rest before the first):
        name -> (robots,) float64 (NaN for a robot without that sensor).
        CPU backend only for now (BackendError on the GPU)."""
    def sensor_array(self) -> npt.NDArray[np.float64]:
        """``sensors()`` as one (robots, len(sensor_names)) float64 array."""
    def set_commands(
        self,
        activation: npt.ArrayLike,
        wave_gain: Optional[npt.ArrayLike] = None,
    ) -> None:
        """Commands every actuator from the next frame on (held until the next call):
        actuator k of robot r follows ``clamp(activation[r, k] + wave_gain[r, k] *
        w_wave(t), 0, 1)``. Arrays of shape (robots, max(actuators)) (``wave_gain``
        also a number; None = 0); activation in [0, 1], wave_gain in [-2, 2];
        (0, 1) is the cam. The first call stops the scenarios' own controllers.
        ValueError names a wrong shape (and the expected one) or a value out of
        range; BackendError on the GPU backend."""
    def progress(self) -> npt.NDArray[np.float64]:
        """Per robot, m: the centre of mass's x, or its arclength along the pipe
        route for a robot in one, at the end of the last frame (at rest before)."""
    def render(
        self,
        path: _Path,
        camera: str = "iso",
        width: int = 1280,
        height: int = 720,
        duration: Optional[float] = None,
        fps: float = 30.0,
    ) -> None:
        """A ``.png`` snapshot of the batch now (duration None), or a ``.mp4``
        (ffmpeg on PATH) / ``.gif`` video of the next ``duration`` s of simulated
        time, stepping the batch, ``fps`` video frames per simulated second.
        Camera "side", "iso", "top", "follow" or "follow-route" (a robot in a
        pipe route: the follow view turned with the route; elsewhere as
        "follow"); width and height in pixels."""

def scenarios() -> List[str]:
    """Names of the embedded scenarios."""

def sweep(
    path: _Path,
    out: _Path,
    backend: str = "auto",
    overrides: Optional[Mapping[str, _Value]] = None,
    duration: Optional[float] = None,
) -> Dict[str, Any]:
    """Runs a sweep file into ``out`` (results.csv, results.json; resumes a folder
    holding part of it). ``duration`` in s. Returns variants, ran, failed, results_csv."""

def reproduce(out: _Path, quick: bool = True, backend: str = "auto") -> Dict[str, Any]:
    """``braidworm reproduce``: the paper's figures and claims into ``out``; the report."""

def version() -> str:
    """The library's version and git revision."""
