"""The paper's scenario, Eq. (17): the wearer intends constant joint angles and speeds."""

from __future__ import annotations

from exoarm.components.registry import Param, intent


@intent("step", params=[
    Param("theta_ds", "rad", "intended joint angles", per="joint", symbol="theta_ds, Eq. 17"),
    Param("omega_ds", "rad/s", "intended joint speeds", default=0.0, per="joint",
          symbol="omega_ds, Eq. 17"),
])
def step(s, theta_ds, omega_ds):
    """Constant intent: (theta_ds, omega_ds) at every t."""
    return theta_ds, omega_ds
