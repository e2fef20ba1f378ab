"""Joint-space impedance control about the intended motion (Hogan, J. Dyn. Syst. Meas.
Control 107, 1985).

The exoskeleton renders a virtual spring K and damper D between the arm and the
wearer's intended motion, and cancels its own gravity and viscous friction so that what
the wearer meets is that impedance plus the arm's inertia: u_C = K (theta_ds - theta) +
D (omega_ds - omega) + G(theta) + b omega, one (K, D) for every joint, as a torque
through the motors' inverse static model. A constant external torque tau then deflects
a joint by tau / K at rest.
"""

from __future__ import annotations

from exoarm.components.registry import Param, controller


@controller("impedance", drive="inverse-static", params=[
    Param("K", "N m/rad", "virtual joint stiffness", default=5.0, check="nonnegative",
          tune=(0.1, 500.0)),
    Param("D", "N m s/rad", "virtual joint damping", default=1.0, check="nonnegative",
          tune=(0.01, 100.0)),
], doc="Joint impedance about the intended motion, gravity and friction compensated")
def impedance(s, K, D):
    """u_C = K (theta_ds - theta) + D (omega_ds - omega) + G(theta) + b omega, N m."""
    return K * s.theta_err + D * s.omega_err + s.gravity + s.friction
