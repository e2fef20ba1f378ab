"""The 4-lane vector type: every operation lane by lane equals NumPy's float64 result."""

from __future__ import annotations

import math

import numba
import numpy as np

from exoarm import _llvm, _simd
from exoarm._simd import any_lane, insert, lane, load, select, splat, store


@numba.njit
def _ops(a, b, out):
    x, y = load(a, 0), load(b, 0)
    store(out, 0, x + y)
    store(out, 4, x - y)
    store(out, 8, x * y)
    store(out, 12, x / y)
    store(out, 16, -x)
    store(out, 20, abs(x))
    store(out, 24, _llvm.sqrt(abs(x)))
    store(out, 28, math.floor(x))
    store(out, 32, x ** 2)
    store(out, 36, 2 * x + 0.5)          # int and float scalars broadcast
    store(out, 40, 1.0 - x / 3)
    store(out, 44, select(x < y, x, y))
    store(out, 48, select((x >= y) | (x == y), 1.0, 0.0))
    store(out, 52, select((x > y) & (x <= 1.0), 1.0, 0.0))
    store(out, 56, select(x != x, 1.0, 0.0))
    store(out, 60, insert(splat(7.0), 2, lane(x, 1)))
    return any_lane(x > 1e300), any_lane(x == x)


def test_each_operation_matches_numpy(rng):
    a = np.concatenate([rng.normal(0, 10, 3), [np.nan]])
    b = np.concatenate([rng.normal(0, 10, 3), [2.0]])
    b[1] = a[1]  # one equal pair
    out = np.zeros(64)
    big, finite = _ops(a, b, out)
    r = out.reshape(16, 4)
    with np.errstate(invalid="ignore"):
        expect = [a + b, a - b, a * b, a / b, -a, np.abs(a), np.sqrt(np.abs(a)),
                  np.floor(a), a * a, 2.0 * a + 0.5, 1.0 - a / 3.0,
                  np.where(a < b, a, b), np.where((a >= b) | (a == b), 1.0, 0.0),
                  np.where((a > b) & (a <= 1.0), 1.0, 0.0), np.where(a != a, 1.0, 0.0),
                  np.array([7.0, 7.0, a[1], 7.0])]
    for got, want in zip(r, expect, strict=True):
        np.testing.assert_array_equal(got, want)  # bit for bit, nan where numpy has nan
    assert not big and finite


def test_lanes_and_width():
    assert _simd.WIDTH == 4
    v = np.arange(8.0)
    out = np.zeros(8)

    @numba.njit
    def shift(v, out):
        store(out, 4, load(v, 0))
        store(out, 0, load(v, 4))

    shift(v, out)
    np.testing.assert_array_equal(out, [4.0, 5.0, 6.0, 7.0, 0.0, 1.0, 2.0, 3.0])
