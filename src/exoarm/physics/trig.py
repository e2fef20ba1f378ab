"""sin and cos written out, so that the compiler can inline them into the physics.

Every right-hand-side evaluation needs the sine and cosine of each joint angle and the
sine of the disturbance's phase. Called through the C library, those were ~18 % of the
instructions of a simulation: a call per value, ~90 instructions each, and every live
floating-point register saved around each call. Here they are short polynomials that
LLVM inlines, evaluated by Estrin's scheme so that their dependency chains stay short:
the right-hand side waits on them first. The quadrant is chosen with selects instead of
branches, so that the same code runs on vectors of lanes (:mod:`exoarm._simd`).

Method (Cody & Waite range reduction, then polynomials): ``x = k pi/2 + r`` with
``k = round(2 x / pi)`` and ``|r| <= pi/4``; ``r`` is computed as
``((x - k P1) - k P2) - k P3`` where ``P1 + P2 + P3 = pi/2`` to ~100 bits and P1, P2 have
33 significant bits, so that ``k P1`` and ``k P2`` are exact for ``|k| < 2^20``. On
``|r| <= pi/4``, polynomials of degree 13 (sin) and 14 (cos) whose error is below the
rounding of a double. Arguments with ``|x| >= 2^19`` (and inf, nan) go to the C
library. Accuracy against it (``tests/physics/test_trig.py``): within 1 unit
in the last place for ``|x| <= 100``, within 2 below ``2^19``.
"""

from __future__ import annotations

import math
import struct
from fractions import Fraction

from numba.core import types
from numba.extending import overload

from exoarm._jit import INLINE, jit
from exoarm._simd import any_lane, insert, lane, lanes, mask_not, select

# pi to 75 digits (a mathematical constant, not a model parameter)
_PI = Fraction("3.14159265358979323846264338327950288419716939937510582097494459230781640629")


def _top_bits(x: Fraction, bits: int) -> float:
    """The double nearest x, truncated to its leading ``bits`` significant bits."""
    (u,) = struct.unpack("<Q", struct.pack("<d", float(x)))
    (v,) = struct.unpack("<d", struct.pack("<Q", u & ~((1 << (53 - bits)) - 1)))
    return v


PIO2_1 = _top_bits(_PI / 2, 33)
PIO2_2 = _top_bits(_PI / 2 - Fraction(PIO2_1), 33)
PIO2_3 = float(_PI / 2 - Fraction(PIO2_1) - Fraction(PIO2_2))
TWO_OVER_PI = float(2 / _PI)
LIMIT = 2.0 ** 19  # |x| below this: |k| < 2^19, so k P1 and k P2 are exact

# sin r = r + r z PS(z) and cos r = 1 - z/2 + z^2 PC(z), z = r^2: PS and PC are the
# degree-5 polynomials that interpolate the series remainders (sin r / r - 1) / z and
# (cos r - 1 + z/2) / z^2 at the 6 Chebyshev nodes of [0, (pi/4)^2], solved in 60-digit
# decimal arithmetic (``tests/physics/test_trig.py`` repeats the derivation). Their
# error on the interval is below 3.2e-17 and 2.4e-18.
S1, S2, S3 = -0.16666666666666666, 0.008333333333330948, -0.00019841269836758574
S4, S5, S6 = 2.755731610255244e-06, -2.5051131845003624e-08, 1.5918129294866608e-10
C1, C2, C3 = 0.041666666666666664, -0.0013888888888887398, 2.480158729876569e-05
C4, C5, C6 = -2.7557317271729793e-07, 2.08761462684032e-09, -1.1382632425521717e-11


@jit
def _sin_poly(r: float, z: float) -> float:
    """sin r for |r| <= pi/4, z = r^2 (Estrin's scheme: short dependency chains)."""
    z2 = z * z
    g = (S1 + z * S2) + z2 * ((S3 + z * S4) + z2 * (S5 + z * S6))
    return r + (r * z) * g


@jit
def _cos_poly(z: float) -> float:
    """cos r for |r| <= pi/4, z = r^2; ``1 - z/2`` is kept with its rounding error."""
    z2 = z * z
    g = (C1 + z * C2) + z2 * ((C3 + z * C4) + z2 * (C5 + z * C6))
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + z2 * g)


@jit
def _sincos_reduced(x: float) -> tuple:
    """(sin x, cos x) for ``|x| < LIMIT``, the quadrant chosen by selects, not branches,
    so that the same code compiles for a float and for a vector of lanes."""
    k = math.floor(x * TWO_OVER_PI + 0.5)
    r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3
    q = k - 4.0 * math.floor(0.25 * k)  # k mod 4, exact for |k| < 2^52
    z = r * r
    s, c = _sin_poly(r, z), _cos_poly(z)
    odd = (q == 1.0) | (q == 3.0)
    s1 = select(odd, c, s)
    c1 = select(odd, s, c)
    return select(q >= 2.0, -s1, s1), select((q == 1.0) | (q == 2.0), -c1, c1)


@jit
def _sincos_branches(x: float) -> tuple:
    """:func:`_sincos_reduced` for a float, the quadrant chosen by branches: the same
    bits, and faster where the quadrant rarely changes (a trajectory's angles)."""
    k = math.floor(x * TWO_OVER_PI + 0.5)
    r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3
    q = int(k) & 3
    z = r * r
    s, c = _sin_poly(r, z), _cos_poly(z)
    if q == 0:
        return s, c
    if q == 1:
        return c, -s
    if q == 2:
        return -s, -c
    return -c, s


def _quadrants(x):
    """(sin x, cos x) for |x| < LIMIT: by branches for a float, by selects for a vector."""
    return _sincos_reduced(x)


@overload(_quadrants, jit_options=INLINE)
def _ov_quadrants(x):
    if isinstance(x, types.Float):
        return lambda x: _sincos_branches(x)
    return lambda x: _sincos_reduced(x)


@jit
def sincos(x: float) -> tuple:
    """(sin x, cos x) of an angle x in rad, a float or each lane of a vector; beyond
    the reduction's range (``|x| >= 2^19``, inf, nan) the C library's."""
    s, c = _quadrants(x)
    if any_lane(mask_not(abs(x) < LIMIT)):
        for i in range(lanes(x)):
            xi = lane(x, i)
            if not abs(xi) < LIMIT:
                s, c = insert(s, i, math.sin(xi)), insert(c, i, math.cos(xi))
    return s, c


@jit
def sin(x: float) -> float:
    """sin x of an angle x in rad (a float or a vector)."""
    return sincos(x)[0]
