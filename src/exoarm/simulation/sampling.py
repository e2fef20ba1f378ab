"""What an integrator does at each output time: accumulate metrics, store the state.

Both integrators call :func:`sample` at every grid time ``k dt`` (and
:func:`accumulate_refined` at ode45's own output points, when asked), so the metrics of
a batch run are computed in the loop without storing trajectories; the other signals
of a stored run are computed afterwards, on demand, by :func:`grid_outputs`.

The accumulator ``acc`` holds sums over samples; :mod:`exoarm.metrics` turns them into
RMS values. Its layout is fixed by the offsets below.
"""

from __future__ import annotations

import numpy as np

from exoarm._jit import jit, jit_call
from exoarm.model import layout as L
from exoarm.model.schema import MAX_CUFFS, MAX_JOINTS
from exoarm.physics import system
from exoarm.physics.workspace import CUFF_EF, W_CUFF, W_JNT

ACC_SUM_EF2 = 0                                  # sum of e_F^2 per cuff, N^2
ACC_COUNT = ACC_SUM_EF2 + MAX_CUFFS              # number of grid samples
ACC_PEAK_ERR = ACC_COUNT + 1                     # max |theta_ds - theta| per joint, rad
ACC_FINAL_ERR = ACC_PEAK_ERR + MAX_JOINTS        # theta_ds - theta at the last sample, rad
ACC_SUM_TH2 = ACC_FINAL_ERR + MAX_JOINTS         # sum of (theta_ds - theta)^2, rad^2
ACC_REF_SUM_EF2 = ACC_SUM_TH2 + MAX_JOINTS       # e_F^2 sums at ode45's refined points
ACC_REF_COUNT = ACC_REF_SUM_EF2 + MAX_CUFFS
ACC_SIZE = ACC_REF_COUNT + 1

# counters (int64): function evaluations, accepted steps, rejected steps, next grid index
CNT_NFEV, CNT_NACCEPT, CNT_NREJECT, CNT_NEXT = 0, 1, 2, 3
CNT_SIZE = 4

# status codes of an integration
OK, BLOWUP, STEP_TOO_SMALL, TOO_MANY_STEPS, NOT_POSITIVE_DEFINITE = 0, 1, 2, 3, 4


@jit
def output_width(p: np.ndarray) -> int:
    """Columns of the stored outputs: 4 per cuff (F_H, F_ds, F_ms, e_F), 5 per joint."""
    return 4 * int(p[L.N_CUFFS]) + 5 * int(p[L.N_JOINTS])


@jit
def _accumulate(p: np.ndarray, w: np.ndarray, acc: np.ndarray, base: int,
                count: int) -> None:
    for c in range(int(p[L.N_CUFFS])):
        acc[base + c] += w[W_CUFF + 4 * c + CUFF_EF] ** 2
    acc[count] += 1.0


@jit_call
def sample(t: float, y: np.ndarray, p: np.ndarray, w: np.ndarray, scratch: np.ndarray, k: int,
           store: bool, Y_out: np.ndarray, acc: np.ndarray) -> None:
    """At grid sample k (time t, state y): add the cuff forces and joint errors to the
    metric sums, and store the state if asked. The other signals are computed from the
    stored states only when a user asks for them (:func:`grid_outputs`)."""
    system.outputs(t, y, p, w, scratch, system.FORCES, t >= p[L.T_SWITCH])
    n = int(p[L.N_JOINTS])
    _accumulate(p, w, acc, ACC_SUM_EF2, ACC_COUNT)
    for j in range(n):
        e = p[L.THETA_DS + j] - y[j]
        acc[ACC_FINAL_ERR + j] = e
        acc[ACC_SUM_TH2 + j] += e * e
        if abs(e) > acc[ACC_PEAK_ERR + j]:
            acc[ACC_PEAK_ERR + j] = abs(e)
    if store:
        for i in range(y.shape[0]):
            Y_out[k, i] = y[i]


@jit_call
def grid_outputs(p: np.ndarray, t: np.ndarray, Y: np.ndarray, w: np.ndarray,
                 scratch: np.ndarray, O_out: np.ndarray) -> None:
    """Every output signal at the stored states: O_out[k] holds, per cuff, F_H, F_ds,
    F_ms, e_F (N), then per joint u_H, u_E, u_C (N m), U_s (V), u_M (N m)."""
    n = int(p[L.N_JOINTS])
    for k in range(t.shape[0]):
        system.outputs(t[k], Y[k], p, w, scratch, system.OUTPUTS, t[k] >= p[L.T_SWITCH])
        col = 0
        for c in range(int(p[L.N_CUFFS])):
            for m in range(4):
                O_out[k, col] = w[W_CUFF + 4 * c + m]
                col += 1
        for j in range(n):
            for m in range(5):
                O_out[k, col] = w[W_JNT + 6 * j + m]
                col += 1


@jit_call
def accumulate_refined(t: float, y: np.ndarray, p: np.ndarray, w: np.ndarray,
                       scratch: np.ndarray, acc: np.ndarray) -> None:
    """Add e_F^2 at one of ode45's own output points (its ``Refine`` points)."""
    system.outputs(t, y, p, w, scratch, system.FORCES, t >= p[L.T_SWITCH])
    _accumulate(p, w, acc, ACC_REF_SUM_EF2, ACC_REF_COUNT)


@jit
def bad_state(y: np.ndarray) -> int:
    """Index of the first non-finite (or absurdly large, > 1e12) entry of y, else -1."""
    for i in range(y.shape[0]):
        v = y[i]
        if not (abs(v) < 1e12):
            return i
    return -1
