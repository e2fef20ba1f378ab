"""Every output signal of a stored run, computed from its states on demand.

A run stores only its states on the output grid; the forces, torques and voltages the
figures show are the loop's outputs (:func:`exoarm.physics.loop.outputs`) at those
states, evaluated here a vector of instants at a time.
"""

from __future__ import annotations

import numpy as np

from exoarm._jit import jit_alloc
from exoarm._simd import lanes, ld, lget, lset, slots
from exoarm.layout import (
    CUFF_OUT,
    HOLD_RATE,
    HOLD_U,
    HOLD_UC,
    JNT_OUT,
    MAX_STATE,
    T_SWITCH,
    W_CUFF,
    W_INTENT,
    W_JNT,
    W_SIZE,
)
from exoarm.physics.loop import joint_outputs
from exoarm.physics.structure import n_cuffs, n_joints

CUFF_SIGNALS = ("F_H", "F_ds", "F_ms", "e_F")                  # the first 4 CuffOut fields
JOINT_SIGNALS = ("u_H", "u_E", "u_C", "U_s", "u_M",            # the first 5 Jnt fields
                 "theta_ds", "omega_ds")                       # the wearer's intent
N_CUFF_SIGNALS = len(CUFF_SIGNALS)
N_JOINT_SIGNALS = len(JOINT_SIGNALS)


@jit_alloc
def signals(sys, zs, p: np.ndarray, t: np.ndarray, Y: np.ndarray, H: np.ndarray,
            O: np.ndarray) -> None:
    """Every output signal at the stored states Y (rows at times t, s) into O: per cuff
    F_H, F_ds, F_ms, e_F (N), then per joint u_H, u_E, u_C (N m), U_s (V), u_M (N m),
    theta_ds (rad), omega_ds (rad/s); lanes(zs) instants at a time. A sampled loop's
    held commands H (rows as Y's: U, u_C, rate per joint) go into p's HOLD slots
    instant by instant (then zs must be a float: one instant at a time); an empty H
    leaves p as it is."""
    width = lanes(zs)
    ny = Y.shape[1]
    W, SY, SDY, T = slots(zs, W_SIZE), slots(zs, ny), slots(zs, MAX_STATE), slots(zs, 2)
    n, nc = n_joints(sys, p), n_cuffs(sys, p)
    K = t.shape[0]
    for start in range(0, K, width):
        for m in range(width):
            r = min(start + m, K - 1)
            lset(T, 0, m, t[r])
            lset(T, 1, m, 1.0 if t[r] >= p[T_SWITCH] else 0.0)
            for i in range(ny):
                lset(SY, i, m, Y[r, i])
        if H.shape[0] > 0:
            for j in range(n):
                p[HOLD_U + j] = H[start, j]
                p[HOLD_UC + j] = H[start, n + j]
                p[HOLD_RATE + j] = H[start, 2 * n + j]
        joint_outputs(sys, ld(T, 0), SY, p, W, SDY, ld(T, 1) != 0.0)
        for m in range(min(width, K - start)):
            col = 0
            for c in range(nc):
                for f in range(N_CUFF_SIGNALS):
                    O[start + m, col] = lget(W, W_CUFF + CUFF_OUT * c + f, m)
                    col += 1
            for j in range(n):
                for f in range(N_JOINT_SIGNALS - 2):
                    O[start + m, col] = lget(W, W_JNT + JNT_OUT * j + f, m)
                    col += 1
                O[start + m, col] = lget(W, W_INTENT + 2 * j, m)
                O[start + m, col + 1] = lget(W, W_INTENT + 2 * j + 1, m)
                col += 2
