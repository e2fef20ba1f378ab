"""Joint-space dynamics of a serial D-H chain with point masses (the Lagrangian).

For a point mass m at p(q) with position Jacobian J (columns z_j x (p - o_j)):
``M = sum m J^T J + diag(I_L + I_M)``, ``C = sum m J^T (dJ/dt qd)`` and
``G = -sum m J^T g``, which is Eq. (3) for any chain. ``dJ/dt qd`` is the point's
acceleration at zero joint acceleration, built from the joint axes' angular velocities.
"""

from __future__ import annotations

import numpy as np

from exoarm._jit import jit
from exoarm.model import layout as L
from exoarm.model.schema import MAX_JOINTS
from exoarm.physics.kinematics import axis, cross, jacobian_column, point_on_link
from exoarm.physics.workspace import W_C, W_G, W_M, W_S, origin


@jit
def rigid_body_terms(p: np.ndarray, y: np.ndarray, w: np.ndarray, full: bool) -> None:
    """Fill G (N m) and, if ``full``, M (kg m^2) and C (N m) into the workspace.

    Parameters
    ----------
    p : numpy.ndarray
        Packed parameters.
    y : numpy.ndarray
        State; joint speeds (rad/s) are ``y[n:2n]``.
    w : numpy.ndarray
        Workspace with the link frames already filled.
    full : bool
        False computes G only (what output sampling needs).
    """
    n = int(p[L.N_JOINTS])
    gx, gy, gz = p[L.GRAVITY], p[L.GRAVITY + 1], p[L.GRAVITY + 2]
    for i in range(n):
        w[W_C + i] = 0.0
        w[W_G + i] = 0.0
        for j in range(n):
            w[W_M + MAX_JOINTS * i + j] = 0.0
        w[W_M + MAX_JOINTS * i + i] = p[L.LINK_INERTIA + i] + p[L.MOTOR_INERTIA + i]
    if full:
        # W_S row j: angular velocity of the body carrying axis j; row n + j: velocity
        # of the origin o_j.
        wx = wy = wz = 0.0
        for j in range(n):
            s = W_S + 3 * j
            w[s], w[s + 1], w[s + 2] = wx, wy, wz
            vx = vy = vz = 0.0
            for i in range(j):
                cx, cy, cz = jacobian_column(w, i, origin(w, j, 0), origin(w, j, 1),
                                             origin(w, j, 2))
                vx += y[n + i] * cx
                vy += y[n + i] * cy
                vz += y[n + i] * cz
            s = W_S + 3 * (n + j)
            w[s], w[s + 1], w[s + 2] = vx, vy, vz
            zx, zy, zz = axis(w, j)
            wx += y[n + j] * zx
            wy += y[n + j] * zy
            wz += y[n + j] * zz
    for b in range(int(p[L.N_MASSES])):
        base = L.MASSES + L.MASS_STRIDE * b
        k = int(p[base]) + 1  # link frame index of the point
        m = p[base + 1]
        px, py, pz = point_on_link(w, k, p[base + 2], p[base + 3], p[base + 4])
        for i in range(k):
            cx, cy, cz = jacobian_column(w, i, px, py, pz)
            w[W_G + i] -= m * (cx * gx + cy * gy + cz * gz)
        if not full:
            continue
        vx = vy = vz = 0.0
        for j in range(k):
            cx, cy, cz = jacobian_column(w, j, px, py, pz)
            vx += y[n + j] * cx
            vy += y[n + j] * cy
            vz += y[n + j] * cz
        ax = ay = az = 0.0
        for j in range(k):
            zx, zy, zz = axis(w, j)
            s, v = W_S + 3 * j, W_S + 3 * (n + j)
            dzx, dzy, dzz = cross(w[s], w[s + 1], w[s + 2], zx, zy, zz)
            t1 = cross(dzx, dzy, dzz, px - origin(w, j, 0), py - origin(w, j, 1),
                       pz - origin(w, j, 2))
            t2 = cross(zx, zy, zz, vx - w[v], vy - w[v + 1], vz - w[v + 2])
            ax += y[n + j] * (t1[0] + t2[0])
            ay += y[n + j] * (t1[1] + t2[1])
            az += y[n + j] * (t1[2] + t2[2])
        for i in range(k):
            cx, cy, cz = jacobian_column(w, i, px, py, pz)
            w[W_C + i] += m * (cx * ax + cy * ay + cz * az)
            for j in range(i, k):
                dx, dy, dz = jacobian_column(w, j, px, py, pz)
                mij = m * (cx * dx + cy * dy + cz * dz)
                w[W_M + MAX_JOINTS * i + j] += mij
                if j != i:
                    w[W_M + MAX_JOINTS * j + i] += mij
