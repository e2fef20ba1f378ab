"""Forward kinematics of a serial chain from its D-H table, Eq. (1) and (2).

Frames are stored in small work arrays: ``R[k]`` (3 x 3) and ``o[k]`` (3,) are the
rotation and origin, in the base frame {0}, of link frame k (k = 0 is the base after
any leading fixed rows; k = 1..n the D-H frame of link k after its joint's row and the
fixed rows that follow it). Joint j (0-based) turns about ``R[j][:, 2]`` through ``o[j]``.
"""

from __future__ import annotations

import math

import numpy as np

from exoarm._jit import jit
from exoarm.model import layout as L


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
def joint_trig(q: np.ndarray, n: int, cs: np.ndarray) -> None:
    """cs[j] = (cos q_j, sin q_j): the only trigonometry a state evaluation needs."""
    for j in range(n):
        cs[j, 0] = math.cos(q[j])
        cs[j, 1] = math.sin(q[j])


@jit
def cross(ax: float, ay: float, az: float, bx: float, by: float, bz: float) -> tuple:
    """Cross product a x b of two 3-vectors given by components."""
    return (ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)


@jit
def _apply_row(R: np.ndarray, o: np.ndarray, k: int, A: tuple) -> None:
    """Right-multiply frame k by the transform A, in place."""
    r00, r01, r02 = R[k, 0, 0], R[k, 0, 1], R[k, 0, 2]
    r10, r11, r12 = R[k, 1, 0], R[k, 1, 1], R[k, 1, 2]
    r20, r21, r22 = R[k, 2, 0], R[k, 2, 1], R[k, 2, 2]
    o[k, 0] += r00 * A[9] + r01 * A[10] + r02 * A[11]
    o[k, 1] += r10 * A[9] + r11 * A[10] + r12 * A[11]
    o[k, 2] += r20 * A[9] + r21 * A[10] + r22 * A[11]
    for c in range(3):
        a0, a1, a2 = A[c], A[3 + c], A[6 + c]
        R[k, 0, c] = r00 * a0 + r01 * a1 + r02 * a2
        R[k, 1, c] = r10 * a0 + r11 * a1 + r12 * a2
        R[k, 2, c] = r20 * a0 + r21 * a1 + r22 * a2


@jit
def link_frames(p: np.ndarray, cs: np.ndarray, R: np.ndarray, o: np.ndarray) -> None:
    """Fill the link frames of the chain at the joint angles given by cs, Eq. (2).

    Parameters
    ----------
    p : numpy.ndarray
        Packed parameters (see :mod:`exoarm.model.layout`).
    cs : numpy.ndarray
        (n, 2): cosine and sine of each joint angle, from :func:`joint_trig`.
    R : numpy.ndarray
        Output, shape (>= n + 1, 3, 3): link-frame rotations R_k^0.
    o : numpy.ndarray
        Output, shape (>= n + 1, 3): link-frame origins in {0}, m.
    """
    for i in range(3):
        o[0, i] = 0.0
        for j in range(3):
            R[0, i, j] = 1.0 if i == j else 0.0
    k = 0
    for r in range(int(p[L.N_ROWS])):
        b = L.DH + L.DH_STRIDE * r
        ct, st = p[b + 7], p[b + 8]  # cos and sin of the row's offset
        if p[b + 4] != 0.0:  # a joint row starts the next link's frame from this one
            cq, sq = cs[k, 0], cs[k, 1]
            ct, st = cq * ct - sq * st, sq * ct + cq * st
            for i in range(3):
                o[k + 1, i] = o[k, i]
                for j in range(3):
                    R[k + 1, i, j] = R[k, i, j]
            k += 1
        _apply_row(R, o, k, dh_matrix(p[b], p[b + 5], p[b + 6], p[b + 2], ct, st))


@jit
def point_on_link(R: np.ndarray, o: np.ndarray, k: int, x: float, y: float, z: float) -> tuple:
    """World position of the point with coordinates (x, y, z) in link frame k, m."""
    return (o[k, 0] + R[k, 0, 0] * x + R[k, 0, 1] * y + R[k, 0, 2] * z,
            o[k, 1] + R[k, 1, 0] * x + R[k, 1, 1] * y + R[k, 1, 2] * z,
            o[k, 2] + R[k, 2, 0] * x + R[k, 2, 1] * y + R[k, 2, 2] * z)


@jit
def direction_on_link(R: np.ndarray, k: int, x: float, y: float, z: float) -> tuple:
    """World direction of the vector (x, y, z) given in link frame k."""
    return (R[k, 0, 0] * x + R[k, 0, 1] * y + R[k, 0, 2] * z,
            R[k, 1, 0] * x + R[k, 1, 1] * y + R[k, 1, 2] * z,
            R[k, 2, 0] * x + R[k, 2, 1] * y + R[k, 2, 2] * z)


@jit
def jacobian_column(R: np.ndarray, o: np.ndarray, j: int, px: float, py: float,
                    pz: float) -> tuple:
    """Column j of the position Jacobian of point p: z_j x (p - o_j), m/rad."""
    return cross(R[j, 0, 2], R[j, 1, 2], R[j, 2, 2],
                 px - o[j, 0], py - o[j, 1], pz - o[j, 2])
