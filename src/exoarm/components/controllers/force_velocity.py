"""Feedback force and velocity control: the authors' follow-up law, as read here.

Nguyen et al. (2024), "Feedback force and velocity control of an arm exoskeleton to
assist user motion", regulates, by its abstract, the link forces and the joint
velocities. Its full text was not at hand: this is the hybrid law of Eq. (12) with the
position-error term replaced by a joint-velocity error toward the wearer's intended
speed, u_C = H1 u_E + H3 (omega_ds - omega), through the same drive (Eq. 13). Treat it
as that reading, not as the paper's printed equations.
"""

from __future__ import annotations

from exoarm.components.registry import Param, controller


@controller("force-velocity", params=[
    Param("H1", "", "force-feedback gain on u_E", default=101.0, symbol="H1, Eq. 12",
          tune=(1.0, 500.0)),
    Param("H3", "N m s/rad", "joint-velocity gain", default=20.0, tune=(0.1, 500.0)),
], doc="Force and velocity feedback (Nguyen et al. 2024, as read from its abstract)")
def force_velocity(s, H1, H3):
    """u_C = H1 u_E + H3 (omega_ds - omega), N m, through Eq. (13)."""
    return H1 * s.u_E + H3 * s.omega_err
