"""What the integrator integrates: the closed loop, or any ODE ``f(t, y, dy)``.

The driver (:mod:`exoarm.simulation.driver`) calls four ports, bound at compile time by
the ``system`` part of the :class:`~exoarm.physics.dispatch.Choice`:

- :func:`rhs`: dy/dt at (t, y), and whether the state is admissible;
- :func:`observe`: the outputs at a group of output times (into the workspace);
- :func:`record`: add one output time's outputs to the metric sums;
- :func:`start_check`: a check before the first step (M positive definite).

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
    ACC_COUNT,
    ACC_FINAL_ERR,
    ACC_PEAK_ERR,
    ACC_REF_COUNT,
    ACC_REF_SUM_EF2,
    ACC_SUM_EF2,
    ACC_SUM_TH2,
    CUFF_OUT,
    T_SWITCH,
    THETA0,
    W_CUFF,
    W_INTENT,
    CuffOut,
)
from exoarm.physics.dispatch import ChoiceType
from exoarm.physics.loop import evaluate, forces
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
    return _by_system(sys, lambda sys, t, y, p, w, dy, stage2: forces(sys, t, y, p, w, dy,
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
