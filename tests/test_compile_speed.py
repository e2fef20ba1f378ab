"""Numba's typing with exoarm's shortcuts gives Numba's own answers: compiler flags with
the same values (and order), hash and equality, set, unset and set to their default;
NumPy's array operator template the same signature or refusal for arrays, optional
arrays and scalars."""

from __future__ import annotations

import itertools
import operator

import numba
import numpy as np
from numba.core import targetconfig, types
from numba.core.compiler import Flags
from numba.core.typing import npydecl

from exoarm import _compile_speed as _flags


def _instances() -> list[Flags]:
    out = [Flags()]
    f = Flags()
    f.no_cpython_wrapper = True
    f.nrt = False
    out.append(f)
    f = Flags()
    f.nrt = Flags.options["nrt"].default  # set, to its default
    out.append(f)
    f = Flags()
    f.error_model = "numpy"
    f.fastmath = True
    out.append(f)
    f = f.copy()
    f.inline = "always"
    out.append(f)
    return out


def _reference(a) -> dict:
    """Numba's values(), by its own option properties (not through values())."""
    return {k: getattr(a, k) for k in a.options}


class _MoreFlags(Flags):
    extra_option = targetconfig.Option(type=bool, default=False, doc="a subclass's own")


def test_values_hash_and_equality_are_numbas():
    _flags.fast_flags()
    flags = _instances()
    more = _MoreFlags()
    more.extra_option = True
    more.nrt = not Flags.options["nrt"].default
    flags += [more, Flags(more)]  # a subclass, and a config copied from one
    for a in flags:
        assert _flags._values(a) == _reference(a)
        assert list(_flags._values(a)) == list(_reference(a))
        assert hash(a) == hash(tuple(sorted(_reference(a))))
    for a, b in itertools.product(flags, repeat=2):
        assert (a == b) == (_reference(a) == _reference(b))
    assert flags[0] == flags[2] and flags[1] != flags[0] and flags[3] != flags[4]
    assert "extra_option" not in _flags._values(flags[-1]) and flags[-1] != flags[0]
    assert (flags[0] == "nrt") is False  # not a config: NotImplemented, then identity


def test_array_operator_template_refuses_only_what_numba_refuses():
    _flags.install()
    ctx = numba.core.registry.cpu_target.typing_context
    arr, f, i = types.float64[:], types.float64, types.int64
    cases = [(arr, arr), (arr, f), (f, arr), (types.Optional(arr), f), (f, f), (f, i),
             (i, i), (types.Optional(f), f), (types.UniTuple(f, 4), f)]
    for key in (operator.add, operator.mul, operator.lt):
        template = type("T", (npydecl.NumpyRulesArrayOperator,), {"key": key})(ctx)
        for args in cases:
            fast = _call(template.generic, args)
            real = _call(lambda a, k, t=template: _flags.ORIGINAL["operator"](t, a, k), args)
            assert fast == real, (key, args)
        assert _call(template.generic, (arr, f)) is not None
        assert _call(template.generic, (f, f)) is None
    assert np.add(np.ones(2), 1.0)[0] == 2.0  # NumPy itself untouched


def _call(fn, args):
    try:
        return fn(tuple(args), {})
    except numba.core.errors.TypingError:
        return "TypingError"
