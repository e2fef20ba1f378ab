"""The Runge-Kutta methods exoarm ships, one file each: importing this package imports
every module here, which registers each method (a new method is one new file)."""

from __future__ import annotations

import importlib
import pkgutil

for _info in pkgutil.iter_modules(__path__):
    importlib.import_module(f"{__name__}.{_info.name}")
