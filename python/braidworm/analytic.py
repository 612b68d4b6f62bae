"""The paper's analytic model (src/analytic/ of the Rust library).

- ``strain``: axial strain of a four-bar cell, eq. (8).
- ``kinematics``: position and velocity of a point under a sine wave,
  eqs. (10)-(12).
- ``fit_q``: the strain loss Q of eq. (12) fitted to a measured trajectory.
"""

from ._braidworm import analytic_fit_q as fit_q
from ._braidworm import analytic_kinematics as kinematics
from ._braidworm import analytic_strain as strain

__all__ = ["fit_q", "kinematics", "strain"]
