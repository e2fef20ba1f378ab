"""The closed loop of Eq. (3): arm, wearer, controller and motors in one right-hand side.

State ``y = [theta (n), omega (n), I_a (n, only if some L_a > 0), z (n, only if the
controller has a state of its own)]``. The components
(arm dynamics, wearer, desired force, force sensor, intent, controller) are the ones a
:class:`~exoarm.physics.dispatch.Choice` selects; this module is the wiring between
them, written once. Every function is generic (:mod:`exoarm._simd`): with 1-D arrays it
evaluates one run; with 2-D slot arrays several runs side by side in SIMD lanes, each lane
rounding exactly as the one-run code does; with the parameters 1-D and the state and
workspace 2-D, one run at several instants, one to a lane (how the output grid is sampled).

Every quantity the figures and metrics need is left in the workspace by :func:`outputs`,
which :func:`evaluate` calls, so sampling an output costs one call and no second
implementation.
"""

from __future__ import annotations

import numpy as np

from exoarm._jit import jit, jit_call
from exoarm._simd import ld, ldi, select, st, zero_like
from exoarm.layout import (
    ALL_METRICS,
    BACK_EMF,
    BEFORE_SWITCH,
    CUFF_OUT,
    CUFF_STRIDE,
    CUFFS,
    D_AMP,
    D_FREQ,
    D_OFFSET,
    D_PHASE,
    FORCES,
    FRICTION,
    FULL,
    HOLD_RATE,
    HOLD_U,
    HOLD_UC,
    JNT_OUT,
    KT,
    LA,
    MOTOR_GAIN,
    MU,
    OMEGA0,
    OUTPUTS,
    RA,
    SENSED,
    STALL,
    THETA0,
    UMAX,
    W_C,
    W_CUFF,
    W_G,
    W_INTENT,
    W_JNT,
    W_MEAS,
    Cuff,
    CuffOut,
    Jnt,
)
from exoarm.physics.cholesky import cholesky_solve
from exoarm.physics.dispatch import (
    arm_terms,
    control_law,
    desired_force,
    intent,
    inverse_drive,
    sampled_loop,
    sensor_force,
    uses,
    wearer_force,
)
from exoarm.physics.disturbance import disturbance
from exoarm.physics.kinematics import (
    direction_on_link,
    jacobian_column,
    joint_trig,
    point_on_link,
)
from exoarm.physics.motor import (
    current_rate,
    current_torque,
    inverse_static_voltage,
    motor_torque,
    motor_voltage,
)
from exoarm.physics.signals import CuffSignals, IntentSignals, JointSignals, SensorSignals
from exoarm.physics.structure import (
    cuff_joint,
    cuff_link,
    has_inductance,
    n_cuffs,
    n_joints,
    n_state,
)


@jit
def outputs(sys, t: float, y: np.ndarray, p: np.ndarray, w: np.ndarray, dy: np.ndarray,
            level: int, stage2: bool) -> None:
    """The loop's outputs at time t (s) and state y, into the workspace w.

    ``stage2`` says whether the controller drives the motors (t >= t_switch): a bool,
    or a mask for lanes; the integrators pass the stage of the segment they are in, so
    that a step ending at the switch sees the law of its own stage.

    ``FORCES``: the cuff forces only (Eq. 5, 6, 8 to 10), what the metrics need.
    ``OUTPUTS``: also the joint torques (Eq. 7, 11 to 16). ``FULL``: also M, C and the
    generalized force ``u_M + u_H - C - G - F`` (``Jnt.TAU``) that Eq. (3) needs; the
    cuff force errors and forces are mapped to the joints (``u_E``, ``u_F``) only if
    the controller reads them. ``SENSED``: the controller's view at a tick of a sampled
    loop (y holds the measured angles and speeds, the measured cuff forces are in the
    workspace's ``W_MEAS`` slots), up to the command ``U`` and the law's rate in dy.

    In a sampled loop (``DISCRETE``) every level but ``SENSED`` applies the command
    held since the last tick (``HOLD_*`` slots of p) instead of evaluating the law.
    dI_a/dt, if any, goes into dy.
    """
    n = n_joints(sys, p)
    joint_trig(y, n, w)
    arm_terms(sys, p, y, w, level)
    zero = zero_like(w)
    for j in range(n):
        th_ds, om_ds = intent(sys, p, j, 0, IntentSignals(t, ld(p, THETA0 + j),
                                                          ld(p, OMEGA0 + j)))
        st(w, W_INTENT + 2 * j, th_ds)
        st(w, W_INTENT + 2 * j + 1, om_ds)
        o = W_JNT + JNT_OUT * j
        st(w, o + Jnt.U_H, zero)
        st(w, o + Jnt.U_E, zero)
        st(w, o + Jnt.U_F, zero)

    F_d = disturbance(t, ld(p, D_AMP), ld(p, D_FREQ), ld(p, D_PHASE), ld(p, D_OFFSET))
    for c in range(n_cuffs(sys, p)):
        b = CUFFS + CUFF_STRIDE * c
        k = cuff_link(sys, p, c) + 1
        jc = cuff_joint(sys, p, c)
        th, om = ld(y, jc), ld(y, n + jc)
        th_ds, om_ds = ld(w, W_INTENT + 2 * jc), ld(w, W_INTENT + 2 * jc + 1)
        s = CuffSignals(t, th, om, th_ds, om_ds, th_ds - th, om_ds - om, ld(w, W_G + jc))
        F_H = wearer_force(sys, p, jc, c, s)
        F_ds = desired_force(sys, p, jc, c, s)
        F_ms = sensor_force(sys, p, jc, c, SensorSignals(F_H, F_d))
        if level == SENSED:
            F_ms = ld(w, W_MEAS + c) + zero
        e_F = F_ds - F_ms
        o = W_CUFF + CUFF_OUT * c
        st(w, o + CuffOut.F_H, F_H)
        st(w, o + CuffOut.F_DS, F_ds)
        st(w, o + CuffOut.F_MS, F_ms)
        st(w, o + CuffOut.E_F, e_F)
        if level == FORCES:
            continue
        px, py, pz = point_on_link(w, k, ld(p, b + Cuff.X), ld(p, b + Cuff.Y), ld(p, b + Cuff.Z))
        dx, dy_, dz = direction_on_link(w, k, ld(p, b + Cuff.AX), ld(p, b + Cuff.AY),
                                        ld(p, b + Cuff.AZ))
        for j in range(k):  # J^T R^0 e_axis: Eq. (7) and (11)
            cx, cy, cz = jacobian_column(w, j, px, py, pz)
            lever = cx * dx + cy * dy_ + cz * dz
            o = W_JNT + JNT_OUT * j
            st(w, o + Jnt.U_H, ld(w, o + Jnt.U_H) + F_H * lever)
            if level == OUTPUTS or uses(sys, p, "u_E"):
                st(w, o + Jnt.U_E, ld(w, o + Jnt.U_E) + e_F * lever)
            if level == OUTPUTS or uses(sys, p, "u_F"):
                st(w, o + Jnt.U_F, ld(w, o + Jnt.U_F) + F_ms * lever)

    if level == FORCES:
        return
    active = stage2
    powered = active | (ldi(p, BEFORE_SWITCH) != 0)
    has_L = has_inductance(sys, p)
    held = n_state(sys, p) > (3 if has_L else 2) * n
    z0 = n_state(sys, p) - n  # the law's states come last
    sampled = sampled_loop(sys, p) and level != SENSED
    for j in range(n):
        o = W_JNT + JNT_OUT * j
        th, omega = ld(y, j), ld(y, n + j)
        th_ds, om_ds = ld(w, W_INTENT + 2 * j), ld(w, W_INTENT + 2 * j + 1)
        friction = ld(p, FRICTION + j) * omega
        if sampled:  # the command held since the last tick
            u_C = select(active, ld(p, HOLD_UC + j) + zero, zero)
            U = select(active, ld(p, HOLD_U + j) + zero, zero)
            if held:
                st(dy, z0 + j, select(active, ld(p, HOLD_RATE + j) + zero, zero))
        else:
            z = ld(y, z0 + j) if held else zero
            s = JointSignals(t, th, omega, th_ds, om_ds, th_ds - th, om_ds - omega,
                             ld(w, W_G + j), friction, ld(w, o + Jnt.U_E),
                             ld(w, o + Jnt.U_F), z)
            law, rate = control_law(sys, p, j, 0, s)
            u_C = select(active, law, 0.0)
            if inverse_drive(sys, p):
                U = select(active, inverse_static_voltage(u_C, omega, ld(p, MOTOR_GAIN + j),
                                                          ld(p, BACK_EMF + j),
                                                          ld(p, UMAX + j)), 0.0)
            else:
                U = select(active, motor_voltage(u_C, ld(p, STALL + j), ld(p, UMAX + j)),
                           0.0)
            if held:  # the law's state moves only while it drives the motors
                st(dy, z0 + j, select(active, rate, 0.0))
        st(w, o + Jnt.U_C, u_C)
        st(w, o + Jnt.U_S, U)
        if level == SENSED:
            continue
        static = select(powered, motor_torque(U, omega, ld(p, MOTOR_GAIN + j),
                                              ld(p, BACK_EMF + j)), 0.0)
        if has_L:
            La, cur = ld(p, LA + j), ld(y, 2 * n + j)
            driven = powered & (La > 0.0)
            u_M = select(driven, current_torque(cur, ld(p, KT + j), ld(p, MU + j)), static)
            st(dy, 2 * n + j, select(driven, current_rate(U, cur, omega, ld(p, BACK_EMF + j),
                                                          ld(p, RA + j), La), 0.0))
        else:
            u_M = static
        st(w, o + Jnt.U_M, u_M)
        st(w, o + Jnt.TAU, u_M + ld(w, o + Jnt.U_H) - ld(w, W_C + j) - ld(w, W_G + j)
           - friction)


@jit_call
def evaluate(sys, t: float, y: np.ndarray, p: np.ndarray, w: np.ndarray, dy: np.ndarray,
             stage2: bool):
    """Right-hand side dy/dt of the closed loop at time t (s), Eq. (3); outputs into w.

    ``stage2`` as in :func:`outputs`. Returns whether the inertia matrix is positive
    definite at this state (a bool, or a mask of lanes).
    """
    n = n_joints(sys, p)
    outputs(sys, t, y, p, w, dy, FULL, stage2)
    for j in range(n):
        st(dy, j, ld(y, n + j))
        st(dy, n + j, ld(w, W_JNT + JNT_OUT * j + Jnt.TAU))
    return cholesky_solve(w, dy, n, n)


@jit_call
def forces(sys, t: float, y: np.ndarray, p: np.ndarray, w: np.ndarray, dy: np.ndarray,
           stage2: bool) -> None:
    """:func:`outputs` at ``FORCES`` (what the metrics need), a function of its own."""
    outputs(sys, t, y, p, w, dy, FORCES, stage2)


@jit_call
def sensed(sys, t: float, y: np.ndarray, p: np.ndarray, w: np.ndarray, dy: np.ndarray,
           stage2: bool) -> None:
    """:func:`outputs` at ``SENSED`` (a sampled loop's tick, one run), of its own."""
    outputs(sys, t, y, p, w, dy, SENSED, stage2)


@jit_call
def samples(sys, t: float, y: np.ndarray, p: np.ndarray, w: np.ndarray, dy: np.ndarray,
            stage2: bool) -> None:
    """:func:`outputs` at output samples: ``OUTPUTS`` if the run reports every metric
    (``ALL_METRICS``), else ``FORCES``."""
    outputs(sys, t, y, p, w, dy, OUTPUTS if ldi(p, ALL_METRICS) != 0 else FORCES, stage2)


@jit_call
def joint_outputs(sys, t: float, y: np.ndarray, p: np.ndarray, w: np.ndarray,
                  dy: np.ndarray, stage2: bool) -> None:
    """:func:`outputs` at ``OUTPUTS`` (every signal of a stored run), of its own."""
    outputs(sys, t, y, p, w, dy, OUTPUTS, stage2)


@jit_call
def arm_state(sys, y: np.ndarray, p: np.ndarray, w: np.ndarray, level: int) -> None:
    """Joint trigonometry and the arm dynamics' terms at state y, into w (for queries)."""
    joint_trig(y, n_joints(sys, p), w)
    arm_terms(sys, p, y, w, level)
