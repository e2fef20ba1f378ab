"""Repetitive motion, as in rehabilitation exercise: each joint swings sinusoidally.

    theta_ds(t) = center + amplitude sin(2 pi frequency t + phase),
    omega_ds(t) = 2 pi frequency amplitude cos(2 pi frequency t + phase).
"""

from __future__ import annotations

import math

from exoarm.components.registry import Param, intent
from exoarm.vec import cos, sin


@intent("sinusoid", params=[
    Param("center", "rad", "angle the joint swings about", per="joint"),
    Param("amplitude", "rad", "half the swing", per="joint"),
    Param("frequency", "Hz", "swings per second", default=0.5, check="positive"),
    Param("phase", "rad", "phase at t = 0", default=0.0, per="joint"),
])
def sinusoid(s, center, amplitude, frequency, phase):
    """Intended angle (rad) and speed (rad/s) at time s.t (s)."""
    w = 2.0 * math.pi * frequency
    arg = w * s.t + phase
    return center + amplitude * sin(arg), w * amplitude * cos(arg)
