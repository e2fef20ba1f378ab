"""The component types exoarm ships, one file each, and the decorators that define more.

Importing this package imports every module of its kind folders (``controllers/``,
``humans/``, ``desired_forces/``, ``sensors/``, ``scenarios/``, ``dynamics/``), which
registers each type for model files and for the compiled loop: a new built-in type is
one new file there, a user's type one file anywhere (:mod:`exoarm.components.registry`).
Shipped:

- ``dynamics``: ``paper`` (Eq. 20 to 22 as printed), ``rigid-body`` (the Lagrangian of
  any D-H chain);
- ``human``: ``cuff-springs`` (saturating spring-dampers, Eq. 5 and 6);
- ``desired_force``: ``paper`` (Eq. 8); ``force_sensor``: ``paper`` (Eq. 10);
- ``scenario``: ``step`` (constant intent, Eq. 17), ``minimum-jerk`` and ``sinusoid``;
- ``controller``: ``hybrid`` (Eq. 12), ``force-velocity``, ``pd-gravity``,
  ``impedance``, ``transparent`` and ``admittance``.

:func:`exoarm.model.components.types_of` lists what is registered.
"""

from __future__ import annotations

import importlib
import pkgutil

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

KIND_FOLDERS = ("controllers", "humans", "desired_forces", "sensors", "scenarios", "dynamics")


def _import_all() -> None:
    for folder in KIND_FOLDERS:
        package = importlib.import_module(f"{__name__}.{folder}")
        for info in pkgutil.iter_modules(package.__path__):
            importlib.import_module(f"{package.__name__}.{info.name}")


_import_all()

__all__ = ["Param", "arm_dynamics", "component", "controller", "desired_force",
           "force_sensor", "intent", "wearer"]
