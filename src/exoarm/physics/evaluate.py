"""NumPy-facing wrappers around the compiled physics, for users, reports and tests.

These are not the hot path: they pack the model on each call.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from exoarm.model.layout import T_SWITCH
from exoarm.model.pack import pack
from exoarm.model.schema import MAX_JOINTS
from exoarm.physics import system
from exoarm.physics.workspace import NF, W_C, W_G, W_M, W_O, W_R, W_SIZE, new_workspace

if TYPE_CHECKING:
    from exoarm.model.params import Model


def _vec(x: Any, n: int, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=float).reshape(-1)
    if a.shape != (n,):
        raise ValueError(f"{name} must have {n} entries (one per joint), got {a.shape[0]}")
    return a


def _state(model: Model, q: Any, qd: Any) -> np.ndarray:
    n = model.n_joints
    return np.concatenate([_vec(q, n, "q"), _vec(qd, n, "qd"), np.zeros(n)])


def _mass(w: np.ndarray, n: int) -> np.ndarray:
    return w[W_M:W_M + MAX_JOINTS * MAX_JOINTS].reshape(MAX_JOINTS, MAX_JOINTS)[:n, :n].copy()


def dynamics_terms(model: Model, q: Any, qd: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M(q) (kg m^2), C(q, qd) (N m) and G(q) (N m) of the model's dynamics variant."""
    n = model.n_joints
    w = new_workspace()
    system.dynamics(pack(model), _state(model, q, qd), w, system.FULL)
    return _mass(w, n), w[W_C:W_C + n].copy(), w[W_G:W_G + n].copy()


def mass_matrices(model: Model, qs: Any) -> list[np.ndarray]:
    """M(q) (kg m^2) at each configuration of ``qs``, packing the model once."""
    n = model.n_joints
    p = pack(model)
    w = new_workspace()
    out = []
    for q in qs:
        system.dynamics(p, _state(model, q, np.zeros(n)), w, system.FULL)
        out.append(_mass(w, n))
    return out


def link_transforms(model: Model, q: Any) -> np.ndarray:
    """4 x 4 homogeneous transforms of frames 0..n in the base frame, Eq. (2)."""
    n = model.n_joints
    w = new_workspace()
    system.dynamics(pack(model), _state(model, q, np.zeros(n)), w, system.OUTPUTS)
    T = np.zeros((n + 1, 4, 4))
    T[:, :3, :3] = w[W_R:W_R + 9 * NF].reshape(NF, 3, 3)[:n + 1]
    T[:, :3, 3] = w[W_O:W_O + 3 * NF].reshape(NF, 3)[:n + 1]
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
    w = np.zeros(W_SIZE)

    def f(t: float, y: np.ndarray) -> np.ndarray:
        dy = np.empty_like(y, dtype=float)
        system.evaluate(float(t), np.ascontiguousarray(y, dtype=float), p, w, dy,
                        float(t) >= p[T_SWITCH])
        return dy

    return f


def initial_state(model: Model) -> np.ndarray:
    """The state vector at t = 0."""
    return system.initial_state(pack(model))
