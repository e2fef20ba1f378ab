"""Integrating rows of packed parameter vectors, one run per lane, 1 or a vector's lanes per thread.

:func:`run_rows` is the one integration loop. Each of its lanes runs one row of the
batch with its own time, step size and stage; every step attempt evaluates the
right-hand side of all lanes at once (:func:`~exoarm.simulation.rk.attempt`), and what
differs per lane (accepting or rejecting, the step-size law, the output samples, the
stage switch, failures) is decided per lane with scalar code. A lane whose row has ended
takes the next row not yet taken by any thread (``counter``), so lanes stay busy until
the batch runs dry; a lane with no row left steps a copy of a busy lane, and is ignored.
With one lane this is an ordinary integration loop: a single run, or a batch with as
many threads as rows.

Each row is integrated over stage 1 ``[t_start, t_switch]`` (if any) and stage 2
``[t_switch, t_final]`` (if any), the step-size control restarted at the switch, where
the motor law changes discontinuously.

A row with a sampled control loop (``DISCRETE``) also steps onto every tick
``t_start + k / rate``: no step crosses one. At a tick the controller computer reads the
sensors and computes a command (:func:`exoarm.physics.sampled.tick`); the command of
tick ``k - delay`` goes into the row's ``HOLD`` slots, which the right-hand side applies
until the next tick, and f at the tick is evaluated again with it (the step-size
control goes on). The lanes whose step ended on a tick take it together after the step
(:func:`exoarm.physics.sampled.tick_lanes`); a tick at the start of a row or of a
segment is taken by its lane alone. Each lane keeps its delay line and encoder readings in ``DS``.

The run's arithmetic is the same in every mode, so a row's metrics and counters are
bit for bit the same alone, in a batch, in any lane.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba.extending import overload

from exoarm._jit import INLINE, jit, jit_alloc, jit_call
from exoarm._llvm import take_next
from exoarm._simd import WIDTH, lanes, ld, lget, lset, select, slots, st
from exoarm.layout import (
    ATOL,
    BLOWUP,
    CNT_NACCEPT,
    CNT_NEXT,
    CNT_NFEV,
    CNT_NREJECT,
    DELAY,
    DISCRETE,
    HOLD_RATE,
    HOLD_U,
    HOLD_UC,
    MAX_JOINTS,
    MAX_STAGES,
    MAX_STATE,
    MAX_STEPS,
    N_JOINTS,
    NOT_POSITIVE_DEFINITE,
    OK,
    RATE,
    RTOL,
    SIZE,
    STEP_CONTROL,
    STEP_TOO_SMALL,
    SUBSTEPS,
    T_FINAL,
    T_START,
    T_SWITCH,
    TOO_MANY_STEPS,
    W_SIZE,
    Y0,
)
from exoarm.physics.structure import n_state
from exoarm.simulation import step_control as SC
from exoarm.simulation.rk import NV, V_ERR, V_H, V_OK, V_STAGE2, V_T0, V_TNEW, attempt
from exoarm.simulation.sampling import NG, emit, emit_start, flush, grid_size, grid_time
from exoarm.simulation.systems import (
    control_tick,
    control_ticks,
    never_ticks,
    rhs,
    start_check,
)
from exoarm.simulation.tableau import method_constants

# per-lane numbers (columns of the ``LS`` array); RETICK: 1.0 where the lane's step has
# just ended on a tick not yet taken, -1.0 (until the lane is ended, in the same step)
# where f was not admissible there (:func:`_take_ticks`)
ROW, T, T1, ABSH, HMAX, DONE, NOFAILED, RETRY, STEPS, STAGE, SUB_LEFT, HFIX, TARGET, TICK, \
    WAITING, RETICK = range(16)
NLS = 16
NK = MAX_STAGES + 1
# per-lane numbers of a sampled loop (rows of ``DS``): the last encoder readings, the
# measured state of a tick taken by the lane alone (scratch), the last command (U, u_C,
# law rate per joint), then the delay line,
# (delay + 1) commands (U, u_C per joint) by tick modulo delay + 1
DS_PREV, DS_YM = 0, MAX_JOINTS
DS_CMD = DS_YM + MAX_STATE
DS_RING = DS_CMD + 3 * MAX_JOINTS
DS_ENTRY = 2 * MAX_JOINTS


@jit
def _tick_time(p: np.ndarray, k: float) -> float:
    """Time of tick k of a sampled loop, s."""
    return p[T_START] + k / p[RATE]


def _tick(sys, p, l, t, stage2, PL, LS, Y, w1, y1, k1, DS):
    """Lane l's tick at time t (s) (:func:`_take_tick`); nothing in a kernel for
    continuous runs only, which never has one due."""


@overload(_tick, jit_options=INLINE)
def _ov_tick(sys, p, l, t, stage2, PL, LS, Y, w1, y1, k1, DS):
    if never_ticks(sys):
        return lambda sys, p, l, t, stage2, PL, LS, Y, w1, y1, k1, DS: None
    return lambda sys, p, l, t, stage2, PL, LS, Y, w1, y1, k1, DS: _take_tick(
        sys, p, l, t, stage2, PL, LS, Y, w1, y1, k1, DS)


@jit_call
def _take_tick(sys, p: np.ndarray, l: int, t: float, stage2: bool, PL: np.ndarray,
               LS: np.ndarray, Y: np.ndarray, w1: np.ndarray, y1: np.ndarray,
               k1: np.ndarray, DS: np.ndarray) -> None:
    """Lane l's tick at time t (s), the lane alone: the computer's command, then
    :func:`_hold`."""
    k = int(LS[l, TICK])
    ny = y1.shape[0]
    for i in range(ny):
        y1[i] = lget(Y, i, l)
    d = DS[l]
    control_tick(sys, t, k, y1, p, w1, k1, d[DS_YM:DS_YM + ny],
                 d[DS_PREV:DS_PREV + MAX_JOINTS], d[DS_CMD:DS_RING], stage2)
    _hold(p, l, PL, LS, d)


@jit
def _hold(p: np.ndarray, l: int, PL: np.ndarray, LS: np.ndarray, d: np.ndarray) -> None:
    """After lane l's tick: the computer's command (in d's ``DS_CMD`` slots) into the
    delay line, and the command of ``delay`` ticks ago into the row's and the lane's
    HOLD slots (zeros before the first one arrives). The law's state integrates its
    rate undelayed."""
    k = int(LS[l, TICK])
    n = int(p[N_JOINTS])
    delay = int(p[DELAY])
    put = DS_RING + (k % (delay + 1)) * DS_ENTRY
    for j in range(n):
        d[put + j] = d[DS_CMD + j]
        d[put + MAX_JOINTS + j] = d[DS_CMD + n + j]
    take = DS_RING + ((k - delay) % (delay + 1)) * DS_ENTRY
    for j in range(n):
        U = d[take + j] if k >= delay else 0.0
        u_C = d[take + MAX_JOINTS + j] if k >= delay else 0.0
        rate = d[DS_CMD + 2 * n + j]
        p[HOLD_U + j], p[HOLD_UC + j], p[HOLD_RATE + j] = U, u_C, rate
        lset(PL, HOLD_U + j, l, U)
        lset(PL, HOLD_UC + j, l, u_C)
        lset(PL, HOLD_RATE + j, l, rate)
    LS[l, TICK] = k + 1.0


@jit
def _tick_due(p: np.ndarray, LS: np.ndarray, l: int, t: float) -> bool:
    """Whether lane l's run has a tick at time t (s) not yet taken."""
    return p[DISCRETE] != 0.0 and _tick_time(p, LS[l, TICK]) <= t + 1e-12 * max(1.0, abs(t))


def stage_slots(z, n, ny):
    """Zeroed stage arrays for runs of z's type: (n, ny) or (n, ny, WIDTH)."""
    return np.zeros((n, ny))


@overload(stage_slots, jit_options={"forceinline": True})
def _ov_stage_slots(z, n, ny):
    from exoarm._simd import F64Vec

    if isinstance(z, F64Vec):
        return lambda z, n, ny: np.zeros((n, ny, WIDTH))
    return lambda z, n, ny: np.zeros((n, ny))


@jit
def _lane_bad(Y: np.ndarray, l: int, ny: int) -> int:
    """Index of the first non-finite (or absurdly large, > 1e12) entry of lane l, else -1."""
    for i in range(ny):
        if not (abs(lget(Y, i, l)) < 1e12):
            return i
    return -1


@jit
def _start_segment(sys, p: np.ndarray, l: int, t0: float, t1: float, stage2: bool,
                   PL: np.ndarray, LS: np.ndarray, Y: np.ndarray, K: np.ndarray,
                   V: np.ndarray, w1: np.ndarray, y1: np.ndarray, k1: np.ndarray,
                   cnt: np.ndarray, info: np.ndarray, DS: np.ndarray) -> int:
    """Set-up of a segment [t0, t1] for lane l: the tick at t0 if there is one, f(t0,
    y0) and the first step."""
    pw = method_constants(sys)[1]
    ny = y1.shape[0]
    if _tick_due(p, LS, l, t0):
        _tick(sys, p, l, t0, stage2, PL, LS, Y, w1, y1, k1, DS)
    for i in range(ny):
        y1[i] = lget(Y, i, l)
    LS[l, T], LS[l, T1] = t0, t1
    LS[l, HMAX] = 0.1 * abs(t1 - t0)
    LS[l, STAGE] = 1.0 if stage2 else 0.0
    lset(V, V_STAGE2, l, LS[l, STAGE])
    if not rhs(sys, t0, y1, p, w1, k1, stage2):
        info[0], info[1] = t0, -1.0
        return NOT_POSITIVE_DEFINITE
    cnt[CNT_NFEV] += 1
    for i in range(ny):
        lset(K[0], i, l, k1[i])
    if p[STEP_CONTROL] == 0.0:
        LS[l, ABSH] = SC.first_step(k1, y1, p[ATOL] / p[RTOL], p[RTOL], t0, t1, LS[l, HMAX], pw)
    LS[l, DONE] = 0.0
    LS[l, RETRY] = 0.0
    LS[l, STEPS] = 0.0
    LS[l, SUB_LEFT] = 0.0
    return OK


@jit
def _start_row(sys, P: np.ndarray, b: int, l: int, PL: np.ndarray, LS: np.ndarray,
               Y: np.ndarray, K: np.ndarray, V: np.ndarray, w1: np.ndarray, y1: np.ndarray,
               k1: np.ndarray, SW: np.ndarray, SY: np.ndarray, SDY: np.ndarray,
               G: np.ndarray, acc: np.ndarray,
               cnt: np.ndarray, info: np.ndarray, store: bool, Yout: np.ndarray,
               Q: np.ndarray, DS: np.ndarray) -> int:
    """Load row b into lane l: parameters, the check before the start, initial state,
    the first tick, the first output sample, the set-up of the first segment."""
    p = P[b]
    for j in range(MAX_JOINTS):
        p[HOLD_U + j], p[HOLD_UC + j], p[HOLD_RATE + j] = 0.0, 0.0, 0.0
    LS[l, TICK] = 0.0
    LS[l, WAITING] = 0.0
    LS[l, RETICK] = 0.0
    for s in range(SIZE):
        lset(PL, s, l, p[s])
    ny = y1.shape[0]
    bad = start_check(sys, p, w1, y1, k1, Q)
    if bad >= 0:
        info[0], info[1] = -1.0, float(bad)
        return NOT_POSITIVE_DEFINITE
    for i in range(ny):
        lset(Y, i, l, p[Y0 + i])
    t0, t_sw, t_end = p[T_START], p[T_SWITCH], p[T_FINAL]
    LS[l, ROW] = b
    if _tick_due(p, LS, l, t0):
        _tick(sys, p, l, t0, t_sw <= t0, PL, LS, Y, w1, y1, k1, DS)
    emit_start(sys, l, t0, Y, K, p, SW, SY, SDY, G, t_sw <= t0, acc, store, Yout)
    cnt[CNT_NFEV] += 1
    cnt[CNT_NEXT] = 1
    if t_sw > t0:
        return _start_segment(sys, p, l, t0, t_sw, False, PL, LS, Y, K, V, w1, y1, k1, cnt,
                              info, DS)
    return _start_segment(sys, p, l, t_sw, t_end, True, PL, LS, Y, K, V, w1, y1, k1, cnt,
                          info, DS)


@jit
def _refill(sys, P: np.ndarray, l: int, PL: np.ndarray, LS: np.ndarray, Y: np.ndarray,
            K: np.ndarray, V: np.ndarray, w1: np.ndarray, y1: np.ndarray, k1: np.ndarray,
            SW: np.ndarray, SY: np.ndarray, SDY: np.ndarray, G: np.ndarray,
            acc: np.ndarray, cnt: np.ndarray, info: np.ndarray,
            status: np.ndarray, store: bool, Yout: np.ndarray, Q: np.ndarray,
            counter: np.ndarray, DS: np.ndarray) -> bool:
    """Give lane l the next row not yet taken; False if none is left."""
    LS[l, ROW] = -1.0
    b = take_next(counter)
    while b < P.shape[0]:
        st = _start_row(sys, P, b, l, PL, LS, Y, K, V, w1, y1, k1, SW, SY, SDY, G,
                        acc[b], cnt[b], info[b], store, Yout[b if store else 0], Q, DS)
        if st == OK:
            return True
        status[b] = st
        LS[l, ROW] = -1.0
        b = take_next(counter)
    return False


@jit
def _idle(l: int, LS: np.ndarray, PL: np.ndarray, Y: np.ndarray, K: np.ndarray,
          V: np.ndarray, ny: int) -> None:
    """Lane l has no row: it steps a copy of a busy lane, whose numbers are ignored (a
    finished row's last state may be non-finite, which would slow every lane)."""
    src = 0
    while LS[src, ROW] < 0.0:
        src += 1
    for q in range(SIZE):
        lset(PL, q, l, lget(PL, q, src))
    for i in range(ny):
        lset(Y, i, l, lget(Y, i, src))
        lset(K[0], i, l, lget(K[0], i, src))
    lset(V, V_STAGE2, l, lget(V, V_STAGE2, src))
    LS[l, T] = LS[src, T]


def _ticks(sys, P, LS, Y, K, Ynew, Ytmp, PL, Wk, V, DS, ny):
    """The ticks of the lanes marked ``RETICK`` (:func:`_take_ticks`); nothing in a
    kernel for continuous runs only."""


@overload(_ticks, jit_options=INLINE)
def _ov_ticks(sys, P, LS, Y, K, Ynew, Ytmp, PL, Wk, V, DS, ny):
    if never_ticks(sys):
        return lambda sys, P, LS, Y, K, Ynew, Ytmp, PL, Wk, V, DS, ny: None
    return lambda sys, P, LS, Y, K, Ynew, Ytmp, PL, Wk, V, DS, ny: _take_ticks(
        sys, P, LS, Y, K, Ynew, Ytmp, PL, Wk, V, DS, ny)


@jit
def _take_ticks(sys, P: np.ndarray, LS: np.ndarray, Y: np.ndarray, K: np.ndarray,
                Ynew: np.ndarray, Ytmp: np.ndarray, PL: np.ndarray, Wk: np.ndarray,
                V: np.ndarray, DS: np.ndarray, ny: int) -> None:
    """The ticks of the lanes whose step has just ended on one (``RETICK`` 1.0), all
    lanes at once: the computer's commands (:func:`~exoarm.simulation.systems.
    control_ticks`), :func:`_hold`, then f(t, y) with the new command into K[0]. Each
    lane's numbers are those of its run alone. ``RETICK`` becomes 0.0, or -1.0 where the
    inertia matrix is not positive definite there. Uses V[V_T0], V[V_OK], Ynew, Ytmp, Wk."""
    nl = LS.shape[0]
    due = False
    for l in range(nl):
        due = due or LS[l, RETICK] != 0.0
        lset(V, V_T0, l, LS[l, T])
    if not due:
        return
    t, stage2 = ld(V, V_T0), ld(V, V_STAGE2) != 0.0
    control_ticks(sys, t, LS[:, RETICK], LS[:, TICK], Y, PL, Wk, Ytmp, Ynew,
                  DS[:, DS_PREV:DS_PREV + MAX_JOINTS], DS[:, DS_CMD:DS_RING], stage2)
    for l in range(nl):
        if LS[l, RETICK] != 0.0:
            _hold(P[int(LS[l, ROW])], l, PL, LS, DS[l])
    ok = rhs(sys, t, Y, PL, Wk, Ytmp, stage2)
    st(V, V_OK, select(ok, 1.0, 0.0))
    for l in range(nl):
        if LS[l, RETICK] == 0.0:
            continue
        if lget(V, V_OK, l) == 0.0:
            LS[l, RETICK] = -1.0
            continue
        LS[l, RETICK] = 0.0
        for i in range(ny):
            lset(K[0], i, l, lget(Ytmp, i, l))


@jit_call
def _finish(sys, l: int, ended: int, busy: int, P: np.ndarray, PL: np.ndarray,
            LS: np.ndarray, Y: np.ndarray, K: np.ndarray, V: np.ndarray, w1: np.ndarray,
            y1: np.ndarray, k1: np.ndarray, SW: np.ndarray, SY: np.ndarray,
            SDY: np.ndarray, G: np.ndarray, acc: np.ndarray, cnt: np.ndarray,
            info: np.ndarray, status: np.ndarray, store: bool, Yout: np.ndarray,
            Q: np.ndarray, counter: np.ndarray, DS: np.ndarray) -> int:
    """Lane l's row has ended with status ``ended``: its samples still waiting (a failed
    run's, up to its failure; none after a run's last step), its status, then the next
    row into the lane, or a copy of a busy lane. Returns the number of busy lanes."""
    b = int(LS[l, ROW])
    flush(sys, G[l], int(LS[l, WAITING]), P[b], SW, SY[l], SDY, LS[l, STAGE] != 0.0,
          acc[b], store, Yout[b if store else 0])
    LS[l, WAITING] = 0.0
    status[b] = ended
    busy -= 1
    if _refill(sys, P, l, PL, LS, Y, K, V, w1, y1, k1, SW, SY[l], SDY, G[l], acc, cnt, info,
               status, store, Yout, Q, counter, DS):
        busy += 1
    elif busy > 0:
        _idle(l, LS, PL, Y, K, V, y1.shape[0])
    return busy


@jit
def _propose(p: np.ndarray, l: int, LS: np.ndarray, V: np.ndarray, cnt: np.ndarray) -> None:
    """Lane l's next step (a retry keeps its h): V[V_H], V[V_TNEW], and LS[DONE]."""
    t, t1 = LS[l, T], LS[l, T1]
    tol = 1e-12 * max(1.0, abs(t1))
    tt = _tick_time(p, LS[l, TICK]) if p[DISCRETE] != 0.0 else t1
    if p[STEP_CONTROL] == 0.0:
        _, absh, h, last = SC.next_step(t, t1, LS[l, ABSH], LS[l, HMAX])
        if t + tol < tt < t1 - tol and 1.1 * absh >= tt - t:  # onto the tick
            h = tt - t
            absh = h
            last = False
        LS[l, ABSH] = absh
        LS[l, NOFAILED] = 1.0
    else:
        if LS[l, SUB_LEFT] == 0.0:  # a new output interval: its equal steps
            N = grid_size(p)
            k = cnt[CNT_NEXT]
            tk = grid_time(p, k, N) if k <= N else t1
            target = min(tk, t1)
            if t + tol < tt < target - tol:  # onto the tick
                target = tt
            nsub, hf = SC.fixed_steps(t, target, int(p[SUBSTEPS]), (p[T_FINAL] - p[T_START]) / N)
            LS[l, SUB_LEFT], LS[l, HFIX], LS[l, TARGET] = nsub, hf, target
        h = LS[l, HFIX]
        last = LS[l, SUB_LEFT] == 1.0 and LS[l, TARGET] >= t1
    LS[l, DONE] = 1.0 if last else 0.0
    lset(V, V_H, l, h)
    if p[STEP_CONTROL] != 0.0 and LS[l, SUB_LEFT] == 1.0:
        lset(V, V_TNEW, l, LS[l, TARGET])
    elif p[DISCRETE] != 0.0 and h == tt - t:
        lset(V, V_TNEW, l, tt)
    else:
        lset(V, V_TNEW, l, t1 if last else t + h)


@jit_alloc
def run_rows(sys, z, zs, P: np.ndarray, store: bool, Yout: np.ndarray, acc: np.ndarray,
             cnt: np.ndarray, info: np.ndarray, status: np.ndarray, counter: np.ndarray,
             Q: np.ndarray) -> None:
    """One thread's share of the rows of P, taken from ``counter``, in lanes(z) lanes;
    output samples are evaluated lanes(zs) at a time, each lane's (run's) own, in a group
    per lane that fills over several steps.

    Parameters
    ----------
    sys : Choice
        The system and method.
    z, zs : float or F64Vec
        Only their types matter: a float for one lane, a vector for WIDTH (from Python,
        0.0 or :data:`exoarm._simd.VECTOR`).
    P : numpy.ndarray
        (rows, SIZE) packed parameters; all rows share one structure when lanes > 1.
    store, Yout
        With ``store``, the state at output sample k of row b goes to Yout[b, k].
    acc, cnt, info, status : numpy.ndarray
        Per row: metric sums, work counters, failure time and index, status code.
    counter : numpy.ndarray
        (1,) int64, the next row to take (shared by the threads of a batch).
    Q : numpy.ndarray
        Joint angles (rad) where M(q) must be positive definite before a run starts.
    """
    nl = lanes(z)
    ny = n_state(sys, P[0])
    ring = 1 + int(np.max(P[:, DELAY]))
    _loop(sys, P, store, Yout, acc, cnt, info, status, counter, Q,
          np.zeros((nl, DS_RING + ring * DS_ENTRY)),
          slots(z, SIZE), slots(z, W_SIZE), slots(z, ny), slots(z, ny), slots(z, ny),
          stage_slots(z, NK, ny), slots(z, NV), np.zeros((nl, NLS)), np.zeros(W_SIZE),
          np.zeros(ny), np.zeros(ny), slots(zs, W_SIZE), stage_slots(zs, nl, ny),
          slots(zs, MAX_STATE), stage_slots(zs, nl, NG))


@jit_call
def _loop(sys, P: np.ndarray, store: bool, Yout: np.ndarray, acc: np.ndarray,
          cnt: np.ndarray, info: np.ndarray, status: np.ndarray, counter: np.ndarray,
          Q: np.ndarray, DS: np.ndarray, PL: np.ndarray, Wk: np.ndarray, Y: np.ndarray,
          Ytmp: np.ndarray, Ynew: np.ndarray, K: np.ndarray, V: np.ndarray, LS: np.ndarray,
          w1: np.ndarray, y1: np.ndarray, k1: np.ndarray, SW: np.ndarray, SY: np.ndarray,
          SDY: np.ndarray, G: np.ndarray) -> None:
    """The integration loop of :func:`run_rows` over the arrays it allocated (compiled
    without reference counting: views of these arrays cost nothing)."""
    s, pw, floor, _ = method_constants(sys)
    nl = LS.shape[0]
    ny = y1.shape[0]
    busy = 0
    for l in range(nl):
        if _refill(sys, P, l, PL, LS, Y, K, V, w1, y1, k1, SW, SY[l], SDY, G[l], acc, cnt,
                   info, status, store, Yout, Q, counter, DS):
            busy += 1
    if busy == 0:
        return
    for l in range(nl):
        if LS[l, ROW] < 0.0:
            _idle(l, LS, PL, Y, K, V, ny)
    while busy > 0:
        for l in range(nl):
            if LS[l, ROW] >= 0.0 and LS[l, RETRY] == 0.0:
                _propose(P[int(LS[l, ROW])], l, LS, V, cnt[int(LS[l, ROW])])
            elif LS[l, ROW] < 0.0:
                lset(V, V_H, l, 0.0)
                lset(V, V_TNEW, l, LS[l, T])
            lset(V, V_T0, l, LS[l, T])
        attempt(sys, Y, K, Ytmp, Ynew, PL, Wk, V, ny)
        for l in range(nl):
            if LS[l, ROW] < 0.0:
                continue
            b = int(LS[l, ROW])
            p = P[b]
            t, absh, h = LS[l, T], LS[l, ABSH], lget(V, V_H, l)
            tnew = lget(V, V_TNEW, l)
            done = LS[l, DONE] != 0.0
            cnt[b, CNT_NFEV] += s
            ended = -1
            adaptive = p[STEP_CONTROL] == 0.0
            ok = lget(V, V_OK, l) != 0.0
            err = 0.0
            if adaptive:
                err = lget(V, V_ERR, l) * absh
                if not (ok and math.isfinite(err)):  # a refused or non-finite state
                    err = math.inf  # shrinks the step tenfold, never grows it
            if adaptive and (err > p[RTOL] or not ok):
                cnt[b, CNT_NREJECT] += 1
                hmin = 16.0 * np.spacing(t)
                if absh <= hmin:
                    bad = _lane_bad(Ynew, l, ny)
                    info[b, 0], info[b, 1] = t, float(bad)
                    ended = BLOWUP if bad >= 0 else STEP_TOO_SMALL
                else:
                    absh = SC.shrunk_step(absh, hmin, err, p[RTOL], LS[l, NOFAILED] != 0.0, pw,
                                          floor)
                    LS[l, NOFAILED] = 0.0
                    LS[l, ABSH] = absh
                    lset(V, V_H, l, absh)
                    lset(V, V_TNEW, l, t + absh)
                    LS[l, DONE] = 0.0
                    LS[l, RETRY] = 1.0
                    continue
            elif not ok:  # fixed steps cannot retry
                info[b, 0], info[b, 1] = tnew, -1.0
                ended = NOT_POSITIVE_DEFINITE
            else:
                LS[l, RETRY] = 0.0
                cnt[b, CNT_NACCEPT] += 1
                LS[l, STEPS] += 1.0
                bad = _lane_bad(Ynew, l, ny)
                if bad >= 0:
                    info[b, 0], info[b, 1] = tnew, float(bad)
                    ended = BLOWUP
                else:
                    cnt[b, CNT_NEXT], waiting = emit(
                        sys, l, t, h, tnew, Y, K, Ynew, p, SW, SY[l], SDY, G[l],
                        LS[l, STAGE] != 0.0, acc[b], cnt[b, CNT_NEXT], int(LS[l, WAITING]),
                        done, store, Yout[b if store else 0])
                    LS[l, WAITING] = waiting
                    if adaptive:
                        if LS[l, NOFAILED] != 0.0:
                            LS[l, ABSH] = SC.grown_step(absh, err, p[RTOL], pw)
                    else:
                        LS[l, SUB_LEFT] -= 1.0
                    LS[l, T] = tnew
                    for i in range(ny):
                        lset(Y, i, l, lget(Ynew, i, l))
                        lset(K[0], i, l, lget(K[s], i, l))
                    if LS[l, STEPS] >= p[MAX_STEPS] and not done:
                        info[b, 0], info[b, 1] = tnew, -1.0
                        ended = TOO_MANY_STEPS
                    elif done:
                        t_sw, t_end = p[T_SWITCH], p[T_FINAL]
                        if LS[l, STAGE] == 0.0 and t_sw < t_end:  # stage 1 ended: stage 2
                            ended = _start_segment(sys, p, l, t_sw, t_end, True, PL, LS, Y,
                                                   K, V, w1, y1, k1, cnt[b], info[b], DS)
                            if ended == OK:
                                continue
                        else:
                            ended = OK
                    elif _tick_due(p, LS, l, tnew):  # a tick: a new command, f again
                        # (below, every lane that ticks at once)
                        cnt[b, CNT_NFEV] += 1
                        LS[l, RETICK] = 1.0
            if ended >= 0:
                busy = _finish(sys, l, ended, busy, P, PL, LS, Y, K, V, w1, y1, k1, SW, SY,
                               SDY, G, acc, cnt, info, status, store, Yout, Q, counter, DS)
        _ticks(sys, P, LS, Y, K, Ynew, Ytmp, PL, Wk, V, DS, ny)
        for l in range(nl):
            if LS[l, RETICK] < 0.0:  # not positive definite at the tick
                LS[l, RETICK] = 0.0
                b = int(LS[l, ROW])
                info[b, 0], info[b, 1] = LS[l, T], -1.0
                busy = _finish(sys, l, NOT_POSITIVE_DEFINITE, busy, P, PL, LS, Y, K, V, w1,
                               y1, k1, SW, SY, SDY, G, acc, cnt, info, status, store, Yout,
                               Q, counter, DS)


_COUNTER = 10  # where the shared row counter sits in run_rows's arguments


def row_args(P: np.ndarray, acc: np.ndarray, cnt: np.ndarray, info: np.ndarray,
             status: np.ndarray, Q: np.ndarray, Yout: np.ndarray | None = None) -> tuple:
    """The arguments of :func:`run_rows` after ``(sys, z, zs)`` for the rows of P: their
    output grid stored into Yout if given, else nothing stored, and a fresh row counter
    (that the threads of :func:`batch` share)."""
    store = Yout is not None
    return (P, store, Yout if store else np.zeros((1, 1, 1)), acc, cnt, info, status,
            np.zeros(1, dtype=np.int64), Q)


def batch(args: tuple, threads: int) -> None:
    """Run :func:`run_rows` with ``args`` (``sys, z, zs`` then :func:`row_args`) on up to
    ``threads`` threads, as many as have rows to take (a vector's lanes to a thread).

    The kernel releases the GIL, so Python threads run it side by side; each takes the
    next row not yet taken (the shared counter) until none is left. A batch and a single
    run thus share one compiled kernel per mode: one run per thread is the single run's.
    """
    width = 1 if isinstance(args[1], float) else WIDTH
    n = max(1, min(threads, -(-args[3].shape[0] // width)))
    if n == 1:
        run_rows(*args)
        return
    with ThreadPoolExecutor(max_workers=n) as pool:
        jobs = [pool.submit(run_rows, *args) for _ in range(n)]
        try:
            for job in jobs:
                job.result()
        except BaseException:  # Ctrl-C: the threads end with the rows they hold
            args[_COUNTER][0] = args[3].shape[0]
            raise
