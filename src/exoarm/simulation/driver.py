"""One trajectory, and a parallel batch of them, over packed parameter vectors.

:func:`integrate` samples t = 0, then runs the chosen integrator over stage 1
``[0, t_switch]`` (if any) and stage 2 ``[t_switch, T]`` (if any), restarting the step-size
control at the switch, where the motor law changes discontinuously.
"""

from __future__ import annotations

import numba
import numpy as np

from exoarm._jit import jit_alloc, jit_call
from exoarm._llvm import take_next
from exoarm.model import layout as L
from exoarm.physics import system
from exoarm.physics.workspace import new_workspace_jit
from exoarm.simulation import sampling as S
from exoarm.simulation.dopri5 import dopri5
from exoarm.simulation.rk4 import rk4


@jit_call
def _segment(p: np.ndarray, w: np.ndarray, buf: np.ndarray, y: np.ndarray, t0: float,
             t1: float, store: bool, Y_out: np.ndarray, acc: np.ndarray,
             cnt: np.ndarray, info: np.ndarray, stage2: bool) -> int:
    if p[L.METHOD] == 0.0:
        return dopri5(p, w, buf, y, t0, t1, store, Y_out, acc, cnt, info, stage2)
    return rk4(p, w, buf, y, t0, t1, store, Y_out, acc, cnt, info, stage2)


@jit_alloc
def integrate(p: np.ndarray, store: bool, Y_out: np.ndarray,
              acc: np.ndarray, cnt: np.ndarray, info: np.ndarray) -> int:
    """Simulate one parameter vector; returns a ``sampling`` status code.

    Parameters
    ----------
    p : numpy.ndarray
        Packed parameters.
    store : bool
        Write the state of every grid sample into Y_out.
    Y_out : numpy.ndarray
        (N + 1, state size) when ``store``; else unused.
    acc, cnt, info : numpy.ndarray
        Metric sums (``ACC_SIZE``), work counters (``CNT_SIZE``, int64) and failure
        time / state index (2), all zeroed by the caller.
    """
    w = new_workspace_jit()
    y = system.initial_state(p)
    buf = np.empty((10, y.shape[0]))
    scratch = buf[9]
    S.sample(0.0, y, p, w, scratch, 0, store, Y_out, acc)
    cnt[S.CNT_NFEV] += 1
    cnt[S.CNT_NEXT] = 1
    if p[L.REFINE] > 0.0:
        S.accumulate_refined(0.0, y, p, w, scratch, acc)
    t_sw, T = p[L.T_SWITCH], p[L.T_FINAL]
    if t_sw > 0.0:
        status = _segment(p, w, buf, y, 0.0, t_sw, store, Y_out, acc, cnt, info, False)
        if status != S.OK or t_sw >= T:
            return status
    return _segment(p, w, buf, y, t_sw, T, store, Y_out, acc, cnt, info, True)


@numba.njit(cache=True, parallel=True, error_model="numpy")
def integrate_batch(P: np.ndarray, acc: np.ndarray, cnt: np.ndarray, info: np.ndarray,
                    status: np.ndarray, threads: int) -> None:
    """Simulate every row of P in parallel (metrics only, nothing stored).

    Each of the ``threads`` threads (as set by ``numba.set_num_threads``) takes the next
    row not yet taken, until none is left: runs differ in cost by 4x (10,800 to 45,900
    evaluations over 200 random gains), so any fixed split of the rows leaves a core idle
    at the end of a batch (a plain ``prange`` block split: for a fifth of a BCMO run).
    """
    dummy = np.zeros((1, 1))
    B = P.shape[0]
    T = max(1, min(threads, B))
    counter = np.zeros(1, dtype=np.int64)
    for _ in numba.prange(T):
        b = take_next(counter)
        while b < B:
            status[b] = integrate(P[b], False, dummy, acc[b], cnt[b], info[b])
            b = take_next(counter)
