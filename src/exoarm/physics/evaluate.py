"""NumPy-facing wrappers around the compiled physics, for users, reports and tests.

These are not the hot path: they pack the model on each call.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from exoarm.model.pack import pack
from exoarm.physics import system
from exoarm.physics.kinematics import joint_trig, link_frames

if TYPE_CHECKING:
    from exoarm.model.params import Model


def _vec(x: Any, n: int, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=float).reshape(-1)
    if a.shape != (n,):
        raise ValueError(f"{name} must have {n} entries (one per joint), got {a.shape[0]}")
    return a


def dynamics_terms(model: Model, q: Any, qd: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M(q) (kg m^2), C(q, qd) (N m) and G(q) (N m) of the model's dynamics variant."""
    n = model.n_joints
    p = pack(model)
    ws = system.new_workspace()
    system.dynamics(p, _vec(q, n, "q"), _vec(qd, n, "qd"), ws, True)
    return ws[2][:n, :n].copy(), ws[3][:n].copy(), ws[4][:n].copy()


def mass_matrices(model: Model, qs: Any) -> list[np.ndarray]:
    """M(q) (kg m^2) at each configuration of ``qs``, packing the model once."""
    n = model.n_joints
    p = pack(model)
    ws = system.new_workspace()
    zero = np.zeros(n)
    out = []
    for q in qs:
        system.dynamics(p, _vec(q, n, "q"), zero, ws, True)
        out.append(ws[2][:n, :n].copy())
    return out


def link_transforms(model: Model, q: Any) -> np.ndarray:
    """4 x 4 homogeneous transforms of frames 0..n in the base frame, Eq. (2)."""
    n = model.n_joints
    R = np.zeros((n + 1, 3, 3))
    o = np.zeros((n + 1, 3))
    cs = np.zeros((n, 2))
    joint_trig(_vec(q, n, "q"), n, cs)
    link_frames(pack(model), cs, R, o)
    T = np.zeros((n + 1, 4, 4))
    T[:, :3, :3] = R
    T[:, :3, 3] = o
    T[:, 3, 3] = 1.0
    return T


def cuff_jacobians(model: Model, q: Any) -> tuple[np.ndarray, np.ndarray]:
    """Position Jacobians J_i (m/rad, shape (cuffs, 3, n)) and link rotations R_i^0.

    J_i is the derivative of the cuff's application point with respect to q.
    """
    T = link_transforms(model, q)
    n = model.n_joints
    Js, Rs = [], []
    for c in model.cuffs:
        Rk = T[c.link, :3, :3]
        pt = T[c.link, :3, 3] + Rk @ np.array(c.position)
        J = np.zeros((3, n))
        for j in range(c.link):
            J[:, j] = np.cross(T[j, :3, 2], pt - T[j, :3, 3])
        Js.append(J)
        Rs.append(Rk)
    return np.array(Js), np.array(Rs)


def rhs_function(model: Model) -> Callable[[float, np.ndarray], np.ndarray]:
    """The closed-loop right-hand side as ``f(t, y)``, e.g. for ``scipy.integrate``."""
    p = pack(model)
    ws = system.new_workspace()

    def f(t: float, y: np.ndarray) -> np.ndarray:
        dy = np.empty_like(y, dtype=float)
        system.evaluate(float(t), np.ascontiguousarray(y, dtype=float), p, ws, dy)
        return dy

    return f


def initial_state(model: Model) -> np.ndarray:
    """The state vector at t = 0."""
    return system.initial_state(pack(model))
