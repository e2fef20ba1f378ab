"""Step-size controllers: what to do with a Runge-Kutta step, for one run.

``adaptive`` is MATLAB's error control of ode45 and ode23 (R2023), with the method's
exponent ``pow = 1 / (error order + 1)`` and first-shrink floor:
``err = h max_i |(K e)_i| / max(|y_i|, |ynew_i|, atol/rtol)``; a step passes if
``err <= rtol``; the first rejection of a step shrinks h by
``max(floor, 0.8 (rtol/err)^pow)``, later ones halve it; after a step that needed no
retry h grows by ``min(5, 1 / (1.25 (err/rtol)^pow))``; ``h <= 0.1 (t1 - t0)``; the
initial step is MATLAB's, from f(t0, y0).

``fixed`` crosses each output interval in ``solver.substeps`` equal steps and steps
exactly onto every output time and segment end, so that the output grid needs no
interpolation.

These are scalar functions of one run's numbers; the driver calls them per lane.
"""

from __future__ import annotations

import math

import numpy as np

from exoarm._jit import jit


@jit
def first_step(f0: np.ndarray, y0: np.ndarray, threshold: float, rtol: float, t0: float,
               t1: float, hmax: float, pw: float) -> float:
    """MATLAB's initial step |h| (s) from f0 = f(t0, y0); ``threshold`` is atol/rtol."""
    rh = 0.0
    for i in range(y0.shape[0]):
        rh = max(rh, abs(f0[i]) / max(abs(y0[i]), threshold))
    rh /= 0.8 * rtol ** pw
    absh = min(hmax, t1 - t0)
    if absh * rh > 1.0:
        absh = 1.0 / rh
    return absh


@jit
def next_step(t: float, t1: float, absh: float, hmax: float) -> tuple:
    """(hmin, |h|, h, last): the step from t (s) toward t1, clipped to [hmin, hmax],
    stretched to land on t1 if within 10 %."""
    hmin = 16.0 * np.spacing(t)
    absh = min(hmax, max(hmin, absh))
    h = absh
    last = False
    if 1.1 * absh >= abs(t1 - t):
        h = t1 - t
        absh = abs(h)
        last = True
    return hmin, absh, h, last


@jit
def shrunk_step(absh: float, hmin: float, err: float, rtol: float, first: bool,
                pw: float, floor: float) -> float:
    """|h| after a rejected step: MATLAB's factor on the first failure, halving after."""
    if first:
        if math.isinf(err):
            return max(hmin, 0.1 * absh)
        return max(hmin, absh * max(floor, 0.8 * (rtol / err) ** pw))
    return max(hmin, 0.5 * absh)


@jit
def grown_step(absh: float, err: float, rtol: float, pw: float) -> float:
    """|h| after a step accepted at the first try (at most 5 times larger)."""
    temp = 1.25 * (err / rtol) ** pw
    return absh / temp if temp > 0.2 else 5.0 * absh


@jit
def fixed_steps(t: float, target: float, substeps: int, interval: float) -> tuple:
    """(number of steps, h) to go from t to target (s) in steps of at most
    interval / substeps."""
    nsub = max(1, int(math.ceil(substeps * (target - t) / interval - 1e-9)))
    return nsub, (target - t) / nsub
