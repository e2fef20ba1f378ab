"""The measurement disturbance F_d(t) of the force sensor (Eq. 10)."""

from __future__ import annotations

from exoarm._jit import jit
from exoarm.physics.trig import sin


@jit
def disturbance(t: float, amplitude: float, frequency: float, phase: float,
                offset: float) -> float:
    """F_d(t) = offset + amplitude sin(frequency t + phase), N; t in s, frequency in
    rad/s, phase in rad, amplitude and offset in N."""
    return offset + amplitude * sin(frequency * t + phase)
