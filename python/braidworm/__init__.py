"""braidworm: simulator of peristaltic worm robots whose body is a braided mesh.

A thin Python front over the Rust library (the extension module
``braidworm._braidworm``, built by maturin from ``python/``). All quantities
are SI (m, s, kg, N, rad); keys ending in ``_deg`` are degrees.

>>> import braidworm
>>> s = braidworm.Scenario.load("prototype").with_overrides({"geometry.alpha_deg": 45})
>>> batch = braidworm.Batch([s], backend="cpu")
>>> batch.step(frames=10)
>>> batch.positions().shape    # (robots, nodes, 3), m
"""

from ._braidworm import (
    BackendError,
    Batch,
    Scenario,
    ScenarioError,
    reproduce,
    scenarios,
    sweep,
    version,
)
from . import analytic

__all__ = [
    "BackendError",
    "Batch",
    "Scenario",
    "ScenarioError",
    "analytic",
    "reproduce",
    "scenarios",
    "sweep",
    "version",
]
