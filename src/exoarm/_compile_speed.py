"""Two shortcuts in Numba's typing, each giving Numba's own answers, for a shorter first
compilation (:func:`install`, before a kernel compiles).

Compiler flags. Numba keeps the compiled implementation of each ``@overload`` in a
cache keyed by the compiler flags of the call (``TargetConfig``, about 50 options). Each
lookup hashes and compares the flags through ``values()``, a property read per option,
and a first compilation of exoarm's loops makes tens of thousands of such lookups.
:func:`fast_flags` gives ``TargetConfig`` a ``values()`` that merges the options it
holds into the class's defaults (the same dictionary, in the same order) and a
``__hash__`` computed once per class: the original hashes only the sorted option names,
which are the class's. Results are the same for every instance, so nothing that Numba
decides changes.

Operators. Typing ``a + b`` tries, among its templates, NumPy's array operator, which
matches a ufunc loop to the operands and then refuses unless one of them is an array.
exoarm's loops type about ten thousand operators on scalars and vectors, never on
arrays. :func:`fast_operator_typing` makes that template refuse at once where no
operand is an array (an ``Optional`` counted as its type), as Numba's in-place and unary
array operators already do.
"""

from __future__ import annotations

from typing import Any

from numba.core import targetconfig, types
from numba.core.typing import npydecl

_DEFAULTS: dict[type, dict[str, Any]] = {}
_HASHES: dict[type, int] = {}


def _defaults(cls: type) -> dict[str, Any]:
    d = _DEFAULTS.get(cls)
    if d is None:
        d = _DEFAULTS[cls] = {k: opt.default for k, opt in cls.options.items()}
    return d


def _values(self: Any) -> dict[str, Any]:
    """``{option: value}``, the value set on this instance or the option's default."""
    defaults, held = _defaults(type(self)), self._values
    if held.keys() <= defaults.keys():
        return {**defaults, **held}
    # copied from a config of another class: only this class's options, as Numba's
    return {k: held.get(k, d) for k, d in defaults.items()}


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
    """Install the faster ``values``, ``__hash__`` and ``__eq__`` (idempotent)."""
    cls = targetconfig.TargetConfig
    cls.values = _values
    cls.__hash__ = _hash
    cls.__eq__ = _eq


ORIGINAL["operator"] = npydecl.NumpyRulesArrayOperator.generic


def _has_array(args: Any) -> bool:
    return any(isinstance(a.type if isinstance(a, types.Optional) else a, types.ArrayCompatible)
               for a in args)


def _operator_generic(self: Any, args: Any, kws: Any) -> Any:
    if not _has_array(args):
        return None  # what the template returns after matching a loop
    return ORIGINAL["operator"](self, args, kws)


def fast_operator_typing() -> None:
    """Install the early refusal of NumPy's array operator template (idempotent)."""
    npydecl.NumpyRulesArrayOperator.generic = _operator_generic


def install() -> None:
    """Both shortcuts."""
    fast_flags()
    fast_operator_typing()
