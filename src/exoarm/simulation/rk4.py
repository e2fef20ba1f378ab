"""Classical fixed-step Runge-Kutta 4, compiled; same contract as :mod:`.dopri5`.

Each output interval ``dt`` is crossed in ``solver.substeps`` equal steps, and a
segment boundary inside an interval (the stage switch) is stepped to exactly.
"""

from __future__ import annotations

import math

import numpy as np

from exoarm._jit import jit_call
from exoarm.model import layout as L
from exoarm.physics import system
from exoarm.simulation import sampling as S


@jit_call
def rk4(p: np.ndarray, w: np.ndarray, buf: np.ndarray, y: np.ndarray, t0: float, t1: float,
        store: bool, Y_out: np.ndarray, acc: np.ndarray, cnt: np.ndarray,
        info: np.ndarray, stage2: bool) -> int:
    """Integrate from t0 to t1 (s) in place on y with fixed RK4 steps.

    ``buf`` is scratch of shape (>= 6, len(y)).
    """
    ny = y.shape[0]
    N = int(round(p[L.T_FINAL] / p[L.DT]))
    T = p[L.T_FINAL]
    substeps = int(p[L.SUBSTEPS])
    k1, k2, k3, k4, ytmp, scratch = buf[0], buf[1], buf[2], buf[3], buf[4], buf[5]
    t = t0
    k = cnt[S.CNT_NEXT]
    while t < t1 - 1e-12 * max(1.0, abs(t1)):
        tk = T * k / N if k <= N else t1
        target = min(tk, t1)
        nsub = max(1, int(math.ceil(substeps * (target - t) / (T / N) - 1e-9)))
        h = (target - t) / nsub
        for _ in range(nsub):
            ok = system.evaluate(t, y, p, w, k1, stage2)
            for i in range(ny):
                ytmp[i] = y[i] + 0.5 * h * k1[i]
            system.evaluate(t + 0.5 * h, ytmp, p, w, k2, stage2)
            for i in range(ny):
                ytmp[i] = y[i] + 0.5 * h * k2[i]
            system.evaluate(t + 0.5 * h, ytmp, p, w, k3, stage2)
            for i in range(ny):
                ytmp[i] = y[i] + h * k3[i]
            system.evaluate(t + h, ytmp, p, w, k4, stage2)
            for i in range(ny):
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            cnt[S.CNT_NFEV] += 4
            cnt[S.CNT_NACCEPT] += 1
            t += h
            if not ok:
                info[0], info[1] = t, -1.0
                return S.NOT_POSITIVE_DEFINITE
            bad = S.bad_state(y)
            if bad >= 0:
                info[0], info[1] = t, float(bad)
                return S.BLOWUP
            if cnt[S.CNT_NACCEPT] >= int(p[L.MAX_STEPS]):
                info[0], info[1] = t, -1.0
                return S.TOO_MANY_STEPS
        t = target
        if k <= N and target == tk:
            S.sample(tk, y, p, w, scratch, k, store, Y_out, acc)
            k += 1
            cnt[S.CNT_NEXT] = k
    return S.OK
