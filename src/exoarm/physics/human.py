"""The wearer as saturating spring-dampers at the cuffs, Eq. (5) and (6)."""

from __future__ import annotations

import math

from exoarm._jit import jit


@jit
def saturation(x: float) -> float:
    """Smooth saturation f(x) = x / sqrt(1 + x^2) of Eq. (5) and (13); |f| < 1."""
    return x / math.sqrt(1.0 + x * x)


@jit
def human_force(theta_err: float, omega_err: float, K: float, B: float, lever: float,
                Fmax: float) -> float:
    """Force of the wearer at one cuff, Eq. (5) and (6).

    Parameters
    ----------
    theta_err : float
        theta_ds - theta of the cuff's joint, rad.
    omega_err : float
        omega_ds - omega of the cuff's joint, rad/s.
    K : float
        Spring stiffness, N/m.
    B : float
        Damping, N s/m.
    lever : float
        Lever l_i, m.
    Fmax : float
        Saturation force, N.

    Returns
    -------
    float
        F_H, N, with |F_H| < Fmax.
    """
    eta = (K * lever * theta_err + B * lever * omega_err) / Fmax
    return Fmax * saturation(eta)
