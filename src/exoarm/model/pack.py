"""Packing a :class:`~exoarm.model.params.Model` into the flat parameter vector."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from exoarm.model import layout as L
from exoarm.model.layout import CUFF_STRIDE, DH_STRIDE, MASS_STRIDE
from exoarm.model.params import Model
from exoarm.model.schema import check_controller_value

# Controller fields: each is one packed number, validated only as a finite number, and
# enters no other packed value. A batch that varies only these is packed once.
CONTROLLER_SLOTS = {"controller.H1": L.H1, "controller.H2": L.H2, "controller.a": L.CA,
                    "controller.b": L.CB, "controller.c": L.CC, "controller.P1": L.P1,
                    "controller.P2": L.P2}


def pack(model: Model) -> np.ndarray:
    """Return the model as a ``float64`` vector of length ``layout.SIZE``.

    Parameters
    ----------
    model : Model
        A validated model.

    Returns
    -------
    numpy.ndarray
        The packed parameters; unused slots are 0.
    """
    p = np.zeros(L.SIZE)
    arm, mot, sc, so, ctl, dis = (model.arm, model.motors, model.scenario, model.solver,
                                  model.controller, model.disturbance)
    n = model.n_joints
    p[L.N_JOINTS] = n
    p[L.N_ROWS] = len(arm.dh)
    p[L.N_CUFFS] = len(model.cuffs)
    p[L.N_MASSES] = len(arm.masses)
    p[L.VARIANT] = L.VARIANT_CODES[model.variant]
    p[L.METHOD] = L.METHOD_CODES[so.method]
    p[L.BEFORE_SWITCH] = L.BEFORE_SWITCH_CODES[sc.before_switch]
    p[L.HAS_INDUCTANCE] = float(any(x > 0.0 for x in mot.La))
    p[L.GRAVITY:L.GRAVITY + 3] = arm.gravity
    for i, r in enumerate(arm.dh):
        p[L.DH + DH_STRIDE * i: L.DH + DH_STRIDE * (i + 1)] = (
            r.a, r.alpha, r.d, r.offset, 0.0 if r.fixed else 1.0,
            np.cos(r.alpha), np.sin(r.alpha), np.cos(r.offset), np.sin(r.offset))
    for i, m in enumerate(arm.masses):
        p[L.MASSES + MASS_STRIDE * i: L.MASSES + MASS_STRIDE * (i + 1)] = (
            m.link - 1, m.mass, *m.position)
    for off, vec in ((L.LINK_INERTIA, arm.link_inertia), (L.MOTOR_INERTIA, arm.motor_inertia),
                     (L.FRICTION, arm.friction), (L.KT, mot.kt), (L.KE, mot.ke),
                     (L.RA, mot.Ra), (L.MU, mot.mu), (L.UMAX, mot.Umax), (L.LA, mot.La),
                     (L.THETA_DS, sc.theta_ds), (L.OMEGA_DS, sc.omega_ds),
                     (L.THETA0, sc.theta0), (L.OMEGA0, sc.omega0)):
        p[off:off + n] = vec
    # per-joint motor constants the kernels would otherwise divide out at every step
    kt, ke, Ra, mu = (np.array(v) for v in (mot.kt, mot.ke, mot.Ra, mot.mu))
    p[L.STALL:L.STALL + n] = mot.stall_torque
    p[L.MOTOR_GAIN:L.MOTOR_GAIN + n] = mu * kt / Ra
    p[L.BACK_EMF:L.BACK_EMF + n] = ke * mu
    for i, c in enumerate(model.cuffs):
        p[L.CUFFS + CUFF_STRIDE * i: L.CUFFS + CUFF_STRIDE * (i + 1)] = (
            c.link - 1, *c.position, *c.axis, c.joint - 1, c.lever, c.K, c.B, c.Fmax,
            c.K * c.lever / c.Fmax, c.B * c.lever / c.Fmax)
    for path, slot in CONTROLLER_SLOTS.items():
        p[slot] = getattr(ctl, path.removeprefix("controller."))
    p[L.D_AMP], p[L.D_FREQ], p[L.D_PHASE], p[L.D_OFFSET] = (
        dis.amplitude, dis.frequency, dis.phase, dis.offset)
    p[L.T_FINAL], p[L.T_SWITCH] = sc.T, sc.t_switch
    p[L.RTOL], p[L.ATOL], p[L.DT] = so.rtol, so.atol, so.dt
    p[L.SUBSTEPS], p[L.MAX_STEPS], p[L.REFINE] = so.substeps, so.max_steps, so.refine
    return p


def pack_batch(model: Model, rows: Sequence[Mapping[str, Any]]) -> np.ndarray:
    """One packed vector per override mapping, shape (len(rows), ``layout.SIZE``).

    Rows that override only controller fields (an optimizer's gains) are the model's
    packed vector with those slots set, after the check :func:`build_model` would apply;
    any other row is a re-validated ``model.with_overrides(row)`` packed anew. Both give
    the same vector (``tests/model/test_pack.py``).
    """
    base = pack(model)
    P = np.empty((len(rows), L.SIZE))
    for b, row in enumerate(rows):
        if all(path in CONTROLLER_SLOTS for path in row):
            P[b] = base
            for path, value in row.items():
                P[b, CONTROLLER_SLOTS[path]] = check_controller_value(model.name, path, value)
        else:
            P[b] = pack(model.with_overrides(row))
    return P
