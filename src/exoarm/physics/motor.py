"""Saturated voltage and permanent-magnet DC motor with gearbox, Eq. (13) to (16).

The per-joint constants ``s = mu U_max k_t / R_a`` (stall torque), ``mu k_t / R_a``
(torque per volt) and ``k_e mu`` (back-EMF per joint speed) are computed once per model
(:func:`exoarm.physics.pack.pack`) rather than at every right-hand-side evaluation.
"""

from __future__ import annotations

from exoarm._jit import jit
from exoarm._simd import select
from exoarm.physics.saturation import saturation


@jit
def motor_voltage(u_c: float, stall: float, Umax: float) -> float:
    """Control voltage U_s = U_max f(u_c / s), Eq. (13), V.

    ``u_c`` is the commanded joint torque (N m), ``stall`` the stall torque
    s = mu U_max k_t / R_a (N m, :attr:`exoarm.model.params.Motors.stall_torque`),
    ``Umax`` the supply limit (V).
    """
    return Umax * saturation(u_c / stall)


@jit
def inverse_static_voltage(tau: float, omega: float, gain: float, back_emf: float,
                           Umax: float) -> float:
    """Voltage that makes the motor of Eq. (16) give the joint torque tau, clipped, V.

    ``U = R_a tau / (k_t mu) + k_e mu omega`` limited to [-U_max, U_max], with ``gain =
    mu k_t / R_a`` (N m/V), ``back_emf = k_e mu`` (V s/rad), ``tau`` in N m and the joint
    speed ``omega`` in rad/s: the inverse of :func:`motor_torque`, exact while
    unsaturated and L_a = 0.
    """
    U = tau / gain + back_emf * omega
    return select(U > Umax, Umax, select(U < -Umax, -Umax, U))


@jit
def motor_torque(U: float, omega: float, gain: float, back_emf: float) -> float:
    """Joint torque of a motor with negligible inductance, Eq. (16), N m.

    ``u_M = mu (U - k_e mu omega) k_t / R_a`` with ``gain = mu k_t / R_a`` (N m/V) and
    ``back_emf = k_e mu`` (V s/rad); ``omega`` is the joint speed, rad/s.
    """
    return gain * (U - back_emf * omega)


@jit
def current_rate(U: float, current: float, omega: float, back_emf: float, Ra: float,
                 La: float) -> float:
    """dI_a/dt of Eq. (15) for L_a > 0, A/s: ``(U - R_a I_a - k_e mu omega) / L_a``."""
    return (U - Ra * current - back_emf * omega) / La


@jit
def current_torque(current: float, kt: float, mu: float) -> float:
    """Joint torque from the armature current, Eq. (14): u_M = mu k_t I_a, N m."""
    return mu * kt * current
