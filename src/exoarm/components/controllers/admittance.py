"""Admittance control: the wearer's force drives a virtual mass-damper that the joint
follows (the classic scheme of Newman, Int. J. Robot. Res. 11, 1992, in joint space).

The wearer's force as the sensor measures it, mapped to the joints through J^T R, drives a
virtual joint of inertia Mv and damping Dv, Mv d omega_v/dt = -u_F - Dv omega_v (the
paper's sensor reads the force on the wearer, F_ms = -F_H with P2 = -1, Eq. 10); an inner
velocity loop makes the joint track omega_v with gravity and friction compensated:
u_C = Kv (omega_v - omega) + G(theta) + b omega, a torque through the motors' inverse
static model. omega_v (rad/s) is the law's own state, starting at 0.
"""

from __future__ import annotations

from exoarm.components.registry import Param, controller


@controller("admittance", drive="inverse-static", params=[
    Param("Mv", "kg m^2", "virtual inertia", default=0.1, check="positive",
          tune=(0.01, 5.0)),
    Param("Dv", "N m s/rad", "virtual damping", default=0.5, check="positive",
          tune=(0.01, 20.0)),
    Param("Kv", "N m s/rad", "gain of the inner velocity loop", default=20.0,
          check="nonnegative", tune=(0.1, 500.0)),
], states=[Param("omega_v", "rad/s", "the virtual joint's speed", per="joint")],
   doc="Admittance: measured force into a virtual mass-damper tracked by a velocity loop")
def admittance(s, Mv, Dv, Kv):
    """(u_C, d omega_v/dt) = (Kv (omega_v - omega) + G + b omega, -(u_F + Dv omega_v) / Mv)."""
    return (Kv * (s.state - s.omega) + s.gravity + s.friction,
            -(s.u_F + Dv * s.state) / Mv)
