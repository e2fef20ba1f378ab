"""Layout of the flat scratch vector one trajectory's physics works in.

The physics writes its intermediate results (frames, M, C, G, cuff and joint outputs)
into one ``float64`` vector at fixed offsets, rather than into a tuple of arrays: in
compiled code each array taken out of a tuple costs reference-count traffic, which was
a third of a right-hand-side evaluation. Accessors below keep the kernels readable.
"""

from __future__ import annotations

import numpy as np

from exoarm._jit import jit, jit_alloc
from exoarm.model.schema import MAX_CUFFS, MAX_JOINTS

NF = MAX_JOINTS + 1                     # frames 0..n
W_R = 0                                 # NF x 3 x 3: link-frame rotations R_k^0
W_O = W_R + 9 * NF                      # NF x 3: link-frame origins, m
W_M = W_O + 3 * NF                      # MAX_JOINTS^2: inertia matrix (row-major), kg m^2
W_C = W_M + MAX_JOINTS * MAX_JOINTS     # Coriolis/centrifugal vector, N m
W_G = W_C + MAX_JOINTS                  # gravity vector, N m
W_S = W_G + MAX_JOINTS                  # 2 MAX_JOINTS x 3: axis angular / origin velocities
W_CS = W_S + 6 * MAX_JOINTS             # MAX_JOINTS x 2: cos, sin of joint angles
W_CUFF = W_CS + 2 * MAX_JOINTS          # MAX_CUFFS x 4: F_H, F_ds, F_ms, e_F (N)
W_JNT = W_CUFF + 4 * MAX_CUFFS          # MAX_JOINTS x 6: u_H, u_E, u_C, U_s, u_M, tau
W_SIZE = W_JNT + 6 * MAX_JOINTS

CUFF_FH, CUFF_FDS, CUFF_FMS, CUFF_EF = 0, 1, 2, 3
JOINT_UH, JOINT_UE, JOINT_UC, JOINT_US, JOINT_UM, JOINT_TAU = 0, 1, 2, 3, 4, 5


def new_workspace() -> np.ndarray:
    """A zeroed scratch vector (also callable from compiled code)."""
    return np.zeros(W_SIZE)


new_workspace_jit = jit_alloc(new_workspace)


@jit
def rot(w: np.ndarray, k: int, i: int, j: int) -> float:
    """Entry (i, j) of the rotation of link frame k."""
    return w[W_R + 9 * k + 3 * i + j]


@jit
def origin(w: np.ndarray, k: int, i: int) -> float:
    """Component i of the origin of link frame k, m."""
    return w[W_O + 3 * k + i]
