"""The smooth saturation of the wearer's spring (Eq. 5) and the motor voltage (Eq. 13)."""

from __future__ import annotations

from exoarm._jit import jit
from exoarm._llvm import sqrt


@jit
def saturation(x: float) -> float:
    """f(x) = x / sqrt(1 + x^2), so that |f| < 1 (a float or each lane of a vector)."""
    return x / sqrt(1.0 + x * x)
