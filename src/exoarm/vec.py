"""What a component's equations may use to run in SIMD lanes as well as in one run.

In a batch, exoarm evaluates a vector of runs at once (8 with AVX-512, else 4): the
signals a component receives (:mod:`exoarm.physics.signals`) and its parameters may
then be vectors. An equation written with these compiles for both:

- arithmetic ``+ - * /``, unary ``-``, ``x ** 2``, ``abs``, ``math.floor``, mixing
  vectors with plain numbers;
- comparisons (``<``, ``>=``, ``==``, ...), which give a mask, combined with ``&`` and
  ``|``, and :func:`select` in place of ``if``/``else`` on a value;
- :func:`sqrt`, :func:`sin`, :func:`cos`, :func:`minimum`, :func:`maximum`,
  :func:`clip`, :func:`saturation` below.

Anything else that Numba compiles (``if x > 0:``, ``math.exp``, loops over values) still
works in single runs and in batches, one run per thread: exoarm notices that the
equation does not compile for vectors and says so once.
"""

from __future__ import annotations

from exoarm._jit import jit
from exoarm._llvm import sqrt
from exoarm._simd import select
from exoarm.physics.saturation import saturation
from exoarm.physics.trig import sincos

__all__ = ["clip", "cos", "maximum", "minimum", "saturation", "select", "sin", "sqrt"]


@jit
def sin(x):
    """sin x, x in rad."""
    return sincos(x)[0]


@jit
def cos(x):
    """cos x, x in rad."""
    return sincos(x)[1]


@jit
def minimum(a, b):
    """The smaller of a and b (b where either is nan)."""
    return select(a < b, a, b)


@jit
def maximum(a, b):
    """The larger of a and b (b where either is nan)."""
    return select(a > b, a, b)


@jit
def clip(x, lo, hi):
    """x limited to [lo, hi]."""
    return minimum(maximum(x, lo), hi)
