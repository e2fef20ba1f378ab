"""Adaptive Dormand-Prince 5(4) with MATLAB ode45's error control, compiled.

Solver contract (shared with :mod:`~exoarm.simulation.rk4`): integrate the closed loop
from ``t0`` to ``t1`` in place on ``y``, call :func:`~exoarm.simulation.sampling.sample`
at every grid time in ``(t0, t1]``, count work in ``cnt``, and return a status code
(``sampling.OK`` or a failure, with the time and state index in ``info``). ``stage2``
is the stage of the segment (controller on or off), fixed over the segment.

Error control as ode45 (R2023): ``err = h * max_i |(K E)_i| / max(|y_i|, |ynew_i|,
atol/rtol)``, a step passes if ``err <= rtol``; the first rejection of a step shrinks h
by ``max(0.1, 0.8 (rtol/err)^(1/5))``, later ones halve it; after a step that needed no
retry h grows by ``min(5, 1 / (1.25 (err/rtol)^(1/5)))``; ``h <= 0.1 (t1 - t0)``; the
initial step is ode45's, from ``f(t0, y0)``. Between steps the solution is the usual
4th-order continuous extension (the same one ode45's ``ntrp45`` and SciPy's RK45 use).
"""

from __future__ import annotations

import math

import numpy as np

from exoarm._jit import jit, jit_call
from exoarm.model import layout as L
from exoarm.physics import system
from exoarm.simulation import sampling as S

C2, C3, C4, C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
A21 = 1.0 / 5.0
A31, A32 = 3.0 / 40.0, 9.0 / 40.0
A41, A42, A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
A51, A52, A53, A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
A61, A62, A63 = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0
A64, A65 = 49.0 / 176.0, -5103.0 / 18656.0
B1, B3, B4, B5, B6 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0
E1, E3, E4 = 71.0 / 57600.0, -71.0 / 16695.0, 71.0 / 1920.0
E5, E6, E7 = -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0
# Dense output: b_i(theta) = sum_m P[i, m] theta^(m+1) (Shampine 1986).
P = np.array([
    [1.0, -8048581381.0 / 2820520608.0, 8663915743.0 / 2820520608.0,
     -12715105075.0 / 11282082432.0],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200.0 / 32700410799.0, -68118460800.0 / 10900136933.0,
     87487479700.0 / 32700410799.0],
    [0.0, -1754552775.0 / 470086768.0, 14199869525.0 / 1410260304.0,
     -10690763975.0 / 1880347072.0],
    [0.0, 127303824393.0 / 49829197408.0, -318862633887.0 / 49829197408.0,
     701980252875.0 / 199316789632.0],
    [0.0, -282668133.0 / 205662961.0, 2019193451.0 / 616988883.0,
     -1453857185.0 / 822651844.0],
    [0.0, 40617522.0 / 29380423.0, -110615467.0 / 29380423.0, 69997945.0 / 29380423.0],
])
POW = 1.0 / 5.0


@jit
def dense_weights(theta: float) -> tuple:
    """Weights (b1, b3, b4, b5, b6, b7) of the stages at t + theta h (b2 = 0)."""
    th2 = theta * theta
    th3 = th2 * theta
    th4 = th3 * theta
    return (P[0, 0] * theta + P[0, 1] * th2 + P[0, 2] * th3 + P[0, 3] * th4,
            P[2, 1] * th2 + P[2, 2] * th3 + P[2, 3] * th4,
            P[3, 1] * th2 + P[3, 2] * th3 + P[3, 3] * th4,
            P[4, 1] * th2 + P[4, 2] * th3 + P[4, 3] * th4,
            P[5, 1] * th2 + P[5, 2] * th3 + P[5, 3] * th4,
            P[6, 1] * th2 + P[6, 2] * th3 + P[6, 3] * th4)


@jit_call
def _interpolate(y: np.ndarray, k1: np.ndarray, k3: np.ndarray, k4: np.ndarray,
                 k5: np.ndarray, k6: np.ndarray, k7: np.ndarray, h: float, theta: float,
                 out: np.ndarray) -> None:
    """State at t + theta h from the step's stages (4th-order continuous extension)."""
    b1, b3, b4, b5, b6, b7 = dense_weights(theta)
    for i in range(y.shape[0]):
        out[i] = y[i] + h * (b1 * k1[i] + b3 * k3[i] + b4 * k4[i] + b5 * k5[i]
                             + b6 * k6[i] + b7 * k7[i])


@jit
def first_step(f0: np.ndarray, y0: np.ndarray, threshold: float, rtol: float, t0: float,
               t1: float, hmax: float) -> float:
    """ode45's initial step |h| (s) from f0 = f(t0, y0); ``threshold`` is atol/rtol."""
    rh = 0.0
    for i in range(y0.shape[0]):
        rh = max(rh, abs(f0[i]) / max(abs(y0[i]), threshold))
    rh /= 0.8 * rtol ** POW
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
def scaled_error(k1: float, k3: float, k4: float, k5: float, k6: float, k7: float,
                 y: float, ynew: float, threshold: float) -> float:
    """One component's error estimate (per unit h) over max(|y|, |y_new|, atol/rtol)."""
    e = E1 * k1 + E3 * k3 + E4 * k4 + E5 * k5 + E6 * k6 + E7 * k7
    return abs(e) / max(max(abs(y), abs(ynew)), threshold)


@jit
def shrunk_step(absh: float, hmin: float, err: float, rtol: float, first: bool) -> float:
    """|h| after a rejected step: ode45's factor on the first failure, halving after."""
    if first:
        if math.isinf(err):
            return max(hmin, 0.1 * absh)
        return max(hmin, absh * max(0.1, 0.8 * (rtol / err) ** POW))
    return max(hmin, 0.5 * absh)


@jit
def grown_step(absh: float, err: float, rtol: float) -> float:
    """|h| after a step accepted at the first try (at most 5 times larger)."""
    temp = 1.25 * (err / rtol) ** POW
    return absh / temp if temp > 0.2 else 5.0 * absh


@jit_call
def dopri5(p: np.ndarray, w: np.ndarray, buf: np.ndarray, y: np.ndarray, t0: float,
           t1: float, store: bool, Y_out: np.ndarray, acc: np.ndarray,
           cnt: np.ndarray, info: np.ndarray, stage2: bool) -> int:
    """Integrate from t0 to t1 (s) in place on y; see the module docstring.

    ``buf`` is scratch of shape (>= 10, len(y)) for the stages.
    """
    ny = y.shape[0]
    rtol, atol = p[L.RTOL], p[L.ATOL]
    threshold = atol / rtol
    N = int(round(p[L.T_FINAL] / p[L.DT]))
    T = p[L.T_FINAL]
    refine = int(p[L.REFINE])
    max_steps = int(p[L.MAX_STEPS])
    k1, k2, k3, k4, k5, k6, k7 = buf[0], buf[1], buf[2], buf[3], buf[4], buf[5], buf[6]
    ynew, ytmp, scratch = buf[7], buf[8], buf[9]

    t = t0
    hmax = 0.1 * abs(t1 - t0)
    if not system.evaluate(t, y, p, w, k1, stage2):
        info[0], info[1] = t, -1.0
        return S.NOT_POSITIVE_DEFINITE
    cnt[S.CNT_NFEV] += 1
    absh = first_step(k1, y, threshold, rtol, t0, t1, hmax)
    done = False
    steps = 0
    while not done:
        hmin, absh, h, done = next_step(t, t1, absh, hmax)
        nofailed = True
        while True:
            for i in range(ny):
                ytmp[i] = y[i] + h * A21 * k1[i]
            system.evaluate(t + C2 * h, ytmp, p, w, k2, stage2)
            for i in range(ny):
                ytmp[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i])
            system.evaluate(t + C3 * h, ytmp, p, w, k3, stage2)
            for i in range(ny):
                ytmp[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i])
            system.evaluate(t + C4 * h, ytmp, p, w, k4, stage2)
            for i in range(ny):
                ytmp[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i])
            system.evaluate(t + C5 * h, ytmp, p, w, k5, stage2)
            for i in range(ny):
                ytmp[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i]
                                      + A65 * k5[i])
            system.evaluate(t + h, ytmp, p, w, k6, stage2)
            for i in range(ny):
                ynew[i] = y[i] + h * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i]
                                      + B6 * k6[i])
            tnew = t1 if done else t + h
            ok = system.evaluate(tnew, ynew, p, w, k7, stage2)
            cnt[S.CNT_NFEV] += 6
            err = 0.0
            for i in range(ny):
                err = max(err, scaled_error(k1[i], k3[i], k4[i], k5[i], k6[i], k7[i], y[i],
                                            ynew[i], threshold))
            err *= absh
            if not math.isfinite(err):
                err = math.inf
            if err > rtol or not ok:
                cnt[S.CNT_NREJECT] += 1
                if absh <= hmin:
                    bad = S.bad_state(ynew)
                    info[0], info[1] = t, float(bad)
                    return S.BLOWUP if bad >= 0 else S.STEP_TOO_SMALL
                absh = shrunk_step(absh, hmin, err, rtol, nofailed)
                nofailed = False
                h = absh
                done = False
            else:
                break
        cnt[S.CNT_NACCEPT] += 1
        steps += 1
        bad = S.bad_state(ynew)
        if bad >= 0:
            info[0], info[1] = tnew, float(bad)
            return S.BLOWUP
        # outputs: the grid, then (optionally) ode45's own refined points
        k = cnt[S.CNT_NEXT]
        while k <= N:
            tk = T * k / N
            if tk > tnew + 1e-12 * max(1.0, abs(tnew)):
                break
            _interpolate(y, k1, k3, k4, k5, k6, k7, h, (tk - t) / h, ytmp)
            S.sample(tk, ytmp, p, w, scratch, k, store, Y_out, acc)
            k += 1
        cnt[S.CNT_NEXT] = k
        if refine > 0:
            for r in range(1, refine):
                _interpolate(y, k1, k3, k4, k5, k6, k7, h, r / refine, ytmp)
                S.accumulate_refined(t + h * r / refine, ytmp, p, w, scratch, acc)
            S.accumulate_refined(tnew, ynew, p, w, scratch, acc)
        if nofailed:
            absh = grown_step(absh, err, rtol)
        t = tnew
        for i in range(ny):
            y[i] = ynew[i]
            k1[i] = k7[i]
        if steps >= max_steps and not done:
            info[0], info[1] = t, -1.0
            return S.TOO_MANY_STEPS
    return S.OK
