"""The output grid: where a step's outputs are sampled, and how, up to 4 at a time.

After every accepted step the driver hands its grid times in ``(t, t_new]`` (and, with
``solver.refine``, ode45's own output points) to :func:`emit`, which evaluates the
system's outputs at up to 4 of them at once: the states by the method's dense output
(:func:`~exoarm.simulation.rk.dense_weight`), or the step's own end state where the time
is the step's end; the outputs by the system with the parameters of the one run and the
workspace's lanes as the 4 instants. The metrics are summed sample by sample in time
order (:func:`exoarm.simulation.systems.record`), so the numbers do not depend on how the
samples were grouped, and the states are stored only for a run that keeps them.
"""

from __future__ import annotations

import numpy as np

from exoarm._jit import jit, jit_call
from exoarm._simd import lanes, ld, lget, lset, select, st
from exoarm.layout import DT, REFINE, T_FINAL, T_START
from exoarm.simulation.rk import dense_sum, dense_weights
from exoarm.simulation.systems import observe, record
from exoarm.simulation.tableau import method_arrays

# rows of the group array: time (s), theta of the dense output, 1.0 at the step's end
G_TIME, G_THETA, G_END = 0, 1, 2
NG = 3


@jit
def grid_size(p: np.ndarray) -> int:
    """N, the number of output intervals of [t_start, t_final]."""
    return int(round((p[T_FINAL] - p[T_START]) / p[DT]))


@jit
def grid_time(p: np.ndarray, k: int, N: int) -> float:
    """Time of output sample k of N, s."""
    t0 = p[T_START]
    return t0 + (p[T_FINAL] - t0) * k / N


@jit_call
def _group(sys, G: np.ndarray, count: int, l: int, h: float, Y: np.ndarray, K: np.ndarray,
           Ynew: np.ndarray, p: np.ndarray, SW: np.ndarray, SY: np.ndarray, SDY: np.ndarray,
           BW: np.ndarray, stage2: bool, acc: np.ndarray, refined: bool, store: bool,
           Yout: np.ndarray, kidx: np.ndarray) -> None:
    """Outputs of lane l's run at the ``count`` times in G, into the sums (and Yout)."""
    dense = method_arrays(sys)[9]
    width = lanes(ld(G, 0))
    for m in range(count, width):  # fill unused lanes with the last time, ignored
        for r in range(NG):
            lset(G, r, m, lget(G, r, count - 1))
    at_end = ld(G, G_END) != 0.0
    ny = SY.shape[0]
    if dense:
        b = dense_weights(sys, ld(G, G_THETA))
        for i in range(ny):
            interpolated = lget(Y, i, l) + h * dense_sum(sys, b, K, i, l)
            st(SY, i, select(at_end, lget(Ynew, i, l), interpolated))
    else:  # without a continuous extension every output time is a step's end
        for i in range(ny):
            st(SY, i, lget(Ynew, i, l))
    observe(sys, ld(G, G_TIME), SY, p, SW, SDY, stage2)
    for m in range(count):
        record(sys, SW, SY, p, acc, m, refined)
        if store:
            for i in range(ny):
                Yout[kidx[m], i] = lget(SY, i, m)


@jit
def emit(sys, l: int, t: float, h: float, tnew: float, Y: np.ndarray, K: np.ndarray,
         Ynew: np.ndarray, p: np.ndarray, SW: np.ndarray, SY: np.ndarray, SDY: np.ndarray,
         G: np.ndarray, BW: np.ndarray, kidx: np.ndarray, stage2: bool, acc: np.ndarray,
         cnt_next: int, store: bool, Yout: np.ndarray) -> int:
    """Sample lane l's step from t to tnew (s), step h: the grid times from index
    ``cnt_next`` up to tnew, then ``solver.refine`` points of the step. Returns the
    next grid index."""
    width = lanes(ld(G, 0))
    N = grid_size(p)
    tol = 1e-12 * max(1.0, abs(tnew))
    k = cnt_next
    m = 0
    while k <= N:
        tk = grid_time(p, k, N)
        if tk > tnew + tol:
            break
        lset(G, G_TIME, m, tk)
        lset(G, G_THETA, m, (tk - t) / h)
        lset(G, G_END, m, 1.0 if abs(tk - tnew) <= tol else 0.0)
        kidx[m] = k
        m += 1
        k += 1
        if m == width:
            _group(sys, G, m, l, h, Y, K, Ynew, p, SW, SY, SDY, BW, stage2, acc, False,
                   store, Yout, kidx)
            m = 0
    if m > 0:
        _group(sys, G, m, l, h, Y, K, Ynew, p, SW, SY, SDY, BW, stage2, acc, False, store,
               Yout, kidx)
    refine = int(p[REFINE])
    if refine > 0:
        m = 0
        for r in range(1, refine + 1):
            last = r == refine
            lset(G, G_TIME, m, tnew if last else t + h * r / refine)
            lset(G, G_THETA, m, r / refine)
            lset(G, G_END, m, 1.0 if last else 0.0)
            m += 1
            if m == width or last:
                _group(sys, G, m, l, h, Y, K, Ynew, p, SW, SY, SDY, BW, stage2, acc, True,
                       False, Yout, kidx)
                m = 0
    return k


@jit
def emit_start(sys, l: int, t0: float, Y: np.ndarray, K: np.ndarray, p: np.ndarray,
               SW: np.ndarray, SY: np.ndarray, SDY: np.ndarray, G: np.ndarray,
               BW: np.ndarray, kidx: np.ndarray, stage2: bool, acc: np.ndarray, store: bool,
               Yout: np.ndarray) -> None:
    """The sample at the start time t0 of lane l's run (its state is Y's lane l)."""
    lset(G, G_TIME, 0, t0)
    lset(G, G_THETA, 0, 0.0)
    lset(G, G_END, 0, 1.0)
    kidx[0] = 0
    _group(sys, G, 1, l, 0.0, Y, K, Y, p, SW, SY, SDY, BW, stage2, acc, False, store, Yout,
           kidx)
    if int(p[REFINE]) > 0:
        _group(sys, G, 1, l, 0.0, Y, K, Y, p, SW, SY, SDY, BW, stage2, acc, True, False, Yout,
               kidx)
