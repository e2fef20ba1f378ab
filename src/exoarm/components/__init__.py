"""The component types exoarm ships, one file each, and the decorators that define more.

Importing this package registers every built-in type (for model files and for the
compiled loop). Kinds, their ports and their types:

- ``dynamics``: ``paper`` (Eq. 20 to 22 as printed), ``rigid-body`` (the Lagrangian of
  any D-H chain);
- ``human``: ``cuff-springs`` (saturating spring-dampers, Eq. 5 and 6);
- ``desired_force``: ``paper`` (Eq. 8); ``force_sensor``: ``paper`` (Eq. 10);
- ``scenario``: ``step`` (constant intent, Eq. 17);
- ``controller``: ``hybrid`` (Eq. 12).

A new type is one file with a decorated function (:mod:`exoarm.components.registry`),
here or in a user's own file.
"""

from __future__ import annotations

from exoarm.components.controllers import hybrid  # noqa: F401
from exoarm.components.desired_forces import paper as _desired_paper  # noqa: F401
from exoarm.components.dynamics import paper as _dynamics_paper  # noqa: F401
from exoarm.components.dynamics import rigid_body  # noqa: F401
from exoarm.components.humans import cuff_springs  # noqa: F401
from exoarm.components.registry import (
    Param,
    arm_dynamics,
    component,
    controller,
    desired_force,
    force_sensor,
    intent,
    wearer,
)
from exoarm.components.scenarios import step  # noqa: F401
from exoarm.components.sensors import paper as _sensor_paper  # noqa: F401

__all__ = ["Param", "arm_dynamics", "component", "controller", "desired_force",
           "force_sensor", "intent", "wearer"]
