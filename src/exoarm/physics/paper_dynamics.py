"""M, C and G of the paper's 4-DOF arm exactly as printed, Eq. (20) to (22).

The printed off-diagonal inertias a23, a24, a34 lack constant terms that a Lagrangian
gives (see the paper README, item 1); :mod:`~exoarm.physics.rigid_body` has them. The
printed C is the Christoffel form of both, so only M differs between the variants.
"""

from __future__ import annotations

import numpy as np

from exoarm._jit import jit
from exoarm.model import layout as L
from exoarm.model.schema import MAX_JOINTS
from exoarm.physics.workspace import W_C, W_CS, W_G, W_M


@jit
def paper_parameters(p: np.ndarray) -> tuple:
    """(a2, a3, a4, m2, m3, m4, g) read from the packed vector: m, kg, m/s^2."""
    a2 = p[L.DH + L.DH_STRIDE * 1]
    a3 = p[L.DH + L.DH_STRIDE * 2]
    a4 = p[L.DH + L.DH_STRIDE * 3]
    m2 = m3 = m4 = 0.0
    for b in range(int(p[L.N_MASSES])):
        base = L.MASSES + L.MASS_STRIDE * b
        link = int(p[base])
        if link == 1:
            m2 += p[base + 1]
        elif link == 2:
            m3 += p[base + 1]
        elif link == 3:
            m4 += p[base + 1]
    return a2, a3, a4, m2, m3, m4, -p[L.GRAVITY + 2]


@jit
def paper_formulas(k: tuple, c2: float, s2: float, c3: float, s3: float, c4: float,
                   s4: float, w1: float, w2: float, w3: float, w4: float) -> tuple:
    """Eq. (20) to (22) as a pure function of the joint cos/sin and speeds (rad/s).

    ``k`` is :func:`paper_parameters`. Returns ``(G2, G3, G4, M11, M22, M33, M44, M23,
    M24, M34, C1, C2, C3, C4)``: G (N m; G1 = 0), M's arm part (kg m^2, without the
    link and motor inertias on the diagonal) and C (N m). A caller that needs G only
    leaves the rest unused, and the compiler drops it.
    """
    a2, a3, a4, m2, m3, m4, g = k
    s23, c23 = s2 * c3 + c2 * s3, c2 * c3 - s2 * s3
    s34, c34 = s3 * c4 + c3 * s4, c3 * c4 - s3 * s4
    s234, c234 = s23 * c4 + c23 * s4, c23 * c4 - s23 * s4
    A2, B2 = a2 * s2, a2 * c2
    A3, B3 = a3 * s23, a3 * c23
    A4, B4 = a4 * s234, a4 * c234
    SA, SB = A2 + A3 + A4, B2 + B3 + B4
    G2 = (m2 + m3 + m4) * g * A2 + (m3 + m4) * g * A3 + m4 * g * A4
    G3 = (m3 + m4) * g * A3 + m4 * g * A4
    G4 = m4 * g * A4
    M11 = m2 * A2 ** 2 + m3 * (A2 + A3) ** 2 + m4 * SA ** 2
    M22 = (m2 * a2 ** 2 + m3 * (a2 ** 2 + a3 ** 2 + 2 * a2 * a3 * c3)
           + m4 * (a2 ** 2 + a3 ** 2 + a4 ** 2 + 2 * a2 * a3 * c3
                   + 2 * a2 * a4 * c34 + 2 * a3 * a4 * c4))
    M33 = m3 * a3 ** 2 + m4 * (a3 ** 2 + a4 ** 2 + 2 * a3 * a4 * c4)
    M44 = m4 * a4 ** 2
    M23 = m3 * a2 * a3 * c3 + m4 * (a2 * a3 * c3 + a2 * a4 * c34 + 2 * a3 * a4 * c4)
    M24 = m4 * a2 * a4 * c34 + m4 * a3 * a4 * c4
    M34 = m4 * a3 * a4 * c4
    k23 = m3 * a2 * a3 * s3 + m4 * a2 * a3 * s3 + m4 * a2 * a4 * s34
    k24 = m4 * a2 * a4 * s34 + m4 * a3 * a4 * s4
    k34 = m4 * a3 * a4 * s4
    e2 = m2 * A2 * B2 + m3 * (A2 + A3) * (B2 + B3) + m4 * SA * SB
    e3 = m3 * (A2 + A3) * B3 + m4 * SA * (B3 + B4)
    e4 = m4 * SA * B4
    C1 = 2 * e2 * w1 * w2 + 2 * e3 * w1 * w3 + 2 * e4 * w1 * w4
    C2 = (-k23 * (2 * w2 * w3 + w3 ** 2) - k24 * (2 * w2 * w4 + 2 * w3 * w4 + w4 ** 2)
          - e2 * w1 ** 2)
    C3 = -k34 * (2 * w2 * w4 + 2 * w3 * w4 + w4 ** 2) - e3 * w1 ** 2 + k23 * w2 ** 2
    C4 = -e4 * w1 ** 2 + k24 * w2 ** 2 + 2 * k34 * w2 * w3 + k34 * w3 ** 2
    return G2, G3, G4, M11, M22, M33, M44, M23, M24, M34, C1, C2, C3, C4


@jit
def paper_terms(p: np.ndarray, y: np.ndarray, w: np.ndarray, full: bool) -> None:
    """Fill G (N m) of Eq. (22) and, if ``full``, M (kg m^2) and C (N m) of Eq. (20), (21).

    Reads the joint cos/sin from the workspace and the joint speeds (rad/s) from
    ``y[4:8]``; writes into the workspace.
    """
    r = paper_formulas(paper_parameters(p), w[W_CS + 2], w[W_CS + 3], w[W_CS + 4],
                       w[W_CS + 5], w[W_CS + 6], w[W_CS + 7], y[4], y[5], y[6], y[7])
    w[W_G] = 0.0
    w[W_G + 1], w[W_G + 2], w[W_G + 3] = r[0], r[1], r[2]
    if not full:
        return
    M, J = W_M, MAX_JOINTS
    for i in range(4):
        for j in range(4):
            w[M + J * i + j] = 0.0
    for i in range(4):
        w[M + J * i + i] = p[L.LINK_INERTIA + i] + p[L.MOTOR_INERTIA + i] + r[3 + i]
    w[M + J + 2] = w[M + 2 * J + 1] = r[7]
    w[M + J + 3] = w[M + 3 * J + 1] = r[8]
    w[M + 2 * J + 3] = w[M + 3 * J + 2] = r[9]
    for i in range(4):
        w[W_C + i] = r[10 + i]
