"""The closed loop of Eq. (3): arm, wearer, controller and motors in one right-hand side.

State ``y = [theta (n), omega (n), I_a (n, only if some L_a > 0)]``. Every quantity the
figures and metrics need is left in the workspace by :func:`evaluate`, so sampling an
output costs one more call and no second implementation.
"""

from __future__ import annotations

import math

import numpy as np

from exoarm._jit import jit
from exoarm.model import layout as L
from exoarm.model.schema import MAX_CUFFS, MAX_JOINTS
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

# Columns of the per-cuff and per-joint output blocks in the workspace.
CUFF_FH, CUFF_FDS, CUFF_FMS, CUFF_EF = 0, 1, 2, 3
JOINT_UH, JOINT_UE, JOINT_UC, JOINT_US, JOINT_UM, JOINT_TAU = 0, 1, 2, 3, 4, 5


@jit
def state_size(p: np.ndarray) -> int:
    """Length of the state vector: 2 n, or 3 n with armature currents."""
    n = int(p[L.N_JOINTS])
    return 3 * n if p[L.HAS_INDUCTANCE] != 0.0 else 2 * n


@jit
def initial_state(p: np.ndarray) -> np.ndarray:
    """State at t = 0 from scenario.theta0 and scenario.omega0 (currents 0)."""
    n = int(p[L.N_JOINTS])
    y = np.zeros(state_size(p))
    for j in range(n):
        y[j] = p[L.THETA0 + j]
        y[n + j] = p[L.OMEGA0 + j]
    return y


@jit
def new_workspace() -> tuple:
    """Scratch arrays for one trajectory: frames, M, C, G, cuff and joint outputs."""
    return (np.zeros((MAX_JOINTS + 1, 3, 3)), np.zeros((MAX_JOINTS + 1, 3)),
            np.zeros((MAX_JOINTS, MAX_JOINTS)), np.zeros(MAX_JOINTS), np.zeros(MAX_JOINTS),
            np.zeros((2 * MAX_JOINTS, 3)), np.zeros((MAX_CUFFS, 4)), np.zeros((MAX_JOINTS, 6)),
            np.zeros((MAX_JOINTS, 2)))


@jit
def dynamics(p: np.ndarray, q: np.ndarray, w: np.ndarray, ws: tuple, full: bool) -> None:
    """Frames, then G (and with ``full`` M and C) of the model's variant, into ws."""
    R, o, M, C, G, S, cs = ws[0], ws[1], ws[2], ws[3], ws[4], ws[5], ws[8]
    joint_trig(q, int(p[L.N_JOINTS]), cs)
    link_frames(p, cs, R, o)
    if p[L.VARIANT] == 0.0:
        paper_terms(p, cs, w, M, C, G, full)
    else:
        rigid_body_terms(p, w, R, o, M, C, G, S, full)


@jit
def cholesky_solve(M: np.ndarray, b: np.ndarray, n: int) -> bool:
    """Solve M x = b in place (b becomes x; M's lower triangle becomes its factor).

    Returns False if M is not positive definite.
    """
    for j in range(n):
        s = M[j, j]
        for k in range(j):
            s -= M[j, k] * M[j, k]
        if not s > 0.0:
            return False
        d = math.sqrt(s)
        M[j, j] = d
        for i in range(j + 1, n):
            s = M[i, j]
            for k in range(j):
                s -= M[i, k] * M[j, k]
            M[i, j] = s / d
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= M[i, k] * b[k]
        b[i] = s / M[i, i]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for k in range(i + 1, n):
            s -= M[k, i] * b[k]
        b[i] = s / M[i, i]
    return True


@jit
def outputs(t: float, y: np.ndarray, p: np.ndarray, ws: tuple, dy: np.ndarray,
            full: bool) -> None:
    """Every output of the loop at time t (s) and state y, into ws (see module doc).

    Leaves the generalized force M xi in ``ws[7][:, 5]`` and, with ``full``, M in ws;
    dI_a/dt (if any) goes into dy.
    """
    n = int(p[L.N_JOINTS])
    q = y[:n]
    w = y[n:2 * n]
    dynamics(p, q, w, ws, full)
    R, o, M, C, G, cuff, jnt = ws[0], ws[1], ws[2], ws[3], ws[4], ws[6], ws[7]
    for j in range(n):
        jnt[j, JOINT_UH] = 0.0
        jnt[j, JOINT_UE] = 0.0

    F_d = disturbance(t, p[L.D_AMP], p[L.D_FREQ], p[L.D_PHASE], p[L.D_OFFSET])
    for c in range(int(p[L.N_CUFFS])):
        b = L.CUFFS + L.CUFF_STRIDE * c
        k = int(p[b]) + 1
        jc = int(p[b + 7])
        th_err = p[L.THETA_DS + jc] - q[jc]
        om_err = p[L.OMEGA_DS + jc] - w[jc]
        F_H = human_force(th_err, om_err, p[b + 9], p[b + 10], p[b + 8], p[b + 11])
        F_ds = desired_force(th_err, om_err, G[jc], p[L.CA], p[L.CB], p[L.CC])
        F_ms = measured_force(F_H, F_d, p[L.P1], p[L.P2])
        e_F = F_ds - F_ms
        cuff[c, CUFF_FH], cuff[c, CUFF_FDS] = F_H, F_ds
        cuff[c, CUFF_FMS], cuff[c, CUFF_EF] = F_ms, e_F
        px, py, pz = point_on_link(R, o, k, p[b + 1], p[b + 2], p[b + 3])
        dx, dy_, dz = direction_on_link(R, k, p[b + 4], p[b + 5], p[b + 6])
        for j in range(k):  # J^T R^0 e_axis: Eq. (7) and (11)
            cx, cy, cz = jacobian_column(R, o, j, px, py, pz)
            lever = cx * dx + cy * dy_ + cz * dz
            jnt[j, JOINT_UH] += F_H * lever
            jnt[j, JOINT_UE] += e_F * lever

    active = t >= p[L.T_SWITCH]
    shorted = p[L.BEFORE_SWITCH] != 0.0
    has_L = p[L.HAS_INDUCTANCE] != 0.0
    for j in range(n):
        kt, ke, Ra, mu = p[L.KT + j], p[L.KE + j], p[L.RA + j], p[L.MU + j]
        u_C = 0.0
        U = 0.0
        if active:
            u_C = control_torque(jnt[j, JOINT_UE], p[L.THETA_DS + j] - q[j], p[L.H1], p[L.H2])
            U = motor_voltage(u_C, kt, Ra, mu, p[L.UMAX + j])
        powered = active or shorted
        if has_L:
            La = p[L.LA + j]
            cur = y[2 * n + j]
            if powered and La > 0.0:
                u_M = current_torque(cur, kt, mu)
                dy[2 * n + j] = current_rate(U, cur, w[j], ke, Ra, La, mu)
            elif powered:
                u_M = motor_torque(U, w[j], kt, ke, Ra, mu)
                dy[2 * n + j] = 0.0
            else:
                u_M = 0.0
                dy[2 * n + j] = 0.0
        else:
            u_M = motor_torque(U, w[j], kt, ke, Ra, mu) if powered else 0.0
        jnt[j, JOINT_UC], jnt[j, JOINT_US], jnt[j, JOINT_UM] = u_C, U, u_M
        jnt[j, JOINT_TAU] = u_M + jnt[j, JOINT_UH] - C[j] - G[j] - p[L.FRICTION + j] * w[j]


@jit
def evaluate(t: float, y: np.ndarray, p: np.ndarray, ws: tuple, dy: np.ndarray) -> bool:
    """Right-hand side dy/dt of the closed loop at time t (s), Eq. (3); outputs into ws.

    Returns False if the inertia matrix is not positive definite at this state.
    """
    n = int(p[L.N_JOINTS])
    outputs(t, y, p, ws, dy, True)
    tau = ws[7][:, JOINT_TAU]
    ok = cholesky_solve(ws[2], tau, n)
    for j in range(n):
        dy[j] = y[n + j]
        dy[n + j] = tau[j]
    return ok
