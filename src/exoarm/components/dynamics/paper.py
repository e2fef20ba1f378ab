"""M, C and G of the paper's 4-DOF arm exactly as printed, Eq. (20) to (22).

The printed off-diagonal inertias a23, a24, a34 lack constant terms that a Lagrangian
gives (``docs/paper-notes.md``, item 1); ``rigid-body`` has them. The printed C is the
Christoffel form of both, so only M differs between the two types.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from exoarm._jit import jit
from exoarm._simd import ld, st, zero_like
from exoarm.components.registry import Param, arm_dynamics
from exoarm.layout import (
    FULL,
    LINK_INERTIA,
    MAX_JOINTS,
    MOTOR_INERTIA,
    OUTPUTS,
    W_C,
    W_CS,
    W_G,
    W_M,
)
from exoarm.physics.kinematics import link_frames


def _constants(values: dict, model: Any) -> dict[str, float]:
    """a2, a3, a4 (m), m2, m3, m4 (kg) and g (m/s^2) of Eq. (20) to (22), once per model:
    the lengths of D-H rows 2 to 4, the masses on links 2 to 4, -g_z."""
    arm = model.arm
    out = {"a2": arm.dh[1].a, "a3": arm.dh[2].a, "a4": arm.dh[3].a, "m2": 0.0, "m3": 0.0,
           "m4": 0.0, "g": -arm.gravity[2]}
    for m in arm.masses:
        key = f"m{m.link}"
        out[key] = out[key] + m.mass
    return out


@jit
def paper_formulas(k: tuple, c2: float, s2: float, c3: float, s3: float, c4: float,
                   s4: float, w1: float, w2: float, w3: float, w4: float) -> tuple:
    """Eq. (20) to (22) as a pure function of the joint cos/sin and speeds (rad/s).

    ``k`` is (a2, a3, a4, m2, m3, m4, g), the type's derived values. Returns
    ``(G2, G3, G4, M11, M22, M33, M44, M23, M24, M34, C1, C2, C3, C4)``: G (N m;
    G1 = 0), M's arm part (kg m^2, without the link and motor inertias on the
    diagonal) and C (N m). A caller that needs G only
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


def _check(model) -> tuple[str, str] | None:
    """The printed Eq. (20) to (22) describe the paper's 4-DOF arm only."""
    arm = model.arm
    if arm.n_joints != 4:
        return ("dynamics.variant", f"'paper' needs the paper's 4-joint arm, this arm has "
                f"{arm.n_joints} joints")
    links = sorted(m.link for m in arm.masses)
    if links != [2, 3, 4] or any(m.position != (0.0, 0.0, 0.0) for m in arm.masses):
        return ("dynamics.variant", "'paper' needs point masses on links 2, 3, 4 at their "
                "frame origins (the distal ends), as Eq. (20) to (22) assume")
    gx, gy, gz = arm.gravity
    if gx != 0.0 or gy != 0.0 or gz >= 0.0:
        return ("dynamics.variant", "'paper' needs gravity along -z of the base frame")
    return None


@arm_dynamics("paper", check=_check, derived=[
    Param("a2", "m", "length of link 2 (D-H row 2)"),
    Param("a3", "m", "length of link 3"),
    Param("a4", "m", "length of link 4"),
    Param("m2", "kg", "mass at the end of link 2"),
    Param("m3", "kg", "mass at the end of link 3"),
    Param("m4", "kg", "mass at the end of link 4"),
    Param("g", "m/s^2", "gravitational acceleration along -z0"),
], derive=_constants)
def terms(sys, p: np.ndarray, y: np.ndarray, w: np.ndarray, level: int, a2: float,
          a3: float, a4: float, m2: float, m3: float, m4: float, g: float) -> None:
    """Eq. (20) to (22) as printed (Nguyen et al. 2023): G (N m) always, the link frames
    from ``OUTPUTS`` (for the cuffs), M (kg m^2) and C (N m) at ``FULL``.

    Reads the joint cos/sin from the workspace and the joint speeds (rad/s) from
    ``y[4:8]``; writes into the workspace. The lengths, masses and g are the derived
    values of this type (computed once per model).
    """
    if level >= OUTPUTS:  # closed form: frames are needed only for the cuff mapping
        link_frames(sys, p, w)
    k = (a2, a3, a4, m2, m3, m4, g)
    r = paper_formulas(k, ld(w, W_CS + 2), ld(w, W_CS + 3), ld(w, W_CS + 4),
                       ld(w, W_CS + 5), ld(w, W_CS + 6), ld(w, W_CS + 7), ld(y, 4), ld(y, 5),
                       ld(y, 6), ld(y, 7))
    st(w, W_G, zero_like(w))
    st(w, W_G + 1, r[0])
    st(w, W_G + 2, r[1])
    st(w, W_G + 3, r[2])
    if level != FULL:
        return
    M, J = W_M, MAX_JOINTS
    zero = zero_like(w)
    for i in range(4):
        for j in range(4):
            st(w, M + J * i + j, zero)
    # tuple indices stay constants (the entries' types may differ: M44 is constant)
    st(w, M, ld(p, LINK_INERTIA) + ld(p, MOTOR_INERTIA) + r[3])
    st(w, M + J + 1, ld(p, LINK_INERTIA + 1) + ld(p, MOTOR_INERTIA + 1) + r[4])
    st(w, M + 2 * J + 2, ld(p, LINK_INERTIA + 2) + ld(p, MOTOR_INERTIA + 2) + r[5])
    st(w, M + 3 * J + 3, ld(p, LINK_INERTIA + 3) + ld(p, MOTOR_INERTIA + 3) + r[6])
    st(w, M + J + 2, r[7])
    st(w, M + 2 * J + 1, r[7])
    st(w, M + J + 3, r[8])
    st(w, M + 3 * J + 1, r[8])
    st(w, M + 2 * J + 3, r[9])
    st(w, M + 3 * J + 2, r[9])
    st(w, W_C, r[10])
    st(w, W_C + 1, r[11])
    st(w, W_C + 2, r[12])
    st(w, W_C + 3, r[13])
