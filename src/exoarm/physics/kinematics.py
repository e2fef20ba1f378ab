"""Forward kinematics of a serial chain from its D-H table, Eq. (1) and (2).

Link frame k (k = 0 is the base after any leading fixed rows; k = 1..n the D-H frame of
link k after its joint's row and the fixed rows that follow it) is stored in the
workspace (see :mod:`~exoarm.physics.workspace`). Joint j (0-based) turns about the
z axis of frame j, through its origin.
"""

from __future__ import annotations

import numpy as np

from exoarm._jit import jit
from exoarm.model import layout as L
from exoarm.physics.trig import sincos
from exoarm.physics.workspace import W_CS, W_O, W_R, origin, rot


@jit
def cross(ax: float, ay: float, az: float, bx: float, by: float, bz: float) -> tuple:
    """Cross product a x b of two 3-vectors given by components."""
    return (ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)


@jit
def joint_trig(y: np.ndarray, n: int, w: np.ndarray) -> None:
    """cos and sin of the joint angles y[0..n-1], the only trigonometry of a state."""
    for j in range(n):
        s, c = sincos(y[j])
        w[W_CS + 2 * j] = c
        w[W_CS + 2 * j + 1] = s


@jit
def _store_frame(w: np.ndarray, k: int, F: tuple) -> None:
    """Write frame ``F = (r00, r01, ..., r22, ox, oy, oz)`` into slot k of the workspace."""
    r = W_R + 9 * k
    o = W_O + 3 * k
    w[r], w[r + 1], w[r + 2] = F[0], F[1], F[2]  # tuple indices stay constants
    w[r + 3], w[r + 4], w[r + 5] = F[3], F[4], F[5]
    w[r + 6], w[r + 7], w[r + 8] = F[6], F[7], F[8]
    w[o], w[o + 1], w[o + 2] = F[9], F[10], F[11]


@jit
def compose_dh(F: tuple, a: float, ca: float, sa: float, d: float, ct: float,
               st: float) -> tuple:
    """Frame F (rotation row-major, then origin in m) right-multiplied by one D-H row.

    The row's transform, Eq. (1), has rotation columns (ct, st, 0), (-st ca, ct ca, sa),
    (st sa, -ct sa, ca) and translation (a ct, a st, d); ``a``, ``d`` in m, ``ca``, ``sa``
    the cosine and sine of the twist, ``ct``, ``st`` those of the row's angle. The
    product is written out column by column: with the
    columns x, y, z of F's rotation, the new x is ``u = ct x + st y``, the new y is
    ``ca v + sa z`` and the new z is ``ca z - sa v`` with ``v = ct y - st x``, and the
    origin moves by ``a u + d z``.
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22, ox, oy, oz = F
    u0, u1, u2 = ct * r00 + st * r01, ct * r10 + st * r11, ct * r20 + st * r21
    v0, v1, v2 = ct * r01 - st * r00, ct * r11 - st * r10, ct * r21 - st * r20
    return (u0, ca * v0 + sa * r02, ca * r02 - sa * v0,
            u1, ca * v1 + sa * r12, ca * r12 - sa * v1,
            u2, ca * v2 + sa * r22, ca * r22 - sa * v2,
            ox + a * u0 + d * r02, oy + a * u1 + d * r12, oz + a * u2 + d * r22)


@jit
def link_frames(p: np.ndarray, w: np.ndarray) -> None:
    """Fill the link frames for the joint angles whose cos, sin are in the workspace.

    The running frame is kept in local scalars and written out once per link (frame k is
    final when the row of joint k + 1 starts the next one).

    Parameters
    ----------
    p : numpy.ndarray
        Packed parameters (see :mod:`exoarm.model.layout`).
    w : numpy.ndarray
        Workspace; reads the joint cos/sin (:func:`joint_trig`), writes frames, Eq. (2).
    """
    F = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
    k = 0
    for r in range(int(p[L.N_ROWS])):
        b = L.DH + L.DH_STRIDE * r
        ct, st = p[b + 7], p[b + 8]  # cos and sin of the row's offset
        if p[b + 4] != 0.0:  # a joint row: frame k is complete, the next one starts
            _store_frame(w, k, F)
            cq, sq = w[W_CS + 2 * k], w[W_CS + 2 * k + 1]
            ct, st = cq * ct - sq * st, sq * ct + cq * st
            k += 1
        F = compose_dh(F, p[b], p[b + 5], p[b + 6], p[b + 2], ct, st)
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
