"""The vector type of WIDTH lanes: every operation lane by lane equals NumPy's float64
result."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np

from exoarm import _llvm, _simd
from exoarm._simd import any_lane, insert, lane, load, select, splat, store

W = _simd.WIDTH


@numba.njit
def _ops(a, b, out):
    x, y = load(a, 0), load(b, 0)
    store(out, 0 * W, x + y)
    store(out, 1 * W, x - y)
    store(out, 2 * W, x * y)
    store(out, 3 * W, x / y)
    store(out, 4 * W, -x)
    store(out, 5 * W, abs(x))
    store(out, 6 * W, _llvm.sqrt(abs(x)))
    store(out, 7 * W, math.floor(x))
    store(out, 8 * W, x ** 2)
    store(out, 9 * W, 2 * x + 0.5)          # int and float scalars broadcast
    store(out, 10 * W, 1.0 - x / 3)
    store(out, 11 * W, select(x < y, x, y))
    store(out, 12 * W, select((x >= y) | (x == y), 1.0, 0.0))
    store(out, 13 * W, select((x > y) & (x <= 1.0), 1.0, 0.0))
    store(out, 14 * W, select(x != x, 1.0, 0.0))
    store(out, 15 * W, insert(splat(7.0), 2, lane(x, 1)))
    return any_lane(x > 1e300), any_lane(x == x)


def test_each_operation_matches_numpy(rng):
    a = np.concatenate([rng.normal(0, 10, W - 1), [np.nan]])
    b = np.concatenate([rng.normal(0, 10, W - 1), [2.0]])
    b[1] = a[1]  # one equal pair
    out = np.zeros(16 * W)
    big, finite = _ops(a, b, out)
    r = out.reshape(16, W)
    inserted = np.full(W, 7.0)
    inserted[2] = a[1]
    with np.errstate(invalid="ignore"):
        expect = [a + b, a - b, a * b, a / b, -a, np.abs(a), np.sqrt(np.abs(a)),
                  np.floor(a), a * a, 2.0 * a + 0.5, 1.0 - a / 3.0,
                  np.where(a < b, a, b), np.where((a >= b) | (a == b), 1.0, 0.0),
                  np.where((a > b) & (a <= 1.0), 1.0, 0.0), np.where(a != a, 1.0, 0.0),
                  inserted]
    for got, want in zip(r, expect, strict=True):
        np.testing.assert_array_equal(got, want)  # bit for bit, nan where numpy has nan
    assert not big and finite


def _cpu_has_avx512f() -> bool:
    """Whether this CPU has AVX-512 F, by the kernel's own list (Linux) where it has one,
    else LLVM's."""
    info = Path("/proc/cpuinfo")
    if info.exists():
        return any(line.startswith("flags") and "avx512f" in line.split()
                   for line in info.read_text().splitlines())
    import llvmlite.binding as ll

    return bool(ll.get_host_cpu_features().get("avx512f"))


# what decides the lane width besides the CPU
_WIDTH_VARIABLES = frozenset({"EXOARM_SIMD_WIDTH", "NUMBA_CPU_FEATURES", "NUMBA_CPU_NAME",
                              "NUMBA_ENABLE_AVX"})


def _width_in_a_process(value: str | None,
                        extra: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in _WIDTH_VARIABLES}
    if value is not None:
        env["EXOARM_SIMD_WIDTH"] = value
    env.update(extra or {})
    code = "from exoarm import _simd; print(_simd.WIDTH)"
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True)


def test_width_follows_the_cpu_and_the_variable():
    assert _width_in_a_process(None).stdout.strip() == ("8" if _cpu_has_avx512f() else "4")
    assert _width_in_a_process("4").stdout.strip() == "4"
    assert _width_in_a_process(" 8 ").stdout.strip() == "8"
    if not _WIDTH_VARIABLES & set(os.environ):
        assert W == (8 if _cpu_has_avx512f() else 4)


def test_width_follows_the_features_numba_compiles_for():
    # on any CPU: the features Numba is told to target decide, not the host's
    avx512 = {"NUMBA_CPU_NAME": "generic", "NUMBA_CPU_FEATURES": "+avx2,+avx512f,+fma"}
    avx2 = {"NUMBA_CPU_NAME": "generic", "NUMBA_CPU_FEATURES": "+avx2,-avx512f,+fma"}
    assert _width_in_a_process(None, avx512).stdout.strip() == "8"
    assert _width_in_a_process(None, avx2).stdout.strip() == "4"
    assert _width_in_a_process("8", avx2).stdout.strip() == "8"


def test_a_bad_width_is_one_line_and_exit_2():
    bad = _width_in_a_process("16")
    assert bad.returncode == 2 and bad.stdout == ""
    assert bad.stderr == "exoarm: EXOARM_SIMD_WIDTH must be 4 or 8, not '16'\n"


def test_lanes_and_width():
    assert W in (4, 8)
    v = np.arange(2.0 * W)
    out = np.zeros(2 * W)

    @numba.njit
    def shift(v, out):
        store(out, W, load(v, 0))
        store(out, 0, load(v, W))

    shift(v, out)
    np.testing.assert_array_equal(out, np.concatenate([v[W:], v[:W]]))
