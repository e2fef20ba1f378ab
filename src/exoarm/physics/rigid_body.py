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
from exoarm.physics.kinematics import cross, jacobian_column, point_on_link


@jit
def rigid_body_terms(p: np.ndarray, qd: np.ndarray, R: np.ndarray, o: np.ndarray,
                     M: np.ndarray, C: np.ndarray, G: np.ndarray, S: np.ndarray,
                     full: bool) -> None:
    """Fill G (N m) and, if ``full``, M (kg m^2) and C (N m) from link frames.

    Parameters
    ----------
    p : numpy.ndarray
        Packed parameters.
    qd : numpy.ndarray
        Joint speeds, rad/s.
    R, o : numpy.ndarray
        Link frames from :func:`~exoarm.physics.kinematics.link_frames`.
    M, C, G : numpy.ndarray
        Outputs: inertia matrix (n x n), Coriolis/centrifugal and gravity vectors (n,).
    S : numpy.ndarray
        Scratch, shape (>= 2 n, 3).
    full : bool
        False computes G only (what the output sampling needs).
    """
    n = int(p[L.N_JOINTS])
    gx, gy, gz = p[L.GRAVITY], p[L.GRAVITY + 1], p[L.GRAVITY + 2]
    for i in range(n):
        C[i] = 0.0
        G[i] = 0.0
        for j in range(n):
            M[i, j] = 0.0
        M[i, i] = p[L.LINK_INERTIA + i] + p[L.MOTOR_INERTIA + i]
    if not full:
        for b in range(int(p[L.N_MASSES])):
            base = L.MASSES + L.MASS_STRIDE * b
            k = int(p[base]) + 1
            m = p[base + 1]
            px, py, pz = point_on_link(R, o, k, p[base + 2], p[base + 3], p[base + 4])
            for i in range(k):
                cx, cy, cz = jacobian_column(R, o, i, px, py, pz)
                G[i] -= m * (cx * gx + cy * gy + cz * gz)
        return
    # S[j]: angular velocity of the body carrying axis j; S[n + j]: velocity of origin o_j.
    wx = wy = wz = 0.0
    for j in range(n):
        S[j, 0], S[j, 1], S[j, 2] = wx, wy, wz
        vx = vy = vz = 0.0
        for i in range(j):
            cx, cy, cz = jacobian_column(R, o, i, o[j, 0], o[j, 1], o[j, 2])
            vx += qd[i] * cx
            vy += qd[i] * cy
            vz += qd[i] * cz
        S[n + j, 0], S[n + j, 1], S[n + j, 2] = vx, vy, vz
        wx += qd[j] * R[j, 0, 2]
        wy += qd[j] * R[j, 1, 2]
        wz += qd[j] * R[j, 2, 2]
    for b in range(int(p[L.N_MASSES])):
        base = L.MASSES + L.MASS_STRIDE * b
        k = int(p[base]) + 1  # link frame index of the point
        m = p[base + 1]
        px, py, pz = point_on_link(R, o, k, p[base + 2], p[base + 3], p[base + 4])
        vx = vy = vz = 0.0
        for j in range(k):
            cx, cy, cz = jacobian_column(R, o, j, px, py, pz)
            vx += qd[j] * cx
            vy += qd[j] * cy
            vz += qd[j] * cz
        ax = ay = az = 0.0
        for j in range(k):
            zx, zy, zz = R[j, 0, 2], R[j, 1, 2], R[j, 2, 2]
            dzx, dzy, dzz = cross(S[j, 0], S[j, 1], S[j, 2], zx, zy, zz)
            t1 = cross(dzx, dzy, dzz, px - o[j, 0], py - o[j, 1], pz - o[j, 2])
            t2 = cross(zx, zy, zz, vx - S[n + j, 0], vy - S[n + j, 1], vz - S[n + j, 2])
            ax += qd[j] * (t1[0] + t2[0])
            ay += qd[j] * (t1[1] + t2[1])
            az += qd[j] * (t1[2] + t2[2])
        for i in range(k):
            cx, cy, cz = jacobian_column(R, o, i, px, py, pz)
            C[i] += m * (cx * ax + cy * ay + cz * az)
            G[i] -= m * (cx * gx + cy * gy + cz * gz)
            for j in range(i, k):
                dx, dy, dz = jacobian_column(R, o, j, px, py, pz)
                mij = m * (cx * dx + cy * dy + cz * dz)
                M[i, j] += mij
                if j != i:
                    M[j, i] += mij
