"""Saturated voltage and permanent-magnet DC motor with gearbox, Eq. (13) to (16)."""

from __future__ import annotations

from exoarm._jit import jit
from exoarm.physics.human import saturation


@jit
def stall_torque(kt: float, Ra: float, mu: float, Umax: float) -> float:
    """Maximum allowed torque s = mu U_max k_t / R_a of Eq. (13), N m."""
    return mu * Umax * kt / Ra


@jit
def motor_voltage(u_c: float, kt: float, Ra: float, mu: float, Umax: float) -> float:
    """Control voltage U_s = U_max f(u_c / s), Eq. (13), V."""
    return Umax * saturation(u_c / stall_torque(kt, Ra, mu, Umax))


@jit
def motor_torque(U: float, omega: float, kt: float, ke: float, Ra: float, mu: float) -> float:
    """Joint torque of a motor with negligible inductance, Eq. (16), N m.

    ``u_M = mu (U - k_e mu omega) k_t / R_a``; ``omega`` is the joint speed, rad/s.
    """
    return mu * (U - ke * mu * omega) * kt / Ra


@jit
def current_rate(U: float, current: float, omega: float, ke: float, Ra: float, La: float,
                 mu: float) -> float:
    """dI_a/dt of Eq. (15) for L_a > 0, A/s."""
    return (U - Ra * current - ke * mu * omega) / La


@jit
def current_torque(current: float, kt: float, mu: float) -> float:
    """Joint torque from the armature current, Eq. (14): u_M = mu k_t I_a, N m."""
    return mu * kt * current
