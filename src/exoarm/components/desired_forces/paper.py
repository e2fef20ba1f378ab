"""The desired interaction force of Nguyen et al. (2023), Eq. (8)."""

from __future__ import annotations

from exoarm.components.registry import Param, desired_force


@desired_force("paper", params=[
    Param("a", "N s/rad", "speed-error coefficient", symbol="a, Eq. 8"),
    Param("b", "N/rad", "angle-error coefficient", symbol="b, Eq. 8"),
    Param("c", "1/m", "gravity coefficient (Table 2 prints N; it multiplies G_i, N m)",
          symbol="c, Eq. 8"),
])
def paper(s, a, b, c):
    """F_ds = a (omega_ds - omega) + b (theta_ds - theta) + c G_j(theta), Eq. (8), N."""
    return a * s.omega_err + b * s.theta_err + c * s.gravity
