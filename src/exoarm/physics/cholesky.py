"""Solving M(q) qdd = tau for the joint accelerations of Eq. (3), by Cholesky."""

from __future__ import annotations

import numpy as np

from exoarm._jit import jit
from exoarm._llvm import sqrt
from exoarm._simd import ld, st, zero_like
from exoarm.layout import MAX_JOINTS, W_M


@jit
def cholesky_solve(w: np.ndarray, b: np.ndarray, off: int, n: int):
    """Solve M x = b[off:off + n] in place for the workspace's n x n inertia matrix M.

    b's slots become x and M's lower triangle its Cholesky factor L, with 1 / L_jj
    stored on the diagonal (multiplications instead of divisions). Returns whether M is
    positive definite: a bool, or a mask of the lanes where it is (elsewhere the
    numbers are meaningless).
    """
    M, J = W_M, MAX_JOINTS
    ok = zero_like(w) == 0.0
    for j in range(n):
        s = ld(w, M + J * j + j)
        for k in range(j):
            s = s - ld(w, M + J * j + k) ** 2
        ok = ok & (s > 0.0)
        inv = 1.0 / sqrt(s)
        st(w, M + J * j + j, inv)
        for i in range(j + 1, n):
            s = ld(w, M + J * i + j)
            for k in range(j):
                s = s - ld(w, M + J * i + k) * ld(w, M + J * j + k)
            st(w, M + J * i + j, s * inv)
    for i in range(n):
        s = ld(b, off + i)
        for k in range(i):
            s = s - ld(w, M + J * i + k) * ld(b, off + k)
        st(b, off + i, s * ld(w, M + J * i + i))
    for i in range(n - 1, -1, -1):
        s = ld(b, off + i)
        for k in range(i + 1, n):
            s = s - ld(w, M + J * k + i) * ld(b, off + k)
        st(b, off + i, s * ld(w, M + J * i + i))
    return ok
