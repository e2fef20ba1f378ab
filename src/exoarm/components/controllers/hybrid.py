"""The feedback hybrid force/position controller of Nguyen et al. (2023), Eq. (8) to (12).

The force loop acts on the cuff force errors e_F = F_ds - F_ms (the desired force of
Eq. 8 is the ``[desired_force]`` component, the measured force of Eq. 10 the
``[force_sensor]``), mapped to the joints through J^T R (Eq. 11); the position loop on
the joint angle error.
"""

from __future__ import annotations

from exoarm.components.registry import Param, controller


@controller("hybrid", params=[
    Param("H1", "", "force-feedback gain", symbol="H1, Eq. 12", tune=(1.0, 500.0)),
    Param("H2", "N m/rad", "position gain", symbol="H2, Eq. 12", tune=(1.0, 500.0)),
])
def hybrid(s, H1, H2):
    """Hybrid force/position law, Eq. (12): u_C = H1 u_E + H2 (theta_ds - theta)."""
    return H1 * s.u_E + H2 * s.theta_err
