"""What the controllers' closed-form checks share: a wearer that pushes with a constant
force, and the exact solution of a linear ODE on the output grid."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

import exoarm


@exoarm.wearer("test-constant-force", params=[
    exoarm.Param("F0", "N", "the wearer's force at every cuff", default=1.0)])
def constant_force(s, F0):
    """F_H = F0, N (the product keeps the lane type of the signals)."""
    return F0 + 0.0 * s.theta


def _propagate(A, x0, t):
    """x(t) of x' = A x on the uniform grid t: x_{k+1} = expm(A dt) x_k."""
    E, x = expm(A * (t[1] - t[0])), np.array(x0, dtype=float)
    out = [x]
    for _ in t[1:]:
        out.append(x := E @ x)
    return np.array(out)


@pytest.fixture
def propagate():
    """The exact solution of x' = A x on a uniform grid (SciPy's matrix exponential)."""
    return _propagate
