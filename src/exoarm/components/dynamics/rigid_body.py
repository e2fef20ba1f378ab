"""Joint-space dynamics of any serial D-H chain with point masses (the Lagrangian).

For a point mass m at p(q) with position Jacobian J (columns z_j x (p - o_j)):
``M = sum m J^T J + diag(I_L + I_M)``, ``C = sum m J^T (dJ/dt qd)`` and
``G = -sum m J^T g``, which is Eq. (3) for any chain. ``dJ/dt qd`` is the point's
acceleration at zero joint acceleration, built from the joint axes' angular velocities.
"""

from __future__ import annotations

import numpy as np

from exoarm._jit import jit
from exoarm._simd import ld, st, zero_like
from exoarm.components.registry import arm_dynamics
from exoarm.layout import (
    FULL,
    GRAVITY,
    LINK_INERTIA,
    MASS_STRIDE,
    MASSES,
    MAX_JOINTS,
    MOTOR_INERTIA,
    W_C,
    W_G,
    W_J,
    W_M,
    W_S,
    Mass,
)
from exoarm.physics.kinematics import (
    axis,
    cross,
    jacobian_column,
    link_frames,
    origin,
    point_on_link,
)
from exoarm.physics.structure import mass_link, n_joints, n_masses


@jit
def _axis_velocities(y: np.ndarray, w: np.ndarray, n: int) -> None:
    """W_S row j: angular velocity of the body carrying axis j; row n + j: velocity of
    the origin o_j (joint speeds from y[n:2n])."""
    zero = zero_like(w)
    wx = wy = wz = zero
    for j in range(n):
        s = W_S + 3 * j
        st(w, s, wx)
        st(w, s + 1, wy)
        st(w, s + 2, wz)
        vx = vy = vz = zero
        for i in range(j):
            cx, cy, cz = jacobian_column(w, i, origin(w, j, 0), origin(w, j, 1),
                                         origin(w, j, 2))
            vx = vx + ld(y, n + i) * cx
            vy = vy + ld(y, n + i) * cy
            vz = vz + ld(y, n + i) * cz
        s = W_S + 3 * (n + j)
        st(w, s, vx)
        st(w, s + 1, vy)
        st(w, s + 2, vz)
        zx, zy, zz = axis(w, j)
        wx = wx + ld(y, n + j) * zx
        wy = wy + ld(y, n + j) * zy
        wz = wz + ld(y, n + j) * zz


@jit
def _column(w: np.ndarray, j: int) -> tuple:
    """Column j of the current point's position Jacobian (m/rad), as stored in W_J."""
    return ld(w, W_J + 3 * j), ld(w, W_J + 3 * j + 1), ld(w, W_J + 3 * j + 2)


@arm_dynamics("rigid-body")
def terms(sys, p: np.ndarray, y: np.ndarray, w: np.ndarray, level: int) -> None:
    """The Lagrangian of the chain's point masses and diagonal inertias: link frames and
    G (N m) always, M (kg m^2) and C (N m) at ``FULL``.

    Parameters
    ----------
    sys : Choice
        Its structure part gives the joints and masses.
    p : numpy.ndarray
        Packed parameters.
    y : numpy.ndarray
        State; joint speeds (rad/s) are ``y[n:2n]``.
    w : numpy.ndarray
        Workspace with the joint cos/sin filled.
    level : int
        ``exoarm.layout.FULL`` for M and C too.
    """
    link_frames(sys, p, w)
    n = n_joints(sys, p)
    full = level == FULL
    gx, gy, gz = ld(p, GRAVITY), ld(p, GRAVITY + 1), ld(p, GRAVITY + 2)
    zero = zero_like(w)
    for i in range(n):
        st(w, W_C + i, zero)
        st(w, W_G + i, zero)
        for j in range(n):
            st(w, W_M + MAX_JOINTS * i + j, zero)
        st(w, W_M + MAX_JOINTS * i + i, ld(p, LINK_INERTIA + i) + ld(p, MOTOR_INERTIA + i))
    if full:
        _axis_velocities(y, w, n)
    for b in range(n_masses(sys, p)):
        base = MASSES + MASS_STRIDE * b
        k = mass_link(sys, p, b) + 1  # link frame index of the point
        m = ld(p, base + Mass.MASS)
        px, py, pz = point_on_link(w, k, ld(p, base + Mass.X), ld(p, base + Mass.Y),
                                   ld(p, base + Mass.Z))
        for i in range(k):  # the point's Jacobian columns, computed once
            cx, cy, cz = jacobian_column(w, i, px, py, pz)
            st(w, W_J + 3 * i, cx)
            st(w, W_J + 3 * i + 1, cy)
            st(w, W_J + 3 * i + 2, cz)
            st(w, W_G + i, ld(w, W_G + i) - m * (cx * gx + cy * gy + cz * gz))
        if not full:
            continue
        vx = vy = vz = zero
        for j in range(k):
            cx, cy, cz = _column(w, j)
            vx = vx + ld(y, n + j) * cx
            vy = vy + ld(y, n + j) * cy
            vz = vz + ld(y, n + j) * cz
        ax = ay = az = zero
        for j in range(k):
            zx, zy, zz = axis(w, j)
            s, v = W_S + 3 * j, W_S + 3 * (n + j)
            dzx, dzy, dzz = cross(ld(w, s), ld(w, s + 1), ld(w, s + 2), zx, zy, zz)
            t1 = cross(dzx, dzy, dzz, px - origin(w, j, 0), py - origin(w, j, 1),
                       pz - origin(w, j, 2))
            t2 = cross(zx, zy, zz, vx - ld(w, v), vy - ld(w, v + 1), vz - ld(w, v + 2))
            ax = ax + ld(y, n + j) * (t1[0] + t2[0])
            ay = ay + ld(y, n + j) * (t1[1] + t2[1])
            az = az + ld(y, n + j) * (t1[2] + t2[2])
        for i in range(k):
            cx, cy, cz = _column(w, i)
            st(w, W_C + i, ld(w, W_C + i) + m * (cx * ax + cy * ay + cz * az))
            for j in range(i, k):
                dx, dy, dz = _column(w, j)
                mij = m * (cx * dx + cy * dy + cz * dz)
                st(w, W_M + MAX_JOINTS * i + j, ld(w, W_M + MAX_JOINTS * i + j) + mij)
                if j != i:
                    st(w, W_M + MAX_JOINTS * j + i, ld(w, W_M + MAX_JOINTS * j + i) + mij)
