"""Numba's compiler flags compared and hashed without reading every option.

Numba keeps the compiled implementation of each ``@overload`` in a cache keyed by the
compiler flags of the call (``TargetConfig``, about 50 options). Each lookup hashes and
compares the flags through ``values()``, a property read per option, and exoarm's loops
make some 60,000 such lookups in a first compilation: about 7 % of its time under a
profiler. :func:`fast_flags` gives ``TargetConfig`` a ``values()`` that merges the
options it holds into the class's defaults (the same dictionary, in the same order) and
a ``__hash__`` computed once per class: the original hashes only the sorted option
names, which are the class's. Results are the same for every instance, so nothing that
Numba decides changes.
"""

from __future__ import annotations

from typing import Any

from numba.core import targetconfig

_DEFAULTS: dict[type, dict[str, Any]] = {}
_HASHES: dict[type, int] = {}


def _defaults(cls: type) -> dict[str, Any]:
    d = _DEFAULTS.get(cls)
    if d is None:
        d = _DEFAULTS[cls] = {k: opt.default for k, opt in cls.options.items()}
    return d


def _values(self: Any) -> dict[str, Any]:
    """``{option: value}``, the value set on this instance or the option's default."""
    return {**_defaults(type(self)), **self._values}


def _hash(self: Any) -> int:
    cls = type(self)
    h = _HASHES.get(cls)
    if h is None:
        h = _HASHES[cls] = hash(tuple(sorted(cls.options)))
    return h


def _eq(self: Any, other: Any) -> Any:
    if isinstance(other, targetconfig.TargetConfig):
        return self is other or _values(self) == _values(other)
    return NotImplemented


ORIGINAL = {"values": targetconfig.TargetConfig.values,
            "__hash__": targetconfig.TargetConfig.__hash__,
            "__eq__": targetconfig.TargetConfig.__eq__}


def fast_flags() -> None:
    """Install the faster ``values``, ``__hash__`` and ``__eq__`` (once; idempotent)."""
    cls = targetconfig.TargetConfig
    cls.values = _values
    cls.__hash__ = _hash
    cls.__eq__ = _eq
