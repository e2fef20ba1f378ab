"""The output grid: where a step's outputs are sampled, and how, a vector of them at a time.

After every accepted step the driver hands its grid times in ``(t, t_new]`` (and, with
``solver.refine``, ode45's own output points) to :func:`emit`. Each instant's state comes
from the method's dense output (:func:`~exoarm.simulation.rk.dense_weights`), or is the
step's own end state where the time is the step's end, and waits in its lane's group
(``G``, ``SY``) until the group holds as many instants as a vector has lanes, possibly of
several steps: then the system evaluates the outputs of all of them at once, with the
parameters of the one run and the group's lanes as the instants (:func:`flush`). What
waits is evaluated at the end of each segment (the last step of stage 1 or 2), at every
step of a sampled loop (whose held command changes at each tick), and, by the driver,
when a run fails. The metrics are summed sample by sample in time order
(:func:`exoarm.simulation.systems.record`), so the numbers do not depend on how the
samples were grouped, and the states are stored only for a run that keeps them.
"""

from __future__ import annotations

import numpy as np

from exoarm._jit import jit, jit_call, jit_index
from exoarm._simd import lanes, ld, lget, lset, select, st
from exoarm.layout import (
    DISCRETE,
    DT,
    HOLD_RATE,
    HOLD_U,
    HOLD_UC,
    N_JOINTS,
    REFINE,
    T_FINAL,
    T_START,
)
from exoarm.simulation.rk import dense_sum, dense_weights
from exoarm.simulation.systems import observe, record
from exoarm.simulation.tableau import method_constants

# rows of the group array: time (s), theta of the dense output, 1.0 at the step's end,
# 1.0 for one of ode45's own output points (else a grid sample), the grid index, 1.0 for
# an instant of the step being sampled (its state not yet interpolated)
G_TIME, G_THETA, G_END, G_REFINED, G_INDEX, G_FRESH = 0, 1, 2, 3, 4, 5
NG = 6


@jit
def grid_size(p: np.ndarray) -> int:
    """N, the number of output intervals of [t_start, t_final]."""
    return int(round((p[T_FINAL] - p[T_START]) / p[DT]))


@jit
def grid_time(p: np.ndarray, k: int, N: int) -> float:
    """Time of output sample k of N, s."""
    t0 = p[T_START]
    return t0 + (p[T_FINAL] - t0) * k / N


@jit
def _interpolate(sys, G: np.ndarray, l: int, h: float, Y: np.ndarray, K: np.ndarray,
                 Ynew: np.ndarray, SY: np.ndarray) -> None:
    """The states of the group's fresh instants (``G_FRESH``) of lane l's step of size h
    (s) from Y into SY; the other lanes of SY keep theirs (the dense output is computed
    in every lane, and kept in the fresh ones). Clears ``G_FRESH`` in every lane."""
    dense = method_constants(sys)[3]
    fresh = ld(G, G_FRESH) != 0.0
    at_end = ld(G, G_END) != 0.0
    ny = SY.shape[0]
    if dense:
        b = dense_weights(sys, ld(G, G_THETA))
        for i in range(ny):
            interpolated = lget(Y, i, l) + h * dense_sum(sys, b, K, i, l)
            st(SY, i, select(fresh, select(at_end, lget(Ynew, i, l), interpolated),
                             ld(SY, i)))
    else:  # without a continuous extension (fixed steps only, no refine points) every
        # output time is a step's end
        for i in range(ny):
            st(SY, i, select(fresh, lget(Ynew, i, l), ld(SY, i)))
    st(G, G_FRESH, 0.0)


@jit
def flush(sys, G: np.ndarray, count: int, p: np.ndarray, SW: np.ndarray, SY: np.ndarray,
          SDY: np.ndarray, stage2: bool, acc: np.ndarray, store: bool,
          Yout: np.ndarray) -> None:
    """Outputs of a run at the ``count`` waiting instants of its group (G, SY), into the
    sums in time order (and the grid samples' states into Yout, if ``store``, followed
    in a sampled loop by the command held there: U, u_C and the law's rate per joint).
    Lanes ``count`` and up of G and SY are overwritten with the last instant's."""
    if count == 0:
        return
    width = lanes(ld(G, 0))
    ny = SY.shape[0]
    for m in range(count, width):  # fill unused lanes with the last instant, ignored
        for r in range(NG):
            lset(G, r, m, lget(G, r, count - 1))
        for i in range(ny):
            lset(SY, i, m, lget(SY, i, count - 1))
    observe(sys, ld(G, G_TIME), SY, p, SW, SDY, stage2)
    for m in range(count):
        refined = lget(G, G_REFINED, m) != 0.0
        record(sys, SW, SY, p, acc, m, refined)
        if store and not refined:
            k = int(lget(G, G_INDEX, m))
            for i in range(ny):
                Yout[k, i] = lget(SY, i, m)
            if p[DISCRETE] != 0.0:
                n = int(p[N_JOINTS])
                for j in range(n):
                    Yout[k, ny + j] = p[HOLD_U + j]
                    Yout[k, ny + n + j] = p[HOLD_UC + j]
                    Yout[k, ny + 2 * n + j] = p[HOLD_RATE + j]


@jit_index
def _put(G: np.ndarray, m: int, t: float, theta: float, end: bool, refined: bool,
         k: int) -> None:
    lset(G, G_TIME, m, t)
    lset(G, G_THETA, m, theta)
    lset(G, G_END, m, 1.0 if end else 0.0)
    lset(G, G_REFINED, m, 1.0 if refined else 0.0)
    lset(G, G_INDEX, m, float(k))
    lset(G, G_FRESH, m, 1.0)


@jit
def emit(sys, l: int, t: float, h: float, tnew: float, Y: np.ndarray, K: np.ndarray,
         Ynew: np.ndarray, p: np.ndarray, SW: np.ndarray, SY: np.ndarray, SDY: np.ndarray,
         G: np.ndarray, stage2: bool, acc: np.ndarray, cnt_next: int, waiting: int,
         last: bool, store: bool, Yout: np.ndarray) -> tuple[int, int]:
    """Sample lane l's step from t to tnew (s), step h: the grid times from index
    ``cnt_next`` up to tnew, then ``solver.refine`` points of the step, into the lane's
    group (G, SY) after the ``waiting`` instants already there; each full group is
    evaluated (:func:`flush`), and the rest too if ``last`` or in a sampled loop.
    Returns the next grid index and the number of instants left waiting."""
    width = lanes(ld(G, 0))
    N = grid_size(p)
    tol = 1e-12 * max(1.0, abs(tnew))
    refine = int(p[REFINE])
    k, r = cnt_next, 1
    m = waiting
    while True:
        fresh = 0
        while m < width:
            if k <= N and grid_time(p, k, N) <= tnew + tol:  # the grid first
                tk = grid_time(p, k, N)
                _put(G, m, tk, (tk - t) / h, abs(tk - tnew) <= tol, False, k)
                k += 1
            elif r <= refine:  # then ode45's own points of the step
                end = r == refine
                _put(G, m, tnew if end else t + h * r / refine, r / refine, end, True, -1)
                r += 1
            else:
                break
            m += 1
            fresh += 1
        if fresh > 0:
            _interpolate(sys, G, l, h, Y, K, Ynew, SY)
        if m < width:
            break
        flush(sys, G, m, p, SW, SY, SDY, stage2, acc, store, Yout)
        m = 0
    if last or p[DISCRETE] != 0.0:
        flush(sys, G, m, p, SW, SY, SDY, stage2, acc, store, Yout)
        m = 0
    return k, m


@jit_call
def emit_start(sys, l: int, t0: float, Y: np.ndarray, K: np.ndarray, p: np.ndarray,
               SW: np.ndarray, SY: np.ndarray, SDY: np.ndarray, G: np.ndarray,
               stage2: bool, acc: np.ndarray, store: bool, Yout: np.ndarray) -> None:
    """The sample at the start time t0 of lane l's run (its state is Y's lane l), and
    with ``solver.refine`` one of ode45's points there, evaluated at once (the lane's
    group is empty before and after)."""
    width = lanes(ld(G, 0))
    _put(G, 0, t0, 0.0, True, False, 0)
    m = 1
    if int(p[REFINE]) > 0:
        if m == width:  # one instant at a time: the grid sample first
            _interpolate(sys, G, l, 0.0, Y, K, Y, SY)
            flush(sys, G, m, p, SW, SY, SDY, stage2, acc, store, Yout)
            m = 0
        _put(G, m, t0, 0.0, True, True, -1)
        m += 1
    _interpolate(sys, G, l, 0.0, Y, K, Y, SY)
    flush(sys, G, m, p, SW, SY, SDY, stage2, acc, store, Yout)
