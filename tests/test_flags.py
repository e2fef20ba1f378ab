"""The faster compiler-flag comparisons give Numba's own answers: the same values (and
order), hash and equality for flags with options set, unset and set to their default."""

from __future__ import annotations

import itertools

from numba.core.compiler import Flags

from exoarm import _flags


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


def test_values_hash_and_equality_are_numbas():
    _flags.fast_flags()
    orig = _flags.ORIGINAL
    flags = _instances()
    for a in flags:
        assert _flags._values(a) == orig["values"](a)
        assert list(_flags._values(a)) == list(orig["values"](a))
        assert hash(a) == orig["__hash__"](a)
    for a, b in itertools.product(flags, repeat=2):
        assert (a == b) == orig["__eq__"](a, b)
    assert flags[0] == flags[2] and flags[1] != flags[0] and flags[3] != flags[4]
    assert (flags[0] == "nrt") is False  # not a config: NotImplemented, then identity
