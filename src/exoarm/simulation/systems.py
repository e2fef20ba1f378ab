"""What the integrator integrates: the closed loop, or any ODE ``f(t, y, dy)``.

The driver (:mod:`exoarm.simulation.driver`) calls these ports, bound at compile time by
the ``system`` part of the :class:`~exoarm.physics.dispatch.Choice`:

- :func:`rhs`: dy/dt at (t, y), and whether the state is admissible;
- :func:`observe`: the outputs at a group of output times (into the workspace);
- :func:`record`: add one output time's outputs to the metric sums;
- :func:`start_check`: a check before the first step (M positive definite);
- :func:`control_tick`: a sampled loop's tick (the command the controller computes), and
  :func:`control_ticks` the ticks of several lanes at once.

``closed-loop`` is Eq. (3) (:mod:`exoarm.physics.loop`); ``ode`` is a compiled user
function registered with :func:`register_ode`, whose outputs are its states alone.
"""

from __future__ import annotations

import hashlib
import inspect
from typing import Any

import numpy as np
from numba.extending import overload

from exoarm._jit import INLINE, jit
from exoarm._simd import lget
from exoarm.layout import (
    ACC_AT_LIMIT,
    ACC_COUNT,
    ACC_EDGE_PE,
    ACC_EDGE_PM,
    ACC_FINAL_ERR,
    ACC_LAST_OUT,
    ACC_OVER,
    ACC_PEAK_ERR,
    ACC_PEAK_FH,
    ACC_PEAK_U,
    ACC_REF_COUNT,
    ACC_REF_SUM_EF2,
    ACC_SUM_EF2,
    ACC_SUM_FH2,
    ACC_SUM_PE,
    ACC_SUM_PM,
    ACC_SUM_TH2,
    ACC_TARGET,
    ALL_METRICS,
    CUFF_OUT,
    DT,
    JNT_OUT,
    KT,
    LIMIT_FRACTION,
    MU,
    OMEGA0,
    SETTLING_BAND,
    T_FINAL,
    T_START,
    T_SWITCH,
    THETA0,
    UMAX,
    W_CUFF,
    W_INTENT,
    W_JNT,
    CuffOut,
    Jnt,
)
from exoarm.physics.dispatch import ChoiceType, intent
from exoarm.physics.loop import evaluate, samples
from exoarm.physics.sampled import tick, tick_lanes
from exoarm.physics.signals import IntentSignals
from exoarm.physics.structure import n_cuffs, n_joints

_ODES: dict[str, Any] = {}


def register_ode(fn: Any) -> tuple[str, str]:
    """Register a compiled ``f(t, y, dy)`` (a Numba dispatcher that writes dy/dt into
    dy) as a system; returns its (name, tag) for a Choice."""
    py = fn.py_func
    name = f"{py.__module__}.{py.__qualname__}"
    try:
        text = inspect.getsource(py).encode()
    except (OSError, TypeError):
        text = py.__code__.co_code + repr(py.__code__.co_consts).encode()
    _ODES[name] = fn
    return name, hashlib.sha256(text).hexdigest()[:12]


def _by_system(sys: Any, closed_loop: Any, ode: Any) -> Any:
    """The implementation of a port for the Choice's system: ``closed_loop``, or
    ``ode(fn)`` for the registered ODE function fn."""
    if not isinstance(sys, ChoiceType):
        return None
    if sys.name_of("system") == "closed-loop":
        return closed_loop
    return ode(_ODES[sys.name_of("ode")])


def _ode_rhs(fn: Any) -> Any:
    def impl(sys, t, y, p, w, dy, stage2):
        fn(t, y, dy)
        return True
    return impl


def rhs(sys, t, y, p, w, dy, stage2):
    """dy/dt at time t (s) and state y; returns whether the state is admissible."""


@overload(rhs, jit_options=INLINE)
def _ov_rhs(sys, t, y, p, w, dy, stage2):
    return _by_system(sys, lambda sys, t, y, p, w, dy, stage2: evaluate(sys, t, y, p, w, dy,
                                                                        stage2), _ode_rhs)


def observe(sys, t, y, p, w, dy, stage2):
    """The outputs at output times t (a float or a vector of times) into w."""


@overload(observe, jit_options=INLINE)
def _ov_observe(sys, t, y, p, w, dy, stage2):
    return _by_system(sys, lambda sys, t, y, p, w, dy, stage2: samples(sys, t, y, p, w, dy,
                                                                       stage2),
                      lambda fn: lambda sys, t, y, p, w, dy, stage2: None)


def record(sys, w, y, p, acc, m, refined):
    """Add output time m of the group in (w, y) to the sums in acc: the grid metrics,
    or (``refined``) the sums at ode45's own output points."""


@overload(record, jit_options=INLINE)
def _ov_record(sys, w, y, p, acc, m, refined):
    return _by_system(sys, lambda sys, w, y, p, acc, m, refined: _record_loop(
        sys, w, y, p, acc, m, refined), lambda fn: lambda sys, w, y, p, acc, m, refined: None)


@jit
def _record_loop(sys, w: np.ndarray, y: np.ndarray, p: np.ndarray, acc: np.ndarray, m: int,
                 refined: bool) -> None:
    base = ACC_REF_SUM_EF2 if refined else ACC_SUM_EF2
    for c in range(n_cuffs(sys, p)):
        acc[base + c] += lget(w, W_CUFF + CUFF_OUT * c + CuffOut.E_F, m) ** 2
    acc[ACC_REF_COUNT if refined else ACC_COUNT] += 1.0
    if refined:
        return
    for j in range(n_joints(sys, p)):
        e = lget(w, W_INTENT + 2 * j, m) - lget(y, j, m)
        acc[ACC_FINAL_ERR + j] = e
        acc[ACC_SUM_TH2 + j] += e * e
        if abs(e) > acc[ACC_PEAK_ERR + j]:
            acc[ACC_PEAK_ERR + j] = abs(e)
    if p[ALL_METRICS] != 0.0:
        _record_all(sys, w, y, p, acc, m)


@jit
def _record_all(sys, w: np.ndarray, y: np.ndarray, p: np.ndarray, acc: np.ndarray,
                m: int) -> None:
    """The sums of :func:`_record_loop` that need the joint outputs: interaction forces,
    settling and overshoot toward the final intent, voltage, energy and work."""
    k = acc[ACC_COUNT] - 1.0  # this sample's grid index
    N = round((p[T_FINAL] - p[T_START]) / p[DT])
    t = p[T_START] + (p[T_FINAL] - p[T_START]) * k / N
    first, last = k == 0.0, k == N
    for c in range(n_cuffs(sys, p)):
        F = lget(w, W_CUFF + CUFF_OUT * c + CuffOut.F_H, m)
        acc[ACC_SUM_FH2 + c] += F * F
        acc[ACC_PEAK_FH + c] = max(acc[ACC_PEAK_FH + c], abs(F))
    n = n_joints(sys, p)
    for j in range(n):
        if first:
            target, _ = intent(sys, p, j, 0, IntentSignals(p[T_FINAL], p[THETA0 + j],
                                                           p[OMEGA0 + j]))
            acc[ACC_TARGET + j] = target
            acc[ACC_LAST_OUT + j] = -1.0
        target = acc[ACC_TARGET + j]
        step = target - p[THETA0 + j]
        dev = lget(y, j, m) - target
        if abs(dev) > SETTLING_BAND * abs(step):
            acc[ACC_LAST_OUT + j] = t
        acc[ACC_OVER + j] = max(acc[ACC_OVER + j], dev if step >= 0.0 else -dev)
        o = W_JNT + JNT_OUT * j
        U, u_M = lget(w, o + Jnt.U_S, m), lget(w, o + Jnt.U_M, m)
        acc[ACC_PEAK_U + j] = max(acc[ACC_PEAK_U + j], abs(U))
        if abs(U) >= LIMIT_FRACTION * p[UMAX + j]:
            acc[ACC_AT_LIMIT + j] += 1.0
        power = U * u_M / (p[MU + j] * p[KT + j])  # U I, with u_M = mu k_t I (Eq. 14, 16)
        work = u_M * lget(y, n + j, m)
        acc[ACC_SUM_PE + j] += power
        acc[ACC_SUM_PM + j] += work
        if first or last:
            acc[ACC_EDGE_PE + j] += power
            acc[ACC_EDGE_PM + j] += work


def control_tick(sys, t, k, y, p, w, dy, ym, prev, cmd, stage2):
    """Tick k at time t (s) of a sampled loop: the command into cmd
    (:func:`exoarm.physics.sampled.tick`); nothing for a plain ODE."""


def never_ticks(sys: Any) -> bool:
    """Whether a kernel of Numba type ``sys`` is one for continuous runs only (a one-run
    kernel's Choice, :func:`exoarm.simulation.choice.single_run_choice`): it compiles no
    tick."""
    return (isinstance(sys, ChoiceType) and sys.name_of("system") == "closed-loop"
            and sys.name_of("loop") == "continuous")


def _no_tick(sys, t, k, y, p, w, dy, ym, prev, cmd, stage2):
    return None


@overload(control_tick, jit_options=INLINE)
def _ov_control_tick(sys, t, k, y, p, w, dy, ym, prev, cmd, stage2):
    if never_ticks(sys):
        return _no_tick
    return _by_system(
        sys, lambda sys, t, k, y, p, w, dy, ym, prev, cmd, stage2: tick(
            sys, t, k, y, p, w, dy, ym, prev, cmd, stage2),
        lambda fn: _no_tick)


def control_ticks(sys, t, due, k, y, p, w, dy, ym, prev, cmd, stage2):
    """The ticks of the lanes with ``due[l] != 0`` at once
    (:func:`exoarm.physics.sampled.tick_lanes`); nothing for a plain ODE."""


def _no_ticks(sys, t, due, k, y, p, w, dy, ym, prev, cmd, stage2):
    return None


@overload(control_ticks, jit_options=INLINE)
def _ov_control_ticks(sys, t, due, k, y, p, w, dy, ym, prev, cmd, stage2):
    if never_ticks(sys):
        return _no_ticks
    return _by_system(
        sys, lambda sys, t, due, k, y, p, w, dy, ym, prev, cmd, stage2: tick_lanes(
            sys, t, due, k, y, p, w, dy, ym, prev, cmd, stage2),
        lambda fn: _no_ticks)


def start_check(sys, p, w, y, dy, Q):
    """-1 if the system may start, else the index of the configuration in Q (rows of
    joint angles) where the closed loop's M(q) is not positive definite (y, dy:
    scratch)."""


@overload(start_check, jit_options=INLINE)
def _ov_start_check(sys, p, w, y, dy, Q):
    return _by_system(sys, lambda sys, p, w, y, dy, Q: _inertia_check(sys, p, w, y, dy, Q),
                      lambda fn: lambda sys, p, w, y, dy, Q: -1)


@jit
def _inertia_check(sys, p: np.ndarray, w: np.ndarray, y: np.ndarray, dy: np.ndarray,
                   Q: np.ndarray) -> int:
    """M(q) at the initial angles and at each row of Q (speeds 0), by the right-hand
    side's own Cholesky factorization (one compiled copy of the dynamics)."""
    n = n_joints(sys, p)
    for r in range(Q.shape[0] + 1):
        for i in range(y.shape[0]):
            y[i] = 0.0
        for j in range(n):
            y[j] = p[THETA0 + j] if r == 0 else Q[r - 1, j]
        if not evaluate(sys, p[T_SWITCH], y, p, w, dy, True):
            return r
    return -1
