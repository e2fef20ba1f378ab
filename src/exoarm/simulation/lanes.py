"""A batch of trajectories integrated side by side, four per thread, in SIMD lanes.

Each thread holds ``LANES`` (4) lanes; each runs one row of the batch with its own time,
step size and stage, exactly as :func:`~exoarm.simulation.dopri5.dopri5` runs it alone
(the same arithmetic in the same order, so a row's metrics and counters are those of the
one-row path, bit for bit). Every step attempt evaluates the right-hand side of all
lanes at once (:func:`~exoarm.physics.lanes.evaluate_lanes`); what differs per lane
(accepting or rejecting, the step-size law, the 1 kHz samples, the stage switch,
failures) is decided per lane, with the scalar kernels. A lane whose row has ended takes
the next row not yet taken by any thread, so lanes stay busy until the batch runs dry;
a lane with no row left keeps stepping a copy of its last state, and is ignored. One
4-lane evaluation costs about 1.4 scalar ones (268 against 196 ns, paper model), so a
batch gains from lanes once it has more rows than threads (24 runs on 2 threads: 2.0 to
2.2 times faster for the paper model in both dynamics variants, 1.8 to 2.0 for the
planar arm).

Covers what :func:`supports` accepts: dopri5 without ode45 ``Refine`` points, and the
physics :func:`exoarm.physics.lanes.supports` covers; other batches use
:func:`~exoarm.simulation.driver.integrate_batch`.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from exoarm._jit import jit, jit_alloc, jit_call
from exoarm._llvm import take_next
from exoarm._simd import load, store
from exoarm.model import layout as L
from exoarm.physics import lanes as PL
from exoarm.physics import system
from exoarm.physics.workspace import new_workspace_jit
from exoarm.simulation import dopri5 as D
from exoarm.simulation import sampling as S

LANES = PL.LANES


def supports(P: np.ndarray) -> bool:
    """Whether every row of the packed batch P can run in lanes (one shared structure)."""
    structure = [L.N_JOINTS, L.N_ROWS, L.N_CUFFS, L.N_MASSES, L.VARIANT, L.METHOD,
                 L.BEFORE_SWITCH, L.HAS_INDUCTANCE, L.REFINE]
    structure += [L.DH + L.DH_STRIDE * r + 4 for r in range(int(P[0, L.N_ROWS]))]
    for c in range(int(P[0, L.N_CUFFS])):
        structure += [L.CUFFS + L.CUFF_STRIDE * c, L.CUFFS + L.CUFF_STRIDE * c + 7]
    for b in range(int(P[0, L.N_MASSES])):
        structure.append(L.MASSES + L.MASS_STRIDE * b)
    same = bool(np.all(P[:, structure] == P[0, structure]))
    return (same and P[0, L.METHOD] == 0.0 and P[0, L.REFINE] == 0.0
            and PL.supports(P[0]))


# per-lane scalars, columns of the ``lane`` array (the step size h and the times of an
# attempt are arrays of their own, read by the vectorized stage loops)
ROW, T, T1, ABSH, HMAX, DONE, NOFAILED, RETRY, STEPS = range(9)
NLANE = 9


@jit
def _start_segment(p: np.ndarray, Y: np.ndarray, K: np.ndarray, l: int,
                   lane: np.ndarray, S2: np.ndarray, w: np.ndarray, y1: np.ndarray,
                   k1: np.ndarray, cnt: np.ndarray, info: np.ndarray, t0: float,
                   t1: float, stage2: bool) -> int:
    """dopri5's set-up of a segment [t0, t1] for lane l: f(t0, y0) and the first h."""
    ny = y1.shape[0]
    for i in range(ny):
        y1[i] = Y[i * LANES + l]
    rtol, atol = p[L.RTOL], p[L.ATOL]
    threshold = atol / rtol
    lane[l, T], lane[l, T1] = t0, t1
    lane[l, HMAX] = 0.1 * abs(t1 - t0)
    S2[l] = 1.0 if stage2 else 0.0
    if not system.evaluate(t0, y1, p, w, k1, stage2):
        info[0], info[1] = t0, -1.0
        return S.NOT_POSITIVE_DEFINITE
    cnt[S.CNT_NFEV] += 1
    for i in range(ny):
        K[0, i * LANES + l] = k1[i]
    lane[l, ABSH] = D.first_step(k1, y1, threshold, rtol, t0, t1, lane[l, HMAX])
    lane[l, DONE] = 0.0
    lane[l, RETRY] = 0.0
    lane[l, STEPS] = 0.0
    return S.OK


@jit
def _start_row(p: np.ndarray, b: int, PLn: np.ndarray, W: np.ndarray, Y: np.ndarray,
               K: np.ndarray, l: int, lane: np.ndarray, S2: np.ndarray, w: np.ndarray,
               y1: np.ndarray, k1: np.ndarray, scratch: np.ndarray, dummy: np.ndarray,
               acc: np.ndarray, cnt: np.ndarray, info: np.ndarray) -> int:
    """Load row b (packed vector p) into lane l: parameters, initial state, the t = 0
    sample, and the set-up of its first segment, as
    :func:`~exoarm.simulation.driver.integrate` does."""
    for s in range(p.shape[0]):
        PLn[s * LANES + l] = p[s]
    PL.lane_constants(p, W, l)
    n = int(p[L.N_JOINTS])
    for i in range(y1.shape[0]):
        y1[i] = 0.0
    for j in range(n):
        y1[j] = p[L.THETA0 + j]
        y1[n + j] = p[L.OMEGA0 + j]
    for i in range(y1.shape[0]):
        Y[i * LANES + l] = y1[i]
    S.sample(0.0, y1, p, w, scratch, 0, False, dummy, acc)
    cnt[S.CNT_NFEV] += 1
    cnt[S.CNT_NEXT] = 1
    lane[l, ROW] = b
    t_sw, T_end = p[L.T_SWITCH], p[L.T_FINAL]
    if t_sw > 0.0:
        return _start_segment(p, Y, K, l, lane, S2, w, y1, k1, cnt, info, 0.0, t_sw, False)
    return _start_segment(p, Y, K, l, lane, S2, w, y1, k1, cnt, info, t_sw, T_end, True)


@jit
def _samples(p: np.ndarray, Y: np.ndarray, K: np.ndarray, l: int, t: float, tnew: float,
             h: float, w: np.ndarray, y1: np.ndarray, scratch: np.ndarray,
             dummy: np.ndarray, acc: np.ndarray, cnt: np.ndarray) -> None:
    """dopri5's grid samples in (t, tnew] for lane l, with the scalar kernels."""
    N = int(round(p[L.T_FINAL] / p[L.DT]))
    T_end = p[L.T_FINAL]
    k = cnt[S.CNT_NEXT]
    while k <= N:
        tk = T_end * k / N
        if tk > tnew + 1e-12 * max(1.0, abs(tnew)):
            break
        b1, b3, b4, b5, b6, b7 = D.dense_weights((tk - t) / h)
        for i in range(y1.shape[0]):
            q = i * LANES + l
            y1[i] = Y[q] + h * (b1 * K[0, q] + b3 * K[2, q] + b4 * K[3, q] + b5 * K[4, q]
                                + b6 * K[5, q] + b7 * K[6, q])
        S.sample(tk, y1, p, w, scratch, k, False, dummy, acc)
        k += 1
    cnt[S.CNT_NEXT] = k


@jit_call
def _stages(Y: np.ndarray, K: np.ndarray, Ytmp: np.ndarray, Ynew: np.ndarray,
            PLn: np.ndarray, W: np.ndarray, S2: np.ndarray, OK: np.ndarray,
            Tl: np.ndarray, T0: np.ndarray, Tnew: np.ndarray, Hl: np.ndarray,
            ny: int) -> None:
    """One Dormand-Prince attempt on the 4 lanes, each with its own start time T0, step
    Hl and end time Tnew; the stages go into K[1..6] (K[0] holds f at the start)."""
    k1, k2, k3, k4, k5, k6, k7 = K[0], K[1], K[2], K[3], K[4], K[5], K[6]
    t, h = load(T0, 0), load(Hl, 0)
    store(Tl, 0, t + D.C2 * h)
    for i in range(ny):
        q = i * LANES
        store(Ytmp, q, load(Y, q) + h * D.A21 * load(k1, q))
    PL.evaluate_lanes(Tl, Ytmp, PLn, W, k2, S2, OK)
    store(Tl, 0, t + D.C3 * h)
    for i in range(ny):
        q = i * LANES
        store(Ytmp, q, load(Y, q) + h * (D.A31 * load(k1, q) + D.A32 * load(k2, q)))
    PL.evaluate_lanes(Tl, Ytmp, PLn, W, k3, S2, OK)
    store(Tl, 0, t + D.C4 * h)
    for i in range(ny):
        q = i * LANES
        store(Ytmp, q, load(Y, q) + h * (D.A41 * load(k1, q) + D.A42 * load(k2, q)
                                         + D.A43 * load(k3, q)))
    PL.evaluate_lanes(Tl, Ytmp, PLn, W, k4, S2, OK)
    store(Tl, 0, t + D.C5 * h)
    for i in range(ny):
        q = i * LANES
        store(Ytmp, q, load(Y, q) + h * (D.A51 * load(k1, q) + D.A52 * load(k2, q)
                                         + D.A53 * load(k3, q) + D.A54 * load(k4, q)))
    PL.evaluate_lanes(Tl, Ytmp, PLn, W, k5, S2, OK)
    store(Tl, 0, t + h)
    for i in range(ny):
        q = i * LANES
        store(Ytmp, q, load(Y, q) + h * (D.A61 * load(k1, q) + D.A62 * load(k2, q)
                                         + D.A63 * load(k3, q) + D.A64 * load(k4, q)
                                         + D.A65 * load(k5, q)))
    PL.evaluate_lanes(Tl, Ytmp, PLn, W, k6, S2, OK)
    for i in range(ny):
        q = i * LANES
        store(Ynew, q, load(Y, q) + h * (D.B1 * load(k1, q) + D.B3 * load(k3, q)
                                         + D.B4 * load(k4, q) + D.B5 * load(k5, q)
                                         + D.B6 * load(k6, q)))
    PL.evaluate_lanes(Tnew, Ynew, PLn, W, k7, S2, OK)


@jit
def _refill(P: np.ndarray, PLn: np.ndarray, W: np.ndarray, Y: np.ndarray, K: np.ndarray,
            l: int, lane: np.ndarray, S2: np.ndarray, w: np.ndarray, y1: np.ndarray,
            k1: np.ndarray, scratch: np.ndarray, dummy: np.ndarray, acc: np.ndarray,
            cnt: np.ndarray, info: np.ndarray, status: np.ndarray,
            counter: np.ndarray) -> bool:
    """Give lane l the next row not yet taken; False if none is left."""
    lane[l, ROW] = -1.0
    b = take_next(counter)
    while b < P.shape[0]:
        st = _start_row(P[b], b, PLn, W, Y, K, l, lane, S2, w, y1, k1, scratch, dummy,
                        acc[b], cnt[b], info[b])
        if st == S.OK:
            return True
        status[b] = st
        lane[l, ROW] = -1.0
        b = take_next(counter)
    return False


@jit_alloc
def run_lanes(P: np.ndarray, acc: np.ndarray, cnt: np.ndarray, info: np.ndarray,
              status: np.ndarray, counter: np.ndarray) -> None:
    """One thread's share of a batch: rows taken from ``counter`` into LANES lanes."""
    nl = LANES
    ny = system.state_size(P[0])
    size = P.shape[1]
    PLn = np.zeros(size * LANES)
    W = np.zeros(PL.W_LANE_SIZE * LANES)
    Y = np.zeros(ny * LANES)
    Ytmp = np.zeros(ny * LANES)
    Ynew = np.zeros(ny * LANES)
    K = np.zeros((7, ny * LANES))
    S2, OK, Tl = np.zeros(LANES), np.ones(LANES), np.zeros(LANES)
    T0, Tnew, Hl = np.zeros(LANES), np.zeros(LANES), np.zeros(LANES)
    lane = np.zeros((LANES, NLANE))
    w = new_workspace_jit()
    y1, k1, scratch = np.zeros(ny), np.zeros(ny), np.zeros(ny)
    dummy = np.zeros((1, 1))
    busy = 0
    for l in range(nl):
        if _refill(P, PLn, W, Y, K, l, lane, S2, w, y1, k1, scratch, dummy, acc, cnt,
                   info, status, counter):
            busy += 1
    if busy == 0:
        return
    src = 0
    while lane[src, ROW] < 0.0:
        src += 1
    for l in range(nl):  # a lane without a row steps a copy of a busy one, ignored
        if lane[l, ROW] < 0.0:
            for s in range(size):
                PLn[s * LANES + l] = PLn[s * LANES + src]
            PL.lane_constants(P[int(lane[src, ROW])], W, l)
            for i in range(ny):
                Y[i * LANES + l] = Y[i * LANES + src]
                K[0, i * LANES + l] = K[0, i * LANES + src]
            S2[l] = S2[src]
    while busy > 0:
        for l in range(nl):  # each lane's step set-up (a retry keeps its h)
            if lane[l, ROW] < 0.0:
                Hl[l] = 0.0
            elif lane[l, RETRY] == 0.0:
                _, absh, h, last = D.next_step(lane[l, T], lane[l, T1], lane[l, ABSH],
                                               lane[l, HMAX])
                lane[l, ABSH], Hl[l] = absh, h
                lane[l, DONE] = 1.0 if last else 0.0
                lane[l, NOFAILED] = 1.0
            T0[l] = lane[l, T]
            Tnew[l] = lane[l, T1] if lane[l, DONE] != 0.0 else lane[l, T] + Hl[l]
        _stages(Y, K, Ytmp, Ynew, PLn, W, S2, OK, Tl, T0, Tnew, Hl, ny)
        for l in range(nl):
            if lane[l, ROW] < 0.0:
                continue
            b = int(lane[l, ROW])
            p = P[b]
            rtol, atol = p[L.RTOL], p[L.ATOL]
            threshold = atol / rtol
            t, absh, h = lane[l, T], lane[l, ABSH], Hl[l]
            hmin = 16.0 * np.spacing(t)
            done = lane[l, DONE] != 0.0
            tnew = Tnew[l]
            cnt[b, S.CNT_NFEV] += 6
            err = 0.0
            for i in range(ny):
                q = i * LANES + l
                err = max(err, D.scaled_error(K[0, q], K[2, q], K[3, q], K[4, q], K[5, q],
                                              K[6, q], Y[q], Ynew[q], threshold))
            err *= absh
            if not math.isfinite(err):
                err = math.inf
            ended = -1
            if err > rtol or OK[l] == 0.0:
                cnt[b, S.CNT_NREJECT] += 1
                if absh <= hmin:
                    bad = S.bad_state(Ynew[l::LANES])
                    info[b, 0], info[b, 1] = t, float(bad)
                    ended = S.BLOWUP if bad >= 0 else S.STEP_TOO_SMALL
                else:
                    absh = D.shrunk_step(absh, hmin, err, rtol, lane[l, NOFAILED] != 0.0)
                    lane[l, NOFAILED] = 0.0
                    lane[l, ABSH] = Hl[l] = absh
                    lane[l, DONE] = 0.0
                    lane[l, RETRY] = 1.0
                    continue
            else:
                lane[l, RETRY] = 0.0
                cnt[b, S.CNT_NACCEPT] += 1
                lane[l, STEPS] += 1.0
                bad = S.bad_state(Ynew[l::LANES])
                if bad >= 0:
                    info[b, 0], info[b, 1] = tnew, float(bad)
                    ended = S.BLOWUP
                else:
                    _samples(p, Y, K, l, t, tnew, h, w, y1, scratch, dummy, acc[b], cnt[b])
                    if lane[l, NOFAILED] != 0.0:
                        absh = D.grown_step(absh, err, rtol)
                    lane[l, ABSH] = absh
                    lane[l, T] = tnew
                    for i in range(ny):
                        q = i * LANES + l
                        Y[q] = Ynew[q]
                        K[0, q] = K[6, q]
                    if lane[l, STEPS] >= p[L.MAX_STEPS] and not done:
                        info[b, 0], info[b, 1] = tnew, -1.0
                        ended = S.TOO_MANY_STEPS
                    elif done:
                        t_sw, T_end = p[L.T_SWITCH], p[L.T_FINAL]
                        if S2[l] == 0.0 and t_sw < T_end:  # stage 1 ended: stage 2
                            ended = _start_segment(p, Y, K, l, lane, S2, w, y1, k1,
                                                   cnt[b], info[b], t_sw, T_end, True)
                            if ended == S.OK:
                                continue
                        else:
                            ended = S.OK
            if ended < 0:
                continue
            status[b] = ended
            busy -= 1
            if _refill(P, PLn, W, Y, K, l, lane, S2, w, y1, k1, scratch, dummy, acc, cnt,
                       info, status, counter):
                busy += 1


@numba.njit(cache=True, parallel=True, error_model="numpy")
def integrate_batch_lanes(P: np.ndarray, acc: np.ndarray, cnt: np.ndarray,
                          info: np.ndarray, status: np.ndarray, threads: int) -> None:
    """:func:`~exoarm.simulation.driver.integrate_batch` in lanes: ``threads`` threads
    of LANES lanes each take the next row not yet taken until none is left."""
    B = P.shape[0]
    T_ = max(1, min(threads, (B + LANES - 1) // LANES))
    counter = np.zeros(1, dtype=np.int64)
    for _ in numba.prange(T_):
        run_lanes(P, acc, cnt, info, status, counter)
