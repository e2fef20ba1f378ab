"""The inlined sin and cos against the C library, and their constants re-derived."""

from __future__ import annotations

import math
from decimal import Decimal, getcontext
from fractions import Fraction

import numba
import numpy as np
import pytest

from exoarm._simd import WIDTH, load, store
from exoarm.physics import trig


def _ulps(ours: float, ref: float) -> float:
    return abs(ours - ref) / math.ulp(ref)


@pytest.mark.parametrize(("half_width", "bound"), [(1.0, 1.0), (100.0, 1.0), (5e5, 2.0)])
def test_within_ulps_of_libm(rng, half_width, bound):
    xs = np.concatenate([rng.uniform(-half_width, half_width, 20000),
                         [k * math.pi / 4 for k in range(-40, 41)]])  # quadrant edges
    worst = 0.0
    for x in xs.tolist():
        s, c = trig.sincos(x)
        assert trig.sin(x) == s
        worst = max(worst, _ulps(s, math.sin(x)), _ulps(c, math.cos(x)))
    assert worst <= bound


def test_large_and_non_finite_arguments_go_to_libm():
    for x in (2.0 ** 19, -1e300, 3.0e7):
        assert trig.sincos(x) == (math.sin(x), math.cos(x))
    for x in (math.inf, -math.inf, math.nan):
        assert all(math.isnan(v) for v in trig.sincos(x))


def test_reduction_constants_split_pi_over_2():
    for part in (trig.PIO2_1, trig.PIO2_2):
        m, _ = math.frexp(part)
        assert (Fraction(m) * 2 ** 33).denominator == 1  # at most 33 significant bits
    rest = trig._PI / 2 - Fraction(trig.PIO2_1) - Fraction(trig.PIO2_2) - Fraction(trig.PIO2_3)
    assert abs(rest) < Fraction(1, 10 ** 30)


def _series(z: Decimal, first: int, odd: bool) -> Decimal:
    # sum_{m >= first} (-1)^m z^(m - first) / (2m + odd)!
    return sum(Decimal((-1) ** m) * z ** (m - first) / math.factorial(2 * m + odd)
               for m in range(first, first + 25))


def test_polynomials_interpolate_the_series_at_chebyshev_nodes():
    getcontext().prec = 60
    pi = Decimal(str(trig._PI.numerator)) / Decimal(str(trig._PI.denominator))
    zmax = (pi / 4) ** 2
    nodes = [zmax / 2 * (1 + Decimal(math.cos((2 * k + 1) * math.pi / 12))) for k in range(6)]
    for coef, first, odd in (((trig.S1, trig.S2, trig.S3, trig.S4, trig.S5, trig.S6), 1, 1),
                             ((trig.C1, trig.C2, trig.C3, trig.C4, trig.C5, trig.C6), 2, 0)):
        A = [[z ** j for j in range(6)] + [_series(z, first, odd)] for z in nodes]
        for c in range(6):  # Gauss-Jordan in 60 digits
            piv = max(range(c, 6), key=lambda r, c=c: abs(A[r][c]))
            A[c], A[piv] = A[piv], A[c]
            for r in range(6):
                if r != c:
                    f = A[r][c] / A[c][c]
                    A[r] = [a - f * b for a, b in zip(A[r], A[c], strict=True)]
        assert [float(A[i][6] / A[i][i]) for i in range(6)] == list(coef)


@numba.njit
def _lanes_sincos(x, out):
    s, c = trig.sincos(load(x, 0))
    store(out, 0, s)
    store(out, WIDTH, c)


def test_vector_lanes_and_branches_give_the_same_bits(rng):
    """For a float the quadrant is chosen by branches, for a vector by selects: both
    must give the bits of one definition, in every lane (libm's beyond 2^19 too)."""
    xs = np.concatenate([rng.uniform(-5e5, 5e5, 20000), rng.uniform(-10.0, 10.0, 20000),
                         [k * math.pi / 4 for k in range(-40, 41)], [0.0, -0.0, 1e7, 3e6]])
    xs = xs[:len(xs) // WIDTH * WIDTH]
    out = np.zeros(2 * WIDTH)
    for k in range(0, len(xs), WIDTH):
        x = np.ascontiguousarray(xs[k:k + WIDTH])
        _lanes_sincos(x, out)
        for i in range(WIDTH):
            s, c = trig.sincos(float(x[i]))
            assert (out[i], out[WIDTH + i]) == (s, c)
            if abs(x[i]) < trig.LIMIT:
                assert trig._sincos_reduced(float(x[i])) == (s, c)
