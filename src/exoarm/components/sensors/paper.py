"""The simulated force sensor of Nguyen et al. (2023), Eq. (10)."""

from __future__ import annotations

from exoarm.components.registry import Param, force_sensor


@force_sensor("paper", params=[
    Param("P1", "", "weight of the disturbance F_d in the reading", symbol="P1, Eq. 10"),
    Param("P2", "", "weight of the wearer's force F_H in the reading", symbol="P2, Eq. 10"),
])
def paper(s, P1, P2):
    """F_ms = P1 F_d + P2 F_H, Eq. (10), N."""
    return P1 * s.F_d + P2 * s.F_H
