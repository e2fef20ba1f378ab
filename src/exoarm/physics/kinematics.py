"""Forward kinematics of a serial chain from its D-H table, Eq. (1) and (2).

Link frame k (k = 0 is the base after any leading fixed rows; k = 1..n the D-H frame of
link k after its joint's row and the fixed rows that follow it) is stored in the
workspace (:data:`exoarm.layout.W_R`, :data:`~exoarm.layout.W_O`). Joint j (0-based)
turns about the z axis of frame j, through its origin.

Every function here is generic (:mod:`exoarm._simd`): with 1-D arrays it computes one
run, with 2-D slot arrays a vector of runs at once.
"""

from __future__ import annotations

import numpy as np
from numba.core import types
from numba.extending import overload

from exoarm._jit import INLINE, jit, jit_index
from exoarm._simd import WIDTH, lane, ld, load, st, zero_like
from exoarm.layout import DH, DH_STRIDE, W_CS, W_O, W_R, Dh
from exoarm.physics.structure import n_rows, row_is_joint
from exoarm.physics.trig import sincos


@jit
def cross(ax: float, ay: float, az: float, bx: float, by: float, bz: float) -> tuple:
    """Cross product a x b of two 3-vectors given by components."""
    return (ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)


@jit_index
def rot(w: np.ndarray, k: int, i: int, j: int) -> float:
    """Entry (i, j) of the rotation of link frame k."""
    return ld(w, W_R + 9 * k + 3 * i + j)


@jit_index
def origin(w: np.ndarray, k: int, i: int) -> float:
    """Component i of the origin of link frame k, m."""
    return ld(w, W_O + 3 * k + i)


def joint_trig(y: np.ndarray, n: int, w: np.ndarray) -> None:
    """cos and sin of the joint angles y[0..n-1], the only trigonometry of a state."""
    _joint_trig_each(y, n, w)  # from Python; compiled code takes the overload below


@overload(joint_trig, jit_options=INLINE)
def _ov_joint_trig(y, n, w):
    if isinstance(y, types.Array) and y.ndim == 1 and y.layout == "C":
        return lambda y, n, w: _joint_trig_across(y, n, w)
    return lambda y, n, w: _joint_trig_each(y, n, w)


@jit
def _put_trig(w: np.ndarray, j: int, s: float, c: float) -> None:
    """Store joint j's sine and cosine in the workspace (cos at W_CS + 2 j, sin next)."""
    st(w, W_CS + 2 * j, c)
    st(w, W_CS + 2 * j + 1, s)


@jit
def _joint_trig_each(y: np.ndarray, n: int, w: np.ndarray) -> None:
    """:func:`joint_trig` one joint at a time (a joint's slot holds a float, or a vector
    of several runs' angles)."""
    for j in range(n):
        s, c = sincos(ld(y, j))
        _put_trig(w, j, s, c)


@jit
def _joint_trig_across(y: np.ndarray, n: int, w: np.ndarray) -> None:
    """:func:`joint_trig` of one run, WIDTH joints per vector: the angles
    y[j..j+WIDTH-1] are one vector for :func:`~exoarm.physics.trig.sincos` (each lane
    rounds as the one-angle call does), so that one polynomial serves several joints.
    Lanes past joint n - 1 hold speeds, whose results are not stored; the last joints go
    one by one where the state has no WIDTH values from j on."""
    j = 0
    while j < n and j + WIDTH <= y.shape[0]:
        s, c = sincos(load(y, j))
        for i in range(min(WIDTH, n - j)):
            _put_trig(w, j + i, lane(s, i), lane(c, i))
        j += WIDTH
    while j < n:
        s, c = sincos(y[j])
        _put_trig(w, j, s, c)
        j += 1


@jit
def _store_frame(w: np.ndarray, k: int, F: tuple) -> None:
    """Write frame ``F = (r00, r01, ..., r22, ox, oy, oz)`` into slot k of the workspace."""
    r = W_R + 9 * k
    o = W_O + 3 * k
    st(w, r, F[0])  # tuple indices stay constants
    st(w, r + 1, F[1])
    st(w, r + 2, F[2])
    st(w, r + 3, F[3])
    st(w, r + 4, F[4])
    st(w, r + 5, F[5])
    st(w, r + 6, F[6])
    st(w, r + 7, F[7])
    st(w, r + 8, F[8])
    st(w, o, F[9])
    st(w, o + 1, F[10])
    st(w, o + 2, F[11])


@jit
def compose_dh(F: tuple, a: float, ca: float, sa: float, d: float, ct: float,
               st_: float) -> tuple:
    """Frame F (rotation row-major, then origin in m) right-multiplied by one D-H row.

    The row's transform, Eq. (1), has rotation columns (ct, st, 0), (-st ca, ct ca, sa),
    (st sa, -ct sa, ca) and translation (a ct, a st, d); ``a``, ``d`` in m, ``ca``, ``sa``
    the cosine and sine of the twist, ``ct``, ``st_`` those of the row's angle. The
    product is written out column by column: with the columns x, y, z of F's rotation,
    the new x is ``u = ct x + st y``, the new y is ``ca v + sa z`` and the new z is
    ``ca z - sa v`` with ``v = ct y - st x``, and the origin moves by ``a u + d z``.
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22, ox, oy, oz = F
    u0, u1, u2 = ct * r00 + st_ * r01, ct * r10 + st_ * r11, ct * r20 + st_ * r21
    v0, v1, v2 = ct * r01 - st_ * r00, ct * r11 - st_ * r10, ct * r21 - st_ * r20
    return (u0, ca * v0 + sa * r02, ca * r02 - sa * v0,
            u1, ca * v1 + sa * r12, ca * r12 - sa * v1,
            u2, ca * v2 + sa * r22, ca * r22 - sa * v2,
            ox + a * u0 + d * r02, oy + a * u1 + d * r12, oz + a * u2 + d * r22)


@jit
def link_frames(sys, p: np.ndarray, w: np.ndarray) -> None:
    """Fill the link frames for the joint angles whose cos, sin are in the workspace.

    The running frame is kept in local values and written out once per link (frame k is
    final when the row of joint k + 1 starts the next one).

    Parameters
    ----------
    sys : Choice
        Its structure part gives the rows.
    p : numpy.ndarray
        Packed parameters (see :mod:`exoarm.layout`).
    w : numpy.ndarray
        Workspace; reads the joint cos/sin (:func:`joint_trig`), writes frames, Eq. (2).
    """
    one, zero = zero_like(w) + 1.0, zero_like(w)
    F = (one, zero, zero, zero, one, zero, zero, zero, one, zero, zero, zero)
    k = 0
    for r in range(n_rows(sys, p)):
        b = DH + DH_STRIDE * r
        ct, st_ = ld(p, b + Dh.COS_OFFSET), ld(p, b + Dh.SIN_OFFSET)
        if row_is_joint(sys, p, r):  # a joint row: frame k is complete
            _store_frame(w, k, F)
            cq, sq = ld(w, W_CS + 2 * k), ld(w, W_CS + 2 * k + 1)
            ct, st_ = cq * ct - sq * st_, sq * ct + cq * st_
            k += 1
        else:  # a fixed row's angle is its offset alone, the same in every lane's mode
            ct, st_ = ct + zero, st_ + zero
        F = compose_dh(F, ld(p, b + Dh.A), ld(p, b + Dh.COS_ALPHA), ld(p, b + Dh.SIN_ALPHA),
                       ld(p, b + Dh.D), ct, st_)
    _store_frame(w, k, F)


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
