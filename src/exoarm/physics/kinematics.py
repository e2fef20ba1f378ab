"""Forward kinematics of a serial chain from its D-H table, Eq. (1) and (2).

Link frame k (k = 0 is the base after any leading fixed rows; k = 1..n the D-H frame of
link k after its joint's row and the fixed rows that follow it) is stored in the
workspace (see :mod:`~exoarm.physics.workspace`). Joint j (0-based) turns about the
z axis of frame j, through its origin.
"""

from __future__ import annotations

import math

import numpy as np

from exoarm._jit import jit
from exoarm.model import layout as L
from exoarm.physics.workspace import W_CS, W_O, W_R, origin, rot


@jit
def dh_matrix(a: float, ca: float, sa: float, d: float, ct: float, st: float) -> tuple:
    """Homogeneous transform of one D-H row, Eq. (1).

    Parameters
    ----------
    a : float
        Link length, m.
    ca, sa : float
        Cosine and sine of the link twist alpha.
    d : float
        Link offset, m.
    ct, st : float
        Cosine and sine of the row's angle theta (joint angle plus offset).

    Returns
    -------
    tuple
        ``(r00, r01, r02, r10, r11, r12, r20, r21, r22, px, py, pz)``: rotation row-major,
        then translation in m.
    """
    return (ct, -st * ca, st * sa,
            st, ct * ca, -ct * sa,
            0.0, sa, ca,
            a * ct, a * st, d)


@jit
def cross(ax: float, ay: float, az: float, bx: float, by: float, bz: float) -> tuple:
    """Cross product a x b of two 3-vectors given by components."""
    return (ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)


@jit
def joint_trig(y: np.ndarray, n: int, w: np.ndarray) -> None:
    """cos and sin of the joint angles y[0..n-1], the only trigonometry of a state."""
    for j in range(n):
        w[W_CS + 2 * j] = math.cos(y[j])
        w[W_CS + 2 * j + 1] = math.sin(y[j])


@jit
def _apply_row(w: np.ndarray, k: int, A: tuple) -> None:
    """Right-multiply link frame k by the transform A, in place."""
    r = W_R + 9 * k
    o = W_O + 3 * k
    r00, r01, r02 = w[r], w[r + 1], w[r + 2]
    r10, r11, r12 = w[r + 3], w[r + 4], w[r + 5]
    r20, r21, r22 = w[r + 6], w[r + 7], w[r + 8]
    w[o] += r00 * A[9] + r01 * A[10] + r02 * A[11]
    w[o + 1] += r10 * A[9] + r11 * A[10] + r12 * A[11]
    w[o + 2] += r20 * A[9] + r21 * A[10] + r22 * A[11]
    for c in range(3):
        a0, a1, a2 = A[c], A[3 + c], A[6 + c]
        w[r + c] = r00 * a0 + r01 * a1 + r02 * a2
        w[r + 3 + c] = r10 * a0 + r11 * a1 + r12 * a2
        w[r + 6 + c] = r20 * a0 + r21 * a1 + r22 * a2


@jit
def link_frames(p: np.ndarray, w: np.ndarray) -> None:
    """Fill the link frames for the joint angles whose cos, sin are in the workspace.

    Parameters
    ----------
    p : numpy.ndarray
        Packed parameters (see :mod:`exoarm.model.layout`).
    w : numpy.ndarray
        Workspace; reads the joint cos/sin (:func:`joint_trig`), writes frames, Eq. (2).
    """
    for i in range(9):
        w[W_R + i] = 1.0 if i % 4 == 0 else 0.0
    for i in range(3):
        w[W_O + i] = 0.0
    k = 0
    for r in range(int(p[L.N_ROWS])):
        b = L.DH + L.DH_STRIDE * r
        ct, st = p[b + 7], p[b + 8]  # cos and sin of the row's offset
        if p[b + 4] != 0.0:  # a joint row starts the next link's frame from this one
            cq, sq = w[W_CS + 2 * k], w[W_CS + 2 * k + 1]
            ct, st = cq * ct - sq * st, sq * ct + cq * st
            for i in range(9):
                w[W_R + 9 * (k + 1) + i] = w[W_R + 9 * k + i]
            for i in range(3):
                w[W_O + 3 * (k + 1) + i] = w[W_O + 3 * k + i]
            k += 1
        _apply_row(w, k, dh_matrix(p[b], p[b + 5], p[b + 6], p[b + 2], ct, st))


@jit
def point_on_link(w: np.ndarray, k: int, x: float, y: float, z: float) -> tuple:
    """World position of the point with coordinates (x, y, z) in link frame k, m."""
    return (origin(w, k, 0) + rot(w, k, 0, 0) * x + rot(w, k, 0, 1) * y + rot(w, k, 0, 2) * z,
            origin(w, k, 1) + rot(w, k, 1, 0) * x + rot(w, k, 1, 1) * y + rot(w, k, 1, 2) * z,
            origin(w, k, 2) + rot(w, k, 2, 0) * x + rot(w, k, 2, 1) * y + rot(w, k, 2, 2) * z)


@jit
def direction_on_link(w: np.ndarray, k: int, x: float, y: float, z: float) -> tuple:
    """World direction of the vector (x, y, z) given in link frame k."""
    return (rot(w, k, 0, 0) * x + rot(w, k, 0, 1) * y + rot(w, k, 0, 2) * z,
            rot(w, k, 1, 0) * x + rot(w, k, 1, 1) * y + rot(w, k, 1, 2) * z,
            rot(w, k, 2, 0) * x + rot(w, k, 2, 1) * y + rot(w, k, 2, 2) * z)


@jit
def axis(w: np.ndarray, j: int) -> tuple:
    """Unit axis z_j of joint j in the base frame."""
    return rot(w, j, 0, 2), rot(w, j, 1, 2), rot(w, j, 2, 2)


@jit
def jacobian_column(w: np.ndarray, j: int, px: float, py: float, pz: float) -> tuple:
    """Column j of the position Jacobian of point p: z_j x (p - o_j), m/rad."""
    zx, zy, zz = axis(w, j)
    return cross(zx, zy, zz, px - origin(w, j, 0), py - origin(w, j, 1), pz - origin(w, j, 2))
