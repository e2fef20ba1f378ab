"""Transparent mode: the exoskeleton follows the wearer, driving the cuff forces to zero.

The standard transparency baseline (for example Jarrasse et al., IEEE Trans. Haptics 1,
2008): the measured cuff forces, mapped to the joints through J^T R (``u_F``), are fed
back with a gain Kf, the arm's gravity and viscous friction are compensated, and an
optional joint damping Dt steadies the loop (as most implementations add):
u_C = -Kf u_F + G(theta) + b omega - Dt omega, as a torque through the motors' inverse
static model. The sign is the paper's sensor's (Eq. 10, P2 = -1): F_ms reads the force on the
wearer, -F_H, so -u_F pushes the arm the way the wearer does. With exact compensation
and F_ms = -F_H the wearer feels the arm's inertia divided by 1 + Kf. It ignores the
intended motion: only the wearer's force moves the arm.
"""

from __future__ import annotations

from exoarm.components.registry import Param, controller


@controller("transparent", drive="inverse-static", params=[
    Param("Kf", "", "gain of the measured-force feedback", default=10.0,
          check="nonnegative", tune=(0.0, 200.0)),
    Param("Dt", "N m s/rad", "joint damping", default=0.0, check="nonnegative",
          tune=(0.0, 20.0)),
], doc="Zero interaction force: measured-force feedback with gravity and friction "
       "compensation")
def transparent(s, Kf, Dt):
    """u_C = -Kf J^T R F_ms + G(theta) + b omega - Dt omega, N m."""
    return s.gravity + s.friction - Kf * s.u_F - Dt * s.omega
