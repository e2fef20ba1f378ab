"""Joint PD control toward the wearer's intended motion with gravity compensation.

The field's first baseline (Takegaki and Arimoto, J. Dyn. Syst. Meas. Control 103, 1981,
for the regulator with gravity compensation): u_C = Kp (theta_ds - theta) + Kd (omega_ds
- omega) + G(theta), one gain pair for every joint, a torque that reaches the motors
through their inverse static model. It ignores the cuff forces: the exoskeleton moves
along the intended motion however the wearer pushes.
"""

from __future__ import annotations

from exoarm.components.registry import Param, controller


@controller("pd-gravity", drive="inverse-static", params=[
    Param("Kp", "N m/rad", "joint stiffness toward the intended angle", default=20.0,
          check="nonnegative", tune=(0.1, 500.0)),
    Param("Kd", "N m s/rad", "joint damping toward the intended speed", default=2.0,
          check="nonnegative", tune=(0.01, 100.0)),
], doc="Joint PD toward the intended motion with gravity compensation")
def pd_gravity(s, Kp, Kd):
    """u_C = Kp (theta_ds - theta) + Kd (omega_ds - omega) + G(theta), N m."""
    return Kp * s.theta_err + Kd * s.omega_err + s.gravity
