"""Dynamics queries on a model: M(q), C(q, qd), G(q), link frames, cuff Jacobians.

Each is a function of a :class:`~exoarm.model.params.Model` and joint angles (rad) or
speeds (rad/s), computed by the model's own arm dynamics type (``dynamics.variant``)
and kinematics, the same compiled code the simulation runs. These are not the hot
path: they pack the model on each call.

::

    import exoarm
    from exoarm import dynamics

    model = exoarm.load_model("paper2023")
    M = dynamics.mass_matrix(model, [0.1, 0.2, 0.3, 0.4])   # kg m^2
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from exoarm import layout as L
from exoarm.model.params import Model
from exoarm.physics.loop import arm_state, evaluate
from exoarm.physics.pack import pack
from exoarm.simulation.choice import loop_choice

__all__ = ["coriolis", "cuff_jacobians", "dynamics_terms", "forward_kinematics", "gravity",
           "initial_state", "mass_matrix", "rhs_function"]


def _vec(x: Any, n: int, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=float).reshape(-1)
    if a.shape != (n,):
        raise ValueError(f"{name} must have {n} entries (one per joint), got {a.shape[0]}")
    return a


def _state(model: Model, q: Any, qd: Any) -> np.ndarray:
    n = model.n_joints
    return np.concatenate([_vec(q, n, "q"), _vec(qd, n, "qd"), np.zeros(n)])


def _workspace(model: Model, q: Any, qd: Any, level: int) -> np.ndarray:
    w = np.zeros(L.W_SIZE)
    arm_state(loop_choice(model), _state(model, q, qd), pack(model), w, level)
    return w


def dynamics_terms(model: Model, q: Any, qd: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M(q) (kg m^2), C(q, qd) (N m) and G(q) (N m) of Eq. (3), by the model's dynamics.

    Parameters
    ----------
    model : Model
    q : array_like
        Joint angles, rad (one per joint).
    qd : array_like
        Joint speeds, rad/s.

    Returns
    -------
    M : numpy.ndarray
        (n, n) joint-space inertia, kg m^2.
    C : numpy.ndarray
        (n,) Coriolis and centrifugal torques, N m.
    G : numpy.ndarray
        (n,) gravity torques, N m.
    """
    n = model.n_joints
    w = _workspace(model, q, qd, L.FULL)
    M = w[L.W_M:L.W_M + L.MAX_JOINTS ** 2].reshape(L.MAX_JOINTS, L.MAX_JOINTS)[:n, :n]
    return M.copy(), w[L.W_C:L.W_C + n].copy(), w[L.W_G:L.W_G + n].copy()


def mass_matrix(model: Model, q: Any) -> np.ndarray:
    """Joint-space inertia matrix M(q) of Eq. (3), kg m^2; q in rad."""
    return dynamics_terms(model, q, np.zeros(model.n_joints))[0]


def coriolis(model: Model, q: Any, qd: Any) -> np.ndarray:
    """Coriolis and centrifugal vector C(q, qd) of Eq. (3), N m; q rad, qd rad/s."""
    return dynamics_terms(model, q, qd)[1]


def gravity(model: Model, q: Any) -> np.ndarray:
    """Gravity vector G(q) of Eq. (3), N m; q in rad."""
    return dynamics_terms(model, q, np.zeros(model.n_joints))[2]


def forward_kinematics(model: Model, q: Any) -> np.ndarray:
    """Homogeneous transforms of the link frames in the base frame, shape (n + 1, 4, 4).

    Entry 0 is the base frame {0}, entry k the D-H frame of link k, Eq. (2);
    translations in m. q in rad.
    """
    n = model.n_joints
    w = np.zeros(L.W_SIZE)
    y = _state(model, q, np.zeros(n))
    arm_state(loop_choice(model), y, pack(model), w, L.OUTPUTS)
    T = np.zeros((n + 1, 4, 4))
    T[:, :3, :3] = w[L.W_R:L.W_R + 9 * L.NF].reshape(L.NF, 3, 3)[:n + 1]
    T[:, :3, 3] = w[L.W_O:L.W_O + 3 * L.NF].reshape(L.NF, 3)[:n + 1]
    T[:, 3, 3] = 1.0
    return T


def cuff_jacobians(model: Model, q: Any) -> tuple[np.ndarray, np.ndarray]:
    """Position Jacobians J_i (m/rad, shape (cuffs, 3, n)) of the cuffs' points of
    application, and their links' rotations R_i^0 (shape (cuffs, 3, 3)); q in rad."""
    T = forward_kinematics(model, q)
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
    """The closed-loop right-hand side as ``f(t, y)``, e.g. for ``scipy.integrate``.

    Parameters
    ----------
    model : Model

    Returns
    -------
    callable
        ``f(t, y) -> dy/dt`` with t in s (the controller acts from
        ``scenario.t_switch``) and y laid out as :func:`initial_state`'s; dy/dt holds
        the joint speeds (rad/s), accelerations (rad/s^2), current rates (A/s, if some
        L_a > 0) and the law state's rates (its unit per s, if the law has a state).
    """
    sys = loop_choice(model)
    p = pack(model)
    w = np.zeros(L.W_SIZE)

    def f(t: float, y: np.ndarray) -> np.ndarray:
        dy = np.empty_like(y, dtype=float)
        evaluate(sys, float(t), np.ascontiguousarray(y, dtype=float), p, w, dy,
                 float(t) >= p[L.T_SWITCH])
        return dy

    return f


def initial_state(model: Model) -> np.ndarray:
    """The state vector at t = 0, shape (n_state,).

    Per joint, in blocks: angles (rad), speeds (rad/s), then armature currents (A) only
    if some motor has L_a > 0, then the controller's own state only if its law has one
    (admittance's virtual speed, rad/s): 2 n, 3 n or 4 n entries.
    """
    p = pack(model)
    return p[L.Y0:L.Y0 + int(p[L.N_STATE])].copy()
