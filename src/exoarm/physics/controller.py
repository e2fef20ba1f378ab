"""The feedback hybrid force/position controller, Eq. (8) to (12)."""

from __future__ import annotations

from exoarm._jit import jit
from exoarm.physics import trig


@jit
def desired_force(theta_err: float, omega_err: float, gravity_torque: float, a: float,
                  b: float, c: float) -> float:
    """Desired interaction force at a cuff, Eq. (8), N.

    ``F_ds = a (omega_ds - omega) + b (theta_ds - theta) + c G_j(theta)``, where j is the
    cuff's joint; the units of c are as printed (Table 2 says N).
    """
    return a * omega_err + b * theta_err + c * gravity_torque


@jit
def disturbance_angle(t: float, frequency: float, phase: float) -> float:
    """Phase of the measurement disturbance at time t (s): frequency t + phase, rad."""
    return frequency * t + phase


@jit
def disturbance_from_sine(sine: float, amplitude: float, offset: float) -> float:
    """F_d = offset + amplitude sine, N, given the sine of :func:`disturbance_angle`."""
    return offset + amplitude * sine


@jit
def disturbance(t: float, amplitude: float, frequency: float, phase: float,
                offset: float) -> float:
    """Measurement disturbance F_d(t) = offset + amplitude sin(frequency t + phase), N."""
    return disturbance_from_sine(trig.sin(disturbance_angle(t, frequency, phase)),
                                 amplitude, offset)


@jit
def measured_force(F_H: float, F_d: float, P1: float, P2: float) -> float:
    """Simulated force-sensor reading, Eq. (10): F_ms = P1 F_d + P2 F_H, N."""
    return P1 * F_d + P2 * F_H


@jit
def control_torque(u_E: float, theta_err: float, H1: float, H2: float) -> float:
    """Hybrid law of one joint, Eq. (12): u_C = H1 u_E + H2 (theta_ds - theta), N m."""
    return H1 * u_E + H2 * theta_err
