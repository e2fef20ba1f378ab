"""The wearer as saturating spring-dampers at the cuffs, Eq. (5) and (6)."""

from __future__ import annotations

from exoarm._jit import jit
from exoarm._llvm import sqrt


@jit
def saturation(x: float) -> float:
    """Smooth saturation f(x) = x / sqrt(1 + x^2) of Eq. (5) and (13); |f| < 1."""
    return x / sqrt(1.0 + x * x)


@jit
def human_force(theta_err: float, omega_err: float, k_eta: float, b_eta: float,
                Fmax: float) -> float:
    """Force of the wearer at one cuff, Eq. (5) and (6).

    ``F_H = Fmax f(eta)`` with ``eta = (K l theta_err + B l omega_err) / Fmax``; the two
    per-cuff constants of eta are computed once per model
    (:func:`exoarm.model.pack.pack`).

    Parameters
    ----------
    theta_err : float
        theta_ds - theta of the cuff's joint, rad.
    omega_err : float
        omega_ds - omega of the cuff's joint, rad/s.
    k_eta : float
        K l / Fmax: spring stiffness (N/m) times lever l (m) over the saturation force
        (N), 1/rad.
    b_eta : float
        B l / Fmax: damping (N s/m) times lever over the saturation force, s/rad.
    Fmax : float
        Saturation force, N.

    Returns
    -------
    float
        F_H, N, with |F_H| < Fmax.
    """
    return Fmax * saturation(k_eta * theta_err + b_eta * omega_err)
