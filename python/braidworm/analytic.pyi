"""The paper's analytic model: eq. (8) strain, kinematics (eqs. 10-12), Q fit."""

from typing import Any, Dict, Sequence

def strain(alpha_deg: float, d: float, contraction: float) -> float:
    """Axial strain ``(e' - e) / e`` (dimensionless) of a four-bar cell of width
    ``d`` (m) and initial angle ``alpha_deg`` (degrees) under hoop contraction
    ``contraction`` (m, the unit of ``d``), eq. (8)."""

def kinematics(
    alpha_deg: float,
    d: float,
    contraction: float,
    waves: float,
    wave_speed: float,
    body_length: float,
    q: float = 0.0,
    cycles: float = 1.0,
    samples: int = 200,
) -> Dict[str, Any]:
    """A point under a sine wave of ``waves`` waves at ``wave_speed`` (m/s) on a body
    ``body_length`` (m) long, strain loss ``q``: mean_speed_m_per_s,
    ideal_mean_speed_m_per_s, stride_per_cycle_m, cycle_time_s, frequency_hz,
    mean_strain, and arrays t (s), position (m), velocity (m/s)."""

def fit_q(
    times: Sequence[float],
    positions: Sequence[float],
    alpha_deg: float,
    d: float,
    contraction: float,
    waves: float,
    wave_speed: float,
    body_length: float,
) -> Dict[str, float]:
    """Eq. (12)'s Q fitted to a trajectory (times in s, positions in m): q,
    offset (m), rms_residual (m)."""
