"""A point-to-point reach of minimum jerk (Flash and Hogan, J. Neurosci. 5, 1985).

Each joint moves from its initial angle theta_0 (``scenario.theta0``) to ``target``
between ``start`` and ``start + duration``, along the quintic that minimises the
integral of the squared jerk with zero speed and acceleration at both ends:

    theta_ds(t) = theta_0 + (target - theta_0) (10 tau^3 - 15 tau^4 + 6 tau^5),
    omega_ds(t) = (target - theta_0) / duration * 30 tau^2 (1 - tau)^2,

with tau = (t - start) / duration clipped to [0, 1].
"""

from __future__ import annotations

from exoarm.components.registry import Param, intent
from exoarm.vec import clip


@intent("minimum-jerk", params=[
    Param("target", "rad", "intended joint angles at the end of the reach", per="joint"),
    Param("duration", "s", "duration of the reach", default=1.0, check="positive"),
    Param("start", "s", "time the reach starts", default=0.0, check="nonnegative"),
])
def minimum_jerk(s, target, duration, start):
    """Intended angle (rad) and speed (rad/s) of the reach at time s.t (s)."""
    tau = clip((s.t - start) / duration, 0.0, 1.0)
    tau2 = tau * tau
    d = target - s.theta0
    theta = s.theta0 + d * tau2 * tau * (10.0 + tau * (6.0 * tau - 15.0))
    rest = 1.0 - tau
    return theta, d / duration * 30.0 * tau2 * rest * rest
