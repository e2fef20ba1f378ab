"""The closed loop of Eq. (3): arm, wearer, controller and motors in one right-hand side.

State ``y = [theta (n), omega (n), I_a (n, only if some L_a > 0)]``. Every quantity the
figures and metrics need is left in the workspace by :func:`outputs`, which
:func:`evaluate` calls, so sampling an output costs one call and no second
implementation.
"""

from __future__ import annotations

import numpy as np

from exoarm._jit import jit, jit_alloc, jit_call
from exoarm._llvm import sqrt
from exoarm.model import layout as L
from exoarm.model.schema import MAX_JOINTS
from exoarm.physics.controller import (
    control_torque,
    desired_force,
    disturbance,
    measured_force,
)
from exoarm.physics.human import human_force
from exoarm.physics.kinematics import (
    direction_on_link,
    jacobian_column,
    joint_trig,
    link_frames,
    point_on_link,
)
from exoarm.physics.motor import (
    current_rate,
    current_torque,
    motor_torque,
    motor_voltage,
)
from exoarm.physics.paper_dynamics import paper_terms
from exoarm.physics.rigid_body import rigid_body_terms
from exoarm.physics.workspace import (
    CUFF_EF,
    CUFF_FDS,
    CUFF_FH,
    CUFF_FMS,
    JOINT_TAU,
    JOINT_UC,
    JOINT_UE,
    JOINT_UH,
    JOINT_UM,
    JOINT_US,
    W_C,
    W_CUFF,
    W_G,
    W_JNT,
    W_M,
)


@jit
def state_size(p: np.ndarray) -> int:
    """Length of the state vector: 2 n, or 3 n with armature currents."""
    n = int(p[L.N_JOINTS])
    return 3 * n if p[L.HAS_INDUCTANCE] != 0.0 else 2 * n


@jit_alloc
def initial_state(p: np.ndarray) -> np.ndarray:
    """State at t = 0 from scenario.theta0 and scenario.omega0 (currents 0)."""
    n = int(p[L.N_JOINTS])
    y = np.zeros(state_size(p))
    for j in range(n):
        y[j] = p[L.THETA0 + j]
        y[n + j] = p[L.OMEGA0 + j]
    return y


# How much of the loop :func:`outputs` evaluates.
FORCES, OUTPUTS, FULL = 0, 1, 2


@jit
def dynamics(p: np.ndarray, y: np.ndarray, w: np.ndarray, level: int) -> None:
    """Into w: G, the link frames (from ``OUTPUTS``) and M and C (at ``FULL``)."""
    joint_trig(y, int(p[L.N_JOINTS]), w)
    if p[L.VARIANT] == 0.0:  # closed form: frames are needed only for the cuff mapping
        if level >= OUTPUTS:
            link_frames(p, w)
        paper_terms(p, y, w, level == FULL)
    else:
        link_frames(p, w)
        rigid_body_terms(p, y, w, level == FULL)


@jit
def cholesky_solve(w: np.ndarray, b: np.ndarray, off: int, n: int) -> bool:
    """Solve M x = b[off:off + n] in place for the workspace's n x n inertia matrix M.

    b's slots become x and M's lower triangle its Cholesky factor L, with 1 / L_jj
    stored on the diagonal (multiplications instead of divisions). Returns False if M
    is not positive definite.
    """
    M, J = W_M, MAX_JOINTS
    for j in range(n):
        s = w[M + J * j + j]
        for k in range(j):
            s -= w[M + J * j + k] ** 2
        if not s > 0.0:
            return False
        inv = 1.0 / sqrt(s)
        w[M + J * j + j] = inv
        for i in range(j + 1, n):
            s = w[M + J * i + j]
            for k in range(j):
                s -= w[M + J * i + k] * w[M + J * j + k]
            w[M + J * i + j] = s * inv
    for i in range(n):
        s = b[off + i]
        for k in range(i):
            s -= w[M + J * i + k] * b[off + k]
        b[off + i] = s * w[M + J * i + i]
    for i in range(n - 1, -1, -1):
        s = b[off + i]
        for k in range(i + 1, n):
            s -= w[M + J * k + i] * b[off + k]
        b[off + i] = s * w[M + J * i + i]
    return True


@jit
def outputs(t: float, y: np.ndarray, p: np.ndarray, w: np.ndarray, dy: np.ndarray,
            level: int, stage2: bool) -> None:
    """The loop's outputs at time t (s) and state y, into the workspace w.

    ``stage2`` says whether the controller drives the motors (t >= t_switch); the
    integrators pass the stage of the segment they are in, so that a step ending at the
    switch sees the law of its own stage.

    ``FORCES``: the cuff forces only (Eq. 5, 6, 8 to 10), what the metrics need.
    ``OUTPUTS``: also the joint torques (Eq. 7, 11 to 16). ``FULL``: also M, C and the
    generalized force ``u_M + u_H - C - G - F`` (``JOINT_TAU``) that Eq. (3) needs.
    dI_a/dt, if any, goes into dy.
    """
    n = int(p[L.N_JOINTS])
    dynamics(p, y, w, level)
    for j in range(n):
        w[W_JNT + 6 * j + JOINT_UH] = 0.0
        w[W_JNT + 6 * j + JOINT_UE] = 0.0

    F_d = disturbance(t, p[L.D_AMP], p[L.D_FREQ], p[L.D_PHASE], p[L.D_OFFSET])
    for c in range(int(p[L.N_CUFFS])):
        b = L.CUFFS + L.CUFF_STRIDE * c
        k = int(p[b]) + 1
        jc = int(p[b + 7])
        th_err = p[L.THETA_DS + jc] - y[jc]
        om_err = p[L.OMEGA_DS + jc] - y[n + jc]
        F_H = human_force(th_err, om_err, p[b + 12], p[b + 13], p[b + 11])
        F_ds = desired_force(th_err, om_err, w[W_G + jc], p[L.CA], p[L.CB], p[L.CC])
        F_ms = measured_force(F_H, F_d, p[L.P1], p[L.P2])
        e_F = F_ds - F_ms
        o = W_CUFF + 4 * c
        w[o + CUFF_FH], w[o + CUFF_FDS], w[o + CUFF_FMS], w[o + CUFF_EF] = F_H, F_ds, F_ms, e_F
        if level == FORCES:
            continue
        px, py, pz = point_on_link(w, k, p[b + 1], p[b + 2], p[b + 3])
        dx, dy_, dz = direction_on_link(w, k, p[b + 4], p[b + 5], p[b + 6])
        for j in range(k):  # J^T R^0 e_axis: Eq. (7) and (11)
            cx, cy, cz = jacobian_column(w, j, px, py, pz)
            lever = cx * dx + cy * dy_ + cz * dz
            w[W_JNT + 6 * j + JOINT_UH] += F_H * lever
            w[W_JNT + 6 * j + JOINT_UE] += e_F * lever

    if level == FORCES:
        return
    active = stage2
    shorted = p[L.BEFORE_SWITCH] != 0.0
    has_L = p[L.HAS_INDUCTANCE] != 0.0
    for j in range(n):
        o = W_JNT + 6 * j
        gain, emf = p[L.MOTOR_GAIN + j], p[L.BACK_EMF + j]
        omega = y[n + j]
        u_C = 0.0
        U = 0.0
        if active:
            u_C = control_torque(w[o + JOINT_UE], p[L.THETA_DS + j] - y[j], p[L.H1], p[L.H2])
            U = motor_voltage(u_C, p[L.STALL + j], p[L.UMAX + j])
        powered = active or shorted
        if has_L:
            La = p[L.LA + j]
            cur = y[2 * n + j]
            if powered and La > 0.0:
                u_M = current_torque(cur, p[L.KT + j], p[L.MU + j])
                dy[2 * n + j] = current_rate(U, cur, omega, emf, p[L.RA + j], La)
            elif powered:
                u_M = motor_torque(U, omega, gain, emf)
                dy[2 * n + j] = 0.0
            else:
                u_M = 0.0
                dy[2 * n + j] = 0.0
        else:
            u_M = motor_torque(U, omega, gain, emf) if powered else 0.0
        w[o + JOINT_UC], w[o + JOINT_US], w[o + JOINT_UM] = u_C, U, u_M
        w[o + JOINT_TAU] = (u_M + w[o + JOINT_UH] - w[W_C + j] - w[W_G + j]
                            - p[L.FRICTION + j] * omega)


@jit_call
def evaluate(t: float, y: np.ndarray, p: np.ndarray, w: np.ndarray, dy: np.ndarray,
             stage2: bool) -> bool:
    """Right-hand side dy/dt of the closed loop at time t (s), Eq. (3); outputs into w.

    ``stage2`` as in :func:`outputs`. Returns False if the inertia matrix is not
    positive definite at this state.
    """
    n = int(p[L.N_JOINTS])
    outputs(t, y, p, w, dy, FULL, stage2)
    for j in range(n):
        dy[j] = y[n + j]
        dy[n + j] = w[W_JNT + 6 * j + JOINT_TAU]
    return cholesky_solve(w, dy, n, n)
