"""The closed loop's right-hand side for 4 trajectories at once, one per SIMD lane.

Arrays are flat with the lane as the fast index: entry s of lane l is ``A[4 s + l]``
for the state Y, the packed parameters P and the workspace W (the layout of
:mod:`~exoarm.physics.workspace` plus a few lane slots), so slot s of all lanes is one
:class:`exoarm._simd.F64x4` (:func:`~exoarm._simd.load`, :func:`~exoarm._simd.store`).
The physics is the scalar kernels' own pure functions (``human.human_force``,
``controller``, ``motor``, ``kinematics.compose_dh``, ``paper_dynamics.paper_formulas``,
``trig.sincos_select``), compiled for vectors: each lane computes what
:func:`exoarm.physics.system.evaluate` computes for its parameters, in the same order.
Only the orchestration (the loops over joints, D-H rows, cuffs and point masses of
``kinematics.link_frames``, ``rigid_body.rigid_body_terms`` and ``system.outputs``, and
the Cholesky solve) is written here again, over vectors instead of scalars; the tests
hold it to the scalar kernels bit for bit.

All lanes share the model's structure (joints, D-H rows, cuffs and their links, point
masses' links, dynamics variant), read from lane 0. Covered: both dynamics variants
(the paper's closed form and the rigid-body Lagrangian of any D-H chain), without
armature inductance (:func:`supports`).
"""

from __future__ import annotations

import math

import numpy as np

from exoarm._jit import jit, jit_call
from exoarm._llvm import sqrt
from exoarm._simd import WIDTH, any_lane, insert, lane, load, select, splat, store
from exoarm.model import layout as L
from exoarm.model.schema import MAX_JOINTS
from exoarm.physics.controller import (
    control_torque,
    desired_force,
    disturbance_angle,
    disturbance_from_sine,
    measured_force,
)
from exoarm.physics.human import human_force
from exoarm.physics.kinematics import compose_dh, cross
from exoarm.physics.motor import motor_torque, motor_voltage
from exoarm.physics.paper_dynamics import paper_formulas, paper_parameters
from exoarm.physics.trig import LIMIT, sincos_select
from exoarm.physics.workspace import (
    CUFF_EF,
    CUFF_FDS,
    CUFF_FH,
    CUFF_FMS,
    JOINT_UE,
    JOINT_UH,
    W_C,
    W_CS,
    W_CUFF,
    W_G,
    W_JNT,
    W_M,
    W_O,
    W_R,
    W_S,
    W_SIZE,
)

LANES = WIDTH
# Lane workspace slots after the scalar layout: the paper's (a2, a3, a4, m2, m3, m4, g)
# of each lane's parameters, computed once per trajectory (:func:`lane_constants`).
W_PAPER = W_SIZE
W_LANE_SIZE = W_PAPER + 7


def supports(p: np.ndarray) -> bool:
    """Whether :func:`evaluate_lanes` covers the packed vector p (no armature
    inductance; both dynamics variants)."""
    return p[L.HAS_INDUCTANCE] == 0.0


@jit
def lane_constants(p: np.ndarray, W: np.ndarray, l: int) -> None:
    """Per-trajectory constants of lane l from its packed vector p (once per row)."""
    k = paper_parameters(p)
    for i in range(7):
        W[(W_PAPER + i) * LANES + l] = k[i]


@jit
def _v(A: np.ndarray, s: int):
    return load(A, s * LANES)


@jit
def _put(A: np.ndarray, s: int, v) -> None:
    store(A, s * LANES, v)


@jit
def _sincos(x) -> tuple:
    """sin and cos of each lane; beyond the reduction's range the C library, as sincos."""
    s, c = sincos_select(x)
    if any_lane(abs(x) >= LIMIT):
        for i in range(LANES):
            xi = lane(x, i)
            if not abs(xi) < LIMIT:
                s, c = insert(s, i, math.sin(xi)), insert(c, i, math.cos(xi))
    return s, c


@jit
def _put_frame(W: np.ndarray, k: int, F: tuple) -> None:
    r, o = W_R + 9 * k, W_O + 3 * k
    for i in range(9):
        _put(W, r + i, F[i])
    for i in range(3):
        _put(W, o + i, F[9 + i])


@jit
def _link_frames(P: np.ndarray, W: np.ndarray) -> None:
    """:func:`~exoarm.physics.kinematics.link_frames` on vectors."""
    one, zero = splat(1.0), splat(0.0)
    F = (one, zero, zero, zero, one, zero, zero, zero, one, zero, zero, zero)
    k = 0
    for r in range(int(P[L.N_ROWS * LANES])):
        b = L.DH + L.DH_STRIDE * r
        ct, st = _v(P, b + 7), _v(P, b + 8)
        if P[(b + 4) * LANES] != 0.0:  # a joint row: frame k is complete
            _put_frame(W, k, F)
            cq, sq = _v(W, W_CS + 2 * k), _v(W, W_CS + 2 * k + 1)
            ct, st = cq * ct - sq * st, sq * ct + cq * st
            k += 1
        F = compose_dh(F, _v(P, b), _v(P, b + 5), _v(P, b + 6), _v(P, b + 2), ct, st)
    _put_frame(W, k, F)


@jit
def _rot(W: np.ndarray, k: int, i: int, j: int):
    return _v(W, W_R + 9 * k + 3 * i + j)


@jit
def _origin(W: np.ndarray, k: int, i: int):
    return _v(W, W_O + 3 * k + i)


@jit
def _point(W: np.ndarray, k: int, i: int, x, y, z):
    """Coordinate i of the point (x, y, z) of link frame k, as ``point_on_link``."""
    return _origin(W, k, i) + _rot(W, k, i, 0) * x + _rot(W, k, i, 1) * y + _rot(W, k, i, 2) * z


@jit
def _direction(W: np.ndarray, k: int, i: int, x, y, z):
    """Coordinate i of the direction (x, y, z) of link frame k, as ``direction_on_link``."""
    return _rot(W, k, i, 0) * x + _rot(W, k, i, 1) * y + _rot(W, k, i, 2) * z


@jit
def _jacobian_column(W: np.ndarray, j: int, px, py, pz) -> tuple:
    """:func:`~exoarm.physics.kinematics.jacobian_column` on vectors."""
    return cross(_rot(W, j, 0, 2), _rot(W, j, 1, 2), _rot(W, j, 2, 2), px - _origin(W, j, 0),
                 py - _origin(W, j, 1), pz - _origin(W, j, 2))


@jit
def _rigid_body_terms(Y: np.ndarray, P: np.ndarray, W: np.ndarray, n: int) -> None:
    """:func:`~exoarm.physics.rigid_body.rigid_body_terms` (``full``) on vectors."""
    M, J = W_M, MAX_JOINTS
    gx, gy, gz = _v(P, L.GRAVITY), _v(P, L.GRAVITY + 1), _v(P, L.GRAVITY + 2)
    zero = splat(0.0)
    for i in range(n):
        _put(W, W_C + i, zero)
        _put(W, W_G + i, zero)
        for j in range(n):
            _put(W, M + J * i + j, zero)
        _put(W, M + J * i + i, _v(P, L.LINK_INERTIA + i) + _v(P, L.MOTOR_INERTIA + i))
    wx = wy = wz = zero
    for j in range(n):
        s = W_S + 3 * j
        _put(W, s, wx)
        _put(W, s + 1, wy)
        _put(W, s + 2, wz)
        vx = vy = vz = zero
        for i in range(j):
            cx, cy, cz = _jacobian_column(W, i, _origin(W, j, 0), _origin(W, j, 1),
                                          _origin(W, j, 2))
            vx = vx + _v(Y, n + i) * cx
            vy = vy + _v(Y, n + i) * cy
            vz = vz + _v(Y, n + i) * cz
        s = W_S + 3 * (n + j)
        _put(W, s, vx)
        _put(W, s + 1, vy)
        _put(W, s + 2, vz)
        wx = wx + _v(Y, n + j) * _rot(W, j, 0, 2)
        wy = wy + _v(Y, n + j) * _rot(W, j, 1, 2)
        wz = wz + _v(Y, n + j) * _rot(W, j, 2, 2)
    for b in range(int(P[L.N_MASSES * LANES])):
        base = L.MASSES + L.MASS_STRIDE * b
        k = int(P[base * LANES]) + 1
        m = _v(P, base + 1)
        x, y, z = _v(P, base + 2), _v(P, base + 3), _v(P, base + 4)
        px, py, pz = _point(W, k, 0, x, y, z), _point(W, k, 1, x, y, z), _point(W, k, 2, x, y, z)
        for i in range(k):
            cx, cy, cz = _jacobian_column(W, i, px, py, pz)
            _put(W, W_G + i, _v(W, W_G + i) - m * (cx * gx + cy * gy + cz * gz))
        vx = vy = vz = zero
        for j in range(k):
            cx, cy, cz = _jacobian_column(W, j, px, py, pz)
            vx = vx + _v(Y, n + j) * cx
            vy = vy + _v(Y, n + j) * cy
            vz = vz + _v(Y, n + j) * cz
        ax = ay = az = zero
        for j in range(k):
            zx, zy, zz = _rot(W, j, 0, 2), _rot(W, j, 1, 2), _rot(W, j, 2, 2)
            s, v = W_S + 3 * j, W_S + 3 * (n + j)
            dzx, dzy, dzz = cross(_v(W, s), _v(W, s + 1), _v(W, s + 2), zx, zy, zz)
            t1 = cross(dzx, dzy, dzz, px - _origin(W, j, 0), py - _origin(W, j, 1),
                       pz - _origin(W, j, 2))
            t2 = cross(zx, zy, zz, vx - _v(W, v), vy - _v(W, v + 1), vz - _v(W, v + 2))
            ax = ax + _v(Y, n + j) * (t1[0] + t2[0])
            ay = ay + _v(Y, n + j) * (t1[1] + t2[1])
            az = az + _v(Y, n + j) * (t1[2] + t2[2])
        for i in range(k):
            cx, cy, cz = _jacobian_column(W, i, px, py, pz)
            _put(W, W_C + i, _v(W, W_C + i) + m * (cx * ax + cy * ay + cz * az))
            for j in range(i, k):
                dx, dy, dz = _jacobian_column(W, j, px, py, pz)
                mij = m * (cx * dx + cy * dy + cz * dz)
                _put(W, M + J * i + j, _v(W, M + J * i + j) + mij)
                if j != i:
                    _put(W, M + J * j + i, _v(W, M + J * j + i) + mij)


@jit
def _paper_terms(Y: np.ndarray, P: np.ndarray, W: np.ndarray) -> None:
    """:func:`~exoarm.physics.paper_dynamics.paper_terms` (``full``) on vectors."""
    k = (_v(W, W_PAPER), _v(W, W_PAPER + 1), _v(W, W_PAPER + 2), _v(W, W_PAPER + 3),
         _v(W, W_PAPER + 4), _v(W, W_PAPER + 5), _v(W, W_PAPER + 6))
    r = paper_formulas(k, _v(W, W_CS + 2), _v(W, W_CS + 3), _v(W, W_CS + 4),
                       _v(W, W_CS + 5), _v(W, W_CS + 6), _v(W, W_CS + 7),
                       _v(Y, 4), _v(Y, 5), _v(Y, 6), _v(Y, 7))
    zero = splat(0.0)
    _put(W, W_G, zero)
    _put(W, W_G + 1, r[0])
    _put(W, W_G + 2, r[1])
    _put(W, W_G + 3, r[2])
    M, J = W_M, MAX_JOINTS
    for i in range(4):
        for m in range(4):
            _put(W, M + J * i + m, zero)
    for i in range(4):
        _put(W, M + J * i + i, _v(P, L.LINK_INERTIA + i) + _v(P, L.MOTOR_INERTIA + i)
             + r[3 + i])
    _put(W, M + J + 2, r[7])
    _put(W, M + 2 * J + 1, r[7])
    _put(W, M + J + 3, r[8])
    _put(W, M + 3 * J + 1, r[8])
    _put(W, M + 2 * J + 3, r[9])
    _put(W, M + 3 * J + 2, r[9])
    for i in range(4):
        _put(W, W_C + i, r[10 + i])


@jit
def outputs_lanes(T: np.ndarray, Y: np.ndarray, P: np.ndarray, W: np.ndarray) -> None:
    """What :func:`evaluate_lanes` needs before the motors: joint cos/sin, frames, M, C,
    G, the cuff forces and their joint torques u_H and u_E (as ``system.outputs`` at
    ``FULL``)."""
    n = int(P[L.N_JOINTS * LANES])
    for j in range(n):
        s, c = _sincos(_v(Y, j))
        _put(W, W_CS + 2 * j, c)
        _put(W, W_CS + 2 * j + 1, s)
    _link_frames(P, W)
    if P[L.VARIANT * LANES] == 0.0:
        _paper_terms(Y, P, W)
    else:
        _rigid_body_terms(Y, P, W, n)
    zero = splat(0.0)
    for j in range(n):
        _put(W, W_JNT + 6 * j + JOINT_UH, zero)
        _put(W, W_JNT + 6 * j + JOINT_UE, zero)

    x = disturbance_angle(load(T, 0), _v(P, L.D_FREQ), _v(P, L.D_PHASE))
    F_d = disturbance_from_sine(_sincos(x)[0], _v(P, L.D_AMP), _v(P, L.D_OFFSET))
    for c in range(int(P[L.N_CUFFS * LANES])):
        b = L.CUFFS + L.CUFF_STRIDE * c
        kl = int(P[b * LANES]) + 1
        jc = int(P[(b + 7) * LANES])
        th_err = _v(P, L.THETA_DS + jc) - _v(Y, jc)
        om_err = _v(P, L.OMEGA_DS + jc) - _v(Y, n + jc)
        F_H = human_force(th_err, om_err, _v(P, b + 12), _v(P, b + 13), _v(P, b + 11))
        F_ds = desired_force(th_err, om_err, _v(W, W_G + jc), _v(P, L.CA), _v(P, L.CB),
                             _v(P, L.CC))
        F_ms = measured_force(F_H, F_d, _v(P, L.P1), _v(P, L.P2))
        e_F = F_ds - F_ms
        o = W_CUFF + 4 * c
        _put(W, o + CUFF_FH, F_H)
        _put(W, o + CUFF_FDS, F_ds)
        _put(W, o + CUFF_FMS, F_ms)
        _put(W, o + CUFF_EF, e_F)
        x, y, z = _v(P, b + 1), _v(P, b + 2), _v(P, b + 3)
        px, py, pz = _point(W, kl, 0, x, y, z), _point(W, kl, 1, x, y, z), _point(W, kl, 2, x, y, z)
        x, y, z = _v(P, b + 4), _v(P, b + 5), _v(P, b + 6)
        dx, dy = _direction(W, kl, 0, x, y, z), _direction(W, kl, 1, x, y, z)
        dz = _direction(W, kl, 2, x, y, z)
        for j in range(kl):
            cx, cy, cz = cross(_rot(W, j, 0, 2), _rot(W, j, 1, 2), _rot(W, j, 2, 2),
                               px - _origin(W, j, 0), py - _origin(W, j, 1),
                               pz - _origin(W, j, 2))
            lever = cx * dx + cy * dy + cz * dz
            s_h, s_e = W_JNT + 6 * j + JOINT_UH, W_JNT + 6 * j + JOINT_UE
            _put(W, s_h, _v(W, s_h) + F_H * lever)
            _put(W, s_e, _v(W, s_e) + e_F * lever)


@jit
def _cholesky_solve(W: np.ndarray, DY: np.ndarray, n: int):
    """:func:`~exoarm.physics.system.cholesky_solve` on vectors, on DY[n:2n]; returns the
    mask of lanes whose M is positive definite (the others' numbers are meaningless)."""
    M, J = W_M, MAX_JOINTS
    ok = splat(0.0) == splat(0.0)
    for j in range(n):
        s = _v(W, M + J * j + j)
        for k in range(j):
            s = s - _v(W, M + J * j + k) ** 2
        ok = ok & (s > 0.0)
        inv = 1.0 / sqrt(s)
        _put(W, M + J * j + j, inv)
        for i in range(j + 1, n):
            s = _v(W, M + J * i + j)
            for k in range(j):
                s = s - _v(W, M + J * i + k) * _v(W, M + J * j + k)
            _put(W, M + J * i + j, s * inv)
    for i in range(n):
        s = _v(DY, n + i)
        for k in range(i):
            s = s - _v(W, M + J * i + k) * _v(DY, n + k)
        _put(DY, n + i, s * _v(W, M + J * i + i))
    for i in range(n - 1, -1, -1):
        s = _v(DY, n + i)
        for k in range(i + 1, n):
            s = s - _v(W, M + J * k + i) * _v(DY, n + k)
        _put(DY, n + i, s * _v(W, M + J * i + i))
    return ok


@jit_call
def evaluate_lanes(T: np.ndarray, Y: np.ndarray, P: np.ndarray, W: np.ndarray,
                   DY: np.ndarray, S2: np.ndarray, OK: np.ndarray) -> None:
    """dY/dt of the 4 lanes at times T (s), Eq. (3), as
    :func:`~exoarm.physics.system.evaluate` per lane; ``S2[l]`` is 1.0 where lane l is
    in stage 2 (the controller drives the motors). OK[l] becomes 0.0 where lane l's M
    is not positive definite, else 1.0."""
    n = int(P[L.N_JOINTS * LANES])
    outputs_lanes(T, Y, P, W)
    active = load(S2, 0) != 0.0
    powered = active | (splat(P[L.BEFORE_SWITCH * LANES]) != 0.0)
    for j in range(n):
        o = W_JNT + 6 * j
        omega = _v(Y, n + j)
        u_C = control_torque(_v(W, o + JOINT_UE), _v(P, L.THETA_DS + j) - _v(Y, j),
                             _v(P, L.H1), _v(P, L.H2))
        U = select(active, motor_voltage(u_C, _v(P, L.STALL + j), _v(P, L.UMAX + j)), 0.0)
        u_M = select(powered, motor_torque(U, omega, _v(P, L.MOTOR_GAIN + j),
                                           _v(P, L.BACK_EMF + j)), 0.0)
        _put(DY, j, omega)
        _put(DY, n + j, u_M + _v(W, o + JOINT_UH) - _v(W, W_C + j) - _v(W, W_G + j)
             - _v(P, L.FRICTION + j) * omega)
    ok = _cholesky_solve(W, DY, n)
    store(OK, 0, select(ok, 1.0, 0.0))
